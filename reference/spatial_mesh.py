"""Collision meshes in the producer's spatial world: the float64 pass (docs/spatial.md,
"Meshes: which set a mesh stands for").

A closed mesh M stands for its solid S(M); it meets a core C grown by r iff some
triangle of M is within r of C, or C's reference point lies in S(M) (ray parity);
two meshes meet iff two of their triangles meet or a shell's reference vertex of
one lies in the other's solid.  Everything here is judged in the *mesh frame* (the
collision element's frame), where the vertices are the file's exact rationals and
their floats are fixed: only the other body moves, brought into that frame.

**Why the answers are sound.**  Let m1 be the length margin of
:func:`graspcert.reference.spatial_float.margins`.  A vertex's float is within u·s of
the exact vertex (s the world's scale, which the mesh's extent enters through its
body's bound); a point of the other core, brought into the mesh frame as R̃ᵀ(p̃ − t̃),
is within 5L + 20u·s of the exact one (the same transformation as a segment into a
box's frame, ``margins``), and m1 ≥ 16L + 2¹⁶u·s exceeds both, with the rounding of
the few operations below.  Then every certificate here compares a quantity that
moves by at most m1 (or a bound computed from it) under those errors:

* **apart** by a gap: for any float unit vector n, the exact sets' supports along n
  differ from the float ones by less than m1, and the gap between the supports of
  two sets along a unit vector is at most their distance.  The vectors tried are the
  separating-axis candidates (box axes, triangle normals, edge cross products) and
  the direction between approximate closest points (for a radius r > 0, a gap above
  r + m1 is needed);
* **meet** by a witness: a point x̃ = ã + s·(b̃ − ã) + t·(c̃ − ã) of the float triangle
  (s, t ≥ 0, s + t ≤ 1) has the exact twin a + s·(b − a) + t·(c − a) on the exact
  triangle within a few u·s; if x̃ lies in the other set by more than m1 (inside a
  box shrunk by m1, within r − m1 of a point or segment), the twin lies in the exact
  set;
* **crossing** of a segment pq and a triangle abc by the signs of five 3×3
  determinants (:func:`crossing`): each is trilinear in differences of points that
  are off by at most 2e each (e = m1), so with D bounding those differences' lengths
  the determinant moves by at most 6e·D² + 12e²·D + 8e³, and its own float rounding
  is below 32u·D³; a sign is taken only beyond that sum.  A segment whose ends lie
  strictly on both sides of the plane, and whose line passes strictly inside the
  three edges, crosses the exact triangle too;
* **parity**: a point p off the triangles is inside S(M) iff the segment from p to a
  point q outside M's bounding ball crosses an odd number of triangles, when every
  crossing is decided strictly (general position); an odd count so decided puts p in
  S(M) even if p might lie on a triangle (it is then in S(M) too), an even one means
  outside only for a p shown apart from every triangle.  Triangles
  of exactly zero area are skipped (a segment in general position misses them).  If
  one of a fixed list of directions leaves a triangle undecided the next is tried;
  after the last, the test is left open.

A non-finite number never decides: such a row is left open.
"""

from __future__ import annotations

from collections import defaultdict
from dataclasses import dataclass
from fractions import Fraction

import numpy as np
import numpy.typing as npt

from graspcert.reference import spatial_float as sf
from graspcert.reference.lattice import nearest_float
from graspcert.reference.meshes import Mesh

FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]
IntArray = npt.NDArray[np.int64]

MESH = 3  # the kind code after POINT, SEGMENT, BOX
# ray directions for the parity test, far from the axes and from one another
DIRECTIONS = np.array([[0.5773, 0.6181, 0.5335], [-0.7071, 0.3090, 0.6360],
                       [0.2588, -0.8090, 0.5277], [0.6561, 0.2190, -0.7223],
                       [-0.3827, -0.5878, -0.7127], [0.9135, -0.3420, 0.2206]])
_U = sf.U


def _down(x: Fraction) -> float:
    f = nearest_float(x)
    return f if Fraction(f) <= x else float(np.nextafter(f, -np.inf))


def _up(x: Fraction) -> float:
    f = nearest_float(x)
    return f if Fraction(f) >= x else float(np.nextafter(f, np.inf))


