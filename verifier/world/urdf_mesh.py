"""Mesh primitives of the ``urdf`` world (docs/spatial.md, "Meshes: which set a mesh
stands for"): does a closed mesh meet a core (a point, segment or box grown by r), or
another mesh?

**The set.**  A mesh M stands for its solid S(M): its triangles and the points off
them from which a ray in general position crosses them an odd number of times.  M
meets a core C iff some triangle T has dist(T, C) <= r, or C's reference point (a
point's centre, a segment's first end, a box's centre) lies in S(M); two meshes meet
iff two of their triangles meet, or a shell's reference vertex of one lies in the
other's solid.  A triangle of exactly zero area (known when the mesh is read) is the
segment between its two extreme corners: it is judged as that segment, and left out
of every parity count (a ray in general position misses it).

**Parity, certified.**  The point p is tested along fixed directions d (DIRECTIONS,
none of them special for axis-aligned shapes): the segment from p to q = p + L d with
L |d| - |p - o| above the mesh's reach about its frame origin o, so that the ray
beyond q meets nothing.  A triangle is *crossed* when the segment meets its open
interior transversally, *missed* when the segment misses the closed triangle; both
are decided by the signs of five 3x3 determinants
(:func:`graspcert.verifier.world.urdf_mesh_float.crossings`).  When every non-flat
triangle is crossed or missed, the ray passes through no edge, vertex or plane of a
triangle at a crossing, so it is in general position and the count's parity is p's
membership (p on no non-flat triangle: every certificate needs p off its plane or
outside it).  A triangle that is neither, in the number system at hand, makes the
direction fail; the next is tried.  All decisions of one direction are about the same
exact ray, whatever L each stage chose, so float, interval and exact decisions mix.

**The three stages** (as for the other primitives, :mod:`graspcert.verifier.world.urdf`):

1. float64 (:func:`float_plan`): per triangle (or pair of triangles, after their
   axis-aligned boxes are compared) a verdict beyond ``slack``, and the parity of the
   reference points where every crossing is certified; what is left is a
   :class:`Plan`: the triangles still open, the rays not yet certified.  The world's
   float pass asks only for the verdict, of a mesh and a core at many rows at once
   (:func:`batch_status`: the core moved into the mesh's frame once per row, where
   the triangles apart from it are dropped by the boxes of
   :mod:`graspcert.verifier.world.urdf_mesh_local`, whose docstring proves that
   step; the triangles left placed in the base frame and given the same
   certificates, vectorised over rows and triangles, a corner inside the core
   first); the plan itself is formed again, for one row (a cheap test of each
   triangle's bounding ball first), when the exact path needs it;
2. and 3. (:func:`exact_decide`): the plan's open triangles and uncertified
   crossings only, in the world's system (intervals, then Fractions when the mesh
   frames' numbers are rational), by the three-valued kernels of
   :mod:`graspcert.verifier.world.urdf_mesh_exact`.  A triangle the float pass settled
   is settled for every system (its certificate is about the exact sets).

**Why the float pass is sound.**  A mesh vertex v (exact, in its frame) is placed in
the base frame as c~ + R~·v~, v~ the float of v: a point c + R·h' of the kind
:mod:`graspcert.verifier.world.urdf_bound` bounds for boxes, with h' = v and |h'| at most
the mesh's ``reach`` (there, the mesh's symmetric box's half sides summed, a length
the bound counts as a core's half vector, and v~ within u·|v| of v as any
float of a decimal).  So every float vertex lies within E of the exact one, and so
does every point of a float triangle (the same convex combination of its corners),
every float core point (a sphere's centre, a point of a segment, a box point) and
every float box corner; :func:`batch_status` forms the kept triangles' corners the
same way (c~ + R~·v~, a 3-term dot product per coordinate), so this holds for them.
A corner of a float triangle deeper than ``slack`` in the float box, or closer than
r - ``slack`` to the float core's point nearest it (clamped: a float core point up to
a few ulps of S), is a point of both exact sets up to E: they meet.  A reference point
certified outside the mesh's box in the mesh's frame
(:func:`graspcert.verifier.world.urdf_mesh_local.outside`, with 2·``slack``) is
outside the solid, which lies in the hull of the vertices.  Extreme magnitudes: the
float pass runs only where the world's bound is usable (S <= 2^200, E <= 2^-20 S:
:mod:`graspcert.verifier.world.urdf_bound`); a row whose numbers are not finite, or
whose core lies farther than 3 S from the mesh's origin, is not pruned (NaN compares
as "not apart") and gets the certificates on every triangle, which decide nothing
there but what their margins allow.  The caller's ``slack`` is 4 (E + 1e-9 S) + ROUNDING·S:
more than twice E plus the rounding of the kernels' few operations on numbers below
a few S.  Hence: a gap along a unit direction between the float sets, beyond r +
slack, is a gap beyond r between the exact sets; two float points closer than r -
slack have exact counterparts closer than r; a box depth beyond slack holds the
exact point (the 8ρ*S of E covers the float rotation's departure from orthonormal);
and a 3x3 determinant of vectors within slack of the exact ones and below L in
length is within :func:`graspcert.verifier.world.urdf_mesh_float.det_error` of the
exact determinant, so its sign beyond that is the exact sign.  For the rays, q~ is
p~ + L d with L = 1.5 (|p~ - o~| + reach) + 8 slack, so L |d| - |p - o| exceeds the
exact reach about the exact origin by more than the errors.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Any

import numpy as np

from graspcert.verifier.world.common import Floats, IntRows
from graspcert.verifier.world.urdf_cylinder import polytope_test, to_frame
from graspcert.verifier.world.urdf_mesh_exact import (
    ExactMesh,
    Verdict,
    crossing,
    tri_vs_core,
    tri_vs_tri,
)
from graspcert.verifier.world.urdf_mesh_float import (
    Status,
    box_corners,
    boxes_apart,
    crossings,
    fdot,
    spheres_apart,
    unit,
    vs_box,
    vs_point,
    vs_segment,
    vs_triangles,
)
from graspcert.verifier.world.urdf_mesh_local import (
    MeshIndex,
    balls_apart,
    core_local,
    near_triangles,
    outside,
)
from graspcert.verifier.world.urdf_mesh_read import MeshShape, float_above
from graspcert.verifier.world.urdf_numbers import (
    V3,
    add,
    nabs,
    scale,
    sub,
    upper,
)
from graspcert.verifier.world.urdf_pairs import (
    BOX,
    POINT,
    SEGMENT,
    Core,
)

MESH = 3
DIRECTIONS = tuple(tuple(float(x) for x in unit(np.array(v, dtype=np.float64)))
                   for v in ((0.5773, 0.3183, 0.7519), (-0.3162, 0.8660, 0.3867),
                             (0.7071, -0.5403, 0.4565), (-0.2718, -0.6931, 0.6673),
                             (0.1411, 0.9093, -0.3907), (0.8415, 0.1592, -0.5163)))


# =============================================================== float, one row


@dataclass(frozen=True)
class FloatMesh:
    """A mesh placed by a float frame: its vertices and triangle corners in the base
    frame, their boxes, and its origin and reach (an upper bound of |v|)."""

    shape: MeshShape
    origin: Floats
    reach: float
    a: Floats
    b: Floats
    c: Floats
    lo: Floats  # (T, 3) each triangle's box
    hi: Floats
    world: Floats  # (V, 3)


def place(shape: MeshShape, rot: Floats, pos: Floats) -> FloatMesh:
    w = pos + shape.floats @ rot.T
    t = shape.triangles
    a, b, c = w[t[:, 0]], w[t[:, 1]], w[t[:, 2]]
    with np.errstate(invalid="ignore"):
        lo, hi = np.minimum(np.minimum(a, b), c), np.maximum(np.maximum(a, b), c)
    return FloatMesh(shape, pos, float_above(shape.reach), a, b, c, lo, hi, w)


FloatCore = tuple[int, tuple[Floats, ...], float]  # (kind, (p,) | (a, d) | (c, R, h), r)


def _points(core: FloatCore) -> Floats:
    kind, data, _ = core
    if kind == POINT:
        return data[0][None, :]
    if kind == SEGMENT:
        return np.stack([data[0], data[0] + data[1]])
    return box_corners(*data)


@dataclass
class Ray:
    """A membership test not certified yet: the point (-1: the core's reference point;
    else a vertex of the other mesh) in the solid of the pair's mesh ``into`` (0 or 1),
    along DIRECTIONS[start], with the parity of the certified crossings and the
    triangles ``todo`` left; ``again`` gives (parity, todo) for another direction from
    the float pass (None: every non-flat triangle is left)."""

    into: int
    point: int
    start: int
    parity: int
    todo: IntRows
    again: Callable[[int], tuple[int, IntRows]] | None = None


@dataclass
class Plan:
    """The float pass's answer for one pair at one row: ``status`` 1, 0 or -1; when
    -1, the open triangles (mesh-core: indices; mesh-mesh: (k, 2) index pairs) and the
    rays left."""

    status: int
    tris: IntRows = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    rays: list[Ray] = field(default_factory=list)


def _parity(p: Floats, fm: FloatMesh, k: int, slack: float) -> tuple[int, IntRows]:
    """Along DIRECTIONS[k]: the parity of the certified crossings, and the triangles
    not certified (flat ones are never counted)."""
    d = np.array(DIRECTIONS[k])
    with np.errstate(all="ignore"):
        length = 1.5 * (float(np.linalg.norm(p - fm.origin)) + fm.reach) + 8 * slack
        q = p + length * d
        near = ~fm.shape.flat & ~boxes_apart(fm.lo, fm.hi, np.minimum(p, q),
                                             np.maximum(p, q), slack)
    idx = np.flatnonzero(near)
    got = crossings(p, q, fm.a[idx], fm.b[idx], fm.c[idx], slack)
    if not np.isfinite(length):
        return 0, np.flatnonzero(~fm.shape.flat)
    return int((got == 1).sum() % 2), idx[got == -1]


def _member(p: Floats, fm: FloatMesh, slack: float, into: int,
            point: int) -> int | Ray:
    """1: p certified in the solid, 0: certified outside, else the best Ray."""
    with np.errstate(invalid="ignore"):
        lo, hi = fm.world.min(axis=0), fm.world.max(axis=0)
    if bool(boxes_apart(lo, hi, p, p, slack)):
        return 0
    best: Ray | None = None
    for k in range(len(DIRECTIONS)):
        par, todo = _parity(p, fm, k, slack)
        if len(todo) == 0:
            return par
        if best is None or len(todo) < len(best.todo):
            best = Ray(into, point, k, par, todo)
    assert best is not None
    best.again = lambda j: _parity(p, fm, j, slack)
    return best


def _settle(tris: IntRows, status: Any, members: list[int | Ray]) -> Plan:
    if (status == 1).any() or any(m == 1 for m in members if not isinstance(m, Ray)):
        return Plan(1)
    rays = [m for m in members if isinstance(m, Ray)]
    left = tris[status == -1]
    if len(left) == 0 and not rays:
        return Plan(0)
    return Plan(-1, left, rays)


def _nearest(kind: int, data: tuple[Floats, ...], g: Floats) -> Floats:
    """An approximate nearest point of a core to each point g (n, 3)."""
    with np.errstate(all="ignore"):
        if kind == POINT:
            return np.broadcast_to(data[0], g.shape)
        if kind == SEGMENT:
            a, d = data[0], data[1]
            t = np.clip(((g - a) @ d) / max(float(d @ d), 1e-300), 0.0, 1.0)
            out: Floats = a + t[:, None] * d
            return out
        cen, rot, h = data
        local = np.clip((g - cen) @ rot, -h, h)
        box: Floats = cen + local @ rot.T
        return box


def float_plan(m: FloatMesh, other: FloatMesh | FloatCore, slack: float) -> Plan:
    """Step 1 for a mesh against a core or a mesh (module docstring)."""
    if isinstance(other, FloatMesh):
        return _float_meshes(m, other, slack)
    kind, data, r = other
    pts = _points(other)
    with np.errstate(invalid="ignore"):
        lo, hi = pts.min(axis=0), pts.max(axis=0)
    near = ~boxes_apart(m.lo, m.hi, lo, hi, r + slack)
    idx = np.flatnonzero(near)
    if len(idx):  # then the triangles' bounding balls, far from the core
        g = (m.a[idx] + m.b[idx] + m.c[idx]) / 3.0
        idx = idx[~spheres_apart(m.a[idx], m.b[idx], m.c[idx], pts,
                                 _nearest(kind, data, g), r, slack)]
    status = np.full(len(idx), -1, dtype=np.int8)
    ok = ~m.shape.flat[idx]
    a, b, c = m.a[idx[ok]], m.b[idx[ok]], m.c[idx[ok]]
    if len(a):
        if kind == POINT:
            status[ok] = vs_point(a, b, c, data[0], r, slack)
        elif kind == SEGMENT:
            status[ok] = vs_segment(a, b, c, data[0], data[1], r, slack)
        else:
            status[ok] = vs_box(a, b, c, data[0], data[1], data[2], slack)
    if (status == 1).any():
        return Plan(1)
    return _settle(idx, status, [_member(data[0], m, slack, 0, -1)])


BATCH = 20000  # row-triangle entries per vectorised call of the kernels


def batch_status(shape: MeshShape, rot: Floats, pos: Floats, kind: int,
                 data: tuple[Floats, ...], r: float, slack: float, scale: float,
                 index: MeshIndex | None = None) -> Status:
    """Step 1's verdict (1, 0, -1) for one mesh against one core at many rows at once:
    the mesh placed by ``rot`` (E, 3, 3), ``pos`` (E, 3), the core's data per row
    ((E, 3) arrays; a box's (E, 3, 3) rotation), ``scale`` the world's S, ``index``
    the mesh's boxes (built when not given).  Rows whose balls are apart go first;
    then the core is moved into the mesh's frame, where the triangles and the
    reference point apart from it are dropped
    (:mod:`graspcert.verifier.world.urdf_mesh_local`); the rest are placed in the base
    frame and get, after the boxes of :func:`float_plan`, a corner inside the core as
    a witness, then the certificates of :func:`float_plan` (deepest first, a row that
    meets left), vectorised over rows and triangles; the reference point's ray is cast
    row by row, and only where the mesh's box in its frame does not rule it out."""
    ix = MeshIndex.of(shape) if index is None else index
    grow = r + 2 * slack
    sub = np.flatnonzero(~balls_apart(ix, kind, data, rot, pos, grow))
    rows, ee, tt = near_triangles(ix, core_local(kind, tuple(x[sub] for x in data), rot[sub],
                                                 pos[sub], scale), grow)
    rows, ee = sub[rows], sub[ee]
    flat = shape.flat[tt]
    status = np.zeros(len(ee), dtype=np.int8)
    status[flat] = -1  # flat triangles: the exact path's
    live = np.flatnonzero(~flat)
    tri = shape.triangles
    out = np.full(len(pos), -1, dtype=np.int8)
    e, t = ee[live], tt[live]
    plo, phi = np.zeros((len(pos), 3)), np.zeros((len(pos), 3))
    with np.errstate(all="ignore"):  # the triangles in the base frame, as place()
        w = pos[e][:, None, :] + np.matmul(shape.floats[tri[t]], rot[e].transpose(0, 2, 1))
        lo = np.minimum(np.minimum(w[:, 0], w[:, 1]), w[:, 2])  # the corners' box
        hi = np.maximum(np.maximum(w[:, 0], w[:, 1]), w[:, 2])
        if kind == POINT:
            pts = data[0][rows][:, None, :]
        elif kind == SEGMENT:
            pts = np.stack([data[0][rows], data[0][rows] + data[1][rows]], axis=1)
        else:
            pts = box_corners(data[0][rows], data[1][rows], data[2][rows])
        plo[rows], phi[rows] = pts.min(axis=1), pts.max(axis=1)
        mine = tuple(x[e] for x in data)
    near = ~boxes_apart(lo, hi, plo[e], phi[e], r + slack)  # as float_plan's
    at, e, w = live[near], e[near], w[near]
    mine = tuple(x[near] for x in mine)
    depth = np.max([_corner_depth(kind, mine, w[:, k], r) for k in range(3)], axis=0)
    got = depth > slack  # a corner inside the core (a point of both): meets
    status[at[got]] = 1
    out[e[got]] = 1
    order = np.lexsort((-depth, e))  # row by row, the deepest triangles first
    at, e, w = at[order], e[order], w[order]
    a, b, c = w[:, 0], w[:, 1], w[:, 2]
    first = np.searchsorted(e, e)  # entries are in row order: each one's rank in its row
    rank = np.arange(len(e)) - first
    done, width = 0, 16
    while True:  # doubling windows of ranks, so that a row that meets stops early
        k = np.flatnonzero((rank >= done) & (out[e] != 1))
        k = k[rank[k] < done + width]
        if len(k) == 0:
            break
        done, width = done + width, len(e)  # then all the rest
        tri3, ek = (a[k], b[k], c[k]), e[k]
        if kind == POINT:
            got8 = vs_point(*tri3, data[0][ek], r, slack)
        elif kind == SEGMENT:
            got8 = vs_segment(*tri3, data[0][ek], data[1][ek], r, slack)
        else:
            got8 = vs_box(*tri3, data[0][ek], data[1][ek], data[2][ek], slack)
        status[at[k]] = got8
        out[ek[got8 == 1]] = 1
    still = np.zeros(len(pos), dtype=bool)
    still[ee[status == -1]] = True
    apart = np.ones(len(pos), dtype=bool)  # the core apart from the mesh's box: so is
    rows = rows[out[rows] == -1]  # its reference point
    apart[rows] = outside(ix, data[0][rows], rot[rows], pos[rows], scale, 2 * slack)
    out[(out == -1) & apart & ~still] = 0
    for i in np.flatnonzero((out == -1) & ~apart).tolist():
        member = _member(data[0][i], place(shape, rot[i], pos[i]), slack, 0, -1)
        if member == 1:
            out[i] = 1
        elif member == 0 and not still[i]:
            out[i] = 0
    return out


def _corner_depth(kind: int, data: tuple[Floats, ...], v: Floats, r: float) -> Floats:
    """How deep float points v (n, 3) of the mesh lie in the cores (one per point): a
    box's depth min_k (h_k - |R^T (v - c)|_k), else r minus the distance to the core's
    point nearest v (up to rounding a point of the float core).  Beyond ``slack``, v
    certifies that the exact sets meet (module docstring)."""
    with np.errstate(all="ignore"):
        if kind == BOX:
            u = np.einsum("ni,nij->nj", v - data[0], data[1])
            g = data[2] - np.abs(u)
            out: Floats = np.minimum(np.minimum(g[:, 0], g[:, 1]), g[:, 2])
            return np.where(np.isfinite(out), out, -np.inf)
        x = data[0]
        if kind == SEGMENT:
            d = data[1]
            t = np.clip(fdot(v - x, d) / np.maximum(fdot(d, d), 1e-300), 0.0, 1.0)
            x = x + t[:, None] * d
        out = r - np.linalg.norm(v - x, axis=1)
        return np.where(np.isfinite(out), out, -np.inf)


def _float_meshes(m: FloatMesh, n: FloatMesh, slack: float) -> Plan:
    with np.errstate(invalid="ignore"):
        lo1, hi1 = m.world.min(axis=0), m.world.max(axis=0)
        lo2, hi2 = n.world.min(axis=0), n.world.max(axis=0)
    if bool(boxes_apart(lo1, hi1, lo2, hi2, slack)):
        return Plan(0)
    i1 = np.flatnonzero(~boxes_apart(m.lo, m.hi, lo2, hi2, slack))
    i2 = np.flatnonzero(~boxes_apart(n.lo, n.hi, lo1, hi1, slack))
    pairs = np.zeros((0, 2), dtype=np.int64)
    status = np.zeros(0, dtype=np.int8)
    if len(i1) and len(i2):
        close = ~boxes_apart(m.lo[i1][:, None], m.hi[i1][:, None], n.lo[i2][None, :],
                             n.hi[i2][None, :], slack)
        u, v = np.nonzero(close)
        pairs = np.stack([i1[u], i2[v]], axis=1)
        status = np.full(len(pairs), -1, dtype=np.int8)
        ok = ~m.shape.flat[pairs[:, 0]] & ~n.shape.flat[pairs[:, 1]]
        k1, k2 = pairs[ok, 0], pairs[ok, 1]
        if len(k1):
            status[ok] = vs_triangles(m.a[k1], m.b[k1], m.c[k1], n.a[k2], n.b[k2], n.c[k2],
                                      slack)
        if (status == 1).any():
            return Plan(1)
    members = [_member(n.world[v], m, slack, 0, v) for v in n.shape.refs]
    members += [_member(m.world[v], n, slack, 1, v) for v in m.shape.refs]
    return _settle(pairs, status, members)


def full_plan(m: MeshShape, other: MeshShape | None) -> Plan:
    """The plan with nothing settled (the float pass off): every triangle (pair) open,
    every reference point's ray uncertified."""
    nt = len(m.triangles)
    every = np.flatnonzero(~m.flat)
    if other is None:
        return Plan(-1, np.arange(nt, dtype=np.int64), [Ray(0, -1, 0, 0, every)])
    ii, jj = np.meshgrid(np.arange(nt), np.arange(len(other.triangles)), indexing="ij")
    rays = [Ray(0, v, 0, 0, every) for v in other.refs]
    rays += [Ray(1, v, 0, 0, np.flatnonzero(~other.flat)) for v in m.refs]
    return Plan(-1, np.stack([ii.ravel(), jj.ravel()], axis=1), rays)


def _inside(p: V3, m: ExactMesh, ray: Ray) -> Verdict:
    """Is p in the mesh's solid: along the ray's directions in turn, the float pass's
    certified parity plus the exact crossings of the triangles it left."""
    shape = m.shape
    every = np.flatnonzero(~shape.flat)
    reach = sum(upper(nabs(x)) for x in sub(p, m.pos)) + shape.reach
    for k in range(ray.start, ray.start + len(DIRECTIONS)):
        kk = k % len(DIRECTIONS)
        if kk == ray.start:
            parity, todo = ray.parity, ray.todo
        elif ray.again is not None:
            parity, todo = ray.again(kk)
        else:
            parity, todo = 0, every
        d = [Fraction(x) for x in DIRECTIONS[kk]]
        q = add(p, scale(2 * reach + 1, d))  # |d| > 1/2: beyond the reach, exactly
        for t in todo.tolist():
            v = crossing(p, q, *m.corners(t))
            if v is None:
                break
            parity += v
        else:
            return parity % 2
    return None


def exact_decide(plan: Plan, m: ExactMesh, other: ExactMesh | Core,
                 same_frame: bool = True) -> Verdict:
    """Steps 2 and 3 for one pair in one system: 1 meets, 0 apart, None open.

    ``same_frame``: the exact poses are in the frame the float pass worked in (the
    base).  When not (a self pair judged in its links' common ancestor), a direction
    there is another ray, so the float pass's partial crossings are not reused: each
    ray starts afresh on every triangle (its settled triangles and certified
    memberships stay valid: distances and solids do not depend on the frame)."""
    unknown = False
    for row in plan.tris.tolist():
        if isinstance(other, ExactMesh):
            v = tri_vs_tri(m, row[0], other, row[1])
        else:
            v = tri_vs_core(m, row, other)
        if v == 1:
            return 1
        unknown |= v is None
    sides = (m, other)
    for ray in plan.rays:
        into = sides[ray.into]
        assert isinstance(into, ExactMesh)
        if ray.point < 0:
            assert not isinstance(other, ExactMesh)
            kind, data, _ = other
            p = data if kind == POINT else data[0]
        else:
            src = sides[1 - ray.into]
            assert isinstance(src, ExactMesh)
            p = src.v(ray.point)
        if not same_frame:
            ray = Ray(ray.into, ray.point, 0, 0, np.flatnonzero(~into.shape.flat))
        v = _inside(p, into, ray)
        if v == 1:
            return 1
        unknown |= v is None
    return None if unknown else 0


__all__ = ["BOX", "MESH", "POINT", "SEGMENT", "ExactMesh", "FloatMesh", "Plan", "Ray",
           "batch_status", "exact_decide", "float_plan", "full_plan", "place"]


def mesh_cylinder(m: ExactMesh, cyl: Core) -> Verdict:
    """A posed mesh's solid against a cylinder obstacle's core (CYLINDER, (centre, turn,
    (r, r, h)), 0): a triangle meets the cylinder (a flat one as its segment, as a
    polytope of two corners), or the cylinder's centre lies in the solid; a mesh inside
    the cylinder has its triangles there.  Every triangle is judged (no float plan)."""
    data = cyl[1]
    r, h = data[2][0], data[2][2]
    unknown = False
    for k in range(len(m.shape.triangles)):
        if m.shape.flat[k]:
            ends = m.segment(k)
            corners = [to_frame(data, ends[0]), to_frame(data, add(ends[0], ends[1]))]
            v = polytope_test(corners, [(0, 1)], r, h)
        else:
            corners = [to_frame(data, p) for p in m.corners(k)]
            v = polytope_test(corners, [(0, 1), (1, 2), (0, 2)], r, h)
        if v == 1:
            return 1
        unknown |= v is None
    inside = _inside(data[0], m, Ray(0, -1, 0, 0, np.flatnonzero(~m.shape.flat)))
    if inside == 1:
        return 1
    return None if unknown or inside is None else 0
