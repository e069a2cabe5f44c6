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
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from fractions import Fraction

import numpy as np
import numpy.typing as npt

Point = tuple[int, ...]
IntRows = npt.NDArray[np.int64]

ADJACENCIES = ("axis", "full")


def exact(x: float) -> Fraction:
    """The rational a header number stands for: its shortest decimal form.

    The trace contract (docs/trace-format.md, ``stencil``) reads ``0.1`` as 1/10, not
    as the binary float next to it.
    """
    return Fraction(repr(float(x)))


@dataclass(frozen=True)
class Lattice:
    """X = {lower <= q <= upper} sampled with ``points[i]`` values per joint (inequality (1))."""

    lower: tuple[float, ...]
    upper: tuple[float, ...]
    points: tuple[int, ...]
    adjacency: str
    steps: tuple[Fraction, ...] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        steps = tuple(
            (exact(u) - exact(lo)) / (p - 1)
            for lo, u, p in zip(self.lower, self.upper, self.points, strict=True)
        )
        object.__setattr__(self, "steps", steps)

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
            out: list[Point] = []
            for i in range(self.n):
                for d in (-1, 1):
                    out.append(tuple(d if j == i else 0 for j in range(self.n)))
            return out
        return [m for m in itertools.product((-1, 0, 1), repeat=self.n) if any(m)]

    def neighbours(self, p: Point, moves: Sequence[Point]) -> Iterator[Point]:
        """The lattice neighbours of p that lie in X."""
        for m in moves:
            q = tuple(a + b for a, b in zip(p, m, strict=True))
            if self.inside(q):
                yield q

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

    def contains_all(self, offsets: Sequence[Point]) -> bool:
        """Every offset lies in the ball: one exact int64 batch where no sum of squares
        can pass 2^62 (else :meth:`contains` one by one)."""
        n = len(self.scale)
        if not offsets or max(self.scale) * max(self.extent, default=0) * n > 1 << 30:
            return all(self.contains(d) for d in offsets)
        try:
            d = np.array(offsets, dtype=np.int64).reshape(-1, n)
        except OverflowError:  # beyond int64: far outside the ball
            return False
        if bool((np.abs(d) > np.array(self.extent, dtype=np.int64)).any()):
            return False
        sq = (d * np.array(self.scale, dtype=np.int64)) ** 2  # each < 2^60 / n^2
        r2 = min(self.radius * self.radius, 1 << 62)  # the sums stay below 2^60
        return bool((sq.sum(axis=1) <= r2).all())

    def reach(self) -> tuple[int, ...]:
        """The largest |d_i| of an offset in the ball, per axis."""
        return tuple(min(self.radius // s, e) for s, e in zip(self.scale, self.extent,
                                                              strict=True))

    def _top(self, room: int, axis: int) -> int:
        """The largest x >= 0 with (x * scale)^2 <= room on this axis (within the extent)."""
        s = self.scale[axis]
        return min(math.isqrt(room // (s * s)), self.extent[axis])

    def _prefixes(self) -> Iterator[tuple[int, Point]]:
        """(partial sum, offset) over the first n-1 axes, lazily, in lexicographic order.

        Every prefix extends to at least one offset (last coordinate 0), so a caller that
        stops after ``limit`` offsets has looked at no more than ``limit`` prefixes: the
        limit is checked inside the loops, never after a whole axis was enumerated.
        """
        r2 = self.radius * self.radius
        last = len(self.scale) - 1

        def grow(axis: int, acc: int, pre: Point) -> Iterator[tuple[int, Point]]:
            if axis == last:
                yield acc, pre
                return
            s = self.scale[axis]
            top = self._top(r2 - acc, axis)
            for x in range(-top, top + 1):
                yield from grow(axis + 1, acc + (x * s) ** 2, (*pre, x))

        return grow(0, 0, ())

    def count(self, limit: int) -> int | None:
        """Number of offsets in the ball, or None if it exceeds ``limit``.

        Time O(min(count, limit) * n): an axis whose own line through 0 (2 reach + 1
        offsets, all in the ball) already exceeds the limit answers at once.
        """
        if any(2 * r + 1 > limit for r in self.reach()):
            return None
        r2 = self.radius * self.radius
        last = len(self.scale) - 1
        total = 0
        for acc, _ in self._prefixes():
            total += 2 * self._top(r2 - acc, last) + 1
            if total > limit:
                return None
        return total

    def first_missing(self, have: set[Point], limit: int) -> Point | None:
        """An offset of the ball that is not in ``have`` (looking at most ``limit`` offsets)."""
        r2 = self.radius * self.radius
        last = len(self.scale) - 1
        seen = 0
        for acc, pre in self._prefixes():
            top = self._top(r2 - acc, last)
            for x in range(-top, top + 1):
                d = (*pre, x)
                if d not in have:
                    return d
                seen += 1
                if seen >= limit:
                    return None
        return None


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

    def __init__(self, lattice: Lattice, stencil: Sequence[Point]) -> None:
        n = lattice.n
        self.lattice = lattice
        self.n = n
        self.dims = np.array(lattice.points, dtype=np.int64)
        strides = [1] * n
        for i in range(n - 2, -1, -1):
            strides[i] = strides[i + 1] * lattice.points[i + 1]
        self.strides_py = strides
        self.strides = np.array(strides, dtype=np.int64)
        # offsets with |d_i| >= points_i never land in X (and may not fit in int64);
        # the header check rejects them, Y(c) does not need them
        near = [d for d in stencil
                if all(-p < k < p for k, p in zip(d, lattice.points, strict=True))]
        self.stencil = np.array(near, dtype=np.int64).reshape(-1, n)
        self._last_ball: tuple[Point, IntRows] | None = None

    def rows(self, pts: Sequence[Point]) -> IntRows:
        return np.array(pts, dtype=np.int64).reshape(-1, self.n)

    def inside_rows(self, pts: Sequence[Point]) -> IntRows | None:
        """The points as rows when every one lies in X (inequality (1)), else None."""
        try:
            rows = self.rows(pts)
        except OverflowError:  # beyond int64, so outside X
            return None
        return rows if bool(self.inside(rows).all()) else None

    def in_x(self, pts: Sequence[Point]) -> Sequence[Point]:
        """The points of ``pts`` that lie in X, in order (``pts`` itself when all do)."""
        if len(pts) > 4 and self.inside_rows(pts) is not None:
            return pts
        return [p for p in pts if self.lattice.inside(p)]

    def sorted_codes(self, pts: Sequence[Point]) -> IntRows:
        """The distinct codes, increasing, of the points of ``pts`` that lie in X."""
        try:
            rows = self.rows(pts)
        except OverflowError:  # a forged point beyond int64: drop the outside ones first
            rows = self.rows([p for p in pts if self.lattice.inside(p)])
        out: IntRows = np.unique(self.codes(rows[self.inside(rows)]))
        return out

    def first_leak(self, rows: IntRows, also: Sequence[Point],
                   moves: IntRows) -> tuple[int, int] | None:
        """(i, j): the first neighbour ``rows[i] + moves[j]`` (rows in order, then moves)
        that lies in X and is neither a row nor a point of ``also``, if any."""
        keep = np.union1d(self.codes(rows), self.sorted_codes(also))
        step = max(1, self.BLOCK // max(1, len(moves)))
        for lo in range(0, len(rows), step):
            nb = rows[lo:lo + step, None, :] + moves[None, :, :]
            ok = self.inside(nb)
            bad = ok & ~among(np.where(ok, nb @ self.strides, 0), keep)
            if bad.any():
                i, j = divmod(int(np.argmax(bad)), len(moves))
                return lo + i, j
        return None

    def code(self, p: Point) -> int:
        return sum(k * s for k, s in zip(p, self.strides_py, strict=True))

    def codes(self, rows: IntRows) -> IntRows:
        out: IntRows = rows @ self.strides
        return out

    def inside(self, rows: IntRows) -> npt.NDArray[np.bool_]:
        out: npt.NDArray[np.bool_] = np.all((rows >= 0) & (rows < self.dims), axis=-1)
        return out

    def point(self, code: int) -> Point:
        return tuple(int(x) for x in (code // self.strides) % self.dims)

    def ball(self, c: Point) -> IntRows:
        """Y(c): the rows c + stencil that lie in X (read-only; the last one is kept, since
        a sense event asks for its ball more than once)."""
        if self._last_ball is not None and self._last_ball[0] == c:
            return self._last_ball[1]
        rows = np.array(c, dtype=np.int64)[None, :] + self.stencil
        out: IntRows = rows[self.inside(rows)]
        out.flags.writeable = False
        self._last_ball = (c, out)
        return out


class Centres:
    """The distinct sensor centres so far (each with the seq of its first call), and the
    question invariant 4 (``stays-allowed``) asks of them: does some earlier ball Y(c)
    hold one of these new points?

    Two equivalent numpy batches answer it, whichever is cheaper: compare every new
    point with every centre (few centres), or look up the centres of the ball round
    each new point (many centres).  Ball membership is exact either way.
    """

    BLOCK = 256

    def __init__(self, lattice: Lattice, ball: Ball, codes: Codes, stencil: frozenset[Point],
                 radius: float) -> None:
        self.lattice, self.ball, self.codes, self.stencil = lattice, ball, codes, stencil
        self.radius = radius
        self.seq: dict[Point, int] = {}  # centre -> seq of the first sensor call there
        self.order: list[Point] = []
        self.code_set: set[int] = set()

    def __len__(self) -> int:
        return len(self.order)

    def add(self, c: Point, seq: int) -> None:
        """Record a sensor call at ``c`` (a point of X)."""
        if c not in self.seq:
            self.seq[c] = seq
            self.order.append(c)
            self.code_set.add(self.codes.code(c))

    def covering(self, new: Sequence[Point]) -> tuple[Point, Point] | None:
        """(p, c): a point p of ``new`` inside Y(c) of a recorded centre c, if any."""
        if not self.order or not new:
            return None
        codes, ball, pts = self.codes, self.ball, self.codes.rows(new)
        if len(self.order) <= 4 * len(self.stencil):
            centres = codes.rows(self.order)
            reach = np.array(ball.reach(), dtype=np.int64)
            steps = np.array([float(x) for x in self.lattice.steps], dtype=np.float64)
            r2 = float(exact(self.radius)) ** 2
            # the float test only where it cannot underflow or overflow; else exact only
            fast = bool(np.all((steps >= 1e-100) & (steps <= 1e100))) and 1e-200 <= r2 <= 1e200
            for lo in range(0, len(pts), self.BLOCK):
                block = pts[lo:lo + self.BLOCK]
                diff = block[:, None, :] - centres[None, :, :]
                i, j = np.nonzero((np.abs(diff) <= reach).all(axis=2))
                d = diff[i, j]
                with np.errstate(all="ignore"):  # only read when ``fast``
                    d2 = np.sum((d * steps) ** 2, axis=1)
                if fast:
                    sure = d2 <= r2 * (1 - 1e-9)
                    band = np.flatnonzero(~sure & (d2 <= r2 * (1 + 1e-9))).tolist()
                else:
                    sure = np.zeros(len(d), dtype=bool)
                    band = list(range(len(d)))
                sure[band] = [ball.contains(d[b].tolist()) for b in band]
                hits = np.flatnonzero(sure)
                if len(hits):
                    h = int(hits[0])
                    return tuple(block[i[h]].tolist()), self.order[int(j[h])]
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
