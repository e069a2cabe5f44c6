"""PI: planning on known information (preliminary condition 2, Algorithm 1 STEP 3).

Unknown points count as allowed; known forbidden points and points outside X are
blocked.  The answer is either a shortest path (in moves) or "unreachable" with a
certificate: a set S of lattice points that holds exactly one endpoint and is
*closed*, i.e. every neighbour of every point of S is in S, known forbidden, or
outside X.  A checker verifies S by looking at neighbours only.

Search: two A* searches, one from each endpoint towards the other, advanced in
lockstep (always the one that has expanded fewer points).  The first to reach its
goal gives the path; the first to run out of open points has, as its closed set,
the certificate, so both work and certificate are bounded by the smaller side.

Each A* expands points in order of the key (f, h) with f = g + h, h the exact
obstacle-free distance (L1 for axis moves, L-infinity for full moves: admissible
and consistent).  With unit costs, g = f - h is fixed by the key, so points of one
key can be expanded as a NumPy batch (at most ``batch`` at a time) without losing
optimality; preferring small h among equal f makes the search dive towards the
goal.  State is dictionaries keyed by the touched points only: memory grows with
what the search touches, never with the lattice.  networkx is not used here
because its searches need the graph materialised, and the lattice (up to 10^9
points) must stay implicit.

Two planners share this search (option ``planner``, docs/model.md "PI"):

* ``astar`` (:class:`AStarPlanner`): every plan starts from the obstacle-free
  heuristic, as if nothing had been planned before;
* ``adaptive`` (:class:`AdaptivePlanner`): Adaptive A* (Koenig & Likhachev 2005).
  After a plan that finds a path of length L, every point s the forward side
  expanded, with its exact distance g(s) from the robot, gets the heuristic
  h(s) := max(h(s), F - g(s)), F = min(L, the smallest open key's f).  Since
  d(q^n, q^T) = L <= g(s) + d(s, q^T), this is a lower bound of d(s, q^T); it stays
  one when the known forbidden set grows (distances only grow) and when the robot
  moves (it is a bound on the distance to the target, not from the robot), and it
  keeps the heuristic consistent, so the next search still returns shortest paths
  and may still expand points of one key as a batch.  The table holds one target's
  distances: it is dropped when the target changes (a new Algorithm 1 call) or when
  the known set is not the one the table was learned on, grown (``per-call``
  memory starts each call with an empty set).
"""

from __future__ import annotations

import heapq
import itertools
from collections.abc import Set as AbstractSet
from dataclasses import dataclass, field

import numpy as np

from graspcert.reference.lattice import IntArray, Lattice, Point


@dataclass(frozen=True)
class Path:
    """PI result 1: a path from the current point to the target, both included."""

    points: list[Point]
    expanded: int


@dataclass(frozen=True)
class Unreachable:
    """PI result 2: no path on known information; ``points`` is the closed set."""

    contains: str  # "start" (the robot is sealed in) or "target" (the target is)
    points: list[Point]
    expanded: int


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
    learned: dict[int, int] | None = None  # learned heuristic (AdaptivePlanner), read only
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
        """The obstacle-free distance to the goal, raised to the learned values."""
        d = np.abs(coords - self.goal_coords)
        h: IntArray = d.sum(axis=-1) if self.lattice.adjacency == "axis" else d.max(axis=-1)
        if self.learned:
            got = self.learned.get
            up = np.fromiter(map(got, flat.tolist(), itertools.repeat(0)), np.int64, len(flat))
            h = np.maximum(h, up)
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

    def path_to_goal(self) -> list[int]:
        out = [self.goal]
        while self.closed[out[-1]] != -1:
            out.append(self.closed[out[-1]])
        out.reverse()
        return out


def _bidirectional(lat: Lattice, start: Point, target: Point, known: set[int], batch: int,
                   learned: dict[int, int] | None) -> tuple[Path | Unreachable, _Side]:
    """Both sides in lockstep; ``learned`` raises the forward side's heuristic."""
    s, t = lat.flat(start), lat.flat(target)
    fwd = _Side(lat, s, t, np.array(target, dtype=np.int64), batch, learned)
    bwd = _Side(lat, t, s, np.array(start, dtype=np.int64), batch)
    while True:
        side = fwd if fwd.expanded <= bwd.expanded else bwd
        if side.exhausted:
            pts = lat.unflat_many(np.array(sorted(side.closed), dtype=np.int64))
            return Unreachable(
                "start" if side is fwd else "target",
                [tuple(int(v) for v in row) for row in pts],
                fwd.expanded + bwd.expanded,
            ), fwd
        side.step(known)
        if side.found:
            flats = side.path_to_goal()
            if side is bwd:
                flats.reverse()
            pts = lat.unflat_many(np.array(flats, dtype=np.int64))
            return Path([tuple(int(v) for v in row) for row in pts],
                        fwd.expanded + bwd.expanded), fwd


@dataclass
class AStarPlanner:
    """PI as bidirectional lockstep A* on the implicit lattice (option ``astar``)."""

    lattice: Lattice
    batch: int = 256

    def plan(self, start: Point, target: Point, known: set[int]) -> Path | Unreachable:
        """Algorithm 1 STEP 3: L(q^n, q^T) avoiding ``known`` (flat indices), or a certificate."""
        if start == target:
            return Path([start], 0)
        return _bidirectional(self.lattice, start, target, known, self.batch, None)[0]


@dataclass
class AdaptivePlanner:
    """PI as :class:`AStarPlanner` whose forward heuristic learns (option ``adaptive``).

    State between plans: the learned table for one target, and the known set it was
    learned on with that set's size then.  The table is valid while the target stays
    and the known set only grows (see the module's docstring).
    """

    lattice: Lattice
    batch: int = 256
    learned: dict[int, int] = field(default_factory=dict)
    _target: Point | None = None
    _known: set[int] | None = None
    _known_size: int = 0

    def plan(self, start: Point, target: Point, known: set[int]) -> Path | Unreachable:
        """Algorithm 1 STEP 3, as :meth:`AStarPlanner.plan`, learning from each path found."""
        if target != self._target or known is not self._known or len(known) < self._known_size:
            self.learned = {}  # another target, or a known set that did not just grow
            self._target, self._known = target, known
        self._known_size = len(known)
        if start == target:
            return Path([start], 0)
        res, fwd = _bidirectional(self.lattice, start, target, known, self.batch, self.learned)
        if isinstance(res, Path):
            top = fwd.open_f(len(res.points) - 1)
            learned = self.learned
            for g, nodes in fwd.layers:
                if top - g > 0:
                    get = learned.get
                    learned.update((n, max(top - g, get(n, 0))) for n in nodes)
        return res


PLANNERS = ("adaptive", "astar")


def make_planner(name: str, lattice: Lattice) -> AStarPlanner | AdaptivePlanner:
    """The planner an ``options.planner`` value names."""
    if name == "astar":
        return AStarPlanner(lattice)
    if name == "adaptive":
        return AdaptivePlanner(lattice)
    raise ValueError(f"unknown planner {name!r}")
