"""PI: planning on known information (preliminary condition 2, Algorithm 1 STEP 3).

Unknown points count as allowed; known forbidden points and points outside X are
blocked.  The answer is either a shortest path (in moves) or "unreachable" with a
certificate: a set S of lattice points that holds exactly one endpoint and is
*closed*, i.e. every neighbour of every point of S is in S, known forbidden, or
outside X.  A checker verifies S by looking at neighbours only.

Both planners run two A* searches, one from each endpoint towards the other, in
lockstep; the first to reach its goal gives the length (and, for ``astar``, the
path); the first to run out of open points has, as its closed set, the
certificate, the smaller side (``adaptive``'s work within a factor ``RATIO``).
Keys are (f, h), h the obstacle-free distance (L1 for axis moves, L-infinity for
full moves) or a learned lower bound.
State is dictionaries keyed by the touched points only: memory grows with what the
searches touch, never with the lattice (up to 10^9 points, kept implicit; networkx
would need it materialised).  docs/model.md "PI" explains both planners:

* ``astar`` (:class:`AStarPlanner`, :class:`_Side`): the planner before issue 8,
  kept as the baseline; NumPy batches of one key, a fresh search every plan, the
  path the search met first;
* ``adaptive`` (:class:`AdaptivePlanner`, :class:`_NodeSide`, :class:`_Oracle`,
  :func:`_tie_walk`), the default: one point per step, newest first among equal
  keys; a table of lower bounds of d(., q^T) learned from every plan for the same
  target (Adaptive A*, Koenig & Likhachev 2005), valid while the known set only
  grows; and the path fixed by the tie order, each step decided exactly.
"""

from __future__ import annotations

import heapq
import itertools
from collections.abc import Set as AbstractSet
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from graspcert.reference.lattice import IntArray, Lattice, Point

RATIO = 4  # adaptive: forward points expanded per backward point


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


@dataclass(frozen=True)
class _Steps:
    """The lattice's moves in one order, unpacked for a per-point loop.

    For axis moves each entry also names its joint and sign, so that bounds and
    the obstacle-free distance are updated from the point's own values.
    """

    ids: list[int]  # indices into Lattice.moves, in this order
    moves: list[list[int]]
    deltas: list[int]
    axes: list[tuple[int, int]]  # (joint, +1 or -1); axis adjacency only
    sizes: list[int]

    @staticmethod
    def of(lattice: Lattice, order: list[int]) -> _Steps:
        moves = [lattice.moves[m].tolist() for m in order]
        deltas = [int(lattice.moves[m] @ lattice.strides) for m in order]
        axes = []
        if lattice.adjacency == "axis":
            for mv in moves:
                j = next(k for k, d in enumerate(mv) if d)
                axes.append((j, mv[j]))
        return _Steps(list(order), moves, deltas, axes, list(lattice.points))


def _successors(steps: _Steps, n: int, c: list[int], goal: list[int],
                axis: bool) -> list[tuple[int, int, int]]:
    """(neighbour, its obstacle-free distance to ``goal``, move) for every move that
    stays in X, in the order of ``steps``."""
    sizes = steps.sizes
    out = []
    if axis:
        h0 = sum(abs(a - b) for a, b in zip(c, goal, strict=True))
        for (j, d), delta, m in zip(steps.axes, steps.deltas, steps.ids, strict=True):
            v = c[j] + d
            if 0 <= v < sizes[j]:
                out.append((n + delta, h0 + 1 if (c[j] - goal[j]) * d >= 0 else h0 - 1, m))
        return out
    for mv, delta, m in zip(steps.moves, steps.deltas, steps.ids, strict=True):
        nc = [a + d for a, d in zip(c, mv, strict=True)]
        if all(0 <= v < q for v, q in zip(nc, sizes, strict=True)):
            out.append((n + delta, max(abs(a - b) for a, b in zip(nc, goal, strict=True)), m))
    return out


