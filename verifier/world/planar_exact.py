"""Exact signs of planar-arm quantities (invariant 11, ground truth; preliminary condition 6).

A planar-arm configuration has rational joint values, so its absolute link angles
theta_i are rational and every joint position is

    P_i = base + sum_{j <= i} l_j (cos theta_j, sin theta_j)

with rational base and link lengths (every header number stands for its decimal,
:func:`graspcert.verifier.lattice.exact`).  Every collision or grasp predicate of
:mod:`graspcert.verifier.world` is a boolean function of the SIGNS of polynomials in these
coordinates and in rational constants (orientations, dot products, coordinate
differences, squared distances against r^2).  This module decides such a sign
exactly, in two ways that never guess:

* **Interval arithmetic** (:class:`Iv`), built on mpmath's low-level interval
  functions (``mpmath.libmp.libmpi``, the arithmetic behind ``mpmath.iv``):
  ``mpi_add``, ``mpi_sub``, ``mpi_mul`` round the lower end towards -inf and the upper
  end towards +inf, so the exact result of an operation on any numbers inside the
  operands lies inside the result; ``mpi_cos_sin`` encloses cosine and sine of an
  interval (end points evaluated with 20 guard bits, then widened by 2^10 ulps of
  that working precision, with a quadrant analysis for the extrema).  The leaves are
  built from the exact Fractions (``from_rational`` rounded down for the lower end, up
  for the upper end), never from float strings.  By induction over the expression, the
  exact value lies in the computed interval; when the interval excludes 0, its sign is
  the exact sign.
* **Symbolic zero test** (:class:`TrigPoly`).  Products of sines and cosines of
  rational angles expand (product-to-sum) into ``c + sum_beta (a_beta cos beta + b_beta
  sin beta)`` over distinct rationals beta > 0 with rational coefficients.  By the
  Lindemann-Weierstrass theorem, e^{x_1}, ..., e^{x_m} are linearly independent over
  the algebraic numbers for distinct algebraic x_k; with x = 0, +i beta, -i beta this
  makes 1, cos beta, sin beta (beta > 0 distinct) linearly independent over the
  algebraic numbers, so the value is exactly 0 iff every coefficient is 0.

:func:`sign` combines them: an interval at 128 bits; if it holds 0, the symbolic test
(0 if the expansion vanishes); else the precision doubles until the interval excludes
0, which happens because the value is then a non-zero real and the enclosures shrink
with the precision.  At the cap (16384 bits unless told) it raises :class:`Undecided`,
which the world counts and reports as UNSURE.

Nothing here is module-level mutable state: the only cache (intervals of constants, and
cosine and sine intervals of angles, per precision, :class:`IntervalCache`) is bounded
and owned by the caller.
"""

from __future__ import annotations

from collections import OrderedDict
from collections.abc import Callable, Sequence
from fractions import Fraction

from mpmath.libmp import mpf_sign
from mpmath.libmp.libmpi import mpi_add, mpi_cos_sin, mpi_mul, mpi_neg, mpi_sub

from graspcert.verifier.world.common import CAP_BITS, START_BITS, Mpi, Rational, mpi_of


class Undecided(Exception):
    """A sign whose interval still held 0 at the precision cap (and is not exactly 0)."""


class Scalar:
    """A number of one of the two evaluation systems: :class:`Iv` or :class:`TrigPoly`.

    Both support ``+``, ``-`` and ``*`` with each other's kind (not mixed) and with
    Fractions and ints, so that a predicate's quantity is written once and evaluated
    in both.
    """

    __slots__ = ()

    def __add__(self, other: Scalar | Rational) -> Scalar:
        raise NotImplementedError

    def __radd__(self, other: Rational) -> Scalar:
        return self + other

    def __sub__(self, other: Scalar | Rational) -> Scalar:
        raise NotImplementedError

    def __rsub__(self, other: Rational) -> Scalar:
        return -self + other

    def __mul__(self, other: Scalar | Rational) -> Scalar:
        raise NotImplementedError

    def __rmul__(self, other: Rational) -> Scalar:
        return self * other

    def __neg__(self) -> Scalar:
        raise NotImplementedError


