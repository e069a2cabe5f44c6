"""PI as bidirectional lockstep A* (option ``astar``): the baseline planner.

The planner as it was before the adaptive one (``reference/planner_adaptive.py``),
kept as the baseline (docs/model.md, "PI"): two A* searches, one from each endpoint
towards the other, advanced in lockstep (always the one that has expanded fewer
points).  The first to reach its goal gives the path, the one it met first (ties
among equal keys by push order); the first whose open list empties gives, as its
closed set, the certificate, the smaller side.  Keys are (f, h), h the
obstacle-free distance (L1 for axis moves, L-infinity for full moves); with unit
move costs all open points of one key are expanded together as a NumPy batch.
Every plan searches afresh.  State is dictionaries keyed by the touched points only:
memory grows with what the searches touch, never with the lattice.
"""

from __future__ import annotations

import heapq
from collections.abc import Set as AbstractSet
from dataclasses import dataclass, field

import numpy as np

from graspcert.reference.lattice import IntArray, Lattice, Point
from graspcert.reference.planner_contract import Path, Unreachable


def _first_new(flat: IntArray, *exclude: AbstractSet[int]) -> IntArray:
    """Indices (ascending) of the first occurrence of each value not in ``exclude``.

    Dictionary and ``filter`` calls run in C, so the cost per candidate stays far
    below a Python-level loop and there is no NumPy call overhead on small batches.
    """
    lst = flat.tolist()
    first = dict(zip(reversed(lst), range(len(lst) - 1, -1, -1), strict=True))
    for ex in exclude:
        for x in list(filter(ex.__contains__, first)):
            del first[x]
    idx = np.fromiter(first.values(), np.int64, len(first))
    idx.sort()
    return idx


@dataclass
class _Side:
    """One A* search from ``root`` towards ``goal``."""

    lattice: Lattice
    root: int
    goal: int
    goal_coords: IntArray
    batch: int
    closed: dict[int, int] = field(default_factory=dict)  # point -> parent (-1: root)
    layers: list[tuple[int, list[int]]] = field(default_factory=list)  # (g, points expanded)
    buckets: dict[tuple[int, int], list[tuple[IntArray, IntArray]]] = field(default_factory=dict)
    keys: list[tuple[int, int]] = field(default_factory=list)
    expanded: int = 0
    found: bool = False

    def __post_init__(self) -> None:
        root = np.array([self.root])
        h = self._h(self.lattice.unflat_many(root), root)
        self._push(int(h[0]), int(h[0]), root, np.array([-1]))

    def _h(self, coords: IntArray, flat: IntArray) -> IntArray:
        """The obstacle-free distance to the goal."""
        d = np.abs(coords - self.goal_coords)
        h: IntArray = d.sum(axis=-1) if self.lattice.adjacency == "axis" else d.max(axis=-1)
        return h

    def _push(self, f: int, h: int, nodes: IntArray, parents: IntArray) -> None:
        key = (f, h)
        if key not in self.buckets:
            self.buckets[key] = []
            heapq.heappush(self.keys, key)
        self.buckets[key].append((nodes, parents))

    @property
    def exhausted(self) -> bool:
        return not self.keys

    def step(self, known: set[int]) -> None:
        """Expand up to ``batch`` open points of the smallest key."""
        key = self.keys[0]
        chunks = self.buckets[key]
        nodes = np.concatenate([c[0] for c in chunks])
        parents = np.concatenate([c[1] for c in chunks])
        closed = self.closed
        keep = _first_new(nodes, closed.keys())
        nodes, parents = nodes[keep], parents[keep]
        take, rest = slice(0, self.batch), slice(self.batch, None)
        if len(nodes) > self.batch:
            self.buckets[key] = [(nodes[rest], parents[rest])]
        else:
            del self.buckets[key]
            heapq.heappop(self.keys)
        nodes, parents = nodes[take], parents[take]
        if len(nodes) == 0:
            return
        node_list = nodes.tolist()
        closed.update(zip(node_list, parents.tolist(), strict=True))
        self.expanded += len(nodes)
        f, h = key
        g = f - h
        self.layers.append((g, node_list))
        if self.goal in closed:
            self.found = True
            return
        lat = self.lattice
        coords = lat.unflat_many(nodes)
        nb = coords[:, None, :] + lat.moves[None, :, :]
        inside = lat.inside_mask(nb.reshape(-1, lat.dim))
        flat = (nodes[:, None] + (lat.moves @ lat.strides)[None, :]).reshape(-1)
        src = np.repeat(nodes, len(lat.moves))
        nbc = nb.reshape(-1, lat.dim)
        flat, src, nbc = flat[inside], src[inside], nbc[inside]
        ok = _first_new(flat, closed.keys(), known)
        flat, src, nbc = flat[ok], src[ok], nbc[ok]
        if len(flat) == 0:
            return
        hn = self._h(nbc, flat)
        for hv in np.unique(hn).tolist():
            sel = hn == hv
            self._push(g + 1 + hv, hv, flat[sel], src[sel])

    def open_f(self, bound: int) -> int:
        """The smallest f among the open keys (stale ones included), at most ``bound``."""
        return min(bound, self.keys[0][0]) if self.keys else bound

    def distances(self) -> list[tuple[int, int]]:
        return [(n, g) for g, nodes in self.layers for n in nodes]

    def path_to_goal(self) -> list[int]:
        out = [self.goal]
        while self.closed[out[-1]] != -1:
            out.append(self.closed[out[-1]])
        out.reverse()
        return out

def _bidirectional(lat: Lattice, start: Point, target: Point, known: set[int], batch: int,
                   ) -> Path | Unreachable:
    """``astar``'s search: both :class:`_Side` batches in lockstep; the first to
    reach its goal gives the path, the first to run out its closed set as the
    certificate."""
    s, t = lat.flat(start), lat.flat(target)
    fwd = _Side(lat, s, t, np.array(target, dtype=np.int64), batch)
    bwd = _Side(lat, t, s, np.array(start, dtype=np.int64), batch)
    while True:
        side = fwd if fwd.expanded <= bwd.expanded else bwd
        if side.exhausted:
            pts = lat.unflat_many(np.array(sorted(side.closed), dtype=np.int64))
            return Unreachable(
                "start" if side is fwd else "target",
                [tuple(int(v) for v in row) for row in pts],
                fwd.expanded + bwd.expanded,
            )
        side.step(known)
        if side.found:
            flats = side.path_to_goal()
            if side is bwd:
                flats.reverse()
            pts = lat.unflat_many(np.array(flats, dtype=np.int64))
            return Path([tuple(int(v) for v in row) for row in pts],
                        fwd.expanded + bwd.expanded)


@dataclass
class AStarPlanner:
    """PI as bidirectional lockstep A* on the implicit lattice (option ``astar``).

    The planner as it was before the adaptive one, kept as the baseline: every plan
    searches afresh and the path is the one the search met first (ties among equal
    keys by push order).
    """

    lattice: Lattice
    batch: int = 256

    def plan(self, start: Point, target: Point, known: set[int]) -> Path | Unreachable:
        """Algorithm 1 STEP 3: L(q^n, q^T) avoiding ``known`` (flat indices), or a certificate."""
        if start == target:
            return Path([start], 0)
        return _bidirectional(self.lattice, start, target, known, self.batch)

