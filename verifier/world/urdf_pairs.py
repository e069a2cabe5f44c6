"""The pair kernels of the ``urdf`` world (docs/spatial.md, "Which sets meet" and
"Deciding exactly"): do two collision cores, grown by their radii, meet?

A core is a point, a segment or a box (:mod:`graspcert.verifier.world.urdf`, "The sets"); here are
its distance tests twice over: exact three-valued kernels on
:mod:`graspcert.verifier.world.urdf_numbers` numbers (Fractions or intervals: 1 meet, 0 apart, None
open in this system), and float64 kernels vectorised over entries, giving bounds that
:class:`graspcert.verifier.world.urdf.SpatialWorld` settles only beyond its margins.

**Distances as convex programs.**  Each core is the affine image of a box of
parameters (a point: none; a segment: t in [0, 1]; a box: x in [-h, h]^3), so the
squared distance of two cores is the minimum of a convex quadratic F over a box of
parameters.  For any feasible parameter x^, F(x^) is an upper bound of the minimum and,
by convexity, F(x^) + min over the parameter box of grad F(x^) . (x - x^) (a sum of
per-coordinate minima at the box's ends: the Frank-Wolfe bound) is a lower bound; both
are exact at the minimiser.  Point-point and point-box are closed forms; point-segment,
segment-segment and segment-box use this with x^ from a direct solver (the clamped foot;
the least of the interior and the four end candidates; the root of the piecewise linear
derivative along the segment).  Box-box (r = 0) is judged by separating axes: the
boxes are disjoint iff one of the 15 axes (three face normals of each, nine cross
products of their edges) strictly separates them; a cross product that is exactly the
zero vector (parallel edges) never separates and is skipped.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from fractions import Fraction
from typing import Any

import numpy as np
import numpy.typing as npt

from graspcert.verifier.lattice import exact
from graspcert.verifier.world.common import Floats
from graspcert.verifier.world.urdf_cylinder import CYLINDER, cylinder_test
from graspcert.verifier.world.urdf_numbers import (
    M3,
    ONE,
    V3,
    ZERO,
    Num,
    add,
    col,
    cross,
    dot,
    eye,
    mid,
    nabs,
    nmax,
    nmin,
    quaternion_turn,
    scale,
    sgn,
    sub,
    tmat_vec,
)

POINT, SEGMENT, BOX = 0, 1, 2

Core = tuple[int, Any, Num]  # (kind, data, radius); data per kind, see exact_test


@dataclass(frozen=True)
class Obstacles:
    """The obstacles' cores, boxes first, then posed boxes, then spheres, then meshes:
    their kinds, radii and half sizes (floats; a mesh's the symmetric box round its
    frame's origin holding it), centres (O, 3) and turns (O, 3, 3) as the floats of the
    exact numbers, and the exact cores (Fractions; a mesh's data is (its shape, its
    centre, its turn's rows), for the mesh kernels to place)."""

    kinds: list[int]
    radii: list[float]
    halves: list[tuple[float, float, float]]
    centres: Floats
    turns: Floats
    exact: list[Core]
    placed: list[tuple[list[Fraction], list[Fraction]]]  # turned ones: centre, half sizes


MESH_KIND = 3  # a mesh obstacle's kind (verifier.world.urdf_mesh.MESH)


def obstacle_cores(boxes: Sequence[tuple[Sequence[float], Sequence[float]]],
                   posed: Sequence[tuple[Sequence[float], Sequence[float], Sequence[float]]],
                   spheres: Sequence[tuple[Sequence[float], float]],
                   meshes: Sequence[tuple[Any, Sequence[float], Sequence[float]]] = (),
                   cylinders: Sequence[tuple[Sequence[float], Sequence[float],
                                             Sequence[float]]] = ()) -> Obstacles:
    """Each obstacle as a core: an axis-aligned box its centre and half sizes with the
    identity; a posed box its position, half its sizes and the exact rotation of its
    quaternion (:func:`quaternion_turn`); a sphere its centre and radius; a mesh (its
    shape, position, quaternion) its shape at that position and turn; a cylinder
    ((radius, length), position, quaternion) its centre, turn and (r, r, length/2), its
    own kind (:mod:`graspcert.verifier.world.urdf_cylinder`)."""
    kinds: list[int] = []
    halves: list[tuple[float, float, float]] = []
    cores: list[Core] = []
    for lo, hi in boxes:
        qlo, qhi = [exact(x) for x in lo], [exact(x) for x in hi]
        cores.append((BOX, ([(a + b) / 2 for a, b in zip(qlo, qhi, strict=True)], eye(),
                            [(b - a) / 2 for a, b in zip(qlo, qhi, strict=True)]), ZERO))
    for size, at, quat in posed:
        w, x, y, z = (exact(v) for v in quat)
        cores.append((BOX, ([exact(v) for v in at], quaternion_turn(w, x, y, z),
                            [exact(v) / 2 for v in size]), ZERO))
    for c, rs in spheres:
        cores.append((POINT, [exact(x) for x in c], exact(rs)))
    for shape, at, quat in meshes:
        w, x, y, z = (exact(v) for v in quat)
        cores.append((MESH_KIND, (shape, [exact(v) for v in at], quaternion_turn(w, x, y, z)),
                      ZERO))
    for (radius, length), at, quat in cylinders:
        w, x, y, z = (exact(v) for v in quat)
        rq = exact(radius)
        cores.append((CYLINDER, ([exact(v) for v in at], quaternion_turn(w, x, y, z),
                                 [rq, rq, exact(length) / 2]), ZERO))
    radii = ([0.0] * (len(boxes) + len(posed)) + [float(rs) for _, rs in spheres]
             + [0.0] * (len(meshes) + len(cylinders)))
    placed = [(c[0], c[2]) for k, c, _ in cores[len(boxes):] if k in (BOX, CYLINDER)]
    placed += [([exact(v) for v in at], m.half) for m, at, _ in meshes]
    centres: list[list[float]] = []
    turns: list[list[list[float]]] = []
    for kind, data, _ in cores:
        kinds.append(kind)
        if kind in (BOX, CYLINDER):
            centre, rows, half = data
            halves.append((float(half[0]), float(half[1]), float(half[2])))
        elif kind == MESH_KIND:
            _, centre, rows = data
            h = data[0].half
            halves.append((float(h[0]), float(h[1]), float(h[2])))
        else:
            centre, rows = data, eye()
            halves.append((0.0, 0.0, 0.0))
        turns.append([[float(v) for v in row] for row in rows])
        centres.append([float(v) for v in centre])
    return Obstacles(kinds, radii, halves,
                     np.array(centres, dtype=np.float64).reshape(-1, 3),
                     np.array(turns, dtype=np.float64).reshape(-1, 3, 3), cores, placed)


# =============================================================== exact kernels


def _clamp01(t: Fraction) -> Fraction:
    return min(max(t, ZERO), ONE)


def _clampv(u: Num, h: Num) -> Num:
    """clamp(u, -h, h)."""
    return nmin(nmax(u, -h), h)


def _fw(value: Num, grads: Sequence[Num], at: Sequence[Fraction],
        bounds: Sequence[tuple[Fraction, Fraction]]) -> tuple[Num, Num]:
    """(lower, upper) bounds of a convex function's minimum over a box of parameters
    from its value and gradient at a feasible point (module docstring)."""
    lo = value
    for g, x, (a, b) in zip(grads, at, bounds, strict=True):
        lo = lo + nmin(g * (a - x), g * (b - x))
    return lo, value


Q3 = Sequence[Fraction]


def _qdot(a: Q3, b: Q3) -> Fraction:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def _qsub(a: Q3, b: Q3) -> list[Fraction]:
    return [a[0] - b[0], a[1] - b[1], a[2] - b[2]]


def _qadd(a: Q3, b: Q3) -> list[Fraction]:
    return [a[0] + b[0], a[1] + b[1], a[2] + b[2]]


def _qscale(k: Fraction, a: Q3) -> list[Fraction]:
    return [k * a[0], k * a[1], k * a[2]]


def ps_solve(p: Q3, a: Q3, d: Q3) -> Fraction:
    dd = _qdot(d, d)
    return _clamp01(_qdot(_qsub(p, a), d) / dd) if dd else ZERO


def e_ps(p: V3, a: V3, d: V3) -> tuple[Num, Num]:
    """Point p to segment a + t d: squared distance bounds."""
    t = ps_solve([mid(x) for x in p], [mid(x) for x in a], [mid(x) for x in d])
    v = sub(add(a, scale(t, d)), p)
    return _fw(dot(v, v), [2 * dot(d, v)], [t], [(ZERO, ONE)])


def _ss_value(a1: Q3, d1: Q3, a2: Q3, d2: Q3, s: Fraction, t: Fraction) -> Fraction:
    v = _qsub(_qadd(a1, _qscale(s, d1)), _qadd(a2, _qscale(t, d2)))
    return _qdot(v, v)


def ss_solve(a1: Q3, d1: Q3, a2: Q3, d2: Q3) -> tuple[Fraction, Fraction]:
    """The exact minimiser (s, t) of |a1 + s d1 - a2 - t d2|^2 over [0, 1]^2: the least
    of the interior stationary point (when valid) and the four edge candidates (a
    minimiser on the square's boundary is a point-segment foot)."""
    cands: list[tuple[Fraction, Fraction]] = [
        (ZERO, ps_solve(a1, a2, d2)), (ONE, ps_solve(_qadd(a1, d1), a2, d2)),
        (ps_solve(a2, a1, d1), ZERO), (ps_solve(_qadd(a2, d2), a1, d1), ONE),
    ]
    r = _qsub(a1, a2)
    aa, ee, bb = _qdot(d1, d1), _qdot(d2, d2), _qdot(d1, d2)
    cc, ff = _qdot(d1, r), _qdot(d2, r)
    den = aa * ee - bb * bb
    if den:
        s = (bb * ff - cc * ee) / den
        t = (aa * ff - bb * cc) / den
        if 0 <= s <= 1 and 0 <= t <= 1:
            cands.append((s, t))
    return min(cands, key=lambda st: _ss_value(a1, d1, a2, d2, *st))


def e_ss(a1: V3, d1: V3, a2: V3, d2: V3) -> tuple[Num, Num]:
    s, t = ss_solve(*([mid(x) for x in v] for v in (a1, d1, a2, d2)))
    v = sub(add(a1, scale(s, d1)), add(a2, scale(t, d2)))
    return _fw(dot(v, v), [2 * dot(d1, v), -2 * dot(d2, v)], [s, t],
               [(ZERO, ONE), (ZERO, ONE)])


def e_pb(p: V3, c: V3, r: M3, h: V3) -> tuple[Num, Num]:
    """Point to box: the squared distance in the box's frame, a closed form."""
    x = tmat_vec(r, sub(p, c))
    e = [x[k] - _clampv(x[k], h[k]) for k in range(3)]
    f = dot(e, e)
    return f, f


def _sb_slope(a: Sequence[Fraction], d: Sequence[Fraction], h: Sequence[Fraction],
              t: Fraction) -> Fraction:
    out = ZERO
    for k in range(3):
        u = a[k] + t * d[k]
        out += 2 * (u - min(max(u, -h[k]), h[k])) * d[k]
    return out


def _sb_solve(a: Sequence[Fraction], d: Sequence[Fraction], h: Sequence[Fraction]) -> Fraction:
    """The exact minimiser over [0, 1] of the squared distance from a + t d to the box
    [-h, h]: the root of its derivative, which is nondecreasing and linear between the
    breakpoints a_k + t d_k = +-h_k."""
    ts = {ZERO, ONE}
    for k in range(3):
        if d[k]:
            for e in (-h[k], h[k]):
                t = (e - a[k]) / d[k]
                if 0 < t < 1:
                    ts.add(t)
    order = sorted(ts)
    slopes = [_sb_slope(a, d, h, t) for t in order]
    if slopes[0] >= 0:
        return ZERO
    for i in range(1, len(order)):
        if slopes[i] >= 0:
            t0, t1, f0, f1 = order[i - 1], order[i], slopes[i - 1], slopes[i]
            return t0 - f0 * (t1 - t0) / (f1 - f0)
    return ONE


def e_sb(a: V3, d: V3, c: V3, r: M3, h: V3) -> tuple[Num, Num]:
    """Segment a + t d to box: in the box's frame, the Frank-Wolfe bounds at the
    solver's t."""
    al = tmat_vec(r, sub(a, c))
    dl = tmat_vec(r, d)
    t = _sb_solve([mid(x) for x in al], [mid(x) for x in dl], [mid(x) for x in h])
    u = add(al, scale(t, dl))
    e = [u[k] - _clampv(u[k], h[k]) for k in range(3)]
    return _fw(dot(e, e), [2 * dot(e, dl)], [t], [(ZERO, ONE)])


def _zero(v: Sequence[Num]) -> bool:
    return all(sgn(x) == 0 for x in v)


def e_bb(c1: V3, r1: M3, h1: V3, c2: V3, r2: M3, h2: V3) -> int | None:
    """Box-box by separating axes: 0 apart, 1 meet, None open."""
    e1 = [col(r1, k) for k in range(3)]
    e2 = [col(r2, k) for k in range(3)]
    dc = sub(c2, c1)
    axes = e1 + e2 + [cross(a, b) for a in e1 for b in e2]
    unknown = False
    for ax in axes:
        if _zero(ax):
            continue  # parallel edges: never a separating axis
        sep = nabs(dot(ax, dc))
        for k in range(3):
            sep = sep - h1[k] * nabs(dot(ax, e1[k])) - h2[k] * nabs(dot(ax, e2[k]))
        s = sgn(sep)
        if s == 1:
            return 0
        if s is None:
            unknown = True
    return None if unknown else 1


def exact_test(a: Core, b: Core) -> int | None:
    """Do two cores grown by their radii meet: 1, 0, or None (open in this system)."""
    if a[0] > b[0]:
        a, b = b, a
    ka, da, ra = a
    kb, db, rb = b
    if kb == CYLINDER:
        return cylinder_test(ka, da, ra, db)
    if (ka, kb) == (BOX, BOX):
        return e_bb(*da, *db)
    if (ka, kb) == (POINT, POINT):
        v = sub(da, db)
        lo = hi = dot(v, v)
    elif (ka, kb) == (POINT, SEGMENT):
        lo, hi = e_ps(da, *db)
    elif (ka, kb) == (POINT, BOX):
        lo, hi = e_pb(da, *db)
    elif (ka, kb) == (SEGMENT, SEGMENT):
        lo, hi = e_ss(*da, *db)
    else:
        lo, hi = e_sb(*da, *db)
    r2 = (ra + rb) * (ra + rb)
    s = sgn(hi - r2)
    if s is not None and s <= 0:
        return 1
    if sgn(lo - r2) == 1:
        return 0
    return None


# =============================================================== float kernels
# Each takes per-entry arrays (E, 3), (E, 3, 3) and returns (lower, upper) bounds of the
# squared distance of the FLOAT cores (box-box: a verdict directly).  They use only
# sums, products and quotients of magnitudes bounded by the scale, whose rounding
# verifier.world.urdf's ROUNDING * scale^2 bounds; no step divides by a quantity that may
# vanish without a guard.


def fdot(a: Floats, b: Floats) -> Floats:
    """a·b over the last axis (of 3), summed left to right as numpy sums it."""
    out: Floats = a[..., 0] * b[..., 0] + a[..., 1] * b[..., 1] + a[..., 2] * b[..., 2]
    return out


def f_ps(p: Floats, a: Floats, d: Floats) -> tuple[Floats, Floats]:
    dd = fdot(d, d)
    t = np.clip(fdot(p - a, d) / np.where(dd > 0, dd, 1.0), 0.0, 1.0)
    v = a + t[:, None] * d - p
    f = fdot(v, v)
    g = 2.0 * fdot(d, v)
    return f + np.minimum(-g * t, g * (1.0 - t)), f


def f_ss(a1: Floats, d1: Floats, a2: Floats, d2: Floats) -> tuple[Floats, Floats]:
    """The clamped closest points of two segments (interior point, else the best end
    candidate), then the Frank-Wolfe bounds there."""
    r = a1 - a2
    aa, ee, bb = fdot(d1, d1), fdot(d2, d2), fdot(d1, d2)
    cc, ff = fdot(d1, r), fdot(d2, r)
    den = aa * ee - bb * bb
    ok = den > 1e-12 * aa * ee
    safe = np.where(ok, den, 1.0)
    s = np.clip((bb * ff - cc * ee) / safe, 0.0, 1.0)
    s = np.where(ok, s, 0.0)
    t = (bb * s + ff) / np.where(ee > 0, ee, 1.0)
    low, high = t < 0.0, t > 1.0
    aa1 = np.where(aa > 0, aa, 1.0)
    s = np.where(low, np.clip(-cc / aa1, 0.0, 1.0), np.where(high, np.clip((bb - cc) / aa1,
                                                                          0.0, 1.0), s))
    t = np.clip(t, 0.0, 1.0)
    v = r + s[:, None] * d1 - t[:, None] * d2
    f = fdot(v, v)
    gs, gt = 2.0 * fdot(d1, v), -2.0 * fdot(d2, v)
    lo = f + np.minimum(-gs * s, gs * (1.0 - s)) + np.minimum(-gt * t, gt * (1.0 - t))
    return lo, f


def _tmul(r: Floats, v: Floats) -> Floats:
    """r^T v per entry: r (E, 3, 3), v (E, 3)."""
    out: Floats = (v[:, None, :] @ r)[:, 0, :]
    return out


def _local(p: Floats, c: Floats, r: Floats) -> Floats:
    """r^T (p - c) per entry."""
    return _tmul(r, p - c)


def f_pb(p: Floats, c: Floats, r: Floats, h: Floats) -> tuple[Floats, Floats]:
    x = _local(p, c, r)
    e = x - np.clip(x, -h, h)
    f = fdot(e, e)
    return f, f


def _f_sb_at(al: Floats, dl: Floats, h: Floats, t: Floats) -> tuple[Floats, Floats]:
    """Squared distance to [-h, h] of al + t dl, and its derivative in t."""
    u = al + t[..., None] * dl
    e = u - np.clip(u, -h, h)
    return fdot(e, e), 2.0 * fdot(e, dl)


def f_sb(a: Floats, d: Floats, c: Floats, r: Floats, h: Floats) -> tuple[Floats, Floats]:
    al = _local(a, c, r)
    dl = _tmul(r, d)
    with np.errstate(divide="ignore", invalid="ignore"):
        br = np.concatenate([(-h - al) / dl, (h - al) / dl], axis=1)
    br = np.where(np.isfinite(br), np.clip(br, 0.0, 1.0), 0.0)
    ts = np.sort(np.concatenate([np.zeros((len(a), 1)), np.ones((len(a), 1)), br], axis=1),
                 axis=1)
    _, slopes = _f_sb_at(al[:, None, :], dl[:, None, :], h[:, None, :], ts)
    nonneg = slopes >= 0.0
    k = np.where(nonneg.any(axis=1), np.argmax(nonneg, axis=1), ts.shape[1])
    idx = np.arange(len(a))
    k1 = np.clip(k, 1, ts.shape[1] - 1)
    t0, t1 = ts[idx, k1 - 1], ts[idx, k1]
    f0, f1 = slopes[idx, k1 - 1], slopes[idx, k1]
    dif = f1 - f0
    inter = t0 - f0 * (t1 - t0) / np.where(dif > 0, dif, 1.0)
    t = np.where(k == 0, 0.0, np.where(k >= ts.shape[1], 1.0, np.clip(inter, 0.0, 1.0)))
    f, g = _f_sb_at(al, dl, h, t)
    return f + np.minimum(-g * t, g * (1.0 - t)), f



def _edge_starts() -> list[tuple[int, Floats]]:
    """The 12 edges of a box: the axis each runs along, and the signs of its start
    corner (-1 on that axis, +-1 on the two others)."""
    out = []
    for k in range(3):
        others = [i for i in range(3) if i != k]
        for a in (-1.0, 1.0):
            for b in (-1.0, 1.0):
                sg = np.full(3, -1.0)
                sg[others[0]], sg[others[1]] = a, b
                out.append((k, sg))
    return out


_EDGES = _edge_starts()


def _edges(c: Floats, r: Floats, h: Floats) -> tuple[Floats, Floats]:
    """The 12 edges of boxes (E, ...): starts (E, 12, 3), vectors (E, 12, 3)."""
    starts = []
    vecs = []
    for k, sg in _EDGES:
        starts.append(c + (r @ (sg[None, :] * h)[:, :, None])[:, :, 0])
        vecs.append(2.0 * h[:, k:k + 1] * r[:, :, k])
    return np.stack(starts, axis=1), np.stack(vecs, axis=1)


def _depth(a: Floats, d: Floats, c: Floats, r: Floats, h: Floats) -> Floats:
    """The depth inside box (c, r, h) of a point of each segment a + t d (E, m, 3):
    the midpoint of the part of its line the box's slabs clip (a witness; its depth is
    evaluated directly, so a poor clip only loses depth)."""
    al = (a - c[:, None, :]) @ r
    dl = d @ r
    hh = h[:, None, :]
    with np.errstate(divide="ignore", invalid="ignore"):
        t1, t2 = (-hh - al) / dl, (hh - al) / dl
    flat = dl == 0.0
    inside = np.abs(al) <= hh
    lo = np.where(flat, np.where(inside, -np.inf, np.inf), np.minimum(t1, t2))
    hi = np.where(flat, np.where(inside, np.inf, -np.inf), np.maximum(t1, t2))
    tlo = np.maximum(np.maximum(np.maximum(lo[..., 0], lo[..., 1]), lo[..., 2]), 0.0)
    thi = np.minimum(np.minimum(np.minimum(hi[..., 0], hi[..., 1]), hi[..., 2]), 1.0)
    with np.errstate(invalid="ignore"):
        t = np.where(tlo <= thi, 0.5 * (tlo + thi), 0.5)
    g = hh - np.abs(al + t[..., None] * dl)
    out: Floats = np.minimum(np.minimum(g[..., 0], g[..., 1]), g[..., 2])  # as .min(axis=2)
    return out


def _axis_gaps(axes: Floats, dc: Floats, r1: Floats, h1: Floats, r2: Floats,
               h2: Floats) -> Floats:
    """The gaps (E, K) between boxes (rotations r (E, 3, 3), half sides h (E, 3), centres
    dc (E, 3) apart) along ``axes`` (E, K, 3), normalised: |n·dc| - sum_j |n·r1_j| h1_j
    - the same for box 2, coordinate by coordinate (the 3-term sums written out, in
    order); -inf where not finite."""
    with np.errstate(divide="ignore", invalid="ignore"):
        n0, n1, n2 = axes[..., 0], axes[..., 1], axes[..., 2]
        size = np.sqrt(n0 * n0 + n1 * n1 + n2 * n2)
        n0, n1, n2 = n0 / size, n1 / size, n2 / size
        gap = np.abs(n0 * dc[:, 0:1] + n1 * dc[:, 1:2] + n2 * dc[:, 2:3])
        for r, h in ((r1, h1), (r2, h2)):
            rad = np.zeros_like(gap)
            for j in range(3):
                rad = rad + np.abs(n0 * r[:, 0, j:j + 1] + n1 * r[:, 1, j:j + 1]
                                   + n2 * r[:, 2, j:j + 1]) * h[:, j:j + 1]
            gap = gap - rad
        out: Floats = np.where(np.isfinite(gap), gap, -np.inf)
    return out


def f_bb(c1: Floats, r1: Floats, h1: Floats, c2: Floats, r2: Floats, h2: Floats,
          slack: float) -> npt.NDArray[np.int8]:
    """Box-box: apart when some axis (normalised) separates the float boxes by more
    than ``slack``, meeting when a point of an edge of one lies deeper than ``slack``
    inside the other; else open (-1).  The boxes' face normals are tried first, the
    nine edge cross products only where those do not separate (any axis is sound)."""
    e1 = np.transpose(r1, (0, 2, 1))  # rows: edge directions
    e2 = np.transpose(r2, (0, 2, 1))
    dc = c2 - c1
    gap = _axis_gaps(np.concatenate([e1, e2], axis=1), dc, r1, h1, r2, h2)
    out = np.where(gap.max(axis=1) > slack, 0, -1).astype(np.int8)
    todo = np.flatnonzero(out == -1)
    if len(todo):
        cr = np.cross(e1[todo][:, :, None, :], e2[todo][:, None, :, :]).reshape(-1, 9, 3)
        gap = _axis_gaps(cr, dc[todo], r1[todo], h1[todo], r2[todo], h2[todo])
        out[todo[gap.max(axis=1) > slack]] = 0
    todo = np.flatnonzero(out == -1)
    if len(todo):
        a1, b1, a2, b2 = c1[todo], r1[todo], c2[todo], r2[todo]
        s1, v1 = _edges(a1, b1, h1[todo])
        s2, v2 = _edges(a2, b2, h2[todo])
        deep = np.maximum(_depth(s1, v1, a2, b2, h2[todo]).max(axis=1),
                          _depth(s2, v2, a1, b1, h1[todo]).max(axis=1))
        out[todo[deep > slack]] = 1
    return out


def f_cylinder(ka: int, arm: tuple[Floats, ...], cen: Floats, rot: Floats, half: Floats,
               grow: Floats, big: float, slack1: float, slack2: float
               ) -> npt.NDArray[np.int8]:
    """The float pass against cylinder obstacles (centres, turns, half sizes (r, r, h)),
    by sets whose answers carry over: an arm core (kind ``ka``, gathered; grown by
    ``grow``) apart from the cylinder's box (half sizes (r, r, h)) or from its capsule
    (the axis segment grown by r) is apart from it, both holding it; one meeting the box
    of half sizes (0.7 r, 0.7 r, h), inside it (0.7 < 1/√2), meets it.  Those are a box
    and a segment at the cylinder's pose, whose float error fact 9 of
    verifier.world.urdf_bound bounds (the half sizes (r, r, h) hold both), judged by the
    kernels above with the margins of every pair.  1 meets, 0 apart, -1 open; a mesh
    arm core stays open."""
    out = np.full(len(cen), -1, dtype=np.int8)
    if ka not in (POINT, SEGMENT, BOX):
        return out
    r = half[:, 0]
    z = rot[:, :, 2] * half[:, 2:3]
    cap_a, cap_d = cen - z, 2.0 * z
    inner = np.stack([0.7 * r, 0.7 * r, half[:, 2]], axis=1)
    if ka == BOX:
        bc, br, bh = arm[0], arm[1], arm[2]
        apart = f_bb(bc, br, bh, cen, rot, half, slack1) == 0
        meet = f_bb(bc, br, bh, cen, rot, inner, slack1) == 1
        lo = f_sb(cap_a, cap_d, bc, br, bh)[0]
    else:
        p, d = arm[0], (arm[1] if ka == SEGMENT else arm[0])

        def to_box(h: Floats) -> tuple[Floats, Floats]:
            return f_pb(p, cen, rot, h) if ka == POINT else f_sb(p, d, cen, rot, h)

        apart = to_box(half)[0] > (grow + big) ** 2 + slack2
        inner_r = grow - big
        meet = (inner_r > 0) & (to_box(inner)[1] <= inner_r * inner_r - slack2)
        lo = (f_ps(p, cap_a, cap_d) if ka == POINT else f_ss(p, d, cap_a, cap_d))[0]
    apart |= lo > (grow + r + big) ** 2 + slack2
    out[apart] = 0
    out[meet & ~apart] = 1
    return out