# ------------------------------------------------------------------- intervals


class Iv(Scalar):
    """A closed interval of mpmath floats at ``prec`` bits that holds an exact real."""

    __slots__ = ("cache", "prec", "v")

    def __init__(self, v: Mpi, prec: int, cache: IntervalCache) -> None:
        self.v = v
        self.prec = prec
        self.cache = cache  # where rational constants are converted (bounded)

    def _other(self, other: Scalar | Rational) -> Mpi:
        if isinstance(other, Iv):
            return other.v
        if isinstance(other, int | Fraction):
            return self.cache.const(other, self.prec)
        raise TypeError(f"cannot mix an interval with {type(other).__name__}")

    def __add__(self, other: Scalar | Rational) -> Iv:
        return Iv(mpi_add(self.v, self._other(other), self.prec), self.prec, self.cache)

    def __sub__(self, other: Scalar | Rational) -> Iv:
        return Iv(mpi_sub(self.v, self._other(other), self.prec), self.prec, self.cache)

    def __rsub__(self, other: Rational) -> Iv:
        return Iv(mpi_sub(self._other(other), self.v, self.prec), self.prec, self.cache)

    def __mul__(self, other: Scalar | Rational) -> Iv:
        return Iv(mpi_mul(self.v, self._other(other), self.prec), self.prec, self.cache)

    def __neg__(self) -> Iv:
        return Iv(mpi_neg(self.v), self.prec, self.cache)

    def sign(self) -> int | None:
        """+1 or -1 when the whole interval lies on one side of 0, else None."""
        lo, hi = self.v
        if mpf_sign(lo) > 0:
            return 1
        if mpf_sign(hi) < 0:
            return -1
        return None


class IntervalCache:
    """Intervals of rational constants, and cosine and sine intervals of rational
    angles, per precision: at most ``size`` of each (least recently used dropped)."""

    def __init__(self, size: int = 4096) -> None:
        self.size = size
        self._d: OrderedDict[tuple[Fraction, int], tuple[Mpi, Mpi]] = OrderedDict()
        self._c: OrderedDict[tuple[Rational, int], Mpi] = OrderedDict()

    def const(self, q: Rational, prec: int) -> Mpi:
        """:func:`mpi_of`, remembered."""
        key = (q, prec)
        hit = self._c.get(key)
        if hit is None:
            hit = self._c[key] = mpi_of(q, prec)
            if len(self._c) > self.size:
                self._c.popitem(last=False)
        return hit

    def cos_sin(self, theta: Fraction, prec: int) -> tuple[Mpi, Mpi]:
        """Enclosures of cos theta and sin theta at ``prec`` bits."""
        key = (theta, prec)
        hit = self._d.get(key)
        if hit is not None:
            self._d.move_to_end(key)
            return hit
        c, s = mpi_cos_sin(mpi_of(theta, prec + 16), prec)
        self._d[key] = (c, s)
        if len(self._d) > self.size:
            self._d.popitem(last=False)
        return c, s


# ------------------------------------------------------------------- trig polynomials


