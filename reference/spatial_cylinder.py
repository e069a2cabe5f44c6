"""Cylinder obstacles decided rigorously: the producer's exact path (docs/spatial.md,
"Cylinder obstacles").

A cylinder is C = {ρ ≤ r, |z| ≤ h} in its own frame (ρ² = x² + y², the axis z, h half
its length): exactly the solid, not a capsule.  A core K grown by R meets C iff K
meets C ⊕ B_R, and C ⊕ B_R is the union of

* the tall cylinder {ρ ≤ r, |z| ≤ h + R} and the wide one {ρ ≤ r + R, |z| ≤ h}, and
* the two solid tori (ρ − r)² + (z ∓ h)² ≤ R² round the rims,

(each lies in C ⊕ B_R, and a point within R of C is in one of them: its nearest point
of C is on the side, on a cap, or on a rim).  With f = ρ² + r² + (z ∓ h)² − R² the
torus is {f ≤ 2rρ} = {f ≤ 0} ∪ {P ≤ 0}, P = f² − 4r²ρ²: no square root is needed.

* A point: those conditions at the point.
* A segment a + t·d (an arm cylinder's capsule), t ∈ [0, 1]: each condition is a
  polynomial sign in t (degree 2 for the cylinders, 4 for P).  In Fractions: the t of
  |z| within the slab is a rational interval, and the least of ρ² on it is at a
  rational t; the least of f is too; P ≤ 0 somewhere iff at an end or at a root
  inside, which Sturm's theorem counts.  In balls: [0, 1] is cut into pieces, each
  condition enclosed on each piece (Horner on a ball t), until a piece surely meets
  or every piece is surely apart.
* A box or a triangle (radius 0; an arm box, a mesh's triangle): the polytope meets
  the cylinder iff its part within the slab |z| ≤ h, projected on the xy plane, comes
  within r of the axis.  That part's corners are the polytope's corners within the
  slab and its edges' crossings of the planes z = ±h.  In Fractions the projected
  polygon is built exactly (its convex hull) and its distance to the axis is exact.
  In balls, a *surely inside* set of corners (a subset of the part's) and a *maybe
  inside* set (holding the projection of every corner) give certificates found in
  float64 and checked in balls: a point of the first set's hull (a convex combination
  with rational weights) within r meets; a direction along which every point of the
  second set is beyond r is apart.
"""

from __future__ import annotations

import itertools
from fractions import Fraction
from typing import Any

import numpy as np
from flint import ctx

from graspcert.reference import spatial_float as sf
from graspcert.reference import spatial_geometry as sg
from graspcert.reference.spatial_float import BOX, POINT, SEGMENT

CYLINDER = 4  # a cylinder obstacle's kind (after the point, segment, box and mesh)
MAX_PIECES = 4096  # pieces of [0, 1] a segment's ball test may cut before giving up

Tri = sg.Tri
Num = sg.Num
Vec = sg.Vec


def local(cyl: sg.Core, p: Vec) -> Vec:
    """p in the cylinder's frame (its axes are the columns of ``cyl.axes``)."""
    w = sg.vsub(p, cyl.centre)
    return tuple(sg.vdot(sg.column(cyl.axes, i), w) for i in range(3))


def turned(cyl: sg.Core, d: Vec) -> Vec:
    """A direction d in the cylinder's frame."""
    return (sg.vdot(sg.column(cyl.axes, 0), d), sg.vdot(sg.column(cyl.axes, 1), d),
            sg.vdot(sg.column(cyl.axes, 2), d))


def meets(f: sg.Field, core: sg.Core, cyl: sg.Core, grow: Num) -> Tri:
    """The core grown by ``grow`` meets the cylinder (module docstring)."""
    r, h = cyl.half[0], cyl.half[2]
    if core.kind == POINT:
        return point_meets(local(cyl, core.centre), r, h, grow)
    if core.kind == SEGMENT:
        a, d = core.ends()
        a, d = local(cyl, a), turned(cyl, d)
        if f.rational:
            return _segment_exact(a, d, r, h, grow)
        return _segment_balls(f, a, d, r, h, grow)
    assert core.kind == BOX and f.is_zero(grow), "a box is not grown"
    corners, edges = box_polytope(f, core)
    return polytope_meets(f, [local(cyl, c) for c in corners], edges, r, h)


