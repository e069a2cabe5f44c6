"""The number layer of the ``urdf`` world's exact path (docs/spatial.md, "Deciding
exactly"): what :mod:`graspcert.verifier.world.urdf` and :mod:`graspcert.verifier.world.urdf_pairs`
compute with.

A number is a :class:`fractions.Fraction` or an :class:`IV`, a closed interval of
mpmath floats built on mpmath's interval primitives (``mpmath.libmp.libmpi``, the
arithmetic of ``mpmath.iv``), rounded outwards so that it holds the exact real; in the
exact system of :class:`graspcert.verifier.world.urdf_trig.TrigSum` a pose number may also be a
TrigSum (cosines, sines and reciprocal roots kept symbolically), turned back into Fractions before
any test.  Here: the interval type, exact signs (:func:`sgn`, None when the interval holds 0), a
rational inside a number (:func:`mid`, where the solvers work), min and max as enclosures, square
roots, cosine and sine of exact angles, and the 3-vector and 3x3 matrix helpers over these numbers.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from fractions import Fraction
from typing import Any, cast

from mpmath.libmp import mpf_lt, mpf_sign, to_rational
from mpmath.libmp.libmpi import (
    mpi_abs,
    mpi_add,
    mpi_cos_sin,
    mpi_div,
    mpi_mul,
    mpi_neg,
    mpi_sqrt,
    mpi_sub,
)

from graspcert.verifier.world.common import mpi_of
from graspcert.verifier.world.urdf_trig import TrigSum


class IV:
    """A closed interval of mpmath floats at ``prec`` bits holding an exact real.

    The operations round outwards (``mpi_*``), so by induction every result holds the
    exact value of the expression.  Rational operands are converted with
    :func:`graspcert.verifier.world.planar_exact.mpi_of` (the tightest enclosure); a product with an
    exact 0 is an exact 0, so the zeros of a structurally exact pose stay exact.
    """

    __slots__ = ("prec", "v")

    def __init__(self, v: tuple[Any, Any], prec: int) -> None:
        self.v = v
        self.prec = prec

    def _o(self, other: Arg) -> tuple[Any, Any]:
        if isinstance(other, IV):
            return other.v
        return mpi_of(other, self.prec)

    def __add__(self, other: Arg) -> Num:
        if not isinstance(other, IV) and other == 0:
            return self
        return IV(mpi_add(self.v, self._o(other), self.prec), self.prec)

    __radd__ = __add__

    def __sub__(self, other: Arg) -> Num:
        if not isinstance(other, IV) and other == 0:
            return self
        return IV(mpi_sub(self.v, self._o(other), self.prec), self.prec)

    def __rsub__(self, other: Arg) -> Num:
        return IV(mpi_sub(self._o(other), self.v, self.prec), self.prec)

    def __mul__(self, other: Arg) -> Num:
        if not isinstance(other, IV):
            if other == 0:
                return Fraction(0)
            if other == 1:
                return self
        return IV(mpi_mul(self.v, self._o(other), self.prec), self.prec)

    __rmul__ = __mul__

    def __truediv__(self, other: Arg) -> Num:
        return IV(mpi_div(self.v, self._o(other), self.prec), self.prec)

    def __rtruediv__(self, other: Arg) -> Num:
        if not isinstance(other, IV) and other == 0:
            return Fraction(0)
        return IV(mpi_div(self._o(other), self.v, self.prec), self.prec)

    def __neg__(self) -> IV:
        return IV(mpi_neg(self.v), self.prec)

    def __abs__(self) -> IV:
        return IV(mpi_abs(self.v), self.prec)


Num = Fraction | IV
Arg = Fraction | int | IV
V3 = list[Num]
M3 = list[list[Num]]
ZERO, ONE, HALF = Fraction(0), Fraction(1), Fraction(1, 2)


def sgn(x: Num) -> int | None:
    """The exact sign of x, or None when its interval holds 0 and is not the point 0."""
    if isinstance(x, Fraction):
        return (x > 0) - (x < 0)
    lo, hi = x.v
    if mpf_sign(lo) > 0:
        return 1
    if mpf_sign(hi) < 0:
        return -1
    if mpf_sign(lo) == 0 and mpf_sign(hi) == 0:
        return 0
    return None


def _ends(x: IV) -> tuple[Fraction, Fraction]:
    p, q = to_rational(x.v[0])
    r, s = to_rational(x.v[1])
    return Fraction(p, q), Fraction(r, s)


def mid(x: Num) -> Fraction:
    """A rational inside x (its midpoint): where the solvers work."""
    if isinstance(x, Fraction):
        return x
    a, b = _ends(x)
    return (a + b) / 2


def _lift(x: Num, prec: int) -> IV:
    return x if isinstance(x, IV) else IV(mpi_of(x, prec), prec)


def nmin(a: Num, b: Num) -> Num:
    """min(a, b), an enclosure when either is an interval (min is monotone)."""
    if isinstance(a, Fraction) and isinstance(b, Fraction):
        return min(a, b)
    prec = a.prec if isinstance(a, IV) else b.prec  # type: ignore[union-attr]
    x, y = _lift(a, prec).v, _lift(b, prec).v
    return IV((y[0] if mpf_lt(y[0], x[0]) else x[0], y[1] if mpf_lt(y[1], x[1]) else x[1]),
              prec)


def nmax(a: Num, b: Num) -> Num:
    """max(a, b), likewise."""
    return -nmin(-a, -b)


def sqrt(q: Fraction, prec: int) -> Num:
    """sqrt(q) for q >= 0: exact when q is a rational square, else an interval."""
    a, b = math.isqrt(q.numerator), math.isqrt(q.denominator)
    if a * a == q.numerator and b * b == q.denominator:
        return Fraction(a, b)
    return IV(mpi_sqrt(mpi_of(q, prec + 16), prec), prec)


def cos_sin(theta: Fraction, prec: int | None) -> tuple[Num, Num]:
    """Intervals of ``prec`` bits, or (None) exact
    :class:`graspcert.verifier.world.urdf_trig.TrigSum`;
    exactly 1 and 0 for the angle 0."""
    if theta == 0:
        return ONE, ZERO
    if prec is None:  # typed as Num: pose numbers, Fractions again before any test
        return cast(tuple[Num, Num], TrigSum.cos_sin(theta))
    c, s = mpi_cos_sin(mpi_of(theta, prec + 16), prec)
    return IV(c, prec), IV(s, prec)


def dot(a: Sequence[Num], b: Sequence[Num]) -> Num:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def sub(a: Sequence[Num], b: Sequence[Num]) -> V3:
    return [a[0] - b[0], a[1] - b[1], a[2] - b[2]]


def add(a: Sequence[Num], b: Sequence[Num]) -> V3:
    return [a[0] + b[0], a[1] + b[1], a[2] + b[2]]


def scale(k: Num, a: Sequence[Num]) -> V3:
    return [k * a[0], k * a[1], k * a[2]]


def nabs(x: Num) -> Num:
    if isinstance(x, Fraction):
        return abs(x)
    return abs(x)


def cross(a: Sequence[Num], b: Sequence[Num]) -> V3:
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def mat_vec(m: M3, v: Sequence[Num]) -> V3:
    return [dot(m[0], v), dot(m[1], v), dot(m[2], v)]


def tmat_vec(m: M3, v: Sequence[Num]) -> V3:
    """m^T v."""
    return [m[0][k] * v[0] + m[1][k] * v[1] + m[2][k] * v[2] for k in range(3)]


def mat_mul(a: M3, b: M3) -> M3:
    return [[a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j] for j in range(3)]
            for i in range(3)]


def col(m: M3, k: int) -> V3:
    return [m[0][k], m[1][k], m[2][k]]


def eye() -> M3:
    return [[ONE, ZERO, ZERO], [ZERO, ONE, ZERO], [ZERO, ZERO, ONE]]


def quaternion_turn(w: Fraction, x: Fraction, y: Fraction, z: Fraction) -> M3:
    """Rows of the rotation of the quaternion (w, x, y, z), not 0, exactly: the
    homogeneous quaternion matrix over w² + x² + y² + z² (orthogonal, determinant 1,
    rational: no square root is taken)."""
    n = w * w + x * x + y * y + z * z
    a, b, c, d = w * w, x * x, y * y, z * z
    return [[(a + b - c - d) / n, 2 * (x * y - w * z) / n, 2 * (x * z + w * y) / n],
            [2 * (x * y + w * z) / n, (a - b + c - d) / n, 2 * (y * z - w * x) / n],
            [2 * (x * z - w * y) / n, 2 * (y * z + w * x) / n, (a - b - c + d) / n]]



# --- the URDF conventions over these numbers (docs/urdf.md) ------------------------


def rpy_matrix(rpy: Sequence[Fraction], prec: int | None) -> M3:
    """Rz(yaw) Ry(pitch) Rx(roll) of exact angles (intervals of ``prec`` bits, or
    TrigSums when ``prec`` is None); the identity, exactly, for rpy 0 0 0."""
    if not any(rpy):
        return eye()
    cr, sr = cos_sin(rpy[0], prec)
    cp, sp = cos_sin(rpy[1], prec)
    cy, sy = cos_sin(rpy[2], prec)
    return [
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ]


def unit_axis(axis: Sequence[Fraction], prec: int | None) -> V3:
    """The axis divided by its exact length (not the zero vector)."""
    m = axis[0] ** 2 + axis[1] ** 2 + axis[2] ** 2
    if prec is None:
        inv = cast(Num, TrigSum.inv_root(m))  # typed as Num, as in cos_sin
        return [a * inv for a in axis]
    n = sqrt(m, prec)
    return [a / n for a in axis]


def turn_matrix(u: Sequence[Num], angle: Fraction, prec: int | None) -> M3:
    """The rotation by ``angle`` about the unit axis u: c I + s [u]x + (1 - c) u u^T."""
    if angle == 0:
        return eye()
    c, s = cos_sin(angle, prec)
    v = 1 - c
    ux, uy, uz = u
    return [
        [c + ux * ux * v, ux * uy * v - uz * s, ux * uz * v + uy * s],
        [uy * ux * v + uz * s, c + uy * uy * v, uy * uz * v - ux * s],
        [uz * ux * v - uy * s, uz * uy * v + ux * s, c + uz * uz * v],
    ]


# --- float64 constants, accurate whatever the size of the decimals --------------------

CONSTANT_ERROR = 2.0 ** -52  # |float constant - exact| bound of accurate_floats
_WIDTH = Fraction(1, 2 ** 60)  # an enclosure this narrow rounds to within CONSTANT_ERROR


def accurate_floats(build: Callable[[int], Sequence[Num]], bits: int) -> list[float]:
    """The float64 nearest the midpoint of each number ``build(prec)`` encloses, at a
    precision doubling from ``bits`` until every enclosure is narrower than 2^-60.

    For numbers of magnitude at most 2 (the entries of a rotation, the components of a
    unit axis) each result is then within 2^-60 + 2^-53 < CONSTANT_ERROR of the exact
    number, however large or small the decimals it was built from: nothing here is a
    float64 operation, so nothing overflows or underflows on the way (docs/spatial.md,
    "Numbers").  Intervals shrink with the precision, so the loop ends."""
    prec = max(bits, 64)
    while True:
        nums = build(prec)
        out: list[float] = []
        for x in nums:
            if isinstance(x, Fraction):
                out.append(float(x))
                continue
            lo, hi = _ends(x)
            if hi - lo > _WIDTH:
                break
            out.append(float((lo + hi) / 2))
        else:
            return out
        prec *= 2


def angle_bits(angles: Sequence[Fraction]) -> int:
    """The precision at which :func:`accurate_floats` should start for cosines of these
    angles: the bits of their integer parts and 80 more (the argument's enclosure is
    then about 2^-96 wide, whatever its size)."""
    top = max((abs(a) for a in angles), default=Fraction(0))
    return 80 + int(top).bit_length()


def upper(x: Num) -> Fraction:
    """A rational at least x (its upper end)."""
    return x if isinstance(x, Fraction) else _ends(x)[1]