class _NodeSide:
    """One A* search from ``root`` towards ``goal``, one point at a time.

    The same keys as :class:`_Side` (f, then h), but a single point per step and,
    among equal keys, the last pushed first: the search dives along one line
    towards the goal instead of widening a whole plateau, which is what a learned
    heuristic needs to pay off.  Closed points keep their exact g.
    """

    def __init__(self, lattice: Lattice, root: int, goal: int,
                 bounds: dict[int, int] | None = None) -> None:
        self.lattice = lattice
        self.root, self.goal = root, goal
        self.bounds = bounds if bounds is not None else {}
        self._strides = lattice.strides.tolist()
        self._sizes = list(lattice.points)
        self._axis = lattice.adjacency == "axis"
        self._goal = self._coords(goal)
        self._steps = _Steps.of(lattice, list(range(len(lattice.moves))))
        self.closed: dict[int, int] = {}  # point -> g, its exact distance from the root
        self._g = {root: 0}
        self._parent = {root: -1}
        h = self._h(root, self._coords(root))
        self._heap = [(h, h, 0, root)]
        self._seq = 0
        self.expanded = 0
        self.found = False

    def _coords(self, n: int) -> list[int]:
        return [(n // s) % p for s, p in zip(self._strides, self._sizes, strict=True)]

    def _h(self, n: int, c: list[int]) -> int:
        d = [abs(a - b) for a, b in zip(c, self._goal, strict=True)]
        v = sum(d) if self._axis else max(d)
        return max(v, self.bounds.get(n, 0))

    @property
    def exhausted(self) -> bool:
        return not self._heap

    def step(self, known: set[int]) -> None:
        """Expand the open point of the smallest key (the newest among equals)."""
        heap, closed = self._heap, self.closed
        f, h, _, n = heapq.heappop(heap)
        g = f - h
        if g > self._g[n] or n in closed:
            return  # stale: reached again with fewer moves, or already expanded
        closed[n] = g
        self.expanded += 1
        if n == self.goal:
            self.found = True
            return
        c = self._coords(n)
        gmap, parent, bget = self._g, self._parent, self.bounds.get
        g1 = g + 1
        seq = self._seq
        for nb, hs, _ in _successors(self._steps, n, c, self._goal, self._axis):
            if nb in known or gmap.get(nb, g1 + 1) <= g1:
                continue
            if nb in closed:  # re-opened: learned bounds need not be consistent
                del closed[nb]
            gmap[nb], parent[nb] = g1, n
            hb = bget(nb, 0)
            hn = hs if hs >= hb else hb
            seq -= 1
            heapq.heappush(heap, (g1 + hn, hn, seq, nb))
        self._seq = seq

    def open_f(self, bound: int) -> int:
        """The smallest f among the open keys (stale ones included), at most ``bound``."""
        return min(bound, self._heap[0][0]) if self._heap else bound

    def distances(self) -> list[tuple[int, int]]:
        return list(self.closed.items())

    def path_to_goal(self) -> list[int]:
        out = [self.goal]
        while self._parent[out[-1]] != -1:
            out.append(self._parent[out[-1]])
        out.reverse()
        return out


def _bidirectional(lat: Lattice, start: Point, target: Point, known: set[int], batch: int,
                   bounds: dict[int, int] | None = None, ratio: int = 1,
                   ) -> tuple[Path | Unreachable, Any, Any]:
    """Both sides in lockstep, the forward one ``ratio`` points per backward point.

    The certificate is the smaller closed side: if the forward side runs out first,
    the backward side goes on until it has as many points or runs out too.

    Without ``bounds``: :class:`_Side` batches (``astar``); with them, :class:`_NodeSide`
    whose forward heuristic is raised to the learned bounds (``adaptive``).
    """
    s, t = lat.flat(start), lat.flat(target)
    fwd: Any
    bwd: Any
    if bounds is not None:
        fwd, bwd = _NodeSide(lat, s, t, bounds), _NodeSide(lat, t, s)
    else:
        fwd = _Side(lat, s, t, np.array(target, dtype=np.int64), batch)
        bwd = _Side(lat, t, s, np.array(start, dtype=np.int64), batch)
    while True:
        side = fwd if fwd.expanded <= ratio * bwd.expanded else bwd
        if side.exhausted and side is fwd and ratio > 1:
            # no path; the backward side may still be the smaller closed set
            while not bwd.exhausted and bwd.expanded < fwd.expanded:
                bwd.step(known)
            side = bwd if bwd.exhausted else fwd
        if side.exhausted:
            pts = lat.unflat_many(np.array(sorted(side.closed), dtype=np.int64))
            return Unreachable(
                "start" if side is fwd else "target",
                [tuple(int(v) for v in row) for row in pts],
                fwd.expanded + bwd.expanded,
            ), fwd, bwd
        side.step(known)
        if side.found:
            flats = side.path_to_goal()
            if side is bwd:
                flats.reverse()
            pts = lat.unflat_many(np.array(flats, dtype=np.int64))
            return Path([tuple(int(v) for v in row) for row in pts],
                        fwd.expanded + bwd.expanded), fwd, bwd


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
class _Oracle:
    """Exact answers to "d(n, q^T) <= b ?" on known information, for the tie walk.

    ``exact`` holds distances to the target known to be exact in this plan (points
    on shortest paths found so far, the backward side's closed points); ``bounds``
    is the planner's table of lower bounds of d(., q^T), which a failed question
    raises.  The answers never depend on either table: they only make the bounded
    searches smaller.
    """

    lattice: Lattice
    target: int
    known: set[int]
    bounds: dict[int, int]
    orders: dict[tuple[int, ...], dict[int, _Steps]]  # move orders unpacked, kept by the planner
    exact: dict[int, int] = field(default_factory=dict)
    expanded: int = 0

    def __post_init__(self) -> None:
        lat = self.lattice
        self._strides = lat.strides.tolist()
        self._sizes = list(lat.points)
        self._goal = self._coords(self.target)
        self._axis = lat.adjacency == "axis"

    def _coords(self, n: int) -> list[int]:
        return [(n // s) % p for s, p in zip(self._strides, self._sizes, strict=True)]

    def h(self, n: int, free: int) -> int:
        """A lower bound of d(n, q^T), given ``free``, the obstacle-free distance:
        exact if known, else the best bound learned."""
        if n in self.exact:
            return self.exact[n]
        return max(free, self.bounds.get(n, 0))

    def _free(self, n: int) -> int:
        d = [abs(a - b) for a, b in zip(self._coords(n), self._goal, strict=True)]
        return sum(d) if self._axis else max(d)

    def within(self, n: int, b: int, order: list[int]) -> bool:
        """Is there a path from ``n`` to the target of at most ``b`` moves?

        Callers ask only with ``b <= d(n, q^T)`` (the walk's b is a lower bound by
        the triangle inequality), so a yes means ``d(n, q^T) = b``.  A* bounded by
        f <= b, with re-opening (the learned bounds need not be consistent); among
        equal keys the last pushed first, pushed so that the point's own move and
        then ``order`` come first.  A path found makes its points exact; a failure
        teaches every point m reached with g(m) moves that d(m, q^T) >= b + 1 - g(m).
        """
        exact = self.exact
        if n in exact:
            return exact[n] <= b
        h0 = self.h(n, self._free(n))
        if h0 > b:
            return False
        known = self.known
        prefs = self.orders.setdefault(tuple(order), {})
        g = {n: 0}
        parent = {n: -1}
        came = {n: -1}
        heap = [(h0, h0, 0, n)]
        seq = 0
        end = -1
        while heap:
            f, hm, _, m = heapq.heappop(heap)
            gm = f - hm
            if gm > g[m]:
                continue  # stale: m was reached again with fewer moves
            self.expanded += 1
            if m in exact and gm + exact[m] <= b:
                end = m
                break
            c = self._coords(m)
            pm = came[m]
            steps = prefs.get(pm)
            if steps is None:  # the point's own move first, then ``order``; pushed last
                first = order if pm < 0 else [pm, *(x for x in order if x != pm)]
                steps = prefs[pm] = _Steps.of(self.lattice, first[::-1])
            g1 = gm + 1
            for nb, hs, mv in _successors(steps, m, c, self._goal, self._axis):
                if nb in known or g.get(nb, b + 1) <= g1:
                    continue
                hn = self.h(nb, hs)
                if g1 + hn > b:
                    continue
                g[nb], parent[nb], came[nb] = g1, m, mv
                seq -= 1
                heapq.heappush(heap, (g1 + hn, hn, seq, nb))
        if end < 0:
            bounds = self.bounds
            for m, gm in g.items():
                if b + 1 - gm > bounds.get(m, 0):
                    bounds[m] = b + 1 - gm
            return False
        total = g[end] + exact[end]
        while end >= 0:
            exact[end] = total - g[end]
            end = parent[end]
        return True


def _tie_walk(lat: Lattice, start: int, length: int, order: list[int],
              oracle: _Oracle) -> list[int]:
    """PI's tie order: the shortest path that takes, at every step, the first move of
    ``order`` (the robot's moves, most recently made first) that stays on a
    shortest path; the move taken becomes the most recent.

    The path depends only on (start, target, known set, order), never on how the
    distances were found: each candidate is decided exactly by the oracle.
    """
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
            if nxt not in oracle.known and oracle.within(nxt, length - k, order):
                del order[j]
                order.insert(0, m)
                break
        else:  # pragma: no cover - d(start, target) = length, so a step always exists
            raise AssertionError("no step along a shortest path")
        cur = nxt
        out.append(cur)
    return out


@dataclass
class AStarPlanner:
    """PI as bidirectional lockstep A* on the implicit lattice (option ``astar``).

    Today's A*, kept as the baseline (issue 8): every plan searches afresh and the
    path is the one the search met first (ties among equal keys by push order).
    """

    lattice: Lattice
    batch: int = 256

    def plan(self, start: Point, target: Point, known: set[int]) -> Path | Unreachable:
        """Algorithm 1 STEP 3: L(q^n, q^T) avoiding ``known`` (flat indices), or a certificate."""
        if start == target:
            return Path([start], 0)
        return _bidirectional(self.lattice, start, target, known, self.batch)[0]


@dataclass
class AdaptivePlanner:
    """PI that learns, with the tie order (option ``adaptive``, the default).

    State between plans: ``bounds``, lower bounds of d(., q^T) for one target, valid
    while the known set only grows (distances only grow); ``orders``, move orders
    unpacked for the per-point loops; the robot's move order (:class:`_TieOrder`).
    Each plan (Algorithm 1 STEP 3):

    1. both sides of :class:`_NodeSide` in lockstep (forward ``ratio`` points per
       backward point), the forward heuristic raised to ``bounds``: d(q^n, q^T), or
       the certificate;
    2. the tie walk (:func:`_tie_walk`) picks the path among the shortest;
    3. learning (Adaptive A*, Koenig & Likhachev 2005): each point s the forward
       side closed gets F - g(s), F = min(L, smallest open f) (a lower bound since
       L <= g(s) + d(s, q^T)); each exact distance the walk met is kept as a bound.
    """

    lattice: Lattice
    ratio: int = RATIO
    bounds: dict[int, int] = field(default_factory=dict)
    orders: dict[tuple[int, ...], dict[int, _Steps]] = field(default_factory=dict)
    ties: _TieOrder = field(default_factory=_TieOrder)
    _target: Point | None = None
    _known: set[int] | None = None
    _known_size: int = 0

    def plan(self, start: Point, target: Point, known: set[int]) -> Path | Unreachable:
        """Algorithm 1 STEP 3: L(q^n, q^T) avoiding ``known`` (flat indices), or a certificate."""
        if target != self._target or known is not self._known or len(known) < self._known_size:
            self.bounds = {}  # another target, or a known set that did not just grow
            self._target, self._known = target, known
        self._known_size = len(known)
        order = self.ties.before(self.lattice, start)
        if start == target:
            return self.ties.after(Path([start], 0))
        lat, bounds = self.lattice, self.bounds
        res, fwd, bwd = _bidirectional(lat, start, target, known, 0, bounds, self.ratio)
        if not isinstance(res, Path):
            return self.ties.after(res)
        length = len(res.points) - 1
        top = fwd.open_f(length)
        get = bounds.get
        bounds.update([(n, top - g) for n, g in fwd.distances() if top - g > get(n, 0)])
        oracle = _Oracle(lat, lat.flat(target), known, bounds, self.orders)
        oracle.exact.update(bwd.distances())
        flats = lat.flat_many(np.array(res.points, dtype=np.int64)).tolist()
        oracle.exact.update((n, length - i) for i, n in enumerate(flats))
        walked = _tie_walk(lat, flats[0], length, order, oracle)
        bounds.update([(n, d) for n, d in oracle.exact.items() if d > get(n, 0)])
        pts = lat.unflat_many(np.array(walked, dtype=np.int64))
        return self.ties.after(Path([tuple(int(v) for v in row) for row in pts],
                                    res.expanded + oracle.expanded))


PLANNERS = ("adaptive", "astar")


def make_planner(name: str, lattice: Lattice) -> AStarPlanner | AdaptivePlanner:
    """The planner an ``options.planner`` value names."""
    if name == "astar":
        return AStarPlanner(lattice)
    if name == "adaptive":
        return AdaptivePlanner(lattice)
    raise ValueError(f"unknown planner {name!r}")
