"""Cylinder obstacles in the verifier's ``urdf`` world (docs/spatial.md, "Cylinder
obstacles"): does a core grown by R meet the solid cylinder C = {x² + y² <= r²,
|z| <= h} of its own frame?  Three-valued (1 meets, 0 apart, None open in this
system) on :mod:`graspcert.verifier.world.urdf_numbers` numbers: intervals, or Fractions
when every number is rational (then always decided, but for a segment whose conditions'
roots defeat the piece count: never, as Sturm's theorem is used there).

**The set grown by R.**  A point lies within R of C iff it lies in

    T = {ρ² <= r², |z| <= h + R}  or  W = {ρ² <= (r + R)², |z| <= h}
    or a rim torus (ρ - r)² + (z - s)² <= R², s = ±h,

and the torus condition is g <= 0 or g² - 4 r² ρ² <= 0 with g = ρ² + r² + (z - s)² - R²
(it says g <= 2 r ρ, ρ >= 0), so no root is taken.  T, W and the tori lie within R of C;
a point within R of C is in T or W when its nearest point of C is on a cap or on the
side, and in a torus when it is on a rim.

**Kernels.**

* point: the conditions at the point;
* segment a + t d, t in [0, 1]: the conditions are signs of polynomials in t (degree 2,
  and 4 for the tori's second).  Rational: the slab |z| <= H is an interval of t with
  rational ends, ρ² and g are least on it at a rational t, and a quartic is <= 0
  somewhere in [0, 1] iff at an end or at a root inside, counted by a Sturm sequence.
  Intervals: [0, 1] is bisected, breadth first, each polynomial enclosed on a piece by
  its mean-value form p(m) + p'(piece)·(piece - m), until a piece meets or all are apart;
* box (R = 0) or a mesh's triangle: a polytope meets C iff its part in the slab
  |z| <= h, seen along the axis, comes within r of it.  The part's corners are its own
  corners in the slab and its edges' crossings of z = ±h.  Rational: the projected hull
  is built exactly (monotone chain) and its distance to the origin is exact.  Intervals:
  corners surely in the slab (``sure``) and corners possibly in it with the ends of edges
  nearly in a plane (``maybe``, whose hull holds the whole part); float64 proposes the
  convex weights of ``sure``'s point nearest the axis (checked: within r meets) and the
  direction of ``maybe``'s nearest point (checked: every ``maybe`` point beyond r along
  it is apart).
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from fractions import Fraction
from typing import Any

import numpy as np

from graspcert.verifier.world.common import mpi_of
from graspcert.verifier.world.urdf_numbers import (
    IV,
    V3,
    ZERO,
    Num,
    add,
    col,
    dot,
    mid,
    nabs,
    scale,
    sgn,
    sub,
)

CYLINDER = 4  # the kind of a cylinder obstacle's core (after urdf_pairs' 0, 1, 2, urdf_mesh's 3)
POINT, SEGMENT, BOX = 0, 1, 2  # as verifier.world.urdf_pairs
PIECE_CAP = 4096  # pieces of [0, 1] an interval segment test may cut before giving up

Verdict = int | None
Poly = list[Any]  # coefficients, constant first


def _le0(x: Num) -> Verdict:
    """x <= 0: 1, 0, or None."""
    s = sgn(x)
    return None if s is None else int(s <= 0)


def _any(vs: Sequence[Verdict]) -> Verdict:
    if 1 in vs:
        return 1
    return None if None in vs else 0


def _all(vs: Sequence[Verdict]) -> Verdict:
    if 0 in vs:
        return 0
    return None if None in vs else 1


def to_frame(cyl: tuple[V3, list[list[Num]], V3], p: Sequence[Num]) -> V3:
    """p in the cylinder's frame (its axes: the columns of its turn)."""
    w = sub(p, cyl[0])
    return [dot(col(cyl[1], k), w) for k in range(3)]


def _exact(xs: Sequence[Num]) -> bool:
    return all(isinstance(x, Fraction) for x in xs)


def _q(x: Num) -> Fraction:
    """A number known to be rational, as a Fraction."""
    assert isinstance(x, Fraction)
    return x


