"""Distances between the cores of spatial primitives, decided rigorously.

The geometry is the one of docs/spatial.md ("Which sets meet"): every primitive is a
*core* (a point, a segment or a box) grown by a radius, and two primitives meet iff
the distance between their cores is at most the sum of their radii; touching meets.
The predicates here (``exact_*``) judge one pair over a :class:`Field`: python-flint
``arb`` balls at a working precision (every comparison three-valued: True, False or
``None`` when the balls overlap), or exact :class:`fractions.Fraction` (always
decided).  The caller raises the precision until no ``None`` is left, then tries
rationals (``reference/spatial.py``).  Their float64 twins, vectorised over many
pairs, and the margins that make those sound are in ``reference/spatial_float.py``
(where the pair kinds are listed, with the kinds' codes and a box's corners and
edges).
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from fractions import Fraction
from typing import Any

import numpy as np
from flint import arb

from graspcert.reference.spatial_float import (
    EDGE_AXIS,
    EDGE_START,
    POINT,
    SEGMENT,
    clip_inside,
)

Tri = bool | None
Num = Any  # an arb ball or a Fraction
Vec = tuple[Num, Num, Num]
Mat = tuple[Vec, Vec, Vec]  # rows


class NotRational(ArithmeticError):
    """A rational evaluation met a sine, a cosine or a root that is not rational."""


class Field:
    """Numbers of the exact path: ``arb`` balls (the caller sets the precision), or,
    with ``rational=True``, exact Fractions (raising :class:`NotRational` for a
    non-zero angle or an irrational root).  The rational step builds its poses in
    ``reference.spatial_exact.ExactField`` instead and comes here with rational cores."""

    def __init__(self, rational: bool) -> None:
        self.rational = rational
        self.zero: Num = Fraction(0) if rational else arb(0)
        self.one: Num = Fraction(1) if rational else arb(1)

    def num(self, q: Fraction) -> Num:
        if self.rational:
            return q
        return arb(q.numerator) / arb(q.denominator)

    def cos_sin(self, q: Fraction) -> tuple[Num, Num]:
        if q == 0:
            return self.one, self.zero
        if self.rational:
            raise NotRational("a non-zero angle")
        s, c = self.num(q).sin_cos()
        return c, s

    def inv_sqrt(self, x: Num) -> Num:
        """1/√x for x > 0 (the reciprocal length of an axis)."""
        if not self.rational:
            return 1 / x.sqrt()
        q = Fraction(x)
        num, den = _isqrt_exact(q.numerator), _isqrt_exact(q.denominator)
        if num is None or den is None or num == 0:
            raise NotRational("an irrational length")
        return Fraction(den, num)

    def is_zero(self, x: Num) -> bool:
        """Exactly zero (as opposed to: possibly zero)."""
        if self.rational:
            return bool(x == 0)
        return bool(x.is_exact() and x.is_zero())


def _isqrt_exact(n: int) -> int | None:
    if n < 0:
        return None
    import math

    r = math.isqrt(n)
    return r if r * r == n else None


def le(x: Num, y: Num) -> Tri:
    """x ≤ y: True, False, or None when the balls cannot tell."""
    if x <= y:
        return True
    if x > y:
        return False
    return None


def tri_not(t: Tri) -> Tri:
    return None if t is None else not t


def tri_or(ts: Sequence[Tri]) -> Tri:
    if any(t is True for t in ts):
        return True
    if all(t is False for t in ts):
        return False
    return None


def tri_and(ts: Sequence[Tri]) -> Tri:
    """All true, by De Morgan: not (any not)."""
    return tri_not(tri_or([tri_not(t) for t in ts]))


def num_max(x: Num, y: Num) -> Num:
    """A number holding max(x, y) (for balls: a ball holding it)."""
    if isinstance(x, Fraction):
        return max(x, y)
    return x.max(y)


def num_min(x: Num, y: Num) -> Num:
    if isinstance(x, Fraction):
        return min(x, y)
    return x.min(y)


def vadd(a: Vec, b: Vec) -> Vec:
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


def vsub(a: Vec, b: Vec) -> Vec:
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def vscale(s: Num, a: Vec) -> Vec:
    return (s * a[0], s * a[1], s * a[2])


def vdot(a: Vec, b: Vec) -> Num:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def vcross(a: Vec, b: Vec) -> Vec:
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def column(m: Mat, j: int) -> Vec:
    return (m[0][j], m[1][j], m[2][j])


def mmul(a: Mat, b: Mat) -> Mat:
    return tuple(tuple(a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j]
                       for j in range(3)) for i in range(3))  # type: ignore[return-value]


def mvec(a: Mat, v: Vec) -> Vec:
    return (vdot(a[0], v), vdot(a[1], v), vdot(a[2], v))


class Core:
    """A core placed in the base frame: centre, axes (rotation, rows), half sizes,
    kind; for a segment the half length is ``half[2]`` along axis z."""

    __slots__ = ("axes", "centre", "half", "kind")

    def __init__(self, kind: int, centre: Vec, axes: Mat, half: Vec) -> None:
        self.kind, self.centre, self.axes, self.half = kind, centre, axes, half

    def ends(self) -> tuple[Vec, Vec]:
        """A segment as a + t·d: its start a and its direction d."""
        z = column(self.axes, 2)
        return vsub(self.centre, vscale(self.half[2], z)), vscale(self.half[2] + self.half[2], z)


def exact_point_segment_d2(f: Field, p: Vec, a: Vec, d: Vec) -> Num:
    """A number holding the squared distance from p to a + t·d, t ∈ [0, 1]: the clamp
    of t is enclosed, so the ball encloses the distance at the true t."""
    t = num_max(f.zero, num_min(f.one, vdot(vsub(p, a), d) / vdot(d, d)))
    w = vsub(p, vadd(a, vscale(t, d)))
    return vdot(w, w)


def exact_segment_segment(f: Field, a1: Vec, d1: Vec, a2: Vec, d2: Vec, r2: Num) -> Tri:
    """Segments a1 + s·d1 and a2 + t·d2 (s, t ∈ [0, 1]) are within √r2.

    The squared distance q(s, t) is a convex quadratic on the unit square.  Its least
    value is bmin (the least on the square's boundary: an end of one segment against
    the other segment) unless a critical point lies in the square.  There, with
    a = |d1|², e = |d2|², b = d1·d2, den = ae − b², n = d1 × d2 (|n|² = den) and
    r = a1 − a2, the critical point is s = (bf − ce)/den, t = (af − bc)/den with
    c = d1·r, f = d2·r, and the value is the lines' distance (r·n)²/den.  No division
    by den is needed to rule the interior out: q ≥ bmin − 4·den/(a + e) (the Hessian's
    smaller eigenvalue λ is at most 2·den/(a + e), and from the critical point the
    boundary is reached within √2 along λ's eigenvector), which settles parallel and
    nearly parallel segments.
    """
    bmin = num_min(num_min(exact_point_segment_d2(f, a1, a2, d2),
                     exact_point_segment_d2(f, vadd(a1, d1), a2, d2)),
                num_min(exact_point_segment_d2(f, a2, a1, d1),
                     exact_point_segment_d2(f, vadd(a2, d2), a1, d1)))
    ends = le(bmin, r2)
    if ends is True:
        return True
    a, e, b = vdot(d1, d1), vdot(d2, d2), vdot(d1, d2)
    den = a * e - b * b
    if le(bmin - 4 * den / (a + e), r2) is False:
        return ends  # the interior cannot go below r2
    positive = tri_not(le(den, f.zero))
    if positive is False:
        return ends  # parallel: the least is on the boundary
    if positive is None:
        return None
    r = vsub(a1, a2)
    c, g = vdot(d1, r), vdot(d2, r)
    sn, tn = b * g - c * e, a * g - b * c
    inside = tri_and([le(f.zero, sn), le(sn, den), le(f.zero, tn), le(tn, den)])
    rn = vdot(r, vcross(d1, d2))
    return tri_or([ends, tri_and([inside, le(rn * rn, r2 * den)])])


def exact_point_box_d2(p: Vec, box: Core, zero: Num) -> Num:
    s = _to_frame(box, p)
    total = zero
    for i in range(3):
        ex = num_max(zero, abs(s[i]) - box.half[i])
        total = total + ex * ex
    return total


def _to_frame(box: Core, p: Vec) -> Vec:
    """p in the box's frame (the axes are the columns of box.axes)."""
    w = vsub(p, box.centre)
    return (vdot(column(box.axes, 0), w), vdot(column(box.axes, 1), w),
            vdot(column(box.axes, 2), w))


def exact_sat_apart(f: Field, a: Core, b: Core) -> Tri:
    """Two boxes (a segment counts as a box of half sizes (0, 0, h)) are disjoint: some
    of the 15 axes separates them with a positive gap.  An axis that is exactly zero
    never separates.  False means: no axis separates, so they meet (the SAT)."""
    ea = [column(a.axes, i) for i in range(3)]
    eb = [column(b.axes, i) for i in range(3)]
    t = vsub(b.centre, a.centre)
    axes = ea + eb + [vcross(x, y) for x in ea for y in eb]
    verdicts: list[Tri] = []
    for n in axes:
        if all(f.is_zero(v) for v in n):
            continue
        gap = abs(vdot(n, t))
        for i in range(3):
            gap = gap - a.half[i] * abs(vdot(n, ea[i])) - b.half[i] * abs(vdot(n, eb[i]))
        sep = tri_not(le(gap, f.zero))
        if sep is True:
            return True
        verdicts.append(sep)
    return tri_or(verdicts)


def _inside(f: Field, box: Core, p: Vec) -> Tri:
    s = _to_frame(box, p)
    return tri_and([le(abs(s[i]), box.half[i]) for i in range(3)])


def _corners(f: Field, box: Core) -> list[Vec]:
    out = []
    for signs in itertools.product((1, -1), repeat=3):
        p = box.centre
        for i, sg in enumerate(signs):
            p = vadd(p, vscale(box.half[i] if sg > 0 else -box.half[i], column(box.axes, i)))
        out.append(p)
    return out


def _edges(f: Field, box: Core) -> list[tuple[Vec, Vec]]:
    """The 12 edges as (start, direction); a segment (half (0, 0, h)) gives itself."""
    out = []
    for start, k in zip(EDGE_START.tolist(), EDGE_AXIS, strict=True):
        p = box.centre
        for i in range(3):
            p = vadd(p, vscale(box.half[i] if start[i] > 0 else -box.half[i],
                               column(box.axes, i)))
        d = vscale(box.half[k] + box.half[k], column(box.axes, k))
        out.append((p, d))
    return out


def mid_float(x: Num) -> float:
    return float(x) if isinstance(x, Fraction) else float(x.mid())


def exact_witness(f: Field, a: Core, b: Core) -> bool:
    """A point proved to lie in both boxes: a corner of one inside the other, or the
    point of an edge of one at the parameter the float clip suggests (rationalised)."""
    for one, other in ((a, b), (b, a)):
        for p in _corners(f, one):
            if _inside(f, other, p) is True:
                return True
        h = np.array([mid_float(v) for v in other.half])
        for start, d in _edges(f, one):
            ls, ld = _to_frame(other, start), tuple(vdot(column(other.axes, i), d)
                                                   for i in range(3))
            ok, tm = clip_inside(np.array([[mid_float(v) for v in ls]]),
                                 np.array([[mid_float(v) for v in ld]]), h[None, :], 0.0)
            if not bool(ok[0]):
                continue
            t = f.num(Fraction(float(tm[0])))
            if _inside(f, other, vadd(start, vscale(t, d))) is True:
                return True
    return False


def exact_meet(f: Field, a: Core, b: Core, r2: Num) -> Tri:
    """The cores a and b are within √r2 (r2 = the squared sum of the radii); the
    kinds are ordered a.kind ≤ b.kind."""
    if a.kind == POINT and b.kind == POINT:
        w = vsub(a.centre, b.centre)
        return le(vdot(w, w), r2)
    if a.kind == POINT and b.kind == SEGMENT:
        s, d = b.ends()
        return le(exact_point_segment_d2(f, a.centre, s, d), r2)
    if a.kind == POINT:
        return le(exact_point_box_d2(a.centre, b, f.zero), r2)
    if a.kind == SEGMENT and b.kind == SEGMENT:
        s1, d1 = a.ends()
        s2, d2 = b.ends()
        return exact_segment_segment(f, s1, d1, s2, d2, r2)
    if a.kind == SEGMENT:
        s, d = a.ends()
        parts: list[Tri] = [le(exact_point_box_d2(s, b, f.zero), r2),
                            le(exact_point_box_d2(vadd(s, d), b, f.zero), r2)]
        if any(p is True for p in parts):
            return True
        for es, ed in _edges(f, b):
            parts.append(exact_segment_segment(f, s, d, es, ed, r2))
            if parts[-1] is True:
                return True
        return tri_or([tri_not(_sat_or_witness(f, a, b)), *parts])
    return tri_not(_sat_or_witness(f, a, b))


def _sat_or_witness(f: Field, a: Core, b: Core) -> Tri:
    """Apart (True), meeting (False), or unknown."""
    apart = exact_sat_apart(f, a, b)
    if apart is None and exact_witness(f, a, b):
        return False
    return apart

