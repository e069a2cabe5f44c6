"""The box X of inequality (1) as the trace's integer lattice, and the sensor ball Y.

A trace names configurations by lattice indices: joint ``i`` takes the indices
``0 .. points[i]-1`` and index ``k`` stands for the joint value
``lower[i] + k * (upper[i] - lower[i]) / (points[i] - 1)``.  Everything in this
module is integer or exact rational arithmetic, and every number of the header stands
for the decimal it is written as (its shortest round-trip form, see :func:`exact`), so
its answers carry no rounding.

Written for the verifier from the trace contract (docs/trace-format.md); it shares
no code with the producer.
"""

from __future__ import annotations

import itertools
import math
import operator
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from decimal import Decimal
from fractions import Fraction
from typing import TypeVar

import numpy as np
import numpy.typing as npt

Point = tuple[int, ...]
_T = TypeVar("_T")
IntRows = npt.NDArray[np.int64]

ADJACENCIES = ("axis", "full")


def exact(x: float) -> Fraction:
    """The rational a header number stands for: its shortest decimal form.

    The trace contract (docs/trace-format.md, ``stencil``) reads ``0.1`` as 1/10, not
    as the binary float next to it.
    """
    return Fraction(*ratio(x))  # as Fraction(repr), faster


def ratio(x: float) -> tuple[int, int]:
    """:func:`exact` as (numerator, denominator) in lowest terms, denominator > 0."""
    return Decimal(repr(float(x))).as_integer_ratio()


def _float_or_inf(x: Fraction) -> float:
    try:
        return float(x)
    except OverflowError:
        return math.inf


@dataclass(frozen=True)
class Lattice:
    """X = {lower <= q <= upper} sampled with ``points[i]`` values per joint (inequality (1))."""

    lower: tuple[float, ...]
    upper: tuple[float, ...]
    points: tuple[int, ...]
    adjacency: str
    steps: tuple[Fraction, ...] = field(init=False, repr=False)
    steps_float: tuple[float, ...] = field(init=False, repr=False)  # inf past float64

    def __post_init__(self) -> None:
        steps = tuple(
            (exact(u) - exact(lo)) / (p - 1)
            for lo, u, p in zip(self.lower, self.upper, self.points, strict=True)
        )
        object.__setattr__(self, "steps", steps)
        object.__setattr__(self, "steps_float", tuple(map(_float_or_inf, steps)))

    @property
    def n(self) -> int:
        """Number of joints."""
        return len(self.points)

    @property
    def size(self) -> int:
        """Number of lattice points (a Python int: it may be astronomically large)."""
        return math.prod(self.points)

    def inside(self, p: Sequence[int]) -> bool:
        """Inequality (1) on the lattice: ``0 <= p[i] < points[i]`` for every joint."""
        return min(p) >= 0 and all(map(operator.lt, p, self.points))

    def adjacent(self, a: Point, b: Point) -> bool:
        """One lattice move: one joint by one step (axis) or any joints by one step (full)."""
        if self.adjacency == "axis":
            total = 0
            for x, y in zip(a, b, strict=True):
                total += abs(x - y)
                if total > 1:
                    return False
            return total == 1
        biggest = max(abs(x - y) for x, y in zip(a, b, strict=True))
        return biggest == 1

    def distance(self, a: Point, b: Point) -> int:
        """Moves between a and b with no obstacles: L1 (axis) or L-infinity (full)."""
        d = [abs(x - y) for x, y in zip(a, b, strict=True)]
        return sum(d) if self.adjacency == "axis" else max(d)

    def moves(self) -> list[Point]:
        """The neighbour offsets: 2n (axis) or 3^n - 1 (full)."""
        if self.adjacency == "axis":
            return [tuple(d if j == i else 0 for j in range(self.n)) for i in range(self.n)
                    for d in (-1, 1)]
        return [m for m in itertools.product((-1, 0, 1), repeat=self.n) if any(m)]

    def value(self, axis: int, k: int) -> Fraction:
        """The exact joint value of index k on one axis."""
        return exact(self.lower[axis]) + k * self.steps[axis]


