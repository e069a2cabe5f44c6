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
goal.  A closed point's g is its exact distance from the side's root.

Which shortest path (docs/model.md "PI", the tie order): not the one the search met
first, but one walked from the robot through the winning side's closed points, each
step the first move that stays on a shortest path in the order of the robot's moves
most recently made first (:class:`_TieOrder`, :func:`_walk`): the robot keeps going
the way it went instead of switching among equal detours.  State is dictionaries
keyed by the touched points only: memory grows with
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
import numpy.typing as npt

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
    closed: dict[int, int] = field(default_factory=dict)  # point -> g, its exact distance
    layers: list[tuple[int, list[int]]] = field(default_factory=list)  # (g, points expanded)
    buckets: dict[tuple[int, int], list[IntArray]] = field(default_factory=dict)
    keys: list[tuple[int, int]] = field(default_factory=list)
    expanded: int = 0
    found: bool = False

    def __post_init__(self) -> None:
        root = np.array([self.root])
        h = self._h(self.lattice.unflat_many(root), root)
        self._push(int(h[0]), int(h[0]), root)

    def _h(self, coords: IntArray, flat: IntArray) -> IntArray:
        """The obstacle-free distance to the goal, raised to the learned values."""
        d = np.abs(coords - self.goal_coords)
        h: IntArray = d.sum(axis=-1) if self.lattice.adjacency == "axis" else d.max(axis=-1)
        if self.learned:
            got = self.learned.get
            up = np.fromiter(map(got, flat.tolist(), itertools.repeat(0)), np.int64, len(flat))
            h = np.maximum(h, up)
        return h

    def _push(self, f: int, h: int, nodes: IntArray) -> None:
        key = (f, h)
        if key not in self.buckets:
            self.buckets[key] = []
            heapq.heappush(self.keys, key)
        self.buckets[key].append(nodes)

    @property
    def exhausted(self) -> bool:
        return not self.keys

    def step(self, known: set[int]) -> None:
        """Expand up to ``batch`` open points of the smallest key."""
        key = self.keys[0]
        chunks = self.buckets[key]
        nodes = np.concatenate(chunks)
        closed = self.closed
        nodes = nodes[_first_new(nodes, closed.keys())]
        if len(nodes) > self.batch:
            self.buckets[key] = [nodes[self.batch:]]
            nodes = nodes[:self.batch]
        else:
            del self.buckets[key]
            heapq.heappop(self.keys)
        if len(nodes) == 0:
            return
        node_list = nodes.tolist()
        f, h = key
        g = f - h
        closed.update(dict.fromkeys(node_list, g))
        self.expanded += len(nodes)
        self.layers.append((g, node_list))
        if self.goal in closed:
            self.found = True
            return
        lat = self.lattice
        coords = lat.unflat_many(nodes)
        nb = coords[:, None, :] + lat.moves[None, :, :]
        inside = lat.inside_mask(nb.reshape(-1, lat.dim))
        flat = (nodes[:, None] + (lat.moves @ lat.strides)[None, :]).reshape(-1)
        nbc = nb.reshape(-1, lat.dim)
        flat, nbc = flat[inside], nbc[inside]
        ok = _first_new(flat, closed.keys(), known)
        flat, nbc = flat[ok], nbc[ok]
        if len(flat) == 0:
            return
        hn = self._h(nbc, flat)
        for hv in np.unique(hn).tolist():
            self._push(g + 1 + hv, hv, flat[hn == hv])

    def open_f(self, bound: int) -> int:
        """The smallest f among the open keys (stale ones included), at most ``bound``."""
        return min(bound, self.keys[0][0]) if self.keys else bound


def _neighbours(lat: Lattice, nodes: IntArray) -> tuple[IntArray, npt.NDArray[np.bool_]]:
    """Flat codes of every move from every node (rows), and which of them lie in X."""
    coords = lat.unflat_many(nodes)
    nb = coords[:, None, :] + lat.moves[None, :, :]
    inside = lat.inside_mask(nb.reshape(-1, lat.dim)).reshape(len(nodes), len(lat.moves))
    flat: IntArray = nodes[:, None] + (lat.moves @ lat.strides)[None, :]
    return flat, inside


