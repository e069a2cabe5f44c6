"""PI that learns, with a fixed tie order (option ``adaptive``, the default).

docs/model.md ("PI", ``adaptive``) explains it in three parts:

1. the search (:class:`_NodeSide`, :func:`_meeting`): two A* searches from the two
   endpoints in lockstep, the forward one ``RATIO`` points per backward point, one
   point per step and newest first among equal keys, with partial expansion, the
   sides stopping where they meet;
2. the tie order (:class:`_TieOrder`, :func:`_tie_walk`, :class:`_Oracle`): the
   path among the shortest is fixed by the robot's most recent moves, each step
   decided exactly;
3. learning (Adaptive A*, Koenig & Likhachev 2005): a table of lower bounds of
   d(., q^T) from every plan for the same target, valid while the known set only
   grows;
4. small lattices (:meth:`AdaptivePlanner._by_layers`): exact breadth-first layers
   from q^T, a set of points as the bits of one integer (``reference/planner_bits.py``),
   stand in for 1 and 3, with the same paths and certificates.

Keys are (f, h), h the larger of the obstacle-free distance (L1 for axis moves,
L-infinity for full moves) and the learned bound.  State is dictionaries keyed by
the touched points only: memory grows with what the searches touch, never with the
lattice.
"""

from __future__ import annotations

import heapq
import itertools
import math
import operator
from dataclasses import dataclass, field

import numpy as np

from graspcert.reference.lattice import Lattice, Point
from graspcert.reference.planner_bits import BITS_LIMIT, BitLattice, bits_of, members
from graspcert.reference.planner_contract import Path, Unreachable

RATIO = 8  # adaptive: forward points expanded per backward point


@dataclass(frozen=True)
class _Steps:
    """The lattice's moves in one order, unpacked for a per-point loop.

    For axis moves, ``table`` holds per move (joint, the joint's value from which
    the move leaves X, flat delta, sign, move index), so that a point's successors
    and their obstacle-free distances come from its own values without a bounds
    test per joint.
    """

    ids: list[int]  # indices into Lattice.moves, in this order
    moves: list[list[int]]
    deltas: list[int]
    table: list[tuple[int, int, int, int, int]]  # axis adjacency only
    sizes: list[int]

    @staticmethod
    def of(lattice: Lattice, order: list[int]) -> _Steps:
        moves = lattice.moves[order].tolist()
        deltas = (lattice.moves[order] @ lattice.strides).tolist()
        sizes = list(lattice.points)
        table = []
        if lattice.adjacency == "axis":
            for mv, delta, m in zip(moves, deltas, order, strict=True):
                j = next(k for k, d in enumerate(mv) if d)
                table.append((j, 0 if mv[j] < 0 else sizes[j] - 1, delta, mv[j], m))
        return _Steps(list(order), moves, deltas, table, sizes)

    def reordered(self, order: list[int]) -> _Steps:
        """The same moves in ``order`` (indices into Lattice.moves); ``self`` must be
        in the lattice's order."""
        return _Steps(list(order), [self.moves[m] for m in order],
                      [self.deltas[m] for m in order],
                      [self.table[m] for m in order] if self.table else [], self.sizes)


def _axis_successors(steps: _Steps, n: int, c: list[int],
                     goal: list[int]) -> list[tuple[int, int, int]]:
    """:func:`_successors` for axis moves: a move changes the L1 distance by one."""
    h0 = sum(map(abs, map(operator.sub, c, goal)))
    return [(n + delta, h0 + 1 if (c[j] - goal[j]) * d >= 0 else h0 - 1, m)
            for j, edge, delta, d, m in steps.table if c[j] != edge]


def _successors(steps: _Steps, n: int, c: list[int], goal: list[int],
                axis: bool) -> list[tuple[int, int, int]]:
    """(neighbour, its obstacle-free distance to ``goal``, move) for every move that
    stays in X, in the order of ``steps``."""
    if axis:
        return _axis_successors(steps, n, c, goal)
    sizes = steps.sizes
    out = []
    for mv, delta, m in zip(steps.moves, steps.deltas, steps.ids, strict=True):
        nc = [a + d for a, d in zip(c, mv, strict=True)]
        if all(0 <= v < q for v, q in zip(nc, sizes, strict=True)):
            out.append((n + delta, max(abs(a - b) for a, b in zip(nc, goal, strict=True)), m))
    return out


