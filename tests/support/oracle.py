"""An omniscient oracle (the random scenarios it is asked about: tests/support/strategies.py).

The oracle knows the whole world: a breadth-first search over the truly free lattice
from q0, asking the world about every point it reaches (the free points of q0's
component and the forbidden points on its border; a point that no free point of the
component neighbours cannot be in it, so it is never asked about).  The theorem says
the Algorithm grasps exactly when some target is in that component.
"""

from __future__ import annotations

import itertools
from collections.abc import Collection

import networkx as nx
import numpy as np

from graspcert.reference.lattice import Lattice, Point
from graspcert.reference.scenario import Scenario


def all_points(lat: Lattice) -> np.ndarray:
    return np.array(list(itertools.product(*(range(p) for p in lat.points))), dtype=np.int64)


def _search(sc: Scenario, stop_at: Collection[Point] = ()) -> tuple[set[Point], bool]:
    """Breadth-first from q0 over the truly free lattice, a wave at a time: the points
    first reached in a wave (the lattice neighbours, by ``lattice.moves``, of the free
    points found in the one before, not asked about before) go to the world in one
    batch.  Returns the free points found, and whether the search stopped because one
    of ``stop_at`` is among them (otherwise they are q0's whole free component)."""
    lat = sc.lattice
    moves = [tuple(m) for m in lat.moves.tolist()]
    q0 = tuple(sc.q0)
    seen, wave, found = {q0}, [q0], set()
    while wave:
        forb = sc.world.forbidden(np.array(wave, dtype=np.int64)).tolist()
        free = [p for p, f in zip(wave, forb, strict=True) if not f]
        if q0 in wave and q0 not in free:
            raise ValueError(f"q0 {q0} is forbidden: it has no free component")
        found.update(free)
        if any(t in found for t in stop_at):
            return found, True
        wave = []
        for p in free:
            for m in moves:
                q = tuple(a + b for a, b in zip(p, m, strict=True))
                if q not in seen and lat.contains(q):
                    seen.add(q)
                    wave.append(q)
    return found, False


def free_component(sc: Scenario) -> set[Point]:
    """The truly free lattice points reachable from q0 (full-knowledge BFS)."""
    return _search(sc)[0]


def reaches_a_target(sc: Scenario) -> bool:
    """Whether some target of B_T is in q0's free component (the BFS of
    :func:`free_component`, stopped at the first target it finds)."""
    return _search(sc, set(sc.targets))[1]


def shortest_free_moves(sc: Scenario, goal: Point) -> int:
    """Moves on the shortest truly free path from q0 to goal (full knowledge)."""
    comp = free_component(sc)
    g = nx.Graph()
    for p in comp:
        for m in sc.lattice.moves.tolist():
            q = tuple(a + b for a, b in zip(p, m, strict=True))
            if q in comp:
                g.add_edge(p, q)
    g.add_nodes_from(comp)
    return int(nx.shortest_path_length(g, sc.q0, goal))