@dataclass(frozen=True)
class MeshBody:
    """A closed mesh prepared for the float pass, in its own frame: the exact mesh, its
    float vertices, per triangle an outward-rounded box, the edges and unit normal (in
    float), whether its area is exactly zero; the mesh's own box; the shells' reference
    vertices; and ``half``, the half sizes of the box centred on the frame's origin that
    holds the mesh (the body's core for the broad phase and the prefilter)."""

    uri: str
    mesh: Mesh
    v: FloatArray  # (V, 3)
    tri: IntArray  # (T, 3)
    lo: FloatArray  # (T, 3) every exact triangle lies in [lo, hi]
    hi: FloatArray
    normal: FloatArray  # (T, 3) unit (zero for a flat triangle)
    flat: BoolArray  # (T,) exactly zero area
    box_lo: FloatArray  # (3,) the mesh's box, outward
    box_hi: FloatArray
    radius: float  # every vertex within it of the origin
    shells: tuple[int, ...]  # reference vertices (least index of each shell)
    half: tuple[float, float, float]
    half_q: tuple[Fraction, Fraction, Fraction]
    leaves: IntArray  # (L, LEAF) triangle indices of nearby triangles, -1 padding
    leaf_mid: FloatArray  # (L, 3) a box holding each leaf's triangles: centre,
    leaf_half: FloatArray  # (L, 3) half sizes (outward)


def mesh_body(uri: str, mesh: Mesh) -> MeshBody:
    """The float-pass form of a closed mesh (``mesh`` as ``reference.meshes`` reads it)."""
    vq = mesh.vertices
    tri = np.array(mesh.triangles, dtype=np.int64).reshape(-1, 3)
    lo = np.array([[_down(min(vq[i][k] for i in t)) for k in range(3)] for t in mesh.triangles])
    hi = np.array([[_up(max(vq[i][k] for i in t)) for k in range(3)] for t in mesh.triangles])
    v = np.array([[nearest_float(c) for c in p] for p in vq], dtype=np.float64)
    flat = []
    for a, b, c in mesh.triangles:
        u = [vq[b][k] - vq[a][k] for k in range(3)]
        w = [vq[c][k] - vq[a][k] for k in range(3)]
        cr = (u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0])
        flat.append(all(x == 0 for x in cr))
    e1, e2 = v[tri[:, 1]] - v[tri[:, 0]], v[tri[:, 2]] - v[tri[:, 0]]
    n = np.cross(e1, e2)
    length = np.linalg.norm(n, axis=1)
    normal = np.where(length[:, None] > 0, n / np.where(length > 0, length, 1.0)[:, None], 0.0)
    hq = tuple(max(abs(p[k]) for p in vq) for k in range(3))
    half = (_up(hq[0]), _up(hq[1]), _up(hq[2]))
    radius = float(np.nextafter(np.linalg.norm(half), np.inf))
    groups = _split(np.arange(len(tri)), (lo + hi) / 2)
    leaves = np.full((len(groups), LEAF), -1, dtype=np.int64)
    llo = np.array([lo[g].min(axis=0) for g in groups])
    lhi = np.array([hi[g].max(axis=0) for g in groups])
    for i, g in enumerate(groups):
        leaves[i, :len(g)] = g
    mid = (llo + lhi) / 2
    lhalf = (lhi - llo) / 2 * (1 + 4 * _U) + 4 * _U * np.abs(mid)
    return MeshBody(uri, mesh, v, tri, lo, hi, normal, np.array(flat, dtype=bool),
                    lo.min(axis=0), hi.max(axis=0), radius, shells(mesh), half,
                    (hq[0], hq[1], hq[2]), leaves, mid, lhalf)


LEAF = 16  # triangles per leaf of the split


def _split(ids: IntArray, centre: FloatArray) -> list[IntArray]:
    """Triangles split at the median of their box centres along the widest axis,
    until at most LEAF in a group."""
    if len(ids) <= LEAF:
        return [ids]
    c = centre[ids]
    axis = int(np.argmax(c.max(axis=0) - c.min(axis=0)))
    order = ids[np.argsort(c[:, axis], kind="stable")]
    half = len(order) // 2
    return _split(order[:half], centre) + _split(order[half:], centre)