@dataclass(frozen=True)
class Ball:
    """The closed sensor ball of radius r in joint units, as integer offsets (condition 6).

    An offset d is in the ball iff sum_i (d_i * step_i)^2 <= r^2, decided exactly: the
    steps and r are scaled by a common denominator to integers ``scale[i]`` and
    ``radius``.  As the trace contract says, offsets with |d_i| >= points_i are left
    out: they can never land in X (``extent[i] = points_i - 1``).
    """

    scale: tuple[int, ...]
    radius: int
    extent: tuple[int, ...]

    @staticmethod
    def of(lattice: Lattice, r: float) -> Ball:
        fr = [*lattice.steps, exact(r)]
        den = math.lcm(*(f.denominator for f in fr))
        ints = [int(f * den) for f in fr]
        return Ball(tuple(ints[:-1]), ints[-1], tuple(p - 1 for p in lattice.points))

    def contains(self, d: Sequence[int]) -> bool:
        if any(abs(x) > e for x, e in zip(d, self.extent, strict=True)):
            return False
        r2 = self.radius * self.radius
        return sum((x * s) ** 2 for x, s in zip(d, self.scale, strict=True)) <= r2

    def holds(self, d: IntRows) -> npt.NDArray[np.bool_]:
        """Which offset rows lie in the ball, exactly.

        A float64 pass decides every offset whose sum of squares is off the sphere by
        more than a relative 1e-9: with every |d_i| < 2^52 and the scale, the radius and
        the sums of squares within float64's range, each term is exact to 3 ulp and the
        sum of n positive terms to (n + 3) ulp, far inside 1e-9.  Offsets in that band,
        or all of them when the numbers are out of range, are decided by :meth:`contains`.
        """
        n = len(self.scale)
        ext = np.array(self.extent, dtype=np.int64)
        out = np.asarray((np.abs(d) <= ext).all(axis=1), dtype=bool)
        fast = (max(self.scale) <= 1e100 and self.radius <= 1e100 and n <= 1_000
                and int(ext.max(initial=0)) < 1 << 52)
        if fast:
            s = np.array([float(x) for x in self.scale])
            r2 = float(self.radius) ** 2
            d2 = ((d * s) ** 2).sum(axis=1)
            band = out & (d2 > r2 * (1 - 1e-9)) & (d2 <= r2 * (1 + 1e-9))
            out &= d2 <= r2 * (1 - 1e-9)
        else:
            band, out = out, np.zeros(len(d), dtype=bool)
        for b in np.flatnonzero(band).tolist():
            out[b] = self.contains(d[b].tolist())
        return out

    def reach(self) -> tuple[int, ...]:
        """The largest |d_i| of an offset in the ball, per axis."""
        return tuple(min(self.radius // s, e) for s, e in zip(self.scale, self.extent,
                                                              strict=True))


def distinct(codes: IntRows) -> IntRows:
    """The distinct values of a 1-D integer array, increasing (by sorting: NumPy 2's
    hashing ``np.unique`` costs some 20 times more on the short arrays of a trace)."""
    out: IntRows = np.sort(codes, kind="stable")
    return out[np.concatenate(([True], out[1:] != out[:-1]))] if len(out) else out


def among(codes: IntRows, keep: IntRows) -> npt.NDArray[np.bool_]:
    """Which of ``codes`` are in ``keep`` (distinct codes, increasing): binary search."""
    if not len(keep):
        return np.zeros(codes.shape, dtype=bool)
    at = np.minimum(np.searchsorted(keep, codes), len(keep) - 1)
    out: npt.NDArray[np.bool_] = keep[at] == codes
    return out