def cylinder_test(kind: int, data: Any, grow: Num, cyl: tuple[V3, list[list[Num]], V3]
                  ) -> Verdict:
    """The core (kind, data) grown by ``grow`` against the cylinder (centre, turn, (r, r,
    h)); the kinds' data as verifier.world.urdf_pairs has them."""
    r, h = cyl[2][0], cyl[2][2]
    if kind == POINT:
        return _point(to_frame(cyl, data), r, h, grow)
    if kind == SEGMENT:
        a = to_frame(cyl, data[0])
        d = [dot(col(cyl[1], k), data[1]) for k in range(3)]
        if _exact([*a, *d, r, h, grow]):
            return _segment_rational(a, d, _q(r), _q(h), _q(grow))
        return _segment_pieces(a, d, r, h, grow)
    assert kind == BOX and sgn(grow) == 0, "a box core has radius 0"
    c, rows, half = data
    corners = [add(c, [sum((rows[i][k] * (half[k] if n >> k & 1 else -half[k])
                             for k in range(3)), ZERO) for i in range(3)]) for n in range(8)]
    edges = [(n, n + (1 << k)) for n in range(8) for k in range(3) if not n >> k & 1]
    return polytope_test([to_frame(cyl, p) for p in corners], edges, r, h)


# ------------------------------------------------------------------ a point


def _point(p: V3, r: Num, h: Num, grow: Num) -> Verdict:
    rho2, z = p[0] * p[0] + p[1] * p[1], p[2]
    out = [_all([_le0(rho2 - r * r), _le0(z * z - (h + grow) * (h + grow))]),
           _all([_le0(rho2 - (r + grow) * (r + grow)), _le0(z * z - h * h)])]
    for s in (h, -h):
        g = rho2 + r * r + (z - s) * (z - s) - grow * grow
        out += [_le0(g), _le0(g * g - 4 * r * r * rho2)]
    return _any(out)


# ------------------------------------------------------------------ a segment


def _mul(p: Poly, q: Poly) -> Poly:
    out: Poly = [ZERO] * (len(p) + len(q) - 1)
    for (i, x), (j, y) in itertools.product(enumerate(p), enumerate(q)):
        out[i + j] = out[i + j] + x * y
    return out


def _plus(p: Poly, q: Poly) -> Poly:
    n = max(len(p), len(q))
    return [(p[i] if i < len(p) else ZERO) + (q[i] if i < len(q) else ZERO) for i in range(n)]


def _at(p: Poly, t: Any) -> Any:
    out = ZERO
    for c in reversed(p):
        out = out * t + c
    return out


def _polys(a: V3, d: V3, r: Num, h: Num, grow: Num) -> tuple[Poly, Poly, list[Poly]]:
    """ρ²(t), z(t), and per rim its g and g² - 4 r² ρ²."""
    rho2 = _plus(_mul([a[0], d[0]], [a[0], d[0]]), _mul([a[1], d[1]], [a[1], d[1]]))
    z = [a[2], d[2]]
    tori = []
    for s in (h, -h):
        w = [a[2] - s, d[2]]
        g = _plus(_plus(rho2, _mul(w, w)), [r * r - grow * grow])
        tori += [g, _plus(_mul(g, g), [-4 * r * r * c for c in rho2])]
    return rho2, z, tori


def _segment_pieces(a: V3, d: V3, r: Num, h: Num, grow: Num) -> Verdict:
    rho2, z, tori = _polys(a, d, r, h, grow)
    z2 = _mul(z, z)
    conds = [[_plus(rho2, [-r * r]), _plus(z2, [-(h + grow) * (h + grow)])],
             [_plus(rho2, [-(r + grow) * (r + grow)]), _plus(z2, [-h * h])]] + [[p] for p in tori]
    slopes = [[[k * c for k, c in enumerate(p)][1:] for p in conj] for conj in conds]
    prec = next(x.prec for x in [*a, *d, r, h, grow] if isinstance(x, IV))
    finest = Fraction(1, 1 << (prec + 8))  # narrower and still open: left to the next system
    queue = [(Fraction(0), Fraction(1))]
    left_open = False
    for _ in range(PIECE_CAP):
        if not queue:
            return None if left_open else 0
        lo, hi = queue.pop(0)
        m = (lo + hi) / 2
        piece = IV((mpi_of(lo, prec)[0], mpi_of(hi, prec)[1]), prec)
        off = piece - m
        v = _any([_all([_le0(_at(p, m) + _at(dp, piece) * off)
                        for p, dp in zip(conj, dconj, strict=True)])
                  for conj, dconj in zip(conds, slopes, strict=True)])
        if v == 1:
            return 1
        if v is None and hi - lo < finest:
            left_open = True
        elif v is None:
            queue += [(lo, m), (m, hi)]
    return None


