"""Collision meshes decided rigorously: the exact path's mesh tests (docs/spatial.md,
"Meshes: which set a mesh stands for", and "Deciding exactly", steps 2 and 3).

The twins of ``reference/spatial_mesh.py`` over a
:class:`graspcert.reference.spatial_geometry.Field`: arb balls (three-valued: True,
False, or None when the balls cannot tell) or exact Fractions (always decided,
except a parity whose every ray meets an edge exactly).  The other body is brought
into the mesh frame, where the vertices are the file's rationals; triangles whose
boxes are apart from the other body's enclosing box are apart and not judged.

* a point within √r2 of a triangle: the least of the edges' squared distances, or,
  where the point projects inside the triangle, the plane's;
* a segment within √r2: an end within √r2, an edge within √r2 of the segment, or the
  segment crossing the triangle (its ends strictly on both sides of the plane, its
  line strictly inside the three edges: five determinants' signs);
* a box, or another triangle (r = 0): the separating axis theorem (13 axes for a
  box: its three, the normal, the nine edge cross products; 17 for two triangles:
  the two normals, nine cross products and the six in-plane edge normals), an axis
  that is exactly zero never separating.  With balls an axis that is zero only
  rounds to a ball round 0, so meeting is shown by a witness instead: a corner of
  the triangle in the box, a point of an edge in the box, or an edge of one crossing
  the other;
* inside the solid: the parity of the crossings of a segment from the point to
  beyond the mesh's bounding ball, along the float pass's directions taken exactly,
  every crossing decided strictly (else the next direction).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from fractions import Fraction

import numpy as np

from graspcert.reference import spatial_cylinder
from graspcert.reference import spatial_float as sf
from graspcert.reference import spatial_geometry as sg
from graspcert.reference.spatial_exact import rational
from graspcert.reference.spatial_mesh import DIRECTIONS, MeshBody
from graspcert.reference.spatial_poses import rational_core

Vec = sg.Vec
Tri = sg.Tri


class MeshCore:
    """A mesh posed in the root frame: rotation (columns the frame's axes), origin."""

    __slots__ = ("axes", "body", "centre", "kind")

    def __init__(self, body: MeshBody, centre: Vec, axes: sg.Mat) -> None:
        self.kind, self.body, self.centre, self.axes = 3, body, centre, axes


def _transpose(m: sg.Mat) -> sg.Mat:
    return ((m[0][0], m[1][0], m[2][0]), (m[0][1], m[1][1], m[2][1]),
            (m[0][2], m[1][2], m[2][2]))


def _local(m: MeshCore, p: Vec) -> Vec:
    return sg.mvec(_transpose(m.axes), sg.vsub(p, m.centre))


def _enclose(x: sg.Num) -> tuple[float, float]:
    """Floats below and above the number (a ball: all of it)."""
    if isinstance(x, Fraction):
        f = float(x)
        return float(np.nextafter(f, -np.inf)), float(np.nextafter(f, np.inf))
    m, r = float(x.mid()), float(x.rad())
    slack = (abs(m) + r) * 2.0 ** -50 + 2.0 ** -1000
    return m - r - slack, m + r + slack


def _lt0(x: sg.Num, zero: sg.Num) -> Tri:
    return sg.tri_not(sg.le(zero, x))


def _gt0(x: sg.Num, zero: sg.Num) -> Tri:
    return sg.tri_not(sg.le(x, zero))


def _det(u: Vec, v: Vec, w: Vec) -> sg.Num:
    return sg.vdot(u, sg.vcross(v, w))


def _verts(f: sg.Field, body: MeshBody, t: int) -> tuple[Vec, Vec, Vec]:
    out = []
    for i in body.mesh.triangles[t]:
        v = body.mesh.vertices[i]
        out.append((f.num(v[0]), f.num(v[1]), f.num(v[2])))
    return out[0], out[1], out[2]


def tri_point(f: sg.Field, p: Vec, a: Vec, b: Vec, c: Vec, r2: sg.Num, flat: bool) -> Tri:
    """dist(p, triangle abc)² ≤ r2."""
    e1, e2 = sg.vsub(b, a), sg.vsub(c, a)
    emin = sg.num_min(sg.num_min(sg.exact_point_segment_d2(f, p, a, e1),
                           sg.exact_point_segment_d2(f, p, a, e2)),
                   sg.exact_point_segment_d2(f, p, b, sg.vsub(c, b)))
    edges = sg.le(emin, r2)
    if edges is True or flat:
        return edges
    n = sg.vcross(e1, e2)
    inside = sg.tri_and([sg.le(f.zero, sg.vdot(n, sg.vcross(sg.vsub(v, u), sg.vsub(p, u))))
                         for u, v in ((a, b), (b, c), (c, a))])
    w = sg.vdot(n, sg.vsub(p, a))
    return sg.tri_or([edges, sg.tri_and([inside, sg.le(w * w, r2 * sg.vdot(n, n))])])


def seg_crosses(f: sg.Field, p: Vec, q: Vec, a: Vec, b: Vec, c: Vec) -> Tri:
    """The segment pq crosses the triangle strictly (ends on both sides of the plane,
    the line strictly inside the three edges); False also when it only touches."""
    z = f.zero
    vp = _det(sg.vsub(b, a), sg.vsub(c, a), sg.vsub(p, a))
    vq = _det(sg.vsub(b, a), sg.vsub(c, a), sg.vsub(q, a))
    qp = sg.vsub(q, p)
    ws = [_det(qp, sg.vsub(u, p), sg.vsub(v, p)) for u, v in ((a, b), (b, c), (c, a))]
    sides = sg.tri_or([sg.tri_and([_lt0(vp, z), _gt0(vq, z)]),
                       sg.tri_and([_gt0(vp, z), _lt0(vq, z)])])
    line = sg.tri_or([sg.tri_and([_gt0(w, z) for w in ws]),
                      sg.tri_and([_lt0(w, z) for w in ws])])
    return sg.tri_and([sides, line])


def tri_segment(f: sg.Field, s: Vec, d: Vec, a: Vec, b: Vec, c: Vec, r2: sg.Num,
                flat: bool) -> Tri:
    """dist(segment s + t·d, triangle abc)² ≤ r2."""
    e = sg.vadd(s, d)
    parts: list[Tri] = [tri_point(f, s, a, b, c, r2, flat), tri_point(f, e, a, b, c, r2, flat)]
    if parts[0] is True or parts[1] is True:
        return True
    for u, v in ((a, b), (b, c), (c, a)):
        parts.append(sg.exact_segment_segment(f, u, sg.vsub(v, u), s, d, r2))
        if parts[-1] is True:
            return True
    if not flat:
        parts.append(seg_crosses(f, s, e, a, b, c))
    return sg.tri_or(parts)


def _sat(f: sg.Field, axes: Sequence[Vec], one: Sequence[Vec],
         other: Sequence[Vec] | None, box: sg.Core | None) -> Tri:
    """Some axis strictly separates the points ``one`` from ``other`` (or the box)."""
    verdicts: list[Tri] = []
    for n in axes:
        if all(f.is_zero(x) for x in n):
            continue
        p1 = [sg.vdot(n, x) for x in one]
        lo1, hi1 = p1[0], p1[0]
        for x in p1[1:]:
            lo1, hi1 = sg.num_min(lo1, x), sg.num_max(hi1, x)
        if box is not None:
            mid = sg.vdot(n, box.centre)
            rad = f.zero
            for j in range(3):
                rad = rad + box.half[j] * abs(sg.vdot(n, sg.column(box.axes, j)))
            lo2, hi2 = mid - rad, mid + rad
        else:
            assert other is not None
            p2 = [sg.vdot(n, x) for x in other]
            lo2, hi2 = p2[0], p2[0]
            for x in p2[1:]:
                lo2, hi2 = sg.num_min(lo2, x), sg.num_max(hi2, x)
        sep = sg.tri_or([_gt0(lo2 - hi1, f.zero), _gt0(lo1 - hi2, f.zero)])
        if sep is True:
            return True
        verdicts.append(sep)
    return sg.tri_or(verdicts)


def _in_box(f: sg.Field, box: sg.Core, p: Vec) -> Tri:
    w = sg.vsub(p, box.centre)
    return sg.tri_and([sg.le(abs(sg.vdot(sg.column(box.axes, i), w)), box.half[i])
                       for i in range(3)])


def tri_box(f: sg.Field, a: Vec, b: Vec, c: Vec, box: sg.Core) -> Tri:
    """The triangle abc meets the box (r = 0)."""
    ax = [sg.column(box.axes, j) for j in range(3)]
    edges = [sg.vsub(b, a), sg.vsub(c, b), sg.vsub(a, c)]
    axes = ax + [sg.vcross(edges[0], sg.vsub(c, a))] + [sg.vcross(e, x) for e in edges
                                                          for x in ax]
    apart = _sat(f, axes, (a, b, c), None, box)
    if apart is not None or f.rational:
        return sg.tri_not(apart)
    for p in (a, b, c):  # witnesses
        if _in_box(f, box, p) is True:
            return True
    h = np.array([sg.mid_float(v) for v in box.half])
    for u, v in ((a, b), (b, c), (c, a)):
        w = sg.vsub(u, box.centre)
        d = sg.vsub(v, u)
        ls = np.array([[sg.mid_float(sg.vdot(x, w)) for x in ax]])
        ld = np.array([[sg.mid_float(sg.vdot(x, d)) for x in ax]])
        ok, tm = sf.clip_inside(ls, ld, h[None, :], 0.0)
        if bool(ok[0]) and _in_box(f, box, sg.vadd(u, sg.vscale(
                f.num(Fraction(float(tm[0]))), d))) is True:
            return True
    for start, step in zip(sf.EDGE_START.tolist(), sf.EDGE_DIR.tolist(), strict=True):
        p = box.centre
        q = box.centre
        for i in range(3):
            p = sg.vadd(p, sg.vscale(box.half[i] * int(start[i]), ax[i]))
            q = sg.vadd(q, sg.vscale(box.half[i] * int(start[i] + step[i]), ax[i]))
        if seg_crosses(f, p, q, a, b, c) is True:
            return True
    return None


def tri_tri(f: sg.Field, t1: tuple[Vec, Vec, Vec], t2: tuple[Vec, Vec, Vec]) -> Tri:
    """Two triangles meet (r = 0)."""
    e1 = [sg.vsub(t1[1], t1[0]), sg.vsub(t1[2], t1[1]), sg.vsub(t1[0], t1[2])]
    e2 = [sg.vsub(t2[1], t2[0]), sg.vsub(t2[2], t2[1]), sg.vsub(t2[0], t2[2])]
    n1, n2 = sg.vcross(e1[0], e1[1]), sg.vcross(e2[0], e2[1])
    axes = [n1, n2] + [sg.vcross(x, y) for x in e1 for y in e2]
    axes += [sg.vcross(n1, x) for x in e1] + [sg.vcross(n2, y) for y in e2]
    apart = _sat(f, axes, t1, t2, None)
    if apart is not None or f.rational:
        return sg.tri_not(apart)
    for one, other in ((t1, t2), (t2, t1)):
        for i, j in ((0, 1), (1, 2), (2, 0)):
            if seg_crosses(f, one[i], one[j], *other) is True:
                return True
    return None


def inside(f: sg.Field, body: MeshBody, p: Vec) -> Tri:
    """p (in the mesh frame) lies in the solid by a parity decided strictly (True), or
    outside it (False: only for a p apart from every triangle), or None."""
    reach = 0.0
    for x in p:
        lo, hi = _enclose(x)
        reach = max(reach, abs(lo), abs(hi))
    k = f.num(Fraction(math.ceil(2.0 * (math.sqrt(3.0) * reach + body.radius) + 1.0)))
    keep = [t for t in range(len(body.tri)) if not body.flat[t]]
    tris = [_verts(f, body, t) for t in keep]
    for d in DIRECTIONS.tolist():
        q = sg.vadd(p, sg.vscale(k, (f.num(Fraction(d[0])), f.num(Fraction(d[1])),
                                     f.num(Fraction(d[2])))))
        count, ok = 0, True
        for a, b, c in tris:
            yes = seg_crosses(f, p, q, a, b, c)
            if yes is True:
                count += 1
                continue
            if yes is None or not _missed(f, p, q, a, b, c):
                ok = False
                break
        if ok:
            return count % 2 == 1
    return None


def _missed(f: sg.Field, p: Vec, q: Vec, a: Vec, b: Vec, c: Vec) -> bool:
    """pq surely misses abc, in general position: both ends strictly on one side, or
    the line strictly outside an edge while strictly inside another."""
    z = f.zero
    vp = _det(sg.vsub(b, a), sg.vsub(c, a), sg.vsub(p, a))
    vq = _det(sg.vsub(b, a), sg.vsub(c, a), sg.vsub(q, a))
    if sg.tri_or([sg.tri_and([_gt0(vp, z), _gt0(vq, z)]),
                  sg.tri_and([_lt0(vp, z), _lt0(vq, z)])]) is True:
        return True
    qp = sg.vsub(q, p)
    ws = [_det(qp, sg.vsub(u, p), sg.vsub(v, p)) for u, v in ((a, b), (b, c), (c, a))]
    return (any(_gt0(w, z) is True for w in ws) and any(_lt0(w, z) is True for w in ws))


def _candidates(body: MeshBody, lo: Sequence[float], hi: Sequence[float]) -> list[int]:
    sel = ((body.lo <= np.array(hi)) & (body.hi >= np.array(lo))).all(axis=1)
    return np.flatnonzero(sel).tolist()


def mesh_core(f: sg.Field, m: MeshCore, c: sg.Core, r: sg.Num, r2: sg.Num) -> Tri:
    """The posed mesh meets the core ``c`` grown by r (r2 = r²)."""
    rt = _transpose(m.axes)
    centre = _local(m, c.centre)
    axes = sg.mmul(rt, c.axes)
    local = sg.Core(c.kind, centre, axes, c.half)
    lo, hi = [], []
    for i in range(3):
        ext = r
        for j in range(3):
            ext = ext + abs(axes[i][j]) * c.half[j]
        lo.append(_enclose(centre[i] - ext)[0])
        hi.append(_enclose(centre[i] + ext)[1])
    verdicts: list[Tri] = []
    body = m.body
    for t in _candidates(body, lo, hi):
        a, b, cc = _verts(f, body, t)
        flat = bool(body.flat[t])
        if c.kind == sf.POINT:
            v = tri_point(f, centre, a, b, cc, r2, flat)
        elif c.kind == sf.SEGMENT:
            s, d = local.ends()
            v = tri_segment(f, s, d, a, b, cc, r2, flat)
        else:
            v = tri_box(f, a, b, cc, local)
        if v is True:
            return True
        verdicts.append(v)
    ref = local.ends()[0] if c.kind == sf.SEGMENT else centre
    if any(hi_ < body.box_lo[i] or lo_ > body.box_hi[i] for i, (lo_, hi_)
           in enumerate(_enclose(x) for x in ref)):
        return None if any(v is None for v in verdicts) else False
    got = inside(f, body, ref)
    if got is True:  # in the solid, on a triangle or not
        return True
    return None if any(v is None for v in verdicts) else got


def mesh_mesh(f: sg.Field, ma: MeshCore, mb: MeshCore) -> Tri:
    """Two posed meshes meet."""
    rt = _transpose(ma.axes)
    rel = sg.mmul(rt, mb.axes)
    off = _local(ma, mb.centre)
    vb = []
    for v in mb.body.mesh.vertices:
        vb.append(sg.vadd(sg.mvec(rel, (f.num(v[0]), f.num(v[1]), f.num(v[2]))), off))
    enc = [[_enclose(x) for x in p] for p in vb]
    verdicts: list[Tri] = []
    for i, j, k in mb.body.mesh.triangles:
        lo = [min(enc[i][d][0], enc[j][d][0], enc[k][d][0]) for d in range(3)]
        hi = [max(enc[i][d][1], enc[j][d][1], enc[k][d][1]) for d in range(3)]
        t2 = (vb[i], vb[j], vb[k])
        for ta in _candidates(ma.body, lo, hi):
            got = tri_tri(f, _verts(f, ma.body, ta), t2)
            if got is True:
                return True
            verdicts.append(got)
    unsure = any(v is None for v in verdicts)
    for s in mb.body.shells:  # b's shells in a's solid
        res = inside(f, ma.body, vb[s])
        if res is True:
            return True
        unsure = unsure or res is None
    relt = _transpose(rel)
    for s in ma.body.shells:  # a's shells in b's solid
        v = ma.body.mesh.vertices[s]
        p = sg.mvec(relt, sg.vsub((f.num(v[0]), f.num(v[1]), f.num(v[2])), off))
        res = inside(f, mb.body, p)
        if res is True:
            return True
        unsure = unsure or res is None
    return None if unsure else False


def mesh_cylinder(f: sg.Field, m: MeshCore, cyl: sg.Core) -> Tri:
    """The posed mesh's solid meets the cylinder obstacle: a triangle meets it
    (``reference/spatial_cylinder.py``, a polytope of radius 0), or the cylinder's centre
    lies in the solid (a mesh inside the cylinder has its triangles inside it)."""
    rt = _transpose(m.axes)
    here = sg.Core(cyl.kind, _local(m, cyl.centre), sg.mmul(rt, cyl.axes), cyl.half)
    lo, hi = [], []
    for i in range(3):
        ext = sum((abs(here.axes[i][j]) * here.half[j] for j in range(3)), f.zero)
        lo.append(_enclose(here.centre[i] - ext)[0])
        hi.append(_enclose(here.centre[i] + ext)[1])
    unsure = False
    for t in _candidates(m.body, lo, hi):
        corners = [spatial_cylinder.local(here, v) for v in _verts(f, m.body, t)]
        got = spatial_cylinder.polytope_meets(f, corners, [(0, 1), (1, 2), (0, 2)],
                                              here.half[0], here.half[2])
        if got is True:
            return True
        unsure = unsure or got is None
    if any(h_ < m.body.box_lo[i] or l_ > m.body.box_hi[i] for i, (l_, h_)
           in enumerate(_enclose(x) for x in here.centre)):
        return None if unsure else False
    got = inside(f, m.body, here.centre)
    return True if got is True else (None if unsure else got)


def exact_pair(f: sg.Field, a: sg.Core | MeshCore, b: sg.Core | MeshCore, r: sg.Num) -> sg.Tri:
    """The pair's exact test (kinds ordered: a mesh, then a cylinder, comes second)."""
    if isinstance(b, sg.Core) and b.kind == spatial_cylinder.CYLINDER:
        if isinstance(a, MeshCore):
            return mesh_cylinder(f, a, b)
        return spatial_cylinder.meets(f, a, b, r)
    if isinstance(b, MeshCore):
        if isinstance(a, MeshCore):
            return mesh_mesh(f, a, b)
        return mesh_core(f, b, a, r, r * r)
    assert isinstance(a, sg.Core)
    return sg.exact_meet(f, a, b, r * r)


def rational_pose(c: sg.Core | MeshCore) -> sg.Core | MeshCore:
    """A core, or a mesh's pose, in Fractions (:class:`NotRational` if it is not)."""
    if isinstance(c, MeshCore):
        def vec(v: sg.Vec) -> sg.Vec:
            return (rational(v[0]), rational(v[1]), rational(v[2]))

        return MeshCore(c.body, vec(c.centre), (vec(c.axes[0]), vec(c.axes[1]),
                                                vec(c.axes[2])))
    return rational_core(c)