class Codes:
    """Row-major integer codes of the lattice points, for batch set operations in numpy.

    Only points inside X may be encoded (the caller checks bounds first); X has at most
    2^62 points, so a code fits in int64.
    """

    BLOCK = 1 << 16  # neighbour rows looked at together
    SHORT = 12  # lists of at most this many points are handled point by point

    def __init__(self, lattice: Lattice, stencil: Sequence[Point],
                 stencil_rows: IntRows | None = None) -> None:
        n = lattice.n
        self.lattice = lattice
        self.n = n
        # what one event's lists became (rows, codes, ...), by list identity: an event
        # asks several checks about the same list; forgotten at the next event
        self._memo: dict[int, tuple[object, dict[object, object]]] = {}
        self.dims = np.array(lattice.points, dtype=np.int64)
        self.dims_u = self.dims.astype(np.uint64)
        self.strides_py = [math.prod(lattice.points[i + 1:]) for i in range(n)]
        self.strides = np.array(self.strides_py, dtype=np.int64)
        # offsets with |d_i| >= points_i never land in X (and may not fit in int64);
        # the header check rejects them, Y(c) does not need them
        try:
            rows = stencil_rows if stencil_rows is not None else np.fromiter(
                itertools.chain.from_iterable(stencil), dtype=np.int64,
                count=len(stencil) * n).reshape(-1, n)
            self.stencil = rows[((rows > -self.dims) & (rows < self.dims)).all(axis=1)]
        except OverflowError:
            self.stencil = self.rows([d for d in stencil if all(
                -p < k < p for k, p in zip(d, lattice.points, strict=True))])
        self.reach = np.abs(self.stencil).max(axis=0, initial=0).tolist()
        self.stencil_codes = self.codes(self.stencil)
        self.columns = [np.ascontiguousarray(self.stencil[:, i]) for i in range(n)]
        self._edge: dict[tuple[int, int], npt.NDArray[np.bool_]] = {}  # (axis, c_i) -> rows kept
        self._last_ball: tuple[Point, IntRows, IntRows] | None = None
        self._moves: IntRows | None = None

    def next_event(self) -> None:
        """Forget the last event's lists (called before each event is checked)."""
        self._memo = {}

    def _once(self, pts: Sequence[Point], key: object, make: Callable[[], _T]) -> _T:
        """``make()``, made once per list of this event (by identity; other sequences
        are not kept)."""
        kept = self._memo.get(id(pts))
        if kept is not None and kept[0] is pts:
            memo = kept[1]
        else:
            memo = {}
            if isinstance(pts, list):  # kept with the list: its id stays its own
                self._memo[id(pts)] = (pts, memo)
        if key not in memo:
            memo[key] = make()
        return memo[key]  # type: ignore[return-value]

    def move_rows(self) -> IntRows:
        """The adjacency moves as rows (made on first use: 3^n - 1 of them for full)."""
        if self._moves is None:
            self._moves = self.rows(self.lattice.moves())
        return self._moves

    def rows(self, pts: Sequence[Point]) -> IntRows:
        """The points as rows (read-only): as typing packed them (``fields.Points``)."""
        packed: IntRows | None = getattr(pts, "rows", None)
        if packed is not None:
            return packed

        def make() -> IntRows:
            out = np.fromiter(itertools.chain.from_iterable(pts), dtype=np.int64,
                              count=len(pts) * self.n).reshape(-1, self.n)
            out.flags.writeable = False
            return out
        return self._once(pts, "rows", make)

    def all_in_x(self, pts: Sequence[Point]) -> bool:
        """Does every point lie in X (inequality (1))?  In numpy for a long list (kept
        for the event), point by point for a short one (not kept: cheaper to redo)."""
        if len(pts) <= self.SHORT:
            return all(map(self.lattice.inside, pts))

        def make() -> bool:
            try:
                return bool((self.rows(pts).view(np.uint64) < self.dims_u).all())
            except OverflowError:  # beyond int64, so outside X
                return False
        return self._once(pts, "inside", make)

    def codes_of(self, pts: Sequence[Point]) -> IntRows:
        """The codes of points of X, in order."""
        def make() -> IntRows:
            if len(pts) <= self.SHORT:
                return np.fromiter(map(self.code, pts), dtype=np.int64, count=len(pts))
            return self.codes(self.rows(pts))
        return self._once(pts, "codes", make)

    def first_jump(self, pts: Sequence[Point]) -> int | None:
        """The first i >= 1 where pts[i-1] -> pts[i] is not one lattice move, or None."""
        if len(pts) <= self.SHORT or not self.all_in_x(pts):
            adjacent = self.lattice.adjacent
            return next((i for i in range(1, len(pts)) if not adjacent(pts[i - 1], pts[i])),
                        None)
        rows = self.rows(pts)
        step = np.abs(rows[1:] - rows[:-1])
        size = step.sum(axis=1) if self.lattice.adjacency == "axis" else step.max(axis=1)
        ok = size == 1
        return None if ok.all() else int(np.argmin(ok)) + 1

    def said(self, c: Point, pts: Sequence[Point]) -> npt.NDArray[np.bool_]:
        """Which points of Y(c) (:meth:`ball_and_codes`) are among ``pts``: a set in lexicographic
        order (as Q is typed), so their codes in X increase."""
        return self._once(pts, ("said", c), lambda: among(self.ball_codes(c),
                                                          self.codes_of(self.in_x(pts))))

    def in_x(self, pts: Sequence[Point]) -> Sequence[Point]:
        """The points of ``pts`` that lie in X, in order (``pts`` itself when all do)."""
        if not pts or self.all_in_x(pts):
            return pts
        return [p for p in pts if self.lattice.inside(p)]

    def first_leak(self, pts: Sequence[Point], also: Sequence[Point],
                   moves: IntRows) -> tuple[Point, Point] | None:
        """(p, p + m): the first neighbour (points in order, then moves) of a point of
        ``pts`` (points of X) that lies in X and is neither in ``pts`` nor in ``also``."""
        rows = self.rows(pts)
        keep = distinct(np.concatenate([self.codes(rows), self.codes_of(self.in_x(also))]))
        step = max(1, self.BLOCK // max(1, len(moves)))
        for lo in range(0, len(rows), step):
            nb = rows[lo:lo + step, None, :] + moves[None, :, :]
            ok = self.inside(nb)
            bad = ok & ~among(np.where(ok, nb @ self.strides, 0), keep)
            if bad.any():
                i, j = divmod(int(np.argmax(bad)), len(moves))
                return pts[lo + i], tuple((rows[lo + i] + moves[j]).tolist())
        return None

    def code(self, p: Point) -> int:
        return sum(map(operator.mul, p, self.strides_py))  # p has n coordinates

    def codes(self, rows: IntRows) -> IntRows:
        out: IntRows = rows @ self.strides
        return out

    def inside(self, rows: IntRows) -> npt.NDArray[np.bool_]:
        """Inequality (1) per row: 0 <= k_i < points_i, as one unsigned comparison (a
        negative int64 read as uint64 is at least 2^63, beyond every points_i)."""
        out: npt.NDArray[np.bool_] = np.logical_and.reduce(rows.view(np.uint64) < self.dims_u,
                                                           axis=-1)
        return out

    def point(self, code: int) -> Point:
        return tuple(int(x) for x in (code // self.strides) % self.dims)

    def ball_codes(self, c: Point) -> IntRows:
        """The codes of Y(c), increasing (read-only)."""
        return self.ball_and_codes(c)[1]

    def ball_and_codes(self, c: Point) -> tuple[IntRows, IntRows]:
        """Y(c) as rows c + stencil that lie in X, and their codes (read-only; the last
        ball is kept, as a sense event asks for it more than once); a c at least the
        stencil's reach from every side of X has the whole stencil, at code(c) + the
        stencil's codes."""
        if self._last_ball is None or self._last_ball[0] != c:
            out: IntRows = np.array(c, dtype=np.int64)[None, :] + self.stencil
            codes = self.code(c) + self.stencil_codes
            # only the axes on which c is nearer a side than the reach can leave X
            near = [(i, k, p) for i, (k, r, p) in enumerate(zip(
                c, self.reach, self.lattice.points, strict=True)) if not r <= k < p - r]
            if near:  # the stencil rows that stay in X on axis i at c_i = k (kept, to 4 MB)
                masks = []
                for i, k, p in near:
                    mask = self._edge.get((i, k))
                    if mask is None:
                        col = self.columns[i]
                        mask = (col >= -k) & (col < p - k)
                        if len(self._edge) * len(col) < 1 << 22:
                            self._edge[(i, k)] = mask
                    masks.append(mask)
                keep = masks[0] if len(masks) == 1 else np.logical_and.reduce(masks)
                out, codes = out[keep], codes[keep]
            out.flags.writeable = False
            self._last_ball = (c, out, codes)
        return self._last_ball[1], self._last_ball[2]


class Centres:
    """The distinct sensor centres so far (each with the seq of its first call), and the
    question invariant 4 (``stays-allowed``) asks of them: does some earlier ball Y(c)
    hold one of these new points?

    On a lattice of at most MAX_MARKS points a byte per point (``marks``: 0 never in a
    ball, ALLOWED in some Y(c), FORBIDDEN reported in some Q(c)) answers it at once;
    only the message's centre is then searched for.  Otherwise two equivalent numpy
    batches answer it, whichever is cheaper: compare every new point with every centre
    (few centres), or look up the centres of the ball round each new point (many
    centres).  Ball membership is exact either way.
    """

    BLOCK = 256
    MAX_MARKS = 1 << 26  # bytes; the pages of points never sensed are never touched
    ALLOWED, FORBIDDEN = 1, 2

    def __init__(self, lattice: Lattice, ball: Ball, codes: Codes,
                 stencil: frozenset[Point]) -> None:
        self.lattice, self.ball, self.codes, self.stencil = lattice, ball, codes, stencil
        self.seq: dict[Point, int] = {}  # centre -> seq of the first sensor call there
        self.order: list[Point] = []
        self.code_set: set[int] = set()
        self.marks = (np.zeros(lattice.size, dtype=np.int8)
                      if lattice.size <= self.MAX_MARKS else None)
        self.learned = np.zeros(0, dtype=np.int64)  # without marks: codes reported forbidden

    def add(self, c: Point, seq: int, q: Sequence[Point]) -> None:
        """Record a sensor call at ``c`` (a point of X) that reported ``q`` (points of X)."""
        if c not in self.seq:
            self.seq[c] = seq
            self.order.append(c)
            self.code_set.add(self.codes.code(c))
        if self.marks is not None:
            ball = self.codes.ball_codes(c)
            self.marks[ball] = np.maximum(self.marks[ball], self.ALLOWED)
            if q:
                self.marks[self.codes.codes_of(q)] = self.FORBIDDEN
        elif q:  # merged into the increasing codes ever reported forbidden
            new = distinct(self.codes.codes_of(q))
            new = new[~among(new, self.learned)]
            self.learned = np.insert(self.learned, np.searchsorted(self.learned, new), new)

    def lost(self, ball: IntRows, said: npt.NDArray[np.bool_]) -> IntRows:
        """The codes of ``ball`` some sensor call reported forbidden that are not ``said``
        now (increasing)."""
        was = (self.marks[ball] == self.FORBIDDEN if self.marks is not None
               else among(ball, self.learned))
        out: IntRows = ball[was & ~said]
        return out

    def covering(self, inside: Sequence[Point]) -> tuple[Point, Point] | None:
        """(p, c): a point p of ``inside`` (points of X) never reported forbidden inside
        Y(c) of a recorded centre c, if any."""
        if not self.order or not inside:
            return None
        if self.marks is not None:  # a point of X is FORBIDDEN iff it is learned
            seen = np.flatnonzero(self.marks[self.codes.codes_of(inside)] == self.ALLOWED)
            if not len(seen):
                return None
            pts = self.codes.rows([inside[int(seen[0])]])  # the first: which centre saw it
        else:
            fresh = ~among(self.codes.codes_of(inside), self.learned)
            if not fresh.any():
                return None
            pts = self.codes.rows(inside)[fresh]
        codes, ball = self.codes, self.ball
        if len(self.order) <= 4 * len(self.stencil):
            centres = np.array(self.order, dtype=np.int64)  # order grows: never memoised
            reach = np.array(ball.reach(), dtype=np.int64)  # centres whose balls miss pts' box:
            keep = np.flatnonzero(((centres >= pts.min(axis=0) - reach)  # left out
                                   & (centres <= pts.max(axis=0) + reach)).all(axis=1))
            centres, order = centres[keep], [self.order[j] for j in keep.tolist()]
            for lo in range(0, len(pts), self.BLOCK):
                block = pts[lo:lo + self.BLOCK]
                diff = block[:, None, :] - centres[None, :, :]
                i, j = np.nonzero((np.abs(diff) <= reach).all(axis=2))
                sure = ball.holds(diff[i, j])
                hits = np.flatnonzero(sure)
                if len(hits):
                    h = int(hits[0])
                    return tuple(block[i[h]].tolist()), order[int(j[h])]
            return None
        for lo in range(0, len(pts), self.BLOCK):
            block = pts[lo:lo + self.BLOCK]
            cand = block[:, None, :] - codes.stencil[None, :, :]
            ok = codes.inside(cand)
            found = self.code_set.intersection(codes.codes(cand[ok]).tolist())
            if found:
                c = codes.point(min(found))
                for p in block.tolist():
                    if tuple(a - b for a, b in zip(p, c, strict=True)) in self.stencil:
                        return tuple(p), c
        return None