def shells(mesh: Mesh) -> tuple[int, ...]:
    """The least vertex index of each class of triangles joined by shared vertices."""
    parent = list(range(len(mesh.vertices)))

    def find(i: int) -> int:
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    for a, b, c in mesh.triangles:
        for x in (b, c):
            ra, rx = find(a), find(x)
            if ra != rx:
                parent[max(ra, rx)] = min(ra, rx)
    used = {i for t in mesh.triangles for i in t}
    return tuple(sorted({find(i) for i in used}))


# --------------------------------------------------------------------------------------
# vectorised pieces (leading axis K)


def _dot(a: FloatArray, b: FloatArray) -> FloatArray:
    out: FloatArray = np.einsum("...i,...i->...", a, b)
    return out


def closest_on_triangle(p: FloatArray, a: FloatArray, b: FloatArray,
                        c: FloatArray) -> FloatArray:
    """A point of each triangle abc near the point p: a combination of the corners with
    weights ≥ 0 summing to 1 (so its exact twin lies on the exact triangle), the
    nearest one up to rounding."""
    e1, e2, w = b - a, c - a, p - a
    g11, g12, g22 = _dot(e1, e1), _dot(e1, e2), _dot(e2, e2)
    r1, r2 = _dot(w, e1), _dot(w, e2)
    det = g11 * g22 - g12 * g12
    ok = det > 1e-24 * g11 * g22
    safe = np.where(ok, det, 1.0)
    s = (g22 * r1 - g12 * r2) / safe
    t = (g11 * r2 - g12 * r1) / safe
    inside = ok & (s >= 0) & (t >= 0) & (s + t <= 1)
    best = np.where(inside[:, None], a + s[:, None] * e1 + t[:, None] * e2, np.nan)
    best_d = np.where(inside, _dot(p - best, p - best), np.inf)
    for s0, d in ((a, e1), (a, e2), (b, c - b)):
        dd = _dot(d, d)
        u = np.clip(_dot(p - s0, d) / np.where(dd > 0, dd, 1.0), 0.0, 1.0)
        x = s0 + u[:, None] * d
        dx = _dot(p - x, p - x)
        better = ~(dx >= best_d)
        best = np.where(better[:, None], x, best)
        best_d = np.where(better, dx, best_d)
    return best


