"""The float pass's error bound for the ``urdf`` world (docs/spatial.md, "Numbers").

:class:`graspcert.verifier.world.urdf.SpatialWorld` judges a pair of primitives in float64 only
beyond a margin that bounds how far the float cores lie from the exact ones.  This
module computes that bound from the numbers the world is actually given, once per
world, and says when no bound can be given (then the float pass is off and every
test goes to the exact path).  It is the whole of the float pass's error analysis:
the kernels' own rounding is the separate ROUNDING term of :mod:`graspcert.verifier.world.urdf`.

**What is bounded.**  Every float core point (a sphere's centre, a point of a
segment, a point c + R·h' of a box), the tool point, and every point or frame the
grasp walk forms, against the same point of the exact model; and, since the kernels
use a float rotation R~ as if it were orthonormal (its transpose as its inverse), the
effect of that on a distance: at most ||R~ - R|| times a length below 4 S.

**The facts used** (u = 2^-53; Frobenius norms bound spectral norms):

1. A decimal's float64 is within u|x| + 2^-1075 of it (correct rounding; the
   absolute part for subnormals).  A float operation's result is within u|r| of the
   exact result r of its float operands, plus 2^-1074 when it underflows.  TINY
   (2^-1000) per operation covers every such absolute part many times over.
2. Constants (the rotations of the origins' rpy, the unit axes) are computed from the
   exact decimals to within CONSTANT_ERROR = 2^-52 per entry
   (:func:`graspcert.verifier.world.urdf_numbers.accurate_floats`): their Frobenius error is at
   most 3·2^-52 (a 3x3 rotation) and 2^-51 (a unit axis), however large the angles
   or however extreme the axis components.
3. Assumption: numpy's float64 cosine and sine are within LIBM = 2^-50 (4 ulps of 1)
   of the exact cosine and sine of their float argument, for every finite argument
   (tests/verifier/test_spatial_bound.py measures it, at 1e300 too).
4. A product of float 3x3 matrices A~, B~ with ||A~ - A|| <= a and ||B~ - B|| <= b,
   A and B rotations, is within a + b + ab + G(1 + a)(1 + b) of AB, with G = 3 γ3 +
   9 TINY (γ3 = 3u/(1 - 3u): the rounding of a 3-term dot product, |fl(x·y) - x·y|
   <= γ3 |x|·|y|, summed in Frobenius norm over ||A~||_F ||B~||_F <= 3 (1+a)(1+b)).
   So 1 + error <= (1 + a)(1 + b)(1 + G): multiplicative, whatever the order in which
   a chain of products is formed.  Hence any float evaluation of a product of the
   chain's factors (constant rotations with error 3·2^-52, joint rotations with
   error β below) using at most N products has error at most
   ρ* = prod(1 + e_k) (1 + G)^N - 1, the product over every factor of the arm.
5. A joint rotation c I + s [u]x + (1 - c) u u^T built entrywise (``turns``) from a
   float axis within δ = 2^-51, and a float cosine and sine within ε_c of the exact
   ones, is within β = ε_c (√3 + (1+δ)²) + ε_c √2 (1+δ) + √2 δ + 2δ(2+δ) + 66 u +
   12 TINY of the exact rotation (the formula's change, term by term, plus at most 4
   roundings of quantities below 4.2 in each of the 9 entries).
6. A joint value lower + k·step (then bias + gain·q through a mimic rule) is within
   ε_q = 5u M + 4 TINY of the exact value, M = |lower| + (points - 1)|step|; and
   bias + gain·q within |gain| ε_q + 4u (|gain|(M + ε_q) + |bias|) + 4 TINY (1 + M).
   Its cosine is within ε_c = min(ε_v + LIBM, 2 + LIBM) (cosine is 1-Lipschitz).
7. A point is a sum of translation vectors t_k (the origins' xyz, the slides v·O u,
   the collision origins, the tool, a core's half vector or a mesh vertex, bounded by
   the half sides of the mesh's symmetric box summed), each rotated by a product
   of factors: its float is off by at most sum_k [ρ* T_k + f_k (1 + ρ*) + 64 u (1 +
   ρ*) T_k] + N u (1 + ρ*) Σ + N TINY, with T_k >= |t_k|, f_k the float error of t_k
   itself, Σ = sum_k T_k: each vector meets at most a few matrix-vector products
   (γ3 √3 (1 + ρ*) T_k each) and the grasp walk's Rodrigues form a few more
   operations, all inside 64 u (1 + ρ*) T_k; the N additions round by u times a
   partial sum, below (1 + ρ*) Σ.
8. An obstacle's float centre and half sizes ((lo + hi)/2, (hi - lo)/2 of the float
   ends) are within 3u (|lo| + |hi|) + TINY per coordinate of the exact ones.
9. A posed box's float centre c~, half sizes h~ and turn R~ are the floats of the
   exact c, h and R (R the quaternion's rational rotation), entry by entry: within
   u|.| + TINY each, so ||R~ - R|| <= √3 u + 3 TINY <= ROT_ERROR.  A float point
   c~ + R~ h' of it is then within u|c| + ROT_ERROR |h| + (1 + ROT_ERROR)(u|h| + TINY)
   + 64 u |h| (the matrix-vector product) + u (|c| + |h|) (the sum) + 4 TINY of the
   exact point, below 2u|c| + (ROT_ERROR + 66u)|h|_1 + 8 TINY; twice that is taken.
   Its reach is |c| + |h|_1.  The kernels use R~'s transpose as its inverse, off by
   ||R~ - R||: the orthonormality term below takes max(ρ*, ROT_ERROR).

The bound E is the largest of these errors (7 over the arm's cores and the tool, 8
and 9 over the obstacles) plus 8 max(ρ*, ROT_ERROR) S (fact 4's orthonormality,
twice for both cores; fact 9's for a posed box).
The bound is computed in float64 from non-negative terms, fewer than 10^6
operations, so the computed value is at least (1 - 10^6 u) of the real one; it is
multiplied by SAFETY.  The world then takes margin = TOLERANCE·S + E, so for the
numbers of any ordinary scene (E near 10^-15 S) nothing changes; for extreme ones
(a joint range of 10^10 rad, an rpy of 10^10) the bound grows as it must.

**When no bound is given.**  If S (every length and coordinate, summed; at least
1) exceeds 2^200, squared quantities of the kernels could overflow; if E is not
finite or exceeds 2^-20 S, the pass could decide next to nothing.  Either way the
float pass is off (:attr:`FloatBound.usable` False) and every test is exact.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from fractions import Fraction

from graspcert.verifier.lattice import Lattice
from graspcert.verifier.world.common import LIBM, TINY, U
from graspcert.verifier.world.urdf_numbers import CONSTANT_ERROR
from graspcert.verifier.world.urdf_reader import SpatialArm

GAMMA3 = 3 * U / (1 - 3 * U)
G = 3 * GAMMA3 + 9 * TINY
ROT_ERROR = 3 * CONSTANT_ERROR  # a constant rotation, Frobenius (fact 2)
AXIS_ERROR = 2 * CONSTANT_ERROR  # a unit axis, Euclidean: √3 · 2^-52 < 2^-51
SAFETY = 1.001
SCALE_CAP = 2.0 ** 200
USABLE = 2.0 ** -20  # E beyond this fraction of S: the float pass is off

Vec3 = tuple[float, float, float]


@dataclass(frozen=True)
class FloatBound:
    """S (a bound on every length and coordinate the float pass forms, at least 1),
    E (the bound on a float point's error, module docstring), and whether the float
    pass may be used at all."""

    scale: float
    error: float
    usable: bool


def to_float(x: Fraction) -> float:
    """|x| as a float64, rounded up past overflow to inf (never raises)."""
    try:
        return abs(float(x)) * (1 + 2 * U)
    except OverflowError:
        return math.inf


def _norm(v: Sequence[Fraction]) -> float:
    """An upper bound of the Euclidean norm (the sum of |components|: no square)."""
    return sum(to_float(x) for x in v)


def turn_error(eps_c: float) -> float:
    """β of fact 5, for a float cosine and sine within eps_c."""
    d = AXIS_ERROR
    return (eps_c * (math.sqrt(3) + (1 + d) ** 2) + eps_c * math.sqrt(2) * (1 + d)
            + math.sqrt(2) * d + 2 * d * (2 + d) + 66 * U + 12 * TINY)


def value_errors(arm: SpatialArm, lattice: Lattice) -> list[tuple[float, float]]:
    """Per link: (V, ε_v), a bound on |value| and on the float value's error (fact 6);
    (0, 0) for a link that does not move."""
    big = [to_float(Fraction(repr(float(lo)))) + (p - 1) * to_float(s)
           for lo, p, s in zip(lattice.lower, lattice.points, lattice.steps, strict=True)]
    out: list[tuple[float, float]] = []
    for ex in arm.exact_links:
        if ex.moves == "no":
            out.append((0.0, 0.0))
            continue
        gain, bias = to_float(ex.gain), to_float(ex.bias)
        if ex.source < 0:
            out.append((bias, U * bias + TINY))
            continue
        m = big[ex.source]
        eps_q = 5 * U * m + 4 * TINY
        eps_v = gain * eps_q + 4 * U * (gain * (m + eps_q) + bias) + 4 * TINY * (1 + m)
        out.append((bias + gain * m, eps_v))
    return out


def float_bound(arm: SpatialArm, lattice: Lattice, tool: Sequence[Fraction],
                boxes: Sequence[tuple[Sequence[Fraction], Sequence[Fraction]]],
                spheres: Sequence[tuple[Sequence[Fraction], Fraction]],
                posed: Sequence[tuple[Sequence[Fraction], Sequence[Fraction]]] = (),
                ) -> FloatBound:
    """S and E for this arm, lattice, tool and obstacles (the exact decimals; a posed
    box as its centre and half sizes, its turn being covered by fact 9)."""
    log_growth = 0.0  # log of prod(1 + e_k) over every factor (fact 4)
    vectors: list[tuple[float, float]] = []  # (T_k, f_k) of every translation (fact 7)

    def translation(v: Sequence[Fraction]) -> None:
        t = _norm(v)
        vectors.append((t, U * t + 2 * TINY))

    for ex, (big_v, eps_v) in zip(arm.exact_links, value_errors(arm, lattice), strict=True):
        if ex.parent < 0:
            continue
        translation(ex.xyz)
        if any(ex.rpy):
            log_growth += math.log1p(ROT_ERROR)
        if ex.moves == "turn":
            eps_c = min(eps_v + LIBM, 2 + LIBM)
            log_growth += math.log1p(turn_error(eps_c))
        elif ex.moves == "slide":  # the vector v·(O u): |O u| = 1 (fact 7)
            zeta = (ROT_ERROR * (1 + AXIS_ERROR) + AXIS_ERROR
                    + GAMMA3 * (math.sqrt(3) + ROT_ERROR) * (1 + AXIS_ERROR) + 6 * TINY)
            vectors.append((big_v, eps_v * (1 + zeta) + big_v * zeta
                            + U * (big_v + eps_v) * (1 + zeta) + 2 * TINY))
    radii = 0.0
    for body, eb in zip(arm.bodies, arm.exact_bodies, strict=True):
        translation(eb.xyz)
        if any(eb.rpy):
            log_growth += math.log1p(ROT_ERROR)
        size = [to_float(s) for s in eb.size]
        if body.shape == "sphere":
            radii += size[0]
        elif body.shape == "cylinder":  # the half segment along z, then the radius
            radii += size[0]
            vectors.append((size[1] / 2, U * size[1] + 2 * TINY))
        else:  # a box core's half sizes; a mesh's symmetric box (every vertex v, as the
            # vector c + R·v places, has |v| <= their sum; its float within u|v|_1)
            half = sum(size) / 2
            vectors.append((half, U * half + 2 * TINY))
    translation(tool)
    products = 4 * (len(arm.exact_links) + len(arm.bodies) + 4)
    log_growth += products * math.log1p(G)
    rho = math.expm1(log_growth) if log_growth < 700 else math.inf

    total = sum(t for t, _ in vectors)
    arm_error = (sum(rho * t + f * (1 + rho) + 64 * U * (1 + rho) * t for t, f in vectors)
                 + products * U * (1 + rho) * total + products * TINY)
    obstacle_reach = 0.0
    obstacle_error = 0.0
    for lo, hi in boxes:
        ends = _norm(lo) + _norm(hi)
        obstacle_reach = max(obstacle_reach, ends)
        obstacle_error = max(obstacle_error, 2 * (3 * U * ends + TINY))  # centre, half
    for centre, hq in posed:  # fact 9
        c, h = _norm(centre), sum(abs(to_float(v)) for v in hq)
        obstacle_reach = max(obstacle_reach, c + h)
        obstacle_error = max(obstacle_error,
                             2 * (2 * U * c + (ROT_ERROR + 66 * U) * h + 8 * TINY))
    for centre, r in spheres:
        reach = _norm(centre) + to_float(r)
        obstacle_reach = max(obstacle_reach, reach)
        obstacle_error = max(obstacle_error, U * reach + 2 * TINY)
        radii += to_float(r)
    scale = 1.0 + total + radii + obstacle_reach
    error = SAFETY * (max(arm_error, obstacle_error) + 8 * max(rho, ROT_ERROR) * scale)
    usable = scale <= SCALE_CAP and math.isfinite(error) and error <= USABLE * scale
    return FloatBound(scale, error, usable)