def _least(p: Poly, lo: Fraction, hi: Fraction) -> Fraction:
    """min of p0 + p1 t + p2 t² (p2 >= 0) over [lo, hi]."""
    c0, c1, c2 = [*p, ZERO, ZERO][:3]
    ts = [lo, hi] + ([min(hi, max(lo, -c1 / (2 * c2)))] if c2 > 0 else [])
    return Fraction(min(_at([c0, c1, c2], t) for t in ts))


def _within(z: Poly, bound: Fraction) -> tuple[Fraction, Fraction] | None:
    """[lo, hi] ∩ [0, 1] where |z0 + z1 t| <= bound."""
    z0, z1 = z
    if z1 == 0:
        return (Fraction(0), Fraction(1)) if -bound <= z0 <= bound else None
    u, v = (-bound - z0) / z1, (bound - z0) / z1
    lo, hi = max(Fraction(0), min(u, v)), min(Fraction(1), max(u, v))
    return (lo, hi) if lo <= hi else None


def _segment_rational(a: V3, d: V3, r: Fraction, h: Fraction, grow: Fraction) -> int:
    rho2, z, tori = _polys(a, d, r, h, grow)
    for reach, height in ((r, h + grow), (r + grow, h)):
        span = _within(z, height)
        if span is not None and _least(rho2, *span) <= reach * reach:
            return 1
    g_top, q_top, g_bottom, q_bottom = tori
    zero, one = Fraction(0), Fraction(1)
    if min(_least(g_top, zero, one), _least(g_bottom, zero, one)) <= 0:
        return 1
    return int(_dips(q_top) or _dips(q_bottom))


def _dips(p: Poly) -> bool:
    """p(t) <= 0 for some t of [0, 1] (Sturm's theorem for a root strictly inside)."""
    p = list(p)
    while len(p) > 1 and p[-1] == 0:
        p.pop()
    if _at(p, Fraction(0)) <= 0 or _at(p, Fraction(1)) <= 0:
        return True
    chain = [p, [k * c for k, c in enumerate(p)][1:]]
    while chain[-1] and any(c != 0 for c in chain[-1]):
        num, den = list(chain[-2]), chain[-1]
        while len(den) > 1 and den[-1] == 0:
            den = den[:-1]
        while len(num) >= len(den) and any(c != 0 for c in num):
            k, shift = num[-1] / den[-1], len(num) - len(den)
            num = [c - (k * den[i - shift] if i >= shift else 0) for i, c in enumerate(num)][:-1]
        while num and num[-1] == 0:
            num.pop()
        if not num:
            break
        chain.append([-c for c in num])

    def variations(t: Fraction) -> int:
        vals = [v for v in (_at(q, t) for q in chain if q) if v != 0]
        return sum((u < 0) != (v < 0) for u, v in itertools.pairwise(vals))

    return variations(Fraction(0)) > variations(Fraction(1))


# ------------------------------------------------------------------ a polytope

P2 = tuple[Num, Num]
Q2 = tuple[Fraction, Fraction]


def _part(corners: list[V3], edges: Sequence[tuple[int, int]], h: Num
          ) -> tuple[list[P2], list[P2]]:
    """(sure, maybe) of the polytope's part in |z| <= h, seen along z (module doc)."""
    sure: list[P2] = []
    maybe: list[P2] = []
    for p in corners:
        v = _all([_le0(p[2] - h), _le0(-h - p[2])])
        if v == 1:
            sure.append((p[0], p[1]))
        if v != 0:
            maybe.append((p[0], p[1]))
    for i, j in edges:
        u, w = corners[i], corners[j]
        for s in (h, -h):
            gu, gw = u[2] - s, w[2] - s
            across = _le0(gu * gw)
            if across == 0:
                continue
            den = gu - gw
            if sgn(den) is None:  # nearly along the plane: its ends hold its part
                maybe += [(u[0], u[1]), (w[0], w[1])]
                continue
            if sgn(den) == 0:
                continue  # exactly in the plane: its ends are corners in the slab
            x = add(u, scale(gu / den, sub(w, u)))
            maybe.append((x[0], x[1]))
            if across == 1:
                sure.append((x[0], x[1]))
    return sure, maybe