def closest_segments(a1: FloatArray, d1: FloatArray, a2: FloatArray,
                     d2: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Points of two segments a + t·d (t ∈ [0, 1]) near their closest pair (clamped)."""
    a, e, b = _dot(d1, d1), _dot(d2, d2), _dot(d1, d2)
    r = a1 - a2
    c, f = _dot(d1, r), _dot(d2, r)
    den = a * e - b * b
    s = np.where(den > 1e-24 * a * e, np.clip((b * f - c * e) / np.where(den > 0, den, 1.0),
                                               0.0, 1.0), 0.0)
    t = np.clip((b * s + f) / np.where(e > 0, e, 1.0), 0.0, 1.0)
    s = np.clip((b * t - c) / np.where(a > 0, a, 1.0), 0.0, 1.0)
    return a1 + s[:, None] * d1, a2 + t[:, None] * d2


def _det(u: FloatArray, v: FloatArray, w: FloatArray) -> FloatArray:
    return _dot(u, np.cross(v, w))


def crossing(p: FloatArray, q: FloatArray, a: FloatArray, b: FloatArray, c: FloatArray,
             e: float) -> tuple[BoolArray, BoolArray]:
    """(surely crosses, surely misses): the segments pq against the triangles abc, every
    point off by at most ``e`` from the exact one (module docstring, "crossing")."""
    pts = (b - a, c - a, p - a, q - a, q - p, a - p, b - p, c - p)
    big = np.max(np.stack([np.sqrt(_dot(x, x)) for x in pts]), axis=0) * (1 + 4 * _U) + 2 * e
    bound = (6 * e * big * big + 12 * e * e * big + 8 * e ** 3 + 32 * _U * big ** 3) * 1.01

    def sign(x: FloatArray) -> IntArray:
        out: IntArray = np.where(x > bound, 1, np.where(x < -bound, -1, 0))
        return out

    sp, sq = sign(_det(b - a, c - a, p - a)), sign(_det(b - a, c - a, q - a))
    qp = q - p
    w1 = sign(_det(qp, a - p, b - p))
    w2 = sign(_det(qp, b - p, c - p))
    w3 = sign(_det(qp, c - p, a - p))
    same = (w1 != 0) & (w1 == w2) & (w2 == w3)
    mixed = ((w1 > 0) | (w2 > 0) | (w3 > 0)) & ((w1 < 0) | (w2 < 0) | (w3 < 0))
    yes = (sp * sq == -1) & same
    no = ((sp != 0) & (sp == sq)) | mixed
    return yes, no


def parity(mb: MeshBody, p: FloatArray, e: float) -> tuple[BoolArray, BoolArray]:
    """(surely inside, surely outside) S(M) for points p (N, 3) in the mesh frame, each
    off by at most ``e``, that lie apart from every triangle (module docstring)."""
    n = len(p)
    inside = np.zeros(n, dtype=bool)
    outside = np.zeros(n, dtype=bool)
    keep = np.flatnonzero(~mb.flat)
    if len(keep) == 0 or n == 0:
        outside[:] = np.isfinite(p).all(axis=1)
        return inside, outside
    tlo, thi = mb.lo[keep] - 2 * e, mb.hi[keep] + 2 * e
    finite = np.isfinite(p).all(axis=1)
    away = finite & ((p < mb.box_lo - 2 * e) | (p > mb.box_hi + 2 * e)).any(axis=1)
    outside[away] = True  # beyond the mesh's box: outside its solid
    todo = np.flatnonzero(finite & ~away)
    for d in DIRECTIONS:
        if len(todo) == 0:
            break
        pp = p[todo]
        reach = 2.0 * (np.sqrt(_dot(pp, pp)) + mb.radius) + 1.0
        qq = pp + reach[:, None] * d
        m, t = len(todo), len(keep)
        # a segment that misses a triangle's box grown by 2e misses the triangle (slabs)
        with np.errstate(divide="ignore", invalid="ignore"):
            t1 = (tlo[None] - pp[:, None]) / (reach[:, None, None] * d)
            t2 = (thi[None] - pp[:, None]) / (reach[:, None, None] * d)
        t0 = np.maximum(np.minimum(t1, t2).max(axis=2), 0.0)
        t3 = np.minimum(np.maximum(t1, t2).min(axis=2), 1.0)
        hits = t0 <= t3 * (1 + 1e-9) + 1e-9  # (m, t): the box may be hit
        yes = np.zeros((m, t), dtype=bool)
        no = ~hits
        rr, tt = np.nonzero(hits)
        if len(rr):
            k = keep[tt]
            y, nn = crossing(pp[rr], qq[rr], mb.v[mb.tri[k, 0]], mb.v[mb.tri[k, 1]],
                             mb.v[mb.tri[k, 2]], e)
            yes[rr, tt], no[rr, tt] = y, nn
        decided = (yes | no).all(axis=1)
        odd = yes.sum(axis=1) % 2 == 1
        inside[todo[decided & odd]] = True
        outside[todo[decided & ~odd]] = True
        todo = todo[~decided]
    return inside, outside


def _unit(n: FloatArray) -> FloatArray:
    length = np.sqrt(_dot(n, n))
    out: FloatArray = np.where(length[..., None] > 0,
                               n / np.where(length > 0, length, 1.0)[..., None], 0.0)
    return out


# --------------------------------------------------------------------------------------
# a mesh against a core


def _tri_core(kind: int, tv: FloatArray, normal: FloatArray, c: FloatArray, rot: FloatArray,
              h: FloatArray, r: float, m1: float) -> tuple[BoolArray, BoolArray]:
    """(surely meet, surely apart) for triangles tv (K, 3, 3) against points or segments
    in the mesh frame (centres (K, 3), rotations (K, 3, 3)), grown by r (boxes:
    :func:`_mesh_box`)."""
    a, b, cc = tv[:, 0], tv[:, 1], tv[:, 2]
    if kind == sf.POINT:
        x = closest_on_triangle(c, a, b, cc)
        w = c - x
        dist = np.sqrt(_dot(w, w))
        n = _unit(w)
        gap = _dot(n, c) - np.einsum("kvi,ki->kv", tv, n).max(axis=1)
        return dist + m1 < r, (gap > r + m1) & (dist > 0)
    # a segment a0 + t·d0 (its first end and its direction)
    z = rot[:, :, 2] * h[2]
    a0, d0 = c - z, 2.0 * z
    cands: list[tuple[FloatArray, FloatArray]] = []
    for end in (a0, a0 + d0):
        cands.append((closest_on_triangle(end, a, b, cc), end))
    for s0, s1 in ((a, b), (b, cc), (cc, a)):
        cands.append(closest_segments(s0, s1 - s0, a0, d0))
    nd = _dot(normal, d0)
    tcross = np.clip(_dot(normal, a - a0) / np.where(nd != 0, nd, 1.0), 0.0, 1.0)
    y = a0 + tcross[:, None] * d0
    cands.append((closest_on_triangle(y, a, b, cc), y))
    best_x, best_y = cands[0]
    best_d = _dot(best_x - best_y, best_x - best_y)
    for x, yy in cands[1:]:
        dd = _dot(x - yy, x - yy)
        better = ~(dd >= best_d)
        best_x = np.where(better[:, None], x, best_x)
        best_y = np.where(better[:, None], yy, best_y)
        best_d = np.where(better, dd, best_d)
    dist = np.sqrt(best_d)
    n = _unit(best_y - best_x)
    gap = np.minimum(_dot(n, a0), _dot(n, a0 + d0)) - np.einsum("kvi,ki->kv", tv, n).max(axis=1)
    return dist + m1 < r, (gap > r + m1) & (dist > 0)


def mesh_core(mb: MeshBody, rm: FloatArray, tm: FloatArray, kind: int, c: FloatArray,
              rot: FloatArray, h: FloatArray, r: float,
              m1: float) -> tuple[BoolArray, BoolArray]:
    """(surely meet, surely apart) per row: the mesh posed (rm (N, 3, 3), tm (N, 3))
    against a core of ``kind`` posed (c, rot) with half sizes h (3,), grown by r, all
    in the pair's root frame."""
    n = len(tm)
    meet = np.zeros(n, dtype=bool)
    apart = np.zeros(n, dtype=bool)
    with np.errstate(all="ignore"):
        cl: FloatArray = ((c - tm)[:, None, :] @ rm)[:, 0]  # the core in the mesh frame
        rl: FloatArray = np.transpose(rm, (0, 2, 1)) @ rot
        finite = np.asarray(np.isfinite(cl).all(axis=1) & np.isfinite(rl).all(axis=(1, 2)),
                            dtype=bool)
        open_rows = np.zeros(n, dtype=bool)
        if kind == sf.BOX:
            meet, open_rows = _mesh_box(mb, cl, rl, h, m1, finite)
            rows = np.zeros(0, dtype=np.int64)
        else:
            ext = np.abs(rl) @ h + r + m1
            lo, hi = cl - ext, cl + ext
            cand = ((mb.lo[None] <= hi[:, None]) & (mb.hi[None] >= lo[:, None])).all(axis=2)
            cand &= finite[:, None]
            rows, tris = np.nonzero(cand)
        if len(rows):
            tv = mb.v[mb.tri[tris]]
            tm_, ta = _tri_core(kind, tv, mb.normal[tris], cl[rows], rl[rows], h, r, m1)
            meet[rows[tm_]] = True
            open_rows[rows[~ta]] = True
        # inside or outside, by the reference point: an odd parity decided strictly
        # puts it in the solid whatever else holds; an even one means apart only when
        # every triangle is apart
        ref = cl - rl[:, :, 2] * h[2] if kind == sf.SEGMENT else cl
        need = finite & ~meet
        outside_box = ((ref < mb.box_lo - m1) | (ref > mb.box_hi + m1)).any(axis=1)
        apart[need & ~open_rows & outside_box] = True
        ask = np.flatnonzero(need & ~outside_box)
        if len(ask):
            yes, no = parity(mb, ref[ask], m1)
            meet[ask[yes]] = True
            apart[ask[no & ~open_rows[ask]]] = True
    return meet, apart


def _mesh_box(mb: MeshBody, cl: FloatArray, rl: FloatArray, h: FloatArray, m1: float,
              finite: BoolArray) -> tuple[BoolArray, BoolArray]:
    """(surely meet, some triangle open) per row for the mesh against a box, judged in
    the box's frame (its centre cl and axes rl given in the mesh frame): a vertex
    inside the box shrunk by m1 meets; a triangle whose three vertices lie beyond one
    face grown by m1 is apart; the others by the remaining ten axes, edge witnesses
    and box edges crossing them."""
    n = len(cl)
    meet = np.zeros(n, dtype=bool)
    open_rows = np.zeros(n, dtype=bool)
    # the leaves whose boxes, seen along the box's axes, reach it
    lc: FloatArray = (mb.leaf_mid[None] - cl[:, None]) @ rl  # (N, L, 3): in the box's frame
    lext: FloatArray = mb.leaf_half[None] @ np.abs(rl)
    reach = ((np.abs(lc) - lext) <= h + m1).all(axis=2) & finite[:, None]
    rows_l, leaf = np.nonzero(reach)
    if len(rows_l) == 0:
        return meet, open_rows
    slots = mb.leaves[leaf]  # (K1, LEAF)
    used = slots >= 0
    rows = np.repeat(rows_l, used.sum(axis=1))
    tris = slots[used]
    tv: FloatArray = (mb.v[mb.tri[tris]] - cl[rows][:, None]) @ rl[rows]  # in the box's frame
    inside = np.asarray((np.abs(tv) < h - m1).all(axis=2), dtype=bool).any(axis=1)  # a corner
    meet[rows[inside]] = True
    beyond = np.asarray((tv > h + m1).all(axis=1) | (tv < -h - m1).all(axis=1),
                        dtype=bool).any(axis=1)
    keep = ~beyond & ~meet[rows]
    rows, tris, tv = rows[keep], tris[keep], tv[keep]
    if len(rows) == 0:
        return meet, open_rows
    a, b, c = tv[:, 0], tv[:, 1], tv[:, 2]
    normal = np.einsum("kji,kj->ki", rl[rows], mb.normal[tris])
    axes = [normal] + [_unit(np.cross(ed, np.eye(3)[j][None]))
                       for ed in (b - a, c - b, a - c) for j in range(3)]
    gap = np.full(len(rows), -np.inf)
    for ax in axes:
        proj = np.einsum("kvi,ki->kv", tv, ax)
        rad = (np.abs(ax) * h).sum(axis=1)
        g = np.maximum(proj.min(axis=1) - rad, -rad - proj.max(axis=1))
        gap = np.maximum(gap, np.where(_dot(ax, ax) > 0, g, -np.inf))
    near = ~(gap > m1)
    k = np.flatnonzero(near)
    if len(k) == 0:
        return meet, open_rows
    hk = np.broadcast_to(h, (len(k), 3))
    hit = np.zeros(len(k), dtype=bool)
    for s0, s1 in ((a, b), (b, c), (c, a)):  # an edge of the triangle deep inside
        ok, _ = sf.clip_inside(s0[k], s1[k] - s0[k], hk, m1)
        hit |= ok
    meet[rows[k[hit]]] = True
    rest = k[~hit & ~meet[rows[k]]]
    if len(rest):
        hit2 = np.zeros(len(rest), dtype=bool)
        for start, step in zip(sf.EDGE_START, sf.EDGE_DIR, strict=True):  # a box edge
            p = np.broadcast_to(start * h, (len(rest), 3))
            q = np.broadcast_to((start + step) * h, (len(rest), 3))
            yes, _ = crossing(p, q, a[rest], b[rest], c[rest], m1)
            hit2 |= yes
        meet[rows[rest[hit2]]] = True
        open_rows[rows[rest[~hit2]]] = True
    open_rows &= ~meet
    return meet, open_rows


# --------------------------------------------------------------------------------------
# a mesh against a mesh


def _tri_tri_sat(t1: FloatArray, n1: FloatArray, t2: FloatArray, n2: FloatArray) -> FloatArray:
    """The largest gap between triangle pairs along their 17 separating-axis candidates."""
    e1 = [t1[:, 1] - t1[:, 0], t1[:, 2] - t1[:, 1], t1[:, 0] - t1[:, 2]]
    e2 = [t2[:, 1] - t2[:, 0], t2[:, 2] - t2[:, 1], t2[:, 0] - t2[:, 2]]
    axes = [n1, n2] + [_unit(np.cross(x, y)) for x in e1 for y in e2]
    axes += [_unit(np.cross(n1, x)) for x in e1] + [_unit(np.cross(n2, y)) for y in e2]
    gap = np.full(len(t1), -np.inf)
    for n in axes:
        p1 = np.einsum("kvi,ki->kv", t1, n)
        p2 = np.einsum("kvi,ki->kv", t2, n)
        g = np.maximum(p1.min(axis=1) - p2.max(axis=1), p2.min(axis=1) - p1.max(axis=1))
        gap = np.maximum(gap, np.where(_dot(n, n) > 0, g, -np.inf))
    return gap


def _edges_cross(t1: FloatArray, t2: FloatArray, m1: float) -> BoolArray:
    out = np.zeros(len(t1), dtype=bool)
    for one, other in ((t1, t2), (t2, t1)):
        for i, j in ((0, 1), (1, 2), (2, 0)):
            yes, _ = crossing(one[:, i], one[:, j], other[:, 0], other[:, 1], other[:, 2], m1)
            out |= yes
    return out


def mesh_mesh(ma: MeshBody, ra: FloatArray, ta: FloatArray, mb: MeshBody, rb: FloatArray,
              tb: FloatArray, m1: float) -> tuple[BoolArray, BoolArray]:
    """(surely meet, surely apart) per row for two posed meshes (module docstring)."""
    n = len(ta)
    meet = np.zeros(n, dtype=bool)
    apart = np.zeros(n, dtype=bool)
    with np.errstate(all="ignore"):
        rel = np.einsum("nji,njk->nik", ra, rb)  # b's frame in a's
        off = np.einsum("nji,nj->ni", ra, tb - ta)
        vb = np.einsum("nij,vj->nvi", rel, mb.v) + off[:, None]  # (N, Vb, 3)
        finite = np.isfinite(vb).all(axis=(1, 2))
        tri_b = vb[:, mb.tri]  # (N, Tb, 3, 3)
        blo, bhi = tri_b.min(axis=2) - m1, tri_b.max(axis=2) + m1
        pending: dict[int, bool] = defaultdict(bool)
        for row in np.flatnonzero(finite).tolist():
            # the triangles of each inside the other's box, then the pairs of boxes
            sel_b = np.flatnonzero(((blo[row] <= ma.box_hi) & (bhi[row] >= ma.box_lo)).all(axis=1))
            if len(sel_b):
                glo, ghi = blo[row, sel_b].min(axis=0), bhi[row, sel_b].max(axis=0)
                sel_a = np.flatnonzero(((ma.lo <= ghi) & (ma.hi >= glo)).all(axis=1))
            else:
                sel_a = sel_b
            ia, ib = np.nonzero(((ma.lo[sel_a, None] <= bhi[row, sel_b][None])
                                 & (ma.hi[sel_a, None] >= blo[row, sel_b][None])).all(axis=2))
            if len(ia):
                t1 = ma.v[ma.tri[sel_a[ia]]]
                t2 = tri_b[row, sel_b[ib]]
                n2 = _unit(np.cross(t2[:, 1] - t2[:, 0], t2[:, 2] - t2[:, 0]))
                if _edges_cross(t1, t2, m1).any():
                    meet[row] = True
                    continue
                if not (_tri_tri_sat(t1, ma.normal[sel_a[ia]], t2, n2) > m1).all():
                    pending[row] = True
                    continue
        ask = np.flatnonzero(finite & ~meet & ~np.array([pending[i] for i in range(n)],
                                                         dtype=bool))
        if len(ask):
            inv = np.transpose(rel[ask], (0, 2, 1))
            refs_b = vb[ask][:, list(mb.shells)]  # b's reference vertices in a's frame
            refs_a = np.einsum("nij,vj->nvi", inv, ma.v[list(ma.shells)]) - np.einsum(
                "nij,nj->ni", inv, off[ask])[:, None]
            ins = np.zeros(len(ask), dtype=bool)
            outs = np.ones(len(ask), dtype=bool)
            for body, refs in ((ma, refs_b), (mb, refs_a)):
                for k in range(refs.shape[1]):
                    yes, no = parity(body, refs[:, k], m1)
                    ins |= yes
                    outs &= no
            meet[ask[ins]] = True
            apart[ask[~ins & outs]] = True
    return meet, apart