def _walk(lat: Lattice, side: _Side, forward: bool, start: int, target: int,
          order: list[int]) -> list[int]:
    """The shortest path the tie order picks, through points ``side`` closed.

    A closed point's g is its exact distance from the side's root.  If the forward
    side reached the target, the points on a shortest path are found by a sweep back
    from the target, layer by layer (a point of g = k adjacent to one of the layer
    k + 1); if the backward side reached the robot, a neighbour is one step closer
    along a shortest path exactly when its g (its distance to the target) is one less.
    From the robot, each step takes the first move of ``order`` (most recently made
    first) that stays on a shortest path, and that move becomes the most recent.
    """
    closed = side.closed
    length = closed[side.goal]
    if forward:
        by_g: dict[int, list[int]] = {}
        for g, nodes in side.layers:
            by_g.setdefault(g, []).extend(nodes)
        layer = np.array([target], dtype=np.int64)
        dag = {length: {target}}
        for k in range(length - 1, -1, -1):
            cand = np.array(by_g.get(k, []), dtype=np.int64)
            if len(cand):
                flat, inside = _neighbours(lat, cand)
                hit = (np.isin(flat, layer) & inside).any(axis=1)
                layer = cand[hit]
            else:
                layer = cand
            dag[k] = set(layer.tolist())

        def on_path(k: int, n: int) -> bool:
            return n in dag[k]
    else:
        def on_path(k: int, n: int) -> bool:
            return closed.get(n) == length - k

    order = list(order)
    moves = lat.moves.tolist()
    deltas = (lat.moves @ lat.strides).tolist()
    sizes = lat.points
    out = [start]
    cur = start
    for k in range(1, length + 1):
        ks = lat.unflat(cur)
        for j, m in enumerate(order):
            if not all(0 <= a + d < n for a, d, n in zip(ks, moves[m], sizes, strict=True)):
                continue
            nxt = cur + deltas[m]
            if on_path(k, nxt):
                del order[j]
                order.insert(0, m)
                break
        else:  # pragma: no cover - the closed g are exact, so a step always exists
            raise AssertionError("no step along a shortest path")
        cur = nxt
        out.append(cur)
    return out


def _bidirectional(lat: Lattice, start: Point, target: Point, known: set[int], batch: int,
                   learned: dict[int, int] | None,
                   order: list[int]) -> tuple[Path | Unreachable, _Side]:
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
            flats = _walk(lat, side, side is fwd, s, t, order)
            pts = lat.unflat_many(np.array(flats, dtype=np.int64))
            return Path([tuple(int(v) for v in row) for row in pts],
                        fwd.expanded + bwd.expanded), fwd


@dataclass
class _TieOrder:
    """The robot's moves, most recently made first: PI's order among shortest paths.

    It starts as the lattice's move order (``Lattice.moves``, lexicographic: the
    negative step of the first joint first) and learns from the last path returned:
    when the next plan starts on it, the robot has made its moves up to there.
    """

    order: list[int] = field(default_factory=list)
    last: list[Point] = field(default_factory=list)

    def before(self, lat: Lattice, start: Point) -> list[int]:
        """The order for a plan from ``start``, after the moves made along the last path."""
        if not self.order:
            self.order = list(range(len(lat.moves)))
        if start in self.last:
            index = {tuple(m): i for i, m in enumerate(lat.moves.tolist())}
            upto = self.last[:self.last.index(start) + 1]
            for a, b in itertools.pairwise(upto):
                m = index[tuple(y - x for x, y in zip(a, b, strict=True))]
                self.order.remove(m)
                self.order.insert(0, m)
        self.last = []
        return self.order

    def after(self, res: Path | Unreachable) -> Path | Unreachable:
        if isinstance(res, Path):
            self.last = res.points
        return res


@dataclass
class AStarPlanner:
    """PI as bidirectional lockstep A* on the implicit lattice (option ``astar``)."""

    lattice: Lattice
    batch: int = 256
    ties: _TieOrder = field(default_factory=_TieOrder)

    def plan(self, start: Point, target: Point, known: set[int]) -> Path | Unreachable:
        """Algorithm 1 STEP 3: L(q^n, q^T) avoiding ``known`` (flat indices), or a certificate."""
        order = self.ties.before(self.lattice, start)
        if start == target:
            return self.ties.after(Path([start], 0))
        res = _bidirectional(self.lattice, start, target, known, self.batch, None, order)[0]
        return self.ties.after(res)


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
    ties: _TieOrder = field(default_factory=_TieOrder)
    _target: Point | None = None
    _known: set[int] | None = None
    _known_size: int = 0

    def plan(self, start: Point, target: Point, known: set[int]) -> Path | Unreachable:
        """Algorithm 1 STEP 3, as :meth:`AStarPlanner.plan`, learning from each path found."""
        if target != self._target or known is not self._known or len(known) < self._known_size:
            self.learned = {}  # another target, or a known set that did not just grow
            self._target, self._known = target, known
        self._known_size = len(known)
        order = self.ties.before(self.lattice, start)
        if start == target:
            return self.ties.after(Path([start], 0))
        res, fwd = _bidirectional(self.lattice, start, target, known, self.batch,
                                  self.learned, order)
        if isinstance(res, Path):
            top = fwd.open_f(len(res.points) - 1)
            learned = self.learned
            get = learned.get
            for n, g in fwd.closed.items():
                if top - g > get(n, 0):
                    learned[n] = top - g
        return self.ties.after(res)


PLANNERS = ("adaptive", "astar")


def make_planner(name: str, lattice: Lattice) -> AStarPlanner | AdaptivePlanner:
    """The planner an ``options.planner`` value names."""
    if name == "astar":
        return AStarPlanner(lattice)
    if name == "adaptive":
        return AdaptivePlanner(lattice)
    raise ValueError(f"unknown planner {name!r}")
