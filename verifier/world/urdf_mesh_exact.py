"""The exact kernels of mesh primitives (docs/spatial.md, "Meshes"): steps 2 and 3 of
:mod:`graspcert.verifier.world.urdf_mesh`, three-valued (1 meets, 0 apart, None open in
this system) on :mod:`graspcert.verifier.world.urdf_numbers` numbers (intervals, or
Fractions when the mesh frame is rational).

* Triangle against a point or a segment grown by r: the squared distance's
  Frank-Wolfe bounds (as in :mod:`graspcert.verifier.world.urdf_pairs`) over the
  triangle's parameter simplex (times [0, 1] for a segment), at the exact minimiser of
  the midpoints: exact in Fractions, so an exact touch is decided.
* Triangle against a box, and triangle against triangle (r = 0): separating axes, a
  complete set (the faces' normals, the edges' cross products, and for two coplanar
  triangles the normal crossed with each edge), so "no axis separates" means they meet.
* A flat triangle (zero area) is the segment between its extreme corners, judged by
  the segment kernels of urdf_pairs.
* :func:`crossing`: the segment p -> q against a triangle for the parity of a solid.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from fractions import Fraction

from graspcert.verifier.world.urdf_mesh_read import MeshShape
from graspcert.verifier.world.urdf_numbers import (
    ONE,
    V3,
    ZERO,
    Num,
    add,
    col,
    cross,
    dot,
    mat_vec,
    mid,
    nabs,
    nmax,
    nmin,
    scale,
    sgn,
    sub,
)
from graspcert.verifier.world.urdf_pairs import (
    POINT,
    SEGMENT,
    Core,
    e_ps,
    e_sb,
    e_ss,
    ss_solve,
)

Verdict = int | None



class ExactMesh:
    """A mesh placed by an exact frame (intervals or Fractions): vertices on demand."""

    def __init__(self, shape: MeshShape, rot: list[list[Num]], pos: V3) -> None:
        self.shape, self.rot, self.pos = shape, rot, pos
        self._v: dict[int, V3] = {}

    def v(self, i: int) -> V3:
        got = self._v.get(i)
        if got is None:
            got = add(self.pos, mat_vec(self.rot, list(self.shape.vertices[int(i)])))
            self._v[i] = got
        return got

    def corners(self, k: int) -> tuple[V3, V3, V3]:
        a, b, c = (int(x) for x in self.shape.triangles[k])
        return self.v(a), self.v(b), self.v(c)

    def segment(self, k: int) -> tuple[V3, V3]:
        """A flat triangle as the segment a + t d between its extreme corners."""
        i, j = (int(x) for x in self.shape.ends[k])
        return self.v(i), sub(self.v(j), self.v(i))


Q3 = Sequence[Fraction]


def _qsub(a: Q3, b: Q3) -> list[Fraction]:
    return [a[0] - b[0], a[1] - b[1], a[2] - b[2]]


def _qdot(a: Q3, b: Q3) -> Fraction:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def pt_tri_solve(p: Q3, a: Q3, b: Q3, c: Q3) -> tuple[Fraction, Fraction]:
    """The exact parameters (s, t) of the point a + s(b-a) + t(c-a) of a non-flat
    triangle nearest p (the Voronoi regions of corners, edges, interior)."""
    ab, ac = _qsub(b, a), _qsub(c, a)
    d1, d2 = _qdot(ab, _qsub(p, a)), _qdot(ac, _qsub(p, a))
    if d1 <= 0 and d2 <= 0:
        return ZERO, ZERO
    d3, d4 = _qdot(ab, _qsub(p, b)), _qdot(ac, _qsub(p, b))
    if d3 >= 0 and d4 <= d3:
        return ONE, ZERO
    vc = d1 * d4 - d3 * d2
    if vc <= 0 and d1 >= 0 and d3 <= 0:
        return d1 / (d1 - d3), ZERO
    d5, d6 = _qdot(ab, _qsub(p, c)), _qdot(ac, _qsub(p, c))
    if d6 >= 0 and d5 <= d6:
        return ZERO, ONE
    vb = d5 * d2 - d1 * d6
    if vb <= 0 and d2 >= 0 and d6 <= 0:
        return ZERO, d2 / (d2 - d6)
    va = d3 * d6 - d5 * d4
    if va <= 0 and d4 - d3 >= 0 and d5 - d6 >= 0:
        w = (d4 - d3) / ((d4 - d3) + (d5 - d6))
        return ONE - w, w
    den = va + vb + vc
    return vb / den, vc / den


def _simplex_min(gs: Num, gt: Num, s: Fraction, t: Fraction) -> Num:
    """min over the triangle's parameter simplex of gs (s' - s) + gt (t' - t)."""
    return nmin(nmin(-gs * s - gt * t, gs * (1 - s) - gt * t), -gs * s + gt * (1 - t))


def e_tri_point(a: V3, b: V3, c: V3, p: V3) -> tuple[Num, Num]:
    """Squared distance bounds, triangle to point: Frank-Wolfe at the exact minimiser
    of the midpoints (exact in Fractions)."""
    try:
        s, t = pt_tri_solve(*([mid(x) for x in v] for v in (p, a, b, c)))
    except ZeroDivisionError:  # midpoints collinear: any feasible point bounds soundly
        s, t = ZERO, ZERO
    e1, e2 = sub(b, a), sub(c, a)
    v = sub(add(a, add(scale(s, e1), scale(t, e2))), p)
    f = dot(v, v)
    return f + _simplex_min(2 * dot(e1, v), 2 * dot(e2, v), s, t), f


def tri_seg_solve(a: Q3, b: Q3, c: Q3, p: Q3, d: Q3) -> tuple[Fraction, Fraction, Fraction]:
    """The exact minimiser (s, t, u) of |a + s e1 + t e2 - p - u d|^2: where the
    segment crosses the triangle's plane, else an end against the triangle or the
    segment against an edge (a minimiser of two disjoint sets lies on one's boundary)."""
    e1, e2 = _qsub(b, a), _qsub(c, a)
    cands: list[tuple[Fraction, Fraction, Fraction]] = []
    for u in (ZERO, ONE):
        cands.append((*pt_tri_solve([p[k] + u * d[k] for k in range(3)], a, b, c), u))
    for start, edge, kind in ((a, e1, 0), (a, e2, 1), (b, _qsub(c, b), 2)):
        sig, u = ss_solve(start, edge, p, d)
        st = (sig, ZERO) if kind == 0 else (ZERO, sig) if kind == 1 else (ONE - sig, sig)
        cands.append((st[0], st[1], u))
    n = [e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
         e1[0] * e2[1] - e1[1] * e2[0]]
    h0, h1 = _qdot(n, _qsub(p, a)), _qdot(n, _qsub([p[k] + d[k] for k in range(3)], a))
    if h0 != h1 and h0 * h1 <= 0:
        u = h0 / (h0 - h1)
        cands.append((*pt_tri_solve([p[k] + u * d[k] for k in range(3)], a, b, c), u))

    def value(x: tuple[Fraction, Fraction, Fraction]) -> Fraction:
        s, t, u = x
        w = [a[k] + s * e1[k] + t * e2[k] - p[k] - u * d[k] for k in range(3)]
        return _qdot(w, w)

    return min(cands, key=value)


def e_tri_seg(a: V3, b: V3, c: V3, p: V3, d: V3) -> tuple[Num, Num]:
    """Squared distance bounds, triangle to segment p + u d (Frank-Wolfe)."""
    try:
        s, t, u = tri_seg_solve(*([mid(x) for x in v] for v in (a, b, c, p, d)))
    except ZeroDivisionError:  # as in e_tri_point
        s, t, u = ZERO, ZERO, ZERO
    e1, e2 = sub(b, a), sub(c, a)
    v = sub(add(a, add(scale(s, e1), scale(t, e2))), add(p, scale(u, d)))
    f = dot(v, v)
    gu = -2 * dot(d, v)
    return (f + _simplex_min(2 * dot(e1, v), 2 * dot(e2, v), s, t)
            + nmin(-gu * u, gu * (1 - u)), f)


def _is_zero(v: Sequence[Num]) -> bool:
    return all(sgn(x) == 0 for x in v)


def _span(axis: V3, pts: Sequence[V3]) -> tuple[Num, Num]:
    vals = [dot(axis, p) for p in pts]
    lo = hi = vals[0]
    for x in vals[1:]:
        lo, hi = nmin(lo, x), nmax(hi, x)
    return lo, hi


def _sat(axes: Sequence[V3], spans: Callable[[V3], tuple[Num, Num, Num, Num]]) -> Verdict:
    """Separating axes: 0 if one strictly separates, 1 if none does (the axes are a
    complete set for the pair), None if a sign is open."""
    unknown = False
    for ax in axes:
        if _is_zero(ax):
            continue
        lo1, hi1, lo2, hi2 = spans(ax)
        s = sgn(nmax(lo2 - hi1, lo1 - hi2))
        if s == 1:
            return 0
        if s is None:
            unknown = True
    return None if unknown else 1


def e_tri_box(a: V3, b: V3, c: V3, cen: V3, rot: list[list[Num]], h: V3) -> Verdict:
    """Triangle against box by its 13 axes: the box's faces, the triangle's normal,
    the box's edges crossed with the triangle's."""
    cols = [col(rot, k) for k in range(3)]
    edges = [sub(b, a), sub(c, a), sub(c, b)]

    def spans(ax: V3) -> tuple[Num, Num, Num, Num]:
        lo, hi = _span(ax, [a, b, c])
        mid_ = dot(ax, cen)
        rad: Num = ZERO
        for k in range(3):
            rad = rad + h[k] * nabs(dot(ax, cols[k]))
        return lo, hi, mid_ - rad, mid_ + rad

    axes = cols + [cross(edges[0], edges[1])] + [cross(u, e) for u in cols for e in edges]
    return _sat(axes, spans)


def e_tri_tri(t1: Sequence[V3], t2: Sequence[V3]) -> Verdict:
    """Two non-flat triangles by 17 axes: both normals, the nine cross products of
    their edges, and the first normal crossed with each edge (coplanar triangles)."""
    e1 = [sub(t1[1], t1[0]), sub(t1[2], t1[0]), sub(t1[2], t1[1])]
    e2 = [sub(t2[1], t2[0]), sub(t2[2], t2[0]), sub(t2[2], t2[1])]
    n1, n2 = cross(e1[0], e1[1]), cross(e2[0], e2[1])
    axes = [n1, n2] + [cross(u, v) for u in e1 for v in e2] + [cross(n1, e) for e in e1 + e2]

    def spans(ax: V3) -> tuple[Num, Num, Num, Num]:
        return (*_span(ax, t1), *_span(ax, t2))

    return _sat(axes, spans)


def _judge(lo: Num, hi: Num, r: Num) -> Verdict:
    r2 = r * r
    s = sgn(hi - r2)
    if s is not None and s <= 0:
        return 1
    if sgn(lo - r2) == 1:
        return 0
    return None


def tri_vs_core(m: ExactMesh, k: int, core: Core) -> Verdict:
    """Triangle k of the mesh against a core grown by its radius."""
    kind, data, r = core
    if m.shape.flat[k]:
        a, d = m.segment(k)
        if kind == POINT:
            return _judge(*e_ps(data, a, d), r)
        if kind == SEGMENT:
            return _judge(*e_ss(a, d, *data), r)
        return _judge(*e_sb(a, d, *data), r)
    a, b, c = m.corners(k)
    if kind == POINT:
        return _judge(*e_tri_point(a, b, c, data), r)
    if kind == SEGMENT:
        return _judge(*e_tri_seg(a, b, c, *data), r)
    return e_tri_box(a, b, c, *data)


def tri_vs_tri(m: ExactMesh, k: int, n: ExactMesh, j: int) -> Verdict:
    fm, fn = bool(m.shape.flat[k]), bool(n.shape.flat[j])
    if fm and fn:
        return _judge(*e_ss(*m.segment(k), *n.segment(j)), ZERO)
    if fm or fn:
        tri, seg = (n.corners(j), m.segment(k)) if fm else (m.corners(k), n.segment(j))
        return _judge(*e_tri_seg(*tri, *seg), ZERO)
    return e_tri_tri(m.corners(k), n.corners(j))


def _det(u: V3, v: V3, w: V3) -> Num:
    return dot(u, cross(v, w))


def crossing(p: V3, q: V3, a: V3, b: V3, c: V3) -> Verdict:
    """The segment p -> q against a non-flat triangle: 1 crosses its open interior
    transversally, 0 misses the closed triangle, None neither (an exact zero where a
    strict sign is needed counts as neither: the direction is not general)."""
    ap, bp, cp, dq = sub(a, p), sub(b, p), sub(c, p), sub(q, p)
    s0, s1 = sgn(_det(ap, bp, cp)), sgn(_det(sub(a, q), sub(b, q), sub(c, q)))
    es = [sgn(_det(dq, ap, bp)), sgn(_det(dq, bp, cp)), sgn(_det(dq, cp, ap))]
    if s0 is not None and s1 is not None and s0 * s1 > 0:
        return 0
    if s1 not in (None, 0) and 1 in es and -1 in es:
        return 0
    if s0 is not None and s1 is not None and s0 * s1 < 0 and es[0] in (1, -1) \
            and es[0] == es[1] == es[2]:
        return 1
    return None