class TrigPoly(Scalar):
    """``sum_beta (a_beta cos beta + b_beta sin beta)`` over rationals beta >= 0, exactly.

    ``terms[beta] = (a, b)``; beta = 0 is the constant (its sine part is always 0);
    entries whose coefficients are both 0 are dropped, so the value is 0 iff
    ``terms`` is empty (Lindemann-Weierstrass, module docstring).
    """

    __slots__ = ("terms",)

    def __init__(self, terms: dict[Fraction, tuple[Fraction, Fraction]] | None = None) -> None:
        self.terms: dict[Fraction, tuple[Fraction, Fraction]] = terms if terms is not None else {}

    @staticmethod
    def const(c: Rational) -> TrigPoly:
        """The constant c."""
        return TrigPoly({Fraction(0): (Fraction(c), Fraction(0))} if c else {})

    @staticmethod
    def cos(theta: Fraction) -> TrigPoly:
        """cos theta (even)."""
        return TrigPoly({abs(theta): (Fraction(1), Fraction(0))})

    @staticmethod
    def sin(theta: Fraction) -> TrigPoly:
        """sin theta (odd; sin 0 = 0)."""
        if theta == 0:
            return TrigPoly()
        return TrigPoly({abs(theta): (Fraction(0), Fraction(1 if theta > 0 else -1))})

    def is_zero(self) -> bool:
        """Exactly zero (every coefficient 0: Lindemann-Weierstrass)."""
        return not self.terms

    @staticmethod
    def _acc(d: dict[Fraction, tuple[Fraction, Fraction]], beta: Fraction, a: Fraction,
             b: Fraction) -> None:
        """Add a cos beta + b sin beta to d (any rational beta)."""
        if beta < 0:
            beta, b = -beta, -b
        if beta == 0:
            b = Fraction(0)
        if not a and not b:
            return
        old = d.get(beta)
        if old is not None:
            a, b = old[0] + a, old[1] + b
            if not a and not b:
                del d[beta]
                return
        d[beta] = (a, b)

    def _lift(self, other: Scalar | Rational) -> TrigPoly:
        if isinstance(other, TrigPoly):
            return other
        if isinstance(other, int | Fraction):
            return TrigPoly.const(other)
        raise TypeError(f"cannot mix a trig polynomial with {type(other).__name__}")

    def __add__(self, other: Scalar | Rational) -> TrigPoly:
        d = dict(self.terms)
        for beta, (a, b) in self._lift(other).terms.items():
            self._acc(d, beta, a, b)
        return TrigPoly(d)

    def __neg__(self) -> TrigPoly:
        return TrigPoly({beta: (-a, -b) for beta, (a, b) in self.terms.items()})

    def __sub__(self, other: Scalar | Rational) -> TrigPoly:
        return self + -self._lift(other)

    def __mul__(self, other: Scalar | Rational) -> TrigPoly:
        if isinstance(other, int | Fraction):
            if not other:
                return TrigPoly()
            return TrigPoly({beta: (a * other, b * other) for beta, (a, b) in self.terms.items()})
        rhs = self._lift(other)
        d: dict[Fraction, tuple[Fraction, Fraction]] = {}
        half = Fraction(1, 2)
        for al, (a1, b1) in self.terms.items():
            for be, (a2, b2) in rhs.terms.items():
                # cos a cos b, sin a sin b, cos a sin b, sin a cos b: product to sum
                self._acc(d, al + be, (a1 * a2 - b1 * b2) * half, (a1 * b2 + b1 * a2) * half)
                self._acc(d, al - be, (a1 * a2 + b1 * b2) * half, (b1 * a2 - a1 * b2) * half)
        return TrigPoly(d)


# ------------------------------------------------------------------- one configuration


XY = tuple[Scalar, Scalar]