# ------------------------------------------------------------------ points


def _torus(rho2: Num, w: Num, r: Num, grow: Num) -> tuple[Num, Num]:
    """(f, P) of the rim torus at a point with ρ² = rho2, z ∓ h = w."""
    fv = rho2 + r * r + w * w - grow * grow
    return fv, fv * fv - 4 * r * r * rho2


def point_meets(p: Vec, r: Num, h: Num, grow: Num) -> Tri:
    rho2, z = p[0] * p[0] + p[1] * p[1], p[2]
    parts: list[Tri] = [
        sg.tri_and([sg.le(rho2, r * r), sg.le(z * z, (h + grow) * (h + grow))]),
        sg.tri_and([sg.le(rho2, (r + grow) * (r + grow)), sg.le(z * z, h * h)])]
    for w in (z - h, z + h):
        fv, pv = _torus(rho2, w, r, grow)
        parts += [sg.le(fv, 0 * fv), sg.le(pv, 0 * pv)]
    return sg.tri_or(parts)


# ------------------------------------------------------------------ segments

Poly = list[Any]  # coefficients, constant first


def _pmul(p: Poly, q: Poly) -> Poly:
    out = [p[0] * 0] * (len(p) + len(q) - 1)
    for i, x in enumerate(p):
        for j, y in enumerate(q):
            out[i + j] = out[i + j] + x * y
    return out


def _padd(p: Poly, q: Poly) -> Poly:
    n = max(len(p), len(q))
    zero = (p + q)[0] * 0
    return [(p[i] if i < len(p) else zero) + (q[i] if i < len(q) else zero) for i in range(n)]


def _pscale(k: Any, p: Poly) -> Poly:
    return [k * x for x in p]


def _value(p: Poly, t: Any) -> Any:
    out = p[-1]
    for c in reversed(p[:-1]):
        out = out * t + c
    return out


def _conditions(a: Vec, d: Vec, r: Num, h: Num, grow: Num) -> list[list[Poly]]:
    """The segment's conditions as polynomials in t: a disjunction of conjunctions of
    ``poly ≤ 0`` (the two cylinders, then per rim f ≤ 0 and P ≤ 0)."""
    x, y, z = ([a[i], d[i]] for i in range(3))
    rho2 = _padd(_pmul(x, x), _pmul(y, y))
    z2 = _pmul(z, z)
    out = [[_padd(rho2, [-r * r]), _padd(z2, [-(h + grow) * (h + grow)])],
           [_padd(rho2, [-(r + grow) * (r + grow)]), _padd(z2, [-h * h])]]
    for level in (h, -h):
        w = [z[0] - level, z[1]]
        fp = _padd(_padd(rho2, _pmul(w, w)), [r * r - grow * grow])
        out += [[fp], [_padd(_pmul(fp, fp), _pscale(-4 * r * r, rho2))]]
    return out


def _segment_balls(f: sg.Field, a: Vec, d: Vec, r: Num, h: Num, grow: Num) -> Tri:
    """Cut [0, 1] until a piece surely meets, or every piece is surely apart; each
    condition on a piece T = [lo, hi] with midpoint m is enclosed in its mean-value form
    p(m) + p'(T)·(T − m), whose width shrinks with the piece's square near a simple
    root.  A piece narrower than 2^-(precision + 8) that is still open stays open: the
    answer is then None (an exact touch is the rational step's)."""
    conds = _conditions(a, d, r, h, grow)
    slopes = [[[i * c for i, c in enumerate(p)][1:] for p in conj] for conj in conds]
    finest = Fraction(1, 1 << (ctx.prec + 8))  # a narrower piece is left open, not cut
    todo = [(Fraction(0), Fraction(1))]
    pieces, open_ = 0, False
    while todo:
        lo, hi = todo.pop(0)
        pieces += 1
        if pieces > MAX_PIECES:
            return None
        mid = (lo + hi) / 2
        m, t = f.num(mid), f.num(lo).union(f.num(hi))  # t holds the whole piece
        v = sg.tri_or([sg.tri_and([sg.le(_value(p, m) + _value(dp, t) * (t - m), f.zero)
                                   for p, dp in zip(conj, dconj, strict=True)])
                       for conj, dconj in zip(conds, slopes, strict=True)])
        if v is True:
            return True
        if v is None and hi - lo < finest:
            open_ = True  # an exact touch, or beyond this precision: the next system's
        elif v is None:
            todo += [(lo, mid), (mid, hi)]
    return None if open_ else False