def polytope_test(corners: list[V3], edges: Sequence[tuple[int, int]], r: Num, h: Num
                  ) -> Verdict:
    """A polytope (corners in the cylinder's frame, edges as index pairs) against the
    cylinder of radius r and half length h.  First the cheap test: every corner surely
    beyond one face of the cylinder's box (|x|, |y| <= r, |z| <= h) is apart."""
    for k, bound in ((0, r), (1, r), (2, h)):
        if all(sgn(p[k] - bound) == 1 for p in corners) or all(
                sgn(p[k] + bound) == -1 for p in corners):
            return 0
    sure, maybe = _part(corners, edges, h)
    if not maybe:
        return 0
    if _exact([c for p in corners for c in p] + [r, h]):  # every number, z's too:
        return int(_hull_distance2(maybe) <= _q(r) * _q(r))  # then sure is maybe
    # a witness within a slab a hair thinner (a subset): a corner exactly on a cap's
    # plane, not exact in binary, is surely outside it, and its part is found
    prec = next(x.prec for p in corners for x in [*p, r, h] if isinstance(x, IV))
    sure = _part(corners, edges, h - (nabs(h) + 1) * Fraction(1, 1 << (prec // 2)))[0]
    if sure:
        ws = [Fraction(x) for x in _nearest_weights(sure)]
        total = sum(ws, Fraction(0))
        if total > 0:
            x = sum((wi * p[0] for wi, p in zip(ws, sure, strict=True)), ZERO)
            y = sum((wi * p[1] for wi, p in zip(ws, sure, strict=True)), ZERO)
            if _le0(x * x + y * y - r * r * total * total) == 1:
                return 1
    w = _nearest_weights(maybe)
    nx = Fraction(float(sum(wi * float(mid(p[0])) for wi, p in zip(w, maybe, strict=True))))
    ny = Fraction(float(sum(wi * float(mid(p[1])) for wi, p in zip(w, maybe, strict=True))))
    nn = nx * nx + ny * ny
    along = [nx * p[0] + ny * p[1] for p in maybe]
    if nn > 0 and all(sgn(a) == 1 and _le0(a * a - r * r * nn) == 0 for a in along):
        return 0
    return None


def _nearest_weights(points: Sequence[P2]) -> list[float]:
    """float64 convex weights of the points' hull point nearest the origin (a guess)."""
    pts = np.array([[float(mid(x)), float(mid(y))] for x, y in points])
    n = len(pts)
    best, out = float("inf"), [1.0] + [0.0] * (n - 1)
    for i in range(n):
        if float(pts[i] @ pts[i]) < best:
            best, out = float(pts[i] @ pts[i]), [float(k == i) for k in range(n)]
    for i, j in itertools.combinations(range(n), 2):
        e = pts[j] - pts[i]
        ee = float(e @ e)
        if ee > 0:
            t = min(1.0, max(0.0, -float(pts[i] @ e) / ee))
            q = pts[i] + t * e
            if float(q @ q) < best:
                best = float(q @ q)
                out = [0.0] * n
                out[i], out[j] = 1.0 - t, t
    for i, j, k in itertools.combinations(range(n), 3):
        m = np.array([[pts[i][0], pts[j][0], pts[k][0]], [pts[i][1], pts[j][1], pts[k][1]],
                      [1.0, 1.0, 1.0]])
        if abs(float(np.linalg.det(m))) > 0:
            lam = np.linalg.solve(m, np.array([0.0, 0.0, 1.0]))
            if (lam >= 0).all():
                out = [0.0] * n
                out[i], out[j], out[k] = (float(v) for v in lam)
                return out
    return out


def _hull_distance2(points: Sequence[P2]) -> Fraction:
    """The squared distance from the origin to the hull of exact 2-D points."""
    pts = sorted({(_q(x), _q(y)) for x, y in points})

    def ccw(o: Q2, a: Q2, b: Q2) -> Fraction:
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    chain: list[Q2] = []
    for seq in (pts, pts[::-1]):
        part: list[Q2] = []
        for p in seq:
            while len(part) >= 2 and ccw(part[-2], part[-1], p) <= 0:
                part.pop()
            part.append(p)
        chain += part[:-1]
    hull = chain or pts[:1]
    o = (Fraction(0), Fraction(0))
    if len(hull) >= 3 and all(ccw(hull[i - 1], hull[i], o) >= 0 for i in range(len(hull))):
        return Fraction(0)
    best = min(x * x + y * y for x, y in hull)
    for u, w in zip(hull, hull[1:] + hull[:1], strict=True):
        ex, ey = w[0] - u[0], w[1] - u[1]
        ee = ex * ex + ey * ey
        if ee != 0:
            t = min(Fraction(1), max(Fraction(0), -(u[0] * ex + u[1] * ey) / ee))
            best = min(best, (u[0] + t * ex) ** 2 + (u[1] + t * ey) ** 2)
    return best