class ExactArm:
    """One planar-arm configuration: its joints P_0 (base) .. P_n in both systems.

    ``thetas`` are the exact absolute link angles, ``links`` and ``base`` exact.  The
    trig polynomials and the interval joints (per precision) are built on demand.
    """

    def __init__(self, thetas: Sequence[Fraction], links: Sequence[Fraction],
                 base: tuple[Fraction, Fraction], cache: IntervalCache) -> None:
        self.thetas = list(thetas)
        self.links = list(links)
        self.base = base
        self.cache = cache
        self._symbolic: list[XY] | None = None
        self._intervals: dict[int, list[XY]] = {}

    def symbolic(self) -> list[XY]:
        """The joints as exact trig polynomials."""
        if self._symbolic is None:
            x: Scalar = TrigPoly.const(self.base[0])
            y: Scalar = TrigPoly.const(self.base[1])
            out = [(x, y)]
            for th, ln in zip(self.thetas, self.links, strict=True):
                x = x + TrigPoly.cos(th) * ln
                y = y + TrigPoly.sin(th) * ln
                out.append((x, y))
            self._symbolic = out
        return self._symbolic

    def intervals(self, prec: int) -> list[XY]:
        """The joints as intervals of ``prec`` bits that hold them."""
        got = self._intervals.get(prec)
        if got is None:
            cache = self.cache
            x: Scalar = Iv(cache.const(self.base[0], prec), prec, cache)
            y: Scalar = Iv(cache.const(self.base[1], prec), prec, cache)
            got = [(x, y)]
            for th, ln in zip(self.thetas, self.links, strict=True):
                c, s = cache.cos_sin(th, prec)
                x = x + Iv(c, prec, cache) * ln
                y = y + Iv(s, prec, cache) * ln
                got.append((x, y))
            self._intervals = {prec: got}  # one precision at a time: bounded
        return got


Quantity = Callable[[Sequence[XY]], Scalar]


def sign(quantity: Quantity, arm: ExactArm, cap: int = CAP_BITS,
         start: int = START_BITS) -> int:
    """The exact sign (-1, 0, +1) of ``quantity(joints)`` for this configuration.

    The quantity must use only ``+``, ``-``, ``*`` on the joints and rational constants.
    Intervals from ``start`` bits, doubling; the symbolic zero test the first time an
    interval holds 0.  Raises :class:`Undecided` when the cap is passed (or ``cap <
    start``: no evaluation at all, used by tests to model an undecidable world).
    """
    prec = start
    tested = False
    while prec <= cap:
        v = quantity(arm.intervals(prec))
        assert isinstance(v, Iv)
        s = v.sign()
        if s is not None:
            return s
        if not tested:
            tested = True
            z = quantity(arm.symbolic())
            assert isinstance(z, TrigPoly)
            if z.is_zero():
                return 0
        prec *= 2
    raise Undecided


# ------------------------------------------------------------------- the planar predicates
# Each is a boolean function of exact signs (:func:`sign`) of polynomials in the
# joints P_0..P_n of one configuration and rational constants; touching counts as
# meeting (closed obstacles, closed links: invariant 11).

PointOf = Callable[[Sequence[XY]], XY]


def joint_at(i: int) -> PointOf:
    def get(p: Sequence[XY]) -> XY:
        return p[i]
    return get


def fixed_at(x: Fraction, y: Fraction) -> PointOf:
    def get(p: Sequence[XY]) -> XY:
        return (x, y)  # type: ignore[return-value]  # rationals mix with either system
    return get


def orient(a: PointOf, b: PointOf, c: PointOf) -> Callable[[Sequence[XY]], Scalar]:
    """(B - A) x (C - A): > 0 iff C lies left of the line AB."""
    def q(p: Sequence[XY]) -> Scalar:
        (ax, ay), (bx, by), (cx, cy) = a(p), b(p), c(p)
        return (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)
    return q


def between(a: PointOf, b: PointOf, c: PointOf) -> Callable[[Sequence[XY]], Scalar]:
    """(C - A) . (C - B): <= 0 iff C lies on the segment AB, given that it is on its line."""
    def q(p: Sequence[XY]) -> Scalar:
        (ax, ay), (bx, by), (cx, cy) = a(p), b(p), c(p)
        return (cx - ax) * (cx - bx) + (cy - ay) * (cy - by)
    return q