def _min_quadratic(q: Poly, lo: Fraction, hi: Fraction) -> Fraction:
    """The least of q(t) = q0 + q1 t + q2 t² (q2 ≥ 0) on [lo, hi], exactly."""
    q = q + [Fraction(0)] * (3 - len(q))
    cands = [lo, hi]
    if q[2] > 0:
        cands.append(min(max(-q[1] / (2 * q[2]), lo), hi))
    return Fraction(min(_value(q, t) for t in cands))


def _slab(z: Poly, bound: Fraction) -> tuple[Fraction, Fraction] | None:
    """The t of [0, 1] with |z0 + z1 t| ≤ bound, or None."""
    if z[1] == 0:
        return (Fraction(0), Fraction(1)) if abs(z[0]) <= bound else None
    ends = sorted(((-bound - z[0]) / z[1], (bound - z[0]) / z[1]))
    lo, hi = max(ends[0], Fraction(0)), min(ends[1], Fraction(1))
    return (lo, hi) if lo <= hi else None


def _segment_exact(a: Vec, d: Vec, r: Fraction, h: Fraction, grow: Fraction) -> bool:
    x, y, z = ([a[i], d[i]] for i in range(3))
    rho2 = _padd(_pmul(x, x), _pmul(y, y))
    for reach, height in ((r, h + grow), (r + grow, h)):
        span = _slab(z, height)
        if span is not None and _min_quadratic(rho2, *span) <= reach * reach:
            return True
    for conj in _conditions(a, d, r, h, grow)[2:]:
        p = conj[0]
        if len(p) == 3 and _min_quadratic(p, Fraction(0), Fraction(1)) <= 0:
            return True
        if len(p) > 3 and _somewhere_not_positive(p):
            return True
    return False


def _somewhere_not_positive(p: Poly) -> bool:
    """p(t) ≤ 0 for some t in [0, 1]: at an end, or at a root inside (Sturm)."""
    while len(p) > 1 and p[-1] == 0:
        p = p[:-1]
    if _value(p, Fraction(0)) <= 0 or _value(p, Fraction(1)) <= 0:
        return True
    if len(p) == 1:
        return False
    seq = [p, [i * c for i, c in enumerate(p)][1:]]
    while len(seq[-1]) > 1 or seq[-1][0] != 0:
        rem = _remainder(seq[-2], seq[-1])
        if not rem:
            break
        seq.append([-c for c in rem])

    def changes(t: Fraction) -> int:
        signs = [s for s in (_value(q, t) for q in seq) if s != 0]
        return sum(1 for u, v in itertools.pairwise(signs) if (u > 0) != (v > 0))

    return changes(Fraction(0)) - changes(Fraction(1)) > 0


def _remainder(p: Poly, q: Poly) -> Poly:
    """p mod q, exactly, with trailing zeros dropped ([] for 0)."""
    p = list(p)
    while len(p) >= len(q):
        k = p[-1] / q[-1]
        shift = len(p) - len(q)
        for i, c in enumerate(q):
            p[shift + i] -= k * c
        p.pop()
    while p and p[-1] == 0:
        p.pop()
    return p


# ------------------------------------------------------------------ polytopes


def box_polytope(f: sg.Field, box: sg.Core) -> tuple[list[Vec], list[tuple[int, int]]]:
    """A box's eight corners (bit k of the index: the sign along axis k) and its twelve
    edges (corner pairs differing in one bit)."""
    corners = []
    for i in range(8):
        u = tuple(box.half[k] if i >> k & 1 else -box.half[k] for k in range(3))
        corners.append(sg.vadd(box.centre, sg.mvec(box.axes, u)))
    edges = [(i, i | 1 << k) for i in range(8) for k in range(3) if not i >> k & 1]
    return corners, edges


