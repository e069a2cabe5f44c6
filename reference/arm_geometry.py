"""Planar-arm predicates, written once and evaluated two ways.

The ground truth of a planar arm (``docs/model.md``, "Worlds"; the forbidden points
the sensor of preliminary condition 6 reports) is a boolean function of the SIGNS of
polynomials in the joint positions: orientations (cross products), dot products,
coordinate differences, squared distances against r².  Each predicate below is written
once against the small :class:`Geometry` interface and evaluated by

* :class:`FloatGeometry`: NumPy float64 over a batch, every quantity carried with a
  rigorous error radius (:class:`Approx`), every boolean three-valued (:class:`Tri`:
  certainly true, certainly false, or unsure);
* :class:`ExactGeometry`: one configuration, every quantity an exact exponential sum
  (:class:`graspcert.reference.exact_trig.ExpSum`) whose sign is decided exactly.

A configuration the float evaluation is sure about gets that answer; it is the true
one because the true value of every quantity lies within its radius.  Only the rest go
to the exact evaluation.

Why the radii are sound (:class:`Approx`): a float64 operation rounds its exact
result by at most u|result| with u = 2⁻⁵³ ≈ 1.1e-16 (plus at most 2⁻¹⁰⁷⁴ when the result
is subnormal).  Every operation here adds to the radius ``REL·|result| + TINY`` with
REL = 1e-9 and TINY = 2⁻¹⁰⁰⁰, and multiplies the propagated radius by (1 + REL): that
covers the rounding of the result, of the radius computation itself and of underflow,
many million times over.  Overflow gives ∞ or NaN, which no test below accepts as
certain: such a configuration is simply unsure.  The margin therefore scales with the
magnitudes involved (a polygon vertex at 2³¹ gets a radius of about 2³¹·1e-9), and the
radii of the joint positions themselves (:func:`joint_radii`) grow with the angles.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from fractions import Fraction
from typing import Protocol, TypeVar

import numpy as np
import numpy.typing as npt

from graspcert.reference.exact_trig import ExpSum, sign
from graspcert.reference.lattice import nearest_float

FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]

REL = 1e-9  # relative slack per float64 operation (u = 1.1e-16 is what is needed)
TINY = 2.0**-1000  # absolute slack per operation: covers subnormal rounding
MAX_JOINTS = 1_000_000  # REL covers the (n + 8)·u of a cumulative angle sum up to here

S = TypeVar("S")  # a real quantity
V = TypeVar("V")  # a point or vector of the plane
B = TypeVar("B")  # a truth value


class Geometry(Protocol[S, V, B]):
    """What the predicates need: vector and scalar arithmetic, signs, logic."""

    def point(self, x: Fraction, y: Fraction) -> V: ...
    def const(self, c: Fraction) -> S: ...
    def sub(self, a: V, b: V) -> V: ...
    def cross(self, a: V, b: V) -> S: ...
    def dot(self, a: V, b: V) -> S: ...
    def x(self, a: V) -> S: ...
    def y(self, a: V) -> S: ...
    def smul(self, a: S, b: S) -> S: ...
    def ssub(self, a: S, b: S) -> S: ...
    def pos(self, a: S) -> B: ...
    def neg(self, a: S) -> B: ...
    def all_(self, *bs: B) -> B: ...
    def any_(self, *bs: B) -> B: ...
    def not_(self, b: B) -> B: ...


# --------------------------------------------------------------------------------------
# the predicates (closed sets throughout: touching counts as meeting)


def at_most(g: Geometry[S, V, B], a: S, b: S) -> B:
    """a ≤ b."""
    return g.not_(g.pos(g.ssub(a, b)))


def product_nonpositive(g: Geometry[S, V, B], a: S, b: S) -> B:
    """a·b ≤ 0, from the signs alone (the product itself could overflow)."""
    same = g.any_(g.all_(g.pos(a), g.pos(b)), g.all_(g.neg(a), g.neg(b)))
    return g.not_(same)


def _intervals_overlap(g: Geometry[S, V, B], a1: S, a2: S, b1: S, b2: S) -> B:
    """[min a, max a] meets [min b, max b]: no end of a lies above both ends of b, and
    vice versa, i.e. not (min a > max b) and not (min b > max a)."""
    a_above = g.all_(*(g.pos(g.ssub(a, b)) for a in (a1, a2) for b in (b1, b2)))
    b_above = g.all_(*(g.neg(g.ssub(a, b)) for a in (a1, a2) for b in (b1, b2)))
    return g.not_(g.any_(a_above, b_above))


def segments_meet(g: Geometry[S, V, B], p1: V, p2: V, p3: V, p4: V) -> B:
    """Closed segments p1p2 and p3p4 (each of positive length) share a point.

    With o1, o2 the orientations of p3, p4 against p1p2 and o3, o4 those of p1, p2
    against p3p4: they meet iff o1·o2 ≤ 0 and o3·o4 ≤ 0 and, when all four are 0 (the
    collinear case), their bounding boxes overlap.  (If some but not all are 0, say
    o1 = 0, then p4 is off the line p1p2, the two lines meet only in p3, and o3·o4 ≤ 0
    puts that point on p1p2.)
    """
    d1, d2 = g.sub(p2, p1), g.sub(p4, p3)
    o = (g.cross(d1, g.sub(p3, p1)), g.cross(d1, g.sub(p4, p1)),
         g.cross(d2, g.sub(p1, p3)), g.cross(d2, g.sub(p2, p3)))
    straddle = g.all_(product_nonpositive(g, o[0], o[1]), product_nonpositive(g, o[2], o[3]))
    skew = g.any_(*(g.any_(g.pos(v), g.neg(v)) for v in o))
    boxes = g.all_(
        _intervals_overlap(g, g.x(p1), g.x(p2), g.x(p3), g.x(p4)),
        _intervals_overlap(g, g.y(p1), g.y(p2), g.y(p3), g.y(p4)),
    )
    return g.all_(straddle, g.any_(skew, boxes))


def segment_meets_disc(g: Geometry[S, V, B], p1: V, p2: V, c: V, r2: S) -> B:
    """The closed segment p1p2 meets the closed disc of centre c and squared radius r2.

    Without square roots: an end lies in the disc (|c − p|² ≤ r²), or the foot of the
    perpendicular from c falls strictly inside the segment (0 < (c−p1)·d and
    (c−p2)·d < 0 with d = p2 − p1) and ((c−p1)×d)² ≤ r²·|d|².
    """
    d, w1, w2 = g.sub(p2, p1), g.sub(c, p1), g.sub(c, p2)
    ends = g.any_(at_most(g, g.dot(w1, w1), r2), at_most(g, g.dot(w2, w2), r2))
    inside = g.all_(g.pos(g.dot(w1, d)), g.neg(g.dot(w2, d)))
    cr = g.cross(d, w1)
    perpendicular = at_most(g, g.smul(cr, cr), g.smul(r2, g.dot(d, d)))
    return g.any_(ends, g.all_(inside, perpendicular))


def within(g: Geometry[S, V, B], p: V, c: V, r2: S) -> B:
    """|p − c|² ≤ r2 (closed)."""
    w = g.sub(p, c)
    return at_most(g, g.dot(w, w), r2)


# --------------------------------------------------------------------------------------
# the checks a planar-arm world makes: each one a predicate on the joint positions


@dataclass(frozen=True)
class DiscCheck:
    """Link ``link`` (joints link, link+1) meets a closed disc."""

    link: int
    center: tuple[Fraction, Fraction]
    r2: Fraction

    def __call__(self, g: Geometry[S, V, B], joints: Sequence[V]) -> B:
        return segment_meets_disc(g, joints[self.link], joints[self.link + 1],
                                  g.point(*self.center), g.const(self.r2))


@dataclass(frozen=True)
class EdgeCheck:
    """Link ``link`` meets the closed polygon edge ab."""

    link: int
    a: tuple[Fraction, Fraction]
    b: tuple[Fraction, Fraction]

    def __call__(self, g: Geometry[S, V, B], joints: Sequence[V]) -> B:
        return segments_meet(g, joints[self.link], joints[self.link + 1],
                             g.point(*self.a), g.point(*self.b))


@dataclass(frozen=True)
class SelfCheck:
    """Links i and j (j ≥ i + 2: no shared joint) meet."""

    i: int
    j: int

    def __call__(self, g: Geometry[S, V, B], joints: Sequence[V]) -> B:
        return segments_meet(g, joints[self.i], joints[self.i + 1],
                             joints[self.j], joints[self.j + 1])


@dataclass(frozen=True)
class GraspCheck:
    """The gripper tip (the last joint position) lies within the tolerance (closed)."""

    obj: tuple[Fraction, Fraction]
    tol2: Fraction

    def __call__(self, g: Geometry[S, V, B], joints: Sequence[V]) -> B:
        return within(g, joints[-1], g.point(*self.obj), g.const(self.tol2))


Check = DiscCheck | EdgeCheck | SelfCheck | GraspCheck


# --------------------------------------------------------------------------------------
# float64 with error radii, three-valued


@dataclass(frozen=True)
class Approx:
    """A batch of reals: each true value lies in [v − r, v + r]."""

    v: FloatArray
    r: FloatArray


@dataclass(frozen=True)
class Tri:
    """A batch of three-valued booleans: ``true`` and ``false`` are the certain ones."""

    true: BoolArray
    false: BoolArray

    @property
    def unsure(self) -> BoolArray:
        out: BoolArray = ~(self.true | self.false)
        return out


FloatPoint = tuple[Approx, Approx]


def _grow(r: FloatArray, v: FloatArray) -> FloatArray:
    out: FloatArray = r * (1.0 + REL) + REL * np.abs(v) + TINY
    return out


class FloatGeometry(Geometry[Approx, FloatPoint, Tri]):
    """float64 evaluation with rigorous radii (module docstring).

    Arrays broadcast: a batch of configurations times a group of checks evaluates as
    one (m, K) array per quantity (:func:`float_checks`)."""

    def const(self, c: Fraction) -> Approx:
        return self.consts([c])

    def consts(self, cs: Sequence[Fraction]) -> Approx:
        # correctly rounded; beyond the float range ±inf with an infinite radius (unsure)
        v = np.array([nearest_float(c) for c in cs], dtype=np.float64)
        return Approx(v, REL * np.abs(v) + TINY)

    def point(self, x: Fraction, y: Fraction) -> FloatPoint:
        return self.const(x), self.const(y)

    def points(self, ps: Sequence[tuple[Fraction, Fraction]]) -> FloatPoint:
        return self.consts([p[0] for p in ps]), self.consts([p[1] for p in ps])

    def _add(self, a: Approx, b: Approx, s: float) -> Approx:
        with np.errstate(over="ignore", invalid="ignore"):
            v = a.v + s * b.v
            return Approx(v, _grow(a.r + b.r, v))

    def ssub(self, a: Approx, b: Approx) -> Approx:
        return self._add(a, b, -1.0)

    def smul(self, a: Approx, b: Approx) -> Approx:
        with np.errstate(over="ignore", invalid="ignore"):
            v = a.v * b.v
            r = np.abs(a.v) * b.r + np.abs(b.v) * a.r + a.r * b.r
            return Approx(v, _grow(r, v))

    def sub(self, a: FloatPoint, b: FloatPoint) -> FloatPoint:
        return self.ssub(a[0], b[0]), self.ssub(a[1], b[1])

    def cross(self, a: FloatPoint, b: FloatPoint) -> Approx:
        return self.ssub(self.smul(a[0], b[1]), self.smul(a[1], b[0]))

    def dot(self, a: FloatPoint, b: FloatPoint) -> Approx:
        return self._add(self.smul(a[0], b[0]), self.smul(a[1], b[1]), 1.0)

    def x(self, a: FloatPoint) -> Approx:
        return a[0]

    def y(self, a: FloatPoint) -> Approx:
        return a[1]

    def pos(self, a: Approx) -> Tri:
        # fl(v − r) has the sign of v − r, so a float comparison here is exact;
        # NaN (from overflow) makes both comparisons False: unsure
        with np.errstate(over="ignore", invalid="ignore"):
            return Tri(a.v - a.r > 0, a.v + a.r < 0)

    def neg(self, a: Approx) -> Tri:
        with np.errstate(over="ignore", invalid="ignore"):
            return Tri(a.v + a.r < 0, a.v - a.r > 0)

    def all_(self, *bs: Tri) -> Tri:
        t, f = bs[0].true, bs[0].false
        for b in bs[1:]:
            t, f = t & b.true, f | b.false
        return Tri(t, f)

    def any_(self, *bs: Tri) -> Tri:
        t, f = bs[0].true, bs[0].false
        for b in bs[1:]:
            t, f = t | b.true, f & b.false
        return Tri(t, f)

    def not_(self, b: Tri) -> Tri:
        return Tri(b.false, b.true)


# --------------------------------------------------------------------------------------
# exact


class ExactGeometry(Geometry[ExpSum, ExpSum, bool]):
    """Exact evaluation for one configuration: a point is the complex number x + iy.

    cross(u, v) = Im(conj(u)·v), dot(u, v) = Re(conj(u)·v); signs by
    :func:`graspcert.reference.exact_trig.sign` (exact, Lindemann–Weierstrass for zero).
    """

    def __init__(self) -> None:
        self.signs = 0  # signs evaluated (a cost measure)

    def point(self, x: Fraction, y: Fraction) -> ExpSum:
        return ExpSum.const(x, y)

    def const(self, c: Fraction) -> ExpSum:
        return ExpSum.const(c)

    def sub(self, a: ExpSum, b: ExpSum) -> ExpSum:
        return a - b

    def cross(self, a: ExpSum, b: ExpSum) -> ExpSum:
        return (a.conj() * b).im()

    def dot(self, a: ExpSum, b: ExpSum) -> ExpSum:
        return (a.conj() * b).re()

    def x(self, a: ExpSum) -> ExpSum:
        return a.re()

    def y(self, a: ExpSum) -> ExpSum:
        return a.im()

    def smul(self, a: ExpSum, b: ExpSum) -> ExpSum:
        return a * b

    def ssub(self, a: ExpSum, b: ExpSum) -> ExpSum:
        return a - b

    def _sign(self, a: ExpSum) -> int:
        if a.sign_cache is None:
            self.signs += 1
            a.sign_cache = sign(a)
        return a.sign_cache

    def pos(self, a: ExpSum) -> bool:
        return self._sign(a) > 0

    def neg(self, a: ExpSum) -> bool:
        return self._sign(a) < 0

    def all_(self, *bs: bool) -> bool:
        return all(bs)

    def any_(self, *bs: bool) -> bool:
        return any(bs)

    def not_(self, b: bool) -> bool:
        return not b


# --------------------------------------------------------------------------------------
# the arm's joint positions, both ways


@dataclass(frozen=True)
class ArmModel:
    """Exact scene numbers of an arm: the decimals of the scenario (``lattice.exact``)."""

    lower: tuple[Fraction, ...]
    steps: tuple[Fraction, ...]
    links: tuple[Fraction, ...]
    base: tuple[Fraction, Fraction]


def exact_joints(arm: ArmModel, k: Sequence[int]) -> list[ExpSum]:
    """P_0 = base, P_i = P_{i−1} + l_i e^{iθ_i}, θ_i = v_1 + … + v_i, v_j = lower_j + k_j·step_j:
    all exact (rational angles, rational coefficients)."""
    out = [ExpSum.const(*arm.base)]
    theta = Fraction(0)
    for lo, st, ln, kk in zip(arm.lower, arm.steps, arm.links, k, strict=True):
        theta += lo + kk * st
        out.append(out[-1] + ExpSum.polar(ln, theta))
    return out


def joint_radii(lower: Sequence[float], upper: Sequence[float], links: Sequence[float],
                base: tuple[float, float]) -> FloatArray:
    """Bounds E_i on |float − exact| of each coordinate of joint position i (i = 0 … n).

    The float joint value lower + k·step_f is within about 4u(|lower| + |upper|) of the
    exact v = lower + k·step (the scenario decimal lower is within u|lower| of its float,
    step_f within u·step of step, k·step ≤ upper − lower); the cumulative angle θ_i adds
    one rounding of at most u·A_i per term, A_i = Σ_{j≤i} (|lower_j| + |upper_j|) ≥ |θ_i|.
    So |Δθ_i| ≤ (i + 4)·u·A_i ≤ REL·A_i (n ≤ MAX_JOINTS).  NumPy's cos and sin of a float
    are within a few ulp (measured ≤ 0.6 ulp, tests/reference/test_exact_geometry.py) and are
    1-Lipschitz, so |Δcos θ_i| ≤ REL·A_i + REL, capped at 2.  The sums
    base + Σ l_j cos θ_j add (i + 2)·u·(|base| + Σ l_j) at most.  The angle term is the
    one that scales with |θ|: a joint range of ±10¹⁰⁰ makes every radius ≥ 2·l, i.e. every
    configuration goes to the exact path, which stays correct.
    """
    if len(links) > MAX_JOINTS:
        raise ValueError(f"at most {MAX_JOINTS} joints, got {len(links)}")
    radii = [REL * (abs(base[0]) + abs(base[1])) + TINY]
    a_sum, l_sum, trig_err = 0.0, 0.0, 0.0
    for lo, hi, ln in zip(lower, upper, links, strict=True):
        a_sum += abs(lo) + abs(hi)
        l_sum += ln
        trig_err += ln * min(2.0, REL * a_sum + REL)
        radii.append((trig_err + REL * (abs(base[0]) + abs(base[1]) + l_sum)) * (1 + REL)
                     + TINY)
    out = np.array(radii, dtype=np.float64)
    if not np.all(np.isfinite(out)):
        out[:] = math.inf
    return out


def _joint_points(pos: FloatArray, radii: FloatArray, idx: Sequence[int]) -> FloatPoint:
    """Joint positions idx[k] of every row, shape (m, K), with their radii."""
    i = np.asarray(idx, dtype=np.int64)
    r = radii[i]
    return Approx(pos[:, i, 0], r), Approx(pos[:, i, 1], r)


def _float_group(g: FloatGeometry, pos: FloatArray, radii: FloatArray,
                 group: Sequence[Check]) -> Tri:
    """One kind of check, all of them at once: a (m, K) three-valued answer."""
    def joints(offset: int, attr: str) -> FloatPoint:
        return _joint_points(pos, radii, [getattr(c, attr) + offset for c in group])

    first = group[0]
    if isinstance(first, DiscCheck):
        discs = [c for c in group if isinstance(c, DiscCheck)]
        return segment_meets_disc(g, joints(0, "link"), joints(1, "link"),
                                  g.points([c.center for c in discs]),
                                  g.consts([c.r2 for c in discs]))
    if isinstance(first, EdgeCheck):
        edges = [c for c in group if isinstance(c, EdgeCheck)]
        return segments_meet(g, joints(0, "link"), joints(1, "link"),
                             g.points([c.a for c in edges]), g.points([c.b for c in edges]))
    if isinstance(first, SelfCheck):
        return segments_meet(g, joints(0, "i"), joints(1, "i"), joints(0, "j"), joints(1, "j"))
    grasps = [c for c in group if isinstance(c, GraspCheck)]
    tip = _joint_points(pos, radii, [pos.shape[1] - 1] * len(grasps))
    return within(g, tip, g.points([c.obj for c in grasps]), g.consts([c.tol2 for c in grasps]))


def float_checks(pos: FloatArray, radii: FloatArray, checks: Sequence[Check]) -> Tri:
    """Every check on every row in float64 with radii: a (m, len(checks)) answer.

    ``pos`` are the float joint positions (m, n+1, 2) of forward kinematics and
    ``radii`` their bounds from :func:`joint_radii`.  Checks of one kind that follow
    each other are evaluated together, as one broadcast array.
    """
    g = FloatGeometry()
    trues: list[BoolArray] = []
    falses: list[BoolArray] = []
    start = 0
    while start < len(checks):
        end = start
        while end < len(checks) and type(checks[end]) is type(checks[start]):
            end += 1
        tri = _float_group(g, pos, radii, checks[start:end])
        shape = (pos.shape[0], end - start)
        trues.append(np.broadcast_to(tri.true, shape))
        falses.append(np.broadcast_to(tri.false, shape))
        start = end
    if not trues:
        empty = np.zeros((pos.shape[0], 0), dtype=bool)
        return Tri(empty, empty)
    return Tri(np.concatenate(trues, axis=1), np.concatenate(falses, axis=1))
