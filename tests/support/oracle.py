"""An omniscient oracle and random scenario builders.

The oracle knows the whole world: a breadth-first search over the truly free lattice
from q0, asking the world about every point it reaches (the free points of q0's
component and the forbidden points on its border; a point that no free point of the
component neighbours cannot be in it, so it is never asked about).  The theorem says
the Algorithm grasps exactly when some target is in that component.
"""

from __future__ import annotations

import itertools
from collections.abc import Collection
from typing import Any

import networkx as nx
import numpy as np
from hypothesis import strategies as st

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


# --------------------------------------------------------------------------------------
# random scenarios (mappings in the TOML structure, for reference.scenario.parse)


@st.composite
def cspace_scenarios(draw: Any, dims: tuple[int, int] = (2, 4)) -> dict[str, Any]:
    n = draw(st.integers(*dims))
    max_pts = {2: 12, 3: 7, 4: 5}[n]
    points = [draw(st.integers(3, max_pts)) for _ in range(n)]
    scale = draw(st.sampled_from([1.0, 0.1, 0.25, 0.3]))
    lower = [draw(st.sampled_from([0.0, -1.0, -0.7])) for _ in range(n)]
    upper = [lo + (p - 1) * scale for lo, p in zip(lower, points, strict=True)]
    adjacency = draw(st.sampled_from(["axis", "full"]))

    def coord(i: int) -> float:
        # quarter-steps, so that obstacle faces often fall exactly on lattice values
        return lower[i] + draw(st.integers(-1, 4 * (points[i] - 1) + 1)) * scale / 4

    obstacles: list[dict[str, Any]] = []
    for _ in range(draw(st.integers(0, 5))):
        if draw(st.booleans()):
            a = [coord(i) for i in range(n)]
            b = [coord(i) for i in range(n)]
            obstacles.append({"box": {"lower": [min(x, y) for x, y in zip(a, b, strict=True)],
                                      "upper": [max(x, y) for x, y in zip(a, b, strict=True)]}})
        else:
            obstacles.append({"ball": {"center": [coord(i) for i in range(n)],
                                       "radius": draw(st.integers(1, 8)) * scale / 4}})
    # sensor radius: at least one move (the diagonal for full adjacency), at most ~3 steps
    min_r = scale * (n**0.5 if adjacency == "full" else 1.0)
    radius = min_r * draw(st.sampled_from([1.0, 1.2, 1.5, 2.0, 3.0])) * (1 + 1e-9)
    start = [draw(st.integers(0, p - 1)) for p in points]
    n_targets = draw(st.integers(1, 4))
    targets = draw(
        st.lists(st.tuples(*(st.integers(0, p - 1) for p in points)),
                 min_size=1, max_size=n_targets, unique=True)
    )
    return {
        "name": "random-cspace",
        "space": {"lower": lower, "upper": upper, "points": points, "adjacency": adjacency},
        "robot": {"kind": "cspace"},
        "obstacles": obstacles,
        "sensor": {"radius": radius},
        "start": {"q": [lower[i] + start[i] * scale for i in range(n)]},
        "targets": {"configurations": [[lower[i] + t[i] * scale for i in range(n)]
                                       for t in targets]},
        "options": {"memory": draw(st.sampled_from(["persistent", "per-call"])),
                    "target_order": draw(st.sampled_from(["first", "nearest"]))},
    }


@st.composite
def arm_scenarios(draw: Any) -> dict[str, Any]:
    n = draw(st.integers(2, 3))
    points = draw(st.integers(13, 25)) if n == 2 else draw(st.integers(7, 11))
    lim = draw(st.sampled_from([3.0, 2.5, 3.14159]))
    links = [draw(st.sampled_from([0.5, 0.8, 1.0])) for _ in range(n)]
    obstacles: list[dict[str, Any]] = []
    for _ in range(draw(st.integers(0, 4))):
        cx = draw(st.integers(-20, 20)) / 10
        cy = draw(st.integers(-20, 20)) / 10
        if draw(st.booleans()):
            obstacles.append({"circle": {"center": [cx, cy],
                                         "radius": draw(st.integers(1, 5)) / 10}})
        else:
            w = draw(st.integers(1, 5)) / 10
            obstacles.append({"polygon": [[cx, cy], [cx + w, cy], [cx + w / 2, cy + w]]})
    step = 2 * lim / (points - 1)
    radius = step * (n**0.5 if draw(st.booleans()) else 1.0) * draw(st.sampled_from([1.0, 1.5]))
    radius *= 1 + 1e-9
    adjacency = "full" if radius >= step * n**0.5 and draw(st.booleans()) else "axis"
    start = [draw(st.integers(0, points - 1)) for _ in range(n)]
    targets = draw(st.lists(st.tuples(*(st.integers(0, points - 1) for _ in range(n))),
                            min_size=1, max_size=4, unique=True))
    return {
        "name": "random-arm",
        "space": {"lower": [-lim] * n, "upper": [lim] * n, "points": [points] * n,
                  "adjacency": adjacency},
        "robot": {"kind": "planar-arm", "links": links, "base": [0.0, 0.0],
                  "self_collision": draw(st.booleans())},
        "obstacles": obstacles,
        "sensor": {"radius": radius},
        "start": {"q": [-lim + k * step for k in start]},
        "targets": {"configurations": [[-lim + k * step for k in t] for t in targets]},
        "options": {"memory": draw(st.sampled_from(["persistent", "per-call"])),
                    "target_order": draw(st.sampled_from(["first", "nearest"]))},
    }