def _clip(f: sg.Field, v: list[Vec], edges: list[tuple[int, int]], h: Num
          ) -> tuple[list[tuple[Num, Num]], list[tuple[Num, Num]]]:
    """(surely, maybe): projected points of the polytope's part within |z| ≤ h; every
    corner of that part projects into the hull of ``maybe``; ``surely`` lies in it."""
    surely: list[tuple[Num, Num]] = []
    maybe: list[tuple[Num, Num]] = []
    for p in v:
        inside = sg.tri_and([sg.le(p[2], h), sg.le(-h, p[2])])
        if inside is True:
            surely.append((p[0], p[1]))
        if inside is not False:
            maybe.append((p[0], p[1]))
    for i, j in edges:
        for level in (h, -h):
            gi, gj = v[i][2] - level, v[j][2] - level
            cross = sg.le(gi * gj, f.zero)
            if cross is False:
                continue
            den = gi - gj
            if sg.le(den, f.zero) is None:
                maybe += [(v[i][0], v[i][1]), (v[j][0], v[j][1])]  # nearly in the plane
                continue
            if den == 0:
                continue  # exactly in the plane (Fractions): its ends are corners
            t = gi / den
            q = sg.vadd(v[i], sg.vscale(t, sg.vsub(v[j], v[i])))
            maybe.append((q[0], q[1]))
            if cross is True:
                surely.append((q[0], q[1]))
    return surely, maybe