def segments_meet(arm: ExactArm, s: tuple[PointOf, PointOf], t: tuple[PointOf, PointOf],
                   cap: int) -> bool:
    """Closed segments AB and CD share a point (every degenerate case included)."""
    (a, b), (c, d) = s, t
    o1 = sign(orient(a, b, c), arm, cap)
    o2 = sign(orient(a, b, d), arm, cap)
    if o1 * o2 > 0:
        return False  # C and D strictly on one side of the line AB
    o3 = sign(orient(c, d, a), arm, cap)
    o4 = sign(orient(c, d, b), arm, cap)
    if o3 * o4 > 0:
        return False
    if o1 * o2 < 0 and o3 * o4 < 0:
        return True  # a proper crossing
    return ((o1 == 0 and sign(between(a, b, c), arm, cap) <= 0)
            or (o2 == 0 and sign(between(a, b, d), arm, cap) <= 0)
            or (o3 == 0 and sign(between(c, d, a), arm, cap) <= 0)
            or (o4 == 0 and sign(between(c, d, b), arm, cap) <= 0))


def disc_meets(arm: ExactArm, i: int, c: tuple[Fraction, Fraction], r2: Fraction,
                l2: Fraction, cap: int) -> bool:
    """Link i (P_i-1 P_i, of squared length l2 > 0) meets the closed disc |x - c|^2 <= r2.

    With w = c - A and d = B - A: the nearest point is A if w.d <= 0, B if w.d >= d.d,
    else the foot of the perpendicular, at squared distance (w x d)^2 / |d|^2.
    """
    cx, cy = c

    def wd(p: Sequence[XY]) -> Scalar:
        (ax, ay), (bx, by) = p[i], p[i + 1]
        return (cx - ax) * (bx - ax) + (cy - ay) * (by - ay)

    def to(k: int) -> Callable[[Sequence[XY]], Scalar]:
        def q(p: Sequence[XY]) -> Scalar:
            dx, dy = cx - p[k][0], cy - p[k][1]
            return dx * dx + dy * dy - r2
        return q

    def beyond(p: Sequence[XY]) -> Scalar:
        return wd(p) - l2

    def foot(p: Sequence[XY]) -> Scalar:
        (ax, ay), (bx, by) = p[i], p[i + 1]
        cr = (cx - ax) * (by - ay) - (cy - ay) * (bx - ax)
        return cr * cr - r2 * l2

    if sign(wd, arm, cap) <= 0:
        return sign(to(i), arm, cap) <= 0
    if sign(beyond, arm, cap) >= 0:
        return sign(to(i + 1), arm, cap) <= 0
    return sign(foot, arm, cap) <= 0


def polygon_meets(arm: ExactArm, i: int, poly: list[tuple[Fraction, Fraction]],
                   cap: int) -> bool:
    """Link i meets the closed polygon region: it meets an edge, or an end lies inside.

    Inside by the even-odd rule with exact signs: an edge straddles the horizontal
    through P (sign of V.y - P.y) and P lies left of it directed upwards (orientation).
    An end on no edge is never on the horizontal's crossing point, so this is exact.
    """
    m = len(poly)
    a, b = joint_at(i), joint_at(i + 1)
    for e in range(m):
        v1, v2 = fixed_at(*poly[e]), fixed_at(*poly[(e + 1) % m])
        if segments_meet(arm, (a, b), (v1, v2), cap):
            return True
    return inside(arm, i, poly, cap) or inside(arm, i + 1, poly, cap)


def inside(arm: ExactArm, k: int, poly: list[tuple[Fraction, Fraction]], cap: int) -> bool:
    m = len(poly)
    odd = False
    p = joint_at(k)
    for e in range(m):
        (x1, y1), (x2, y2) = poly[e], poly[(e + 1) % m]

        def above(vy: Fraction) -> Callable[[Sequence[XY]], Scalar]:
            def q(pts: Sequence[XY]) -> Scalar:
                return vy - pts[k][1]
            return q

        up1 = sign(above(y1), arm, cap) > 0
        up2 = sign(above(y2), arm, cap) > 0
        if up1 == up2:
            continue
        o = sign(orient(fixed_at(x1, y1), fixed_at(x2, y2), p), arm, cap)
        if o == 0:
            return True  # on the edge (the callers have ruled it out)
        if (o > 0) == up2:
            odd = not odd
    return odd
