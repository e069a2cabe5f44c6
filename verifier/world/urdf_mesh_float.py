"""The float64 kernels of mesh primitives (docs/spatial.md, "Meshes"), vectorised over
triangles: step 1 of :mod:`graspcert.verifier.world.urdf_mesh`, which proves their
margins and orchestrates them.

Every kernel takes float sets: a triangle by its three corners, a core by its corner
points (a point: 1, a segment: its 2 ends, a box: its 8 corners c + R·(±h)), and
answers per triangle 1 (meets), 0 (apart) or -1 (open) beyond ``slack``, a length
that bounds how far each float point may lie from the exact one, twice, plus the
rounding of these few operations (the caller's proof).  The certificates:

* **apart**: a unit direction n along which the two float sets' projections are apart
  by more than r + ``slack`` (the exact gap along n then exceeds r: the exact sets
  lie within slack/2 of the float ones, point by point).  Directions tried: from the
  approximate closest points, the triangle's normal, the cores' face normals and the
  cross products of edges (separating axes).  Any direction is sound; the choice only
  makes the bound tight.
* **meets**: a pair of points, one on each float set, closer than r - ``slack``; a
  point of a triangle's edge deeper than ``slack`` inside a box; an edge (of a box, a
  triangle, or a segment core) that properly crosses a triangle, shown by 3x3
  determinants whose signs exceed :func:`det_error`.

:func:`crossings` is the certified ray test of the solid's parity (a segment from p to
q against each triangle: 1 crosses its open interior transversally, 0 misses the
closed triangle, -1 not certified).  A NaN anywhere leaves its entry open.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from graspcert.verifier.world.common import Floats

ROUNDING = 1e-11  # relative rounding of a determinant of vectors below a length L: ·L³
Status = npt.NDArray[np.int8]


def fdot(a: Floats, b: Floats) -> Floats:
    """a·b over the last axis (of 3), summed left to right as numpy sums it."""
    out: Floats = a[..., 0] * b[..., 0] + a[..., 1] * b[..., 1] + a[..., 2] * b[..., 2]
    return out


def unit(v: Floats) -> Floats:
    """v / |v| (NaN where v is 0), |v| = sqrt(x² + y² + z²) as np.linalg.norm forms it."""
    v0, v1, v2 = v[..., 0], v[..., 1], v[..., 2]
    with np.errstate(all="ignore"):
        out: Floats = v / np.sqrt(v0 * v0 + v1 * v1 + v2 * v2)[..., None]
    return out


def cross(v: Floats, w: Floats) -> Floats:
    """v x w over the last axis, as ``np.cross`` forms it (the same products and
    differences, so the same floats), without its axis handling."""
    v0, v1, v2 = v[..., 0], v[..., 1], v[..., 2]
    w0, w1, w2 = w[..., 0], w[..., 1], w[..., 2]
    out: Floats = np.stack([v1 * w2 - v2 * w1, v2 * w0 - v0 * w2, v0 * w1 - v1 * w0], axis=-1)
    return out


def det3(u: Floats, v: Floats, w: Floats) -> Floats:
    """det(u, v, w) = u · (v x w), per row."""
    v0, v1, v2 = v[..., 0], v[..., 1], v[..., 2]
    w0, w1, w2 = w[..., 0], w[..., 1], w[..., 2]
    out: Floats = (u[..., 0] * (v1 * w2 - v2 * w1) + u[..., 1] * (v2 * w0 - v0 * w2)
                   + u[..., 2] * (v0 * w1 - v1 * w0))
    return out


def det_error(length: Floats, slack: float) -> Floats:
    """How far a float determinant of three vectors below ``length`` may lie from the
    exact one, when each float vector is within ``slack`` of the exact vector:
    3 δ (L + δ)² (Hadamard's inequality, one column at a time) plus the rounding of
    the six triple products (far below ROUNDING·L³)."""
    big = length + slack
    out: Floats = 3.001 * slack * big * big + ROUNDING * big ** 3
    return out


def _signs(x: Floats, err: Floats) -> npt.NDArray[np.int64]:
    """1 or -1 where certified beyond err, 0 where not (never a certified zero)."""
    return np.where(x > err, 1, np.where(x < -err, -1, 0))


def crossings(p: Floats, q: Floats, a: Floats, b: Floats, c: Floats,
              slack: float) -> Status:
    """Segment p -> q against triangles (a, b, c) (n, 3): 1 crosses the open triangle
    transversally, 0 misses the closed one, -1 not certified (module docstring).

    Signs: s0 = det(a-p, b-p, c-p) and s1 = det(a-q, b-q, c-q) (the ends' sides of
    the plane); e_i = det(q-p, ·-p, ·-p) over the three edges (the line's side of
    each edge).  Misses: s0 s1 > 0, or s1 != 0 and two e_i of opposite signs (the line
    misses the closed triangle).  Crosses: s0 s1 < 0 and the three e_i of one sign."""
    with np.errstate(all="ignore"):
        ap, bp, cp = a - p, b - p, c - p
        dq = np.broadcast_to(q - p, ap.shape)
        length = (np.maximum(np.maximum(np.linalg.norm(ap, axis=-1),
                                        np.linalg.norm(bp, axis=-1)),
                             np.linalg.norm(cp, axis=-1)) + np.linalg.norm(dq, axis=-1))
        err = det_error(length, slack)
        s0 = _signs(det3(ap, bp, cp), err)
        s1 = _signs(det3(a - q, b - q, c - q), err)
        e = np.stack([_signs(det3(dq, ap, bp), err), _signs(det3(dq, bp, cp), err),
                      _signs(det3(dq, cp, ap), err)], axis=-1)
    mixed = (e == 1).any(axis=-1) & (e == -1).any(axis=-1)
    miss = (s0 * s1 == 1) | ((s1 != 0) & mixed)
    cross = (s0 * s1 == -1) & (np.abs(e.sum(axis=-1)) == 3)
    out: Status = np.where(cross, 1, np.where(miss, 0, -1)).astype(np.int8)
    return out


def closest_on_triangles(p: Floats, a: Floats, b: Floats, c: Floats) -> Floats:
    """An approximation of the point of each triangle nearest p (Voronoi regions of the
    corners and edges, then the interior), clamped to the triangle's parameters."""
    with np.errstate(all="ignore"):
        ab, ac = b - a, c - a
        ap, bp, cp = p - a, p - b, p - c
        d1, d2 = fdot(ab, ap), fdot(ac, ap)
        d3, d4 = fdot(ab, bp), fdot(ac, bp)
        d5, d6 = fdot(ab, cp), fdot(ac, cp)
        va, vb, vc = d3 * d6 - d5 * d4, d5 * d2 - d1 * d6, d1 * d4 - d3 * d2
        den = va + vb + vc
        s, t = vb / den, vc / den  # the interior, overridden region by region below
        w = (d4 - d3) / ((d4 - d3) + (d5 - d6))
        cases = [  # last priority first: a later case wins
            ((va <= 0) & (d4 - d3 >= 0) & (d5 - d6 >= 0), 1.0 - w, w),
            ((vb <= 0) & (d2 >= 0) & (d6 <= 0), 0.0 * d2, d2 / (d2 - d6)),
            ((d6 >= 0) & (d5 <= d6), 0.0 * d6, 1.0 + 0.0 * d6),
            ((vc <= 0) & (d1 >= 0) & (d3 <= 0), d1 / (d1 - d3), 0.0 * d1),
            ((d3 >= 0) & (d4 <= d3), 1.0 + 0.0 * d3, 0.0 * d3),
            ((d1 <= 0) & (d2 <= 0), 0.0 * d1, 0.0 * d1),
        ]
        for cond, cs, ct in cases:
            s, t = np.where(cond, cs, s), np.where(cond, ct, t)
        s, t = np.clip(s, 0.0, 1.0), np.clip(t, 0.0, 1.0)
        over = s + t > 1.0
        s, t = np.where(over, s / (s + t), s), np.where(over, t / (s + t), t)
        out: Floats = a + s[..., None] * ab + t[..., None] * ac
    return out


def closest_on_segments(p1: Floats, d1: Floats, p2: Floats, d2: Floats
                        ) -> tuple[Floats, Floats]:
    """Approximate closest points of segments p1 + s d1 and p2 + t d2 (clamped)."""
    with np.errstate(all="ignore"):
        r = p1 - p2
        aa, ee, bb = fdot(d1, d1), fdot(d2, d2), fdot(d1, d2)
        cc, ff = fdot(d1, r), fdot(d2, r)
        den = aa * ee - bb * bb
        s = np.where(den > 0, np.clip((bb * ff - cc * ee) / den, 0.0, 1.0), 0.0)
        t = np.where(ee > 0, (bb * s + ff) / ee, 0.0)
        aa1 = np.where(aa > 0, aa, 1.0)
        s = np.where(t < 0, np.clip(-cc / aa1, 0.0, 1.0),
                     np.where(t > 1, np.clip((bb - cc) / aa1, 0.0, 1.0), s))
        t = np.clip(t, 0.0, 1.0)
        s = np.nan_to_num(s)
        t = np.nan_to_num(t)
    return p1 + s[..., None] * d1, p2 + t[..., None] * d2


def gaps(axes: Floats, one: Floats, two: Floats) -> Floats:
    """The largest gap between two point sets' projections over unit ``axes``
    (n, k, 3): sets ``one`` (n, m1, 3) and ``two`` (n, m2, 3); -inf where not finite.
    The projections (n, m, k) are 3-term dot products (``@``: IEEE products, a NaN
    or an infinity propagating as in any order of the sum)."""
    with np.errstate(all="ignore"):
        t = axes.transpose(0, 2, 1)
        p1, p2 = one @ t, two @ t
        g = np.maximum(p2.min(axis=1) - p1.max(axis=1), p1.min(axis=1) - p2.max(axis=1))
        g = np.where(np.isfinite(g), g, -np.inf)
    out: Floats = g.max(axis=1)
    return out


def _tris(a: Floats, b: Floats, c: Floats) -> Floats:
    return np.stack([a, b, c], axis=1)


def vs_point(a: Floats, b: Floats, c: Floats, p: Floats, r: float, slack: float) -> Status:
    """Triangles against a point grown by r."""
    n = len(a)
    x = closest_on_triangles(p, a, b, c)
    gap_dir = unit(p - x)
    axes = np.stack([gap_dir, unit(cross(b - a, c - a))], axis=1)
    lower = gaps(axes, _tris(a, b, c), np.broadcast_to(p, (n, 3))[:, None, :])
    with np.errstate(all="ignore"):
        upper = np.linalg.norm(p - x, axis=1)
    return _verdict(lower > r + slack, upper < r - slack)


def vs_segment(a: Floats, b: Floats, c: Floats, s0: Floats, d: Floats, r: float,
               slack: float) -> Status:
    """Triangles against the segment s0 + t d grown by r (one segment, or one per
    triangle: s0 and d (n, 3))."""
    n = len(a)
    s0, d = np.broadcast_to(s0, (n, 3)), np.broadcast_to(d, (n, 3))
    s1 = s0 + d
    pairs = [(closest_on_triangles(s0, a, b, c), np.broadcast_to(s0, (n, 3))),
             (closest_on_triangles(s1, a, b, c), np.broadcast_to(s1, (n, 3)))]
    for start, edge in ((a, b - a), (a, c - a), (b, c - b)):
        pairs.append(closest_on_segments(start, edge, np.broadcast_to(s0, (n, 3)),
                                         np.broadcast_to(d, (n, 3))))
    with np.errstate(all="ignore"):
        dists = np.stack([np.linalg.norm(y - x, axis=1) for x, y in pairs], axis=1)
        dists = np.where(np.isfinite(dists), dists, np.inf)
    best = np.argmin(dists, axis=1)
    xs = np.stack([x for x, _ in pairs], axis=1)[np.arange(n), best]
    ys = np.stack([np.broadcast_to(y, (n, 3)) for _, y in pairs], axis=1)[np.arange(n), best]
    dd = np.broadcast_to(d, (n, 3))
    axes = np.stack([unit(ys - xs), unit(cross(b - a, c - a)), unit(cross(b - a, dd)),
                     unit(cross(c - a, dd)), unit(cross(c - b, dd))], axis=1)
    lower = gaps(axes, _tris(a, b, c), np.stack([s0, s1], axis=1))
    pierce = crossings(s0, s1, a, b, c, slack) == 1
    return _verdict(lower > r + slack, (dists[np.arange(n), best] < r - slack) | pierce)


_SIGNS = np.array([[x, y, z] for x in (-1.0, 1.0) for y in (-1.0, 1.0) for z in (-1.0, 1.0)])


def box_corners(cen: Floats, rot: Floats, h: Floats) -> Floats:
    """The 8 corners (8, 3) of the float box c + R·h', |h'| <= h; of boxes (n, 8, 3)
    for cen (n, 3), rot (n, 3, 3), h (n, 3)."""
    if rot.ndim == 2:
        out: Floats = cen + (_SIGNS * h) @ rot.T
        return out
    batch: Floats = cen[:, None, :] + np.einsum("nij,nkj->nki", rot,
                                                _SIGNS[None, :, :] * h[:, None, :])
    return batch


_BOX_EDGES = [(i, j) for i in range(8) for j in range(i + 1, 8)
              if bin(i ^ j).count("1") == 1]  # corners differing in one sign


def _edge_depth(p0: Floats, e: Floats, cen: Floats, rot: Floats, h: Floats) -> Floats:
    """Depth inside the box of the midpoint of the part of each segment p0 + t e
    (n, 3) its slabs clip (in the box frame R^T (x - c); a poor clip only loses depth)."""
    with np.errstate(all="ignore"):
        al = np.einsum("ni,nij->nj", p0 - cen, rot)
        dl = np.einsum("ni,nij->nj", e, rot)
        t1, t2 = (-h - al) / dl, (h - al) / dl
        flat = dl == 0.0
        inside = np.abs(al) <= h
        lo = np.where(flat, np.where(inside, -np.inf, np.inf), np.minimum(t1, t2))
        hi = np.where(flat, np.where(inside, np.inf, -np.inf), np.maximum(t1, t2))
        tlo, thi = np.maximum(lo.max(axis=1), 0.0), np.minimum(hi.min(axis=1), 1.0)
        t = np.where(tlo <= thi, 0.5 * (tlo + thi), 0.5)
        u = al + t[:, None] * dl
        out: Floats = (h - np.abs(u)).min(axis=1)
    return np.where(np.isfinite(out), out, -np.inf)


def vs_box(a: Floats, b: Floats, c: Floats, cen: Floats, rot: Floats, h: Floats,
           slack: float) -> Status:
    """Triangles against a box (r = 0): separating axes, then witnesses (one box, or
    one per triangle: cen, h (n, 3), rot (n, 3, 3))."""
    n = len(a)
    cen, h = np.broadcast_to(cen, (n, 3)), np.broadcast_to(h, (n, 3))
    rot = np.broadcast_to(rot, (n, 3, 3))
    corners = box_corners(cen, rot, h)
    edges = [b - a, c - a, c - b]
    axes = [unit(rot[:, :, k]) for k in range(3)]
    axes.append(unit(cross(edges[0], edges[1])))
    axes += [unit(cross(rot[:, :, k], e)) for k in range(3) for e in edges]
    lower = gaps(np.stack(axes, axis=1), _tris(a, b, c), corners)
    deep = np.zeros(n, dtype=bool)  # the witnesses, where no axis separates (both sound)
    k = np.flatnonzero(~(lower > slack))
    deep[k] = np.max(np.stack([_edge_depth(s[k], e[k], cen[k], rot[k], h[k])
                               for s, e in ((a, edges[0]), (a, edges[1]), (b, edges[2]))]),
                     axis=0) > slack
    k = k[~deep[k]]
    if len(k):  # the twelve box edges against each triangle, in one batch
        i, j = zip(*_BOX_EDGES, strict=True)
        p, q = corners[k][:, list(i)], corners[k][:, list(j)]  # (m, 12, 3)
        ta, tb, tc = (np.broadcast_to(x[k][:, None, :], p.shape).reshape(-1, 3)
                      for x in (a, b, c))
        hit = crossings(p.reshape(-1, 3), q.reshape(-1, 3), ta, tb, tc, slack) == 1
        deep[k] |= hit.reshape(len(k), -1).any(axis=1)
    return _verdict(lower > slack, deep)


def vs_triangles(a1: Floats, b1: Floats, c1: Floats, a2: Floats, b2: Floats, c2: Floats,
                 slack: float) -> Status:
    """Triangle pairs (r = 0): separating axes (both normals, the nine edge cross
    products) for apart, an edge of one properly crossing the other for meets."""
    n1, n2 = cross(b1 - a1, c1 - a1), cross(b2 - a2, c2 - a2)
    e1, e2 = [b1 - a1, c1 - a1, c1 - b1], [b2 - a2, c2 - a2, c2 - b2]
    axes = [unit(n1), unit(n2)] + [unit(cross(u, v)) for u in e1 for v in e2]
    lower = gaps(np.stack(axes, axis=1), _tris(a1, b1, c1), _tris(a2, b2, c2))
    meet = np.zeros(len(a1), dtype=bool)
    for (p, q), (a, b, c) in [(e, (a2, b2, c2)) for e in ((a1, b1), (a1, c1), (b1, c1))] + \
            [(e, (a1, b1, c1)) for e in ((a2, b2), (a2, c2), (b2, c2))]:
        meet |= crossings(p, q, a, b, c, slack) == 1
    return _verdict(lower > slack, meet)


def _verdict(apart: npt.NDArray[np.bool_], meet: npt.NDArray[np.bool_]) -> Status:
    out: Status = np.where(meet, 1, np.where(apart, 0, -1)).astype(np.int8)
    return out


def boxes_apart(lo1: Floats, hi1: Floats, lo2: Floats, hi2: Floats,
                grow: float) -> npt.NDArray[np.bool_]:
    """Axis-aligned boxes (broadcasting (..., 3)) apart along an axis by more than
    ``grow``; False where a bound is NaN."""
    with np.errstate(invalid="ignore"):
        out = np.asarray(((lo2 > hi1 + grow) | (lo1 > hi2 + grow)).any(axis=-1))
    return out


def spheres_apart(a: Floats, b: Floats, c: Floats, core: Floats, near: Floats, r: float,
                  slack: float) -> npt.NDArray[np.bool_]:
    """A cheap first test: triangles whose bounding ball (centroid g, radius the
    farthest corner) is apart from a convex set (its corner points ``core`` (m, 3)) by
    more than r + ``slack``, by the gap along the unit direction from ``near`` (an
    approximate nearest point of the set to each g, (n, 3)) to g: every point of the
    set lies at most max n·x along it, so dist(T, set) >= n·g - max n·x - radius."""
    with np.errstate(all="ignore"):
        g = (a + b + c) / 3.0
        rad = np.maximum(np.maximum(np.linalg.norm(a - g, axis=1),
                                    np.linalg.norm(b - g, axis=1)), np.linalg.norm(c - g, axis=1))
        n = unit(g - near)
        gap = fdot(n, g) - (n @ core.T).max(axis=1) - rad
        out = np.asarray(gap > r + slack)
    return out