def polytope_meets(f: sg.Field, v: list[Vec], edges: list[tuple[int, int]], r: Num,
                   h: Num) -> Tri:
    """The polytope of corners ``v`` (in the cylinder's frame) and ``edges`` meets the
    cylinder of radius r, half length h.  Apart at once when every corner lies surely
    beyond one face of the cylinder's box."""
    for k, bound in ((0, r), (1, r), (2, h)):
        if all(sg.le(p[k], bound) is False for p in v) or all(
                sg.le(-bound, p[k]) is False for p in v):
            return False
    surely, maybe = _clip(f, v, edges, h)
    if not maybe:
        return False
    if f.rational:
        return bool(_hull_d2(surely) <= r * r)
    # the witness is sought in a slab thinner by a hair (its part lies in the true one):
    # a corner exactly on a cap's plane, not exact in binary, is then surely beyond it
    surely = _clip(f, v, edges, h - (abs(h) + 1) * f.num(Fraction(1, 1 << (ctx.prec // 2))))[0]
    fl = np.array([[sg.mid_float(x), sg.mid_float(y)] for x, y in surely]).reshape(-1, 2)
    if len(fl):
        w = _weights(fl)
        x = sum((f.num(Fraction(wi)) * p[0] for wi, p in zip(w, surely, strict=True)), f.zero)
        y = sum((f.num(Fraction(wi)) * p[1] for wi, p in zip(w, surely, strict=True)), f.zero)
        total = sum((Fraction(wi) for wi in w), Fraction(0))
        if total > 0 and sg.le(x * x + y * y, r * r * f.num(total) ** 2) is True:
            return True
    fm = np.array([[sg.mid_float(x), sg.mid_float(y)] for x, y in maybe])
    n = _weights(fm) @ fm
    if float(n @ n) > 0:
        nx, ny = f.num(Fraction(float(n[0]))), f.num(Fraction(float(n[1])))
        nn = nx * nx + ny * ny
        if all(sg.le(nx * px + ny * py, f.zero) is False
               and sg.le((nx * px + ny * py) ** 2, r * r * nn) is False for px, py in maybe):
            return False
    return None


def _weights(pts: np.ndarray) -> np.ndarray:
    """Convex weights (float, ≥ 0, sum about 1) of the point of the points' hull
    nearest the origin, found in float64 (a certificate's guess, checked elsewhere)."""
    best, out = np.inf, np.zeros(len(pts))
    for i in range(len(pts)):
        d = float(pts[i] @ pts[i])
        if d < best:
            best, out = d, np.eye(len(pts))[i]
        for j in range(i + 1, len(pts)):
            e = pts[j] - pts[i]
            ee = float(e @ e)
            if ee == 0:
                continue
            t = min(max(-float(pts[i] @ e) / ee, 0.0), 1.0)
            q = pts[i] + t * e
            if float(q @ q) < best:
                best = float(q @ q)
                out = np.zeros(len(pts))
                out[i], out[j] = 1 - t, t
            for k in range(j + 1, len(pts)):
                m = np.array([[pts[i][0], pts[j][0], pts[k][0]],
                              [pts[i][1], pts[j][1], pts[k][1]], [1.0, 1.0, 1.0]])
                try:
                    bary = np.linalg.solve(m, np.array([0.0, 0.0, 1.0]))
                except np.linalg.LinAlgError:
                    continue
                if (bary >= 0).all():
                    out = np.zeros(len(pts))
                    out[[i, j, k]] = bary
                    return out
    return out


def _hull_d2(pts: list[tuple[Num, Num]]) -> Fraction:
    """The squared distance from the origin to the hull of exact points."""
    assert pts, "exact points: every maybe-point is a surely-point"
    p = sorted(set(pts))

    def turn(o: Any, a: Any, b: Any) -> Any:
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower: list[Any] = []
    upper: list[Any] = []
    for q in p:
        while len(lower) >= 2 and turn(lower[-2], lower[-1], q) <= 0:
            lower.pop()
        lower.append(q)
    for q in reversed(p):
        while len(upper) >= 2 and turn(upper[-2], upper[-1], q) <= 0:
            upper.pop()
        upper.append(q)
    hull = lower[:-1] + upper[:-1] or p[:1]
    origin = (Fraction(0), Fraction(0))
    if len(hull) >= 3 and all(turn(hull[i], hull[(i + 1) % len(hull)], origin) >= 0
                              for i in range(len(hull))):
        return Fraction(0)
    best = min(u[0] * u[0] + u[1] * u[1] for u in hull)
    for i in range(len(hull)):
        u, w = hull[i], hull[(i + 1) % len(hull)]
        e = (w[0] - u[0], w[1] - u[1])
        ee = e[0] * e[0] + e[1] * e[1]
        if ee == 0:
            continue
        t = min(max(-(u[0] * e[0] + u[1] * e[1]) / ee, Fraction(0)), Fraction(1))
        q = (u[0] + t * e[0], u[1] + t * e[1])
        best = min(best, q[0] * q[0] + q[1] * q[1])
    return Fraction(best)


# ------------------------------------------------------------------ the float pass


def float_cylinder(kind: int, ca: np.ndarray, ra: np.ndarray, ha: np.ndarray,
                   cc: np.ndarray, rc: np.ndarray, hc: np.ndarray, grow: np.ndarray,
                   m1: float, m2: float, m2p: float) -> tuple[np.ndarray, np.ndarray]:
    """(surely meet, surely apart) of arm cores (kind ``kind``: centres, turns, half
    sizes, radii ``grow``) against cylinders (centres, turns, half sizes (r, r, h)) in
    float64, by sets whose answers carry over: apart from the cylinder's box (r, r, h) or
    from its capsule (its axis segment grown by r), both holding it, is apart; meeting the
    box (0.7 r, 0.7 r, h) inside it (0.7 < 1/√2) is meeting.  Each is a box or a segment
    at the cylinder's pose, judged by :func:`graspcert.reference.spatial_float.float_meet`
    with its margins (the cylinder's float centre and turn are those of a posed box).  A
    mesh core is left open."""
    none = np.zeros(len(ca), dtype=bool)
    if kind not in (POINT, SEGMENT, BOX):
        return none, none
    r, h = hc[:, 0], hc[:, 2]

    def judge(kb: int, hb: np.ndarray, rsum: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        if kind <= kb:
            return sf.float_meet(kind, kb, ca, ra, ha, cc, rc, hb, rsum, m1,
                                 m2p if kind == POINT else m2)
        return sf.float_meet(kb, kind, cc, rc, hb, ca, ra, ha, rsum, m1, m2)

    _, apart_box = judge(BOX, hc, grow)
    _, apart_cap = judge(SEGMENT, np.stack([0 * r, 0 * r, h], axis=1), grow + r)
    meet, _ = judge(BOX, np.stack([0.7 * r, 0.7 * r, h], axis=1), grow)
    apart = apart_box | apart_cap
    return meet & ~apart, apart