class _Frame:
    """Flat index to joint values, and obstacle-free distances to one goal point
    (L1 for axis moves, L-infinity for full moves)."""

    def __init__(self, lattice: Lattice, goal: int) -> None:
        self.pairs = list(zip(lattice.strides.tolist(), lattice.points, strict=True))
        self.axis = lattice.adjacency == "axis"
        self.goal = self.coords(goal)

    def coords(self, n: int) -> list[int]:
        return [(n // s) % p for s, p in self.pairs]

    def free(self, n: int) -> int:
        d = map(abs, map(operator.sub, self.coords(n), self.goal))
        return sum(d) if self.axis else max(d)


class _NodeSide:
    """One A* search from ``root`` towards ``goal``, one point at a time.

    The same keys as ``astar``'s search (``planner_astar._Side``: f, then h), but a
    single point per step and, among equal keys, the last pushed first: the search
    dives along one line towards the goal instead of widening a whole plateau, which
    is what a learned heuristic needs to pay off.  h is the larger of the
    obstacle-free distance and the learned bound in ``bounds``; those need not be
    consistent, so a point reached again with fewer moves is re-opened.

    Each point closed here that the other side has reached is a meeting: g here
    plus g there is the length of a real path; the least is kept in ``meet``
    (shared by both sides) for :func:`_meeting`.
    """

    def __init__(self, lattice: Lattice, steps: _Steps, root: int, goal: int,
                 meet: list[int], bounds: dict[int, int] | None = None) -> None:
        self.root, self.goal = root, goal
        self.bounds = bounds if bounds is not None else {}
        self.frame = _Frame(lattice, goal)
        self.steps = steps  # the lattice's moves in its own order
        self.meet = meet  # [length, point] of the shortest path through a meeting so far
        self.other: _NodeSide = self
        self.closed: dict[int, int] = {}  # point -> g when it was (last) closed
        self.g = {root: 0}  # point -> the fewest moves from the root found so far
        self.parent = {root: -1}
        h = max(self.frame.free(root), self.bounds.get(root, 0))
        self.heap = [(h, h, 0, root)]
        self._seq = 0
        self.expanded = 0

    @property
    def exhausted(self) -> bool:
        return not self.heap

    def lower(self) -> int | float:
        """A lower bound of d(root, goal): the least key in the queue.  With an
        admissible h some open point on a shortest path has f at most d(root, goal)
        (a point waiting with neighbours left has, as its key, their least f)."""
        return self.heap[0][0] if self.heap else math.inf

    def step(self, known: set[int]) -> None:
        """Expand the entry of the smallest key (the newest among equals).

        Partial expansion (Yoshizumi, Miura & Ishida 2000): an entry of key f pushes
        only the neighbours of key at most f; the point goes back into the queue,
        keyed by the least key of the others.  A neighbour whose obstacle-free key
        is already over f is left without a look-up.  On a plateau most neighbours
        lead away from the goal and are never pushed.  A point is closed at its
        first entry; while neighbours are left it has an entry, so a side that ran
        out has a closed set closed under neighbours (the certificate).
        """
        heap, closed, gmap = self.heap, self.closed, self.g
        f, h, _, n = heapq.heappop(heap)
        g = f - h
        if g > gmap[n]:
            return  # stale: reached again with fewer moves since
        if n not in closed:  # its first entry at this g (a later one: neighbours left)
            closed[n] = g
            self.expanded += 1
            there = self.other.g.get(n)
            if there is not None and g + there < self.meet[0]:
                self.meet[0], self.meet[1] = g + there, n
        fr = self.frame
        c = fr.coords(n)
        goal, parent, bget, push = fr.goal, self.parent, self.bounds.get, heapq.heappush
        g1 = g + 1
        rest = -1  # the least key of the neighbours left for later
        seq = self._seq
        if fr.axis:  # the loop below with _axis_successors unrolled: the hot spot of PI
            h0 = sum(map(abs, map(operator.sub, c, goal)))
            for j, edge, delta, d, _ in self.steps.table:
                cj = c[j]
                if cj == edge:
                    continue
                hn = h0 + 1 if (cj - goal[j]) * d >= 0 else h0 - 1
                if g1 + hn > f:
                    if rest < 0 or g1 + hn < rest:
                        rest = g1 + hn
                    continue
                nb = n + delta
                if nb in known:
                    continue
                old = gmap.get(nb)
                if old is not None and old <= g1:
                    continue
                hb = bget(nb, 0)
                if hb > hn:
                    hn = hb
                    if g1 + hn > f:
                        if rest < 0 or g1 + hn < rest:
                            rest = g1 + hn
                        continue
                if old is not None and nb in closed:
                    del closed[nb]
                gmap[nb] = g1
                parent[nb] = n
                seq -= 1
                push(heap, (g1 + hn, hn, seq, nb))
            succ = []
        else:
            succ = _successors(self.steps, n, c, goal, False)
        for nb, hn, _ in succ:
            if g1 + hn > f:  # left for later, on its obstacle-free key
                if rest < 0 or g1 + hn < rest:
                    rest = g1 + hn
                continue
            if nb in known:
                continue
            old = gmap.get(nb)
            if old is not None and old <= g1:
                continue
            hb = bget(nb, 0)
            if hb > hn:
                hn = hb
                if g1 + hn > f:
                    if rest < 0 or g1 + hn < rest:
                        rest = g1 + hn
                    continue
            if old is not None and nb in closed:  # re-opened
                del closed[nb]
            gmap[nb] = g1
            parent[nb] = n
            seq -= 1
            push(heap, (g1 + hn, hn, seq, nb))
        if rest >= 0:
            seq -= 1
            push(heap, (rest, rest - g, seq, n))
        self._seq = seq

    def chain(self, n: int) -> list[int]:
        """The parents from ``n`` back to the root."""
        out = [n]
        while self.parent[out[-1]] != -1:
            out.append(self.parent[out[-1]])
        return out


def _meeting(lat: Lattice, steps: _Steps, s: int, t: int, known: set[int],
             bounds: dict[int, int], ratio: int,
             ) -> tuple[list[int] | Unreachable, _NodeSide, _NodeSide]:
    """``adaptive``'s search: :class:`_NodeSide` from both ends in lockstep, the
    forward one ``ratio`` points per backward point and raised to ``bounds``.

    It stops as soon as the shortest path through a meeting is no longer than a
    lower bound of either side (:meth:`_NodeSide.lower`): that path is then a
    shortest one.  If a side runs out first there is no path; the certificate is
    the smaller closed side: if the forward side runs out first, the backward side
    goes on until it has as many points or runs out too.

    Returns the path's flat indices, or the certificate, and both sides.
    """
    meet: list[int] = [lat.size + 1, -1]
    fwd, bwd = _NodeSide(lat, steps, s, t, meet, bounds), _NodeSide(lat, steps, t, s, meet)
    fwd.other, bwd.other = bwd, fwd
    while True:
        if meet[1] >= 0 and meet[0] <= max(fwd.lower(), bwd.lower()):
            x = meet[1]
            return fwd.chain(x)[::-1] + bwd.chain(x)[1:], fwd, bwd
        side = fwd if fwd.expanded <= ratio * bwd.expanded else bwd
        if side.exhausted:  # no path
            if side is fwd:  # the backward side may still be the smaller closed set
                while not bwd.exhausted and bwd.expanded < fwd.expanded:
                    bwd.step(known)
                side = bwd if bwd.exhausted else fwd
            pts = lat.unflat_many(np.array(sorted(side.closed), dtype=np.int64))
            return Unreachable("start" if side is fwd else "target",
                               [tuple(row) for row in pts.tolist()],
                               fwd.expanded + bwd.expanded), fwd, bwd
        side.step(known)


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
    steps: _Steps  # the lattice's moves in its own order
    exact: dict[int, int] = field(default_factory=dict)
    expanded: int = 0

    def __post_init__(self) -> None:
        self.frame = _Frame(self.lattice, self.target)

    def within(self, n: int, b: int, order: list[int]) -> bool:
        """Is there a path from ``n`` to the target of at most ``b`` moves?

        Callers ask only with ``b <= d(n, q^T)`` (the walk's b is a lower bound by
        the triangle inequality), so a yes means ``d(n, q^T) = b``.  A* bounded by
        f <= b, with re-opening (the learned bounds need not be consistent); among
        equal keys the last pushed first, pushed so that the point's own move and
        then ``order`` come first.  h is the exact distance where known, else the
        larger of the obstacle-free distance and the learned bound.  A path found
        makes its points exact; a failure teaches every point m reached with g(m)
        moves that d(m, q^T) >= b + 1 - g(m).
        """
        exact, bounds = self.exact, self.bounds
        eget, bget = exact.get, bounds.get
        e = eget(n)
        if e is not None:
            return e <= b
        fr = self.frame
        free = fr.free(n)
        known, goal, axis = self.known, fr.goal, fr.axis
        if axis and (b - free) % 2:
            b -= 1  # axis moves: every path from n to q^T has the parity of ``free``
        h0 = max(free, bget(n, 0))
        if h0 > b:
            return False
        push, pop = heapq.heappush, heapq.heappop
        prefs = self.orders.setdefault(tuple(order), {})
        g = {n: 0}
        parent = {n: -1}
        came = {n: -1}
        heap = [(h0, h0, 0, n)]
        seq = 0
        end = -1
        while heap:
            f, hm, _, m = pop(heap)
            gm = f - hm
            if gm > g[m]:
                continue  # stale: m was reached again with fewer moves
            self.expanded += 1
            e = eget(m)
            if e is not None and gm + e <= b:
                end = m
                break
            c = fr.coords(m)
            pm = came[m]
            steps = prefs.get(pm)
            if steps is None:  # the point's own move first, then ``order``; pushed last
                first = order if pm < 0 else [pm, *(x for x in order if x != pm)]
                steps = prefs[pm] = self.steps.reordered(first[::-1])
            g1 = gm + 1
            if axis:
                succ = _axis_successors(steps, m, c, goal)
            else:
                succ = _successors(steps, m, c, goal, False)
            for nb, hs, mv in succ:
                if g1 + hs > b or nb in known:  # over the bound even without obstacles
                    continue
                old = g.get(nb)
                if old is not None and old <= g1:
                    continue
                hn = eget(nb)
                if hn is None:
                    hn = bget(nb, 0)
                    if hs > hn:
                        hn = hs
                if g1 + hn > b:
                    continue
                g[nb] = g1
                parent[nb] = m
                came[nb] = mv
                seq -= 1
                push(heap, (g1 + hn, hn, seq, nb))
        if end < 0:
            # d(m, q^T) > b - g(m); with axis moves d(m, q^T) - (b - g(m)) is even
            low = b + 2 if axis else b + 1
            for m, gm in g.items():
                if low - gm > bget(m, 0):
                    bounds[m] = low - gm
            return False
        total = g[end] + exact[end]
        while end >= 0:
            exact[end] = total - g[end]
            end = parent[end]
        return True


@dataclass
class _Layers:
    """:func:`_tie_walk`'s oracle on a small lattice: ``reach[b]``, the set of points
    within b moves of q^T (``planner_bits.BitLattice.layers``), answers "d(n, q^T) <=
    b ?" exactly, as :class:`_Oracle` would."""

    reach: list[int]
    known: set[int]
    steps: _Steps
    frame: _Frame
    exact: dict[int, int] = field(default_factory=dict)  # none: every answer is a bit

    def within(self, n: int, b: int, order: list[int]) -> bool:
        return bool(self.reach[b] >> n & 1)


def _tie_walk(lat: Lattice, start: int, length: int, order: list[int],
              oracle: _Oracle | _Layers) -> list[int]:
    """PI's tie order: the shortest path that takes, at every step, the first move of
    ``order`` (the robot's moves, most recently made first) that stays on a
    shortest path; the move taken becomes the most recent.

    The path depends only on (start, target, known set, order), never on how the
    distances were found: each candidate is decided exactly by the oracle.
    """
    order = list(order)
    deltas = (lat.moves @ lat.strides).tolist()
    inside = oracle.steps  # per move: does it stay in X?
    known, exact = oracle.known, oracle.exact
    out = [start]
    cur = start
    for k in range(1, length + 1):
        c = oracle.frame.coords(cur)
        b = length - k
        for j, m in enumerate(order):
            if inside.table:
                joint, edge, _, _, _ = inside.table[m]
                if c[joint] == edge:
                    continue
            elif not all(0 <= a + d < q for a, d, q in
                         zip(c, inside.moves[m], inside.sizes, strict=True)):
                continue
            nxt = cur + deltas[m]
            if nxt in known:
                continue
            e = exact.get(nxt)
            if (e <= b) if e is not None else oracle.within(nxt, b, order):
                del order[j]
                order.insert(0, m)
                break
        else:  # pragma: no cover - d(start, target) = length, so a step always exists
            raise AssertionError("no step along a shortest path")
        cur = nxt
        out.append(cur)
    return out


@dataclass
class AdaptivePlanner:
    """PI that learns, with the tie order (option ``adaptive``, the default).

    State between plans: ``bounds``, lower bounds of d(., q^T) for one target, valid
    while the known set only grows (distances only grow); ``orders``, move orders
    unpacked for the per-point loops; the robot's move order (:class:`_TieOrder`).
    Each plan (Algorithm 1 STEP 3):

    1. :func:`_meeting`: both sides of :class:`_NodeSide` in lockstep (forward
       ``ratio`` points per backward point), the forward heuristic raised to
       ``bounds``: L = d(q^n, q^T), or the certificate;
    2. the tie walk (:func:`_tie_walk`) picks the path among the shortest;
    3. learning (Adaptive A*, Koenig & Likhachev 2005): each point s the forward
       side closed gets L - g(s) (a lower bound since L <= g(s) + d(s, q^T)); each
       exact distance the walk met is kept as a bound, and so is what its failed
       questions taught.

    On a lattice of at most ``layers_limit`` points (:data:`BITS_LIMIT`) 1 and 2 are
    breadth-first layers from q^T instead, a whole layer at a time
    (:meth:`_by_layers`, ``reference/planner_bits.py``): the same paths and
    certificates, and nothing to learn.
    """

    lattice: Lattice
    ratio: int = RATIO
    layers_limit: int = BITS_LIMIT  # lattices of at most this many points: by layers
    bounds: dict[int, int] = field(default_factory=dict)
    orders: dict[tuple[int, ...], dict[int, _Steps]] = field(default_factory=dict)
    ties: _TieOrder = field(default_factory=_TieOrder)
    _target: Point | None = None
    _known: set[int] | None = None
    _known_size: int = 0
    _steps: _Steps | None = None
    _bits: BitLattice | None = None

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
        if self._steps is None:
            self._steps = _Steps.of(lat, list(range(len(lat.moves))))
        steps = self._steps
        if lat.size <= self.layers_limit:
            res = self._by_layers(lat.flat(start), lat.flat(target), known, order, steps)
            if res is not None:
                return self.ties.after(res)
        flats, fwd, bwd = _meeting(lat, steps, lat.flat(start), lat.flat(target), known,
                                   bounds, self.ratio)
        if isinstance(flats, Unreachable):
            return self.ties.after(flats)
        length = len(flats) - 1
        get = bounds.get
        bounds.update([(n, length - g) for n, g in fwd.closed.items() if length - g > get(n, 0)])
        oracle = _Oracle(lat, lat.flat(target), known, bounds, self.orders, steps)
        oracle.exact.update(bwd.closed)  # the backward side has a consistent h: exact
        oracle.exact.update((n, length - i) for i, n in enumerate(flats))
        walked = _tie_walk(lat, flats[0], length, order, oracle)
        bounds.update([(n, d) for n, d in oracle.exact.items() if d > get(n, 0)])
        pts = lat.unflat_many(np.array(walked, dtype=np.int64))
        return self.ties.after(Path([tuple(row) for row in pts.tolist()],
                                    fwd.expanded + bwd.expanded + oracle.expanded))



    def _by_layers(self, s: int, t: int, known: set[int], order: list[int],
                   steps: _Steps) -> Path | Unreachable | None:
        """A plan on a small lattice (docs/model.md "PI", small lattices): layers from
        q^T (``reference/planner_bits.py``) give L and answer every question of the
        tie walk, so the path is the search's (the walk's rule alone decides it).
        No path: the smaller component, as :func:`_meeting` gives it.  Its forward
        side closes at least |C_robot| points (exactly, without learned bounds: then
        both heuristics are consistent), the backward one exactly |C_T|; it gives
        C_T iff the backward side runs out first, or before it has as many points as
        the forward one when that runs out.  None, the search decides: an endpoint
        known forbidden, C_robot smaller with learned bounds, components of one size
        (the backward side's queue decides), or too many layers (``LAYER_BITS``).
        """
        if s in known or t in known:
            return None
        lat = self.lattice
        if self._bits is None:
            self._bits = BitLattice(lat)
        bl = self._bits
        free = bl.all & ~bits_of(known, lat.size)
        reach = bl.layers(t, free, s)
        if reach is None:
            return None
        seen = reach[-1].bit_count()
        if not reach[-1] >> s & 1:
            mine = bl.layers(s, free)
            own = -1 if mine is None else mine[-1].bit_count()
            if seen < own:  # C_T, whatever was learned: |C_T| < |C_robot| <= forward's
                side, which = reach, "target"
            elif mine is not None and seen > own and not self.bounds:
                side, which = mine, "start"
            else:
                return None
            pts = lat.unflat_many(members(side[-1], lat.size))
            return Unreachable(which, [tuple(row) for row in pts.tolist()], seen + own)
        walked = _tie_walk(lat, s, len(reach) - 1, order,
                           _Layers(reach, known, steps, _Frame(lat, t)))
        pts = lat.unflat_many(np.array(walked, dtype=np.int64))
        return Path([tuple(row) for row in pts.tolist()], seen)
