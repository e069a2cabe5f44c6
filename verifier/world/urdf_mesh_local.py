"""The mesh's own frame: a conservative prefilter of the float pass of mesh primitives
(docs/spatial.md, "Meshes: which set a mesh stands for", the verifier's certificates),
used by :func:`graspcert.verifier.world.urdf_mesh.batch_status` and the world's mesh
pairs.  It only drops what is apart beyond doubt; the certificates come after it.

Per mesh, once (:class:`MeshIndex`): the axis-aligned box of every triangle in the
mesh's frame, leaves of LEAF triangles (median splits of the centroids along the
widest axis) with the box of their triangles, the box of the whole mesh and its tight
box as a box core (centre, half sides).  Per row, the *other* body is moved into the
mesh's frame (:func:`to_local`: its centre and half vectors, R~^T (x~ - c~) and
R~^T H) instead of every vertex into the base frame; the whole mesh's box, then a
leaf's, then a triangle's, apart from the body along one of the frame's axes or one
of the body's own (separating axes, the body's reach along an axis u being
sum_k |u·H_k|: exact for the parallelepiped the float half vectors span) by more
than ``grow`` is dropped.  Before that, :func:`balls_apart` drops rows by balls in
the base frame.  What is left goes to the kernels in the base frame.

**Why a dropped triangle is apart, exactly** (the float pass's facts,
:mod:`graspcert.verifier.world.urdf_bound` and :mod:`graspcert.verifier.world.urdf_mesh`).
Let E be the world's error bound: every float core point (and the mesh's frame origin
c~, its point h' = 0) lies within E of the exact one, and ||R~ - R|| <= ρ* with
8 ρ* S <= E.  The exact point x of the other body, in the mesh's exact frame, is
R^T (x - c); its float image is fl(R~^T (x~ - c~)).  Their difference is at most
||R~ - R|| |x~ - c~| + |x~ - x| + |c~ - c| plus the rounding of a subtraction and a
3x3 product (below 8 u |x~ - c~|): with |x~ - c~| <= 3 S (checked per row, the body's
centre plus its half vectors: a row past it, or not finite, gets a NaN centre and
drops nothing), at most 3 ρ* S + 2 E + 24 u S < 2.5 E + ROUNDING·S.  A box, a segment
or a point is the image of its float parallelepiped c~ + R~ H h (|h| <= 1) up to E, and
the map is affine, so the exact body in the mesh's frame lies within that of the
float image's parallelepiped (rounded as it is formed: a few ulps of 3 S).  A
triangle's exact corners are the mesh's exact vertices v, within u |v| <= u·reach of
their floats: the stored boxes are grown by 2^-50·reach.  The caller's ``grow`` is
r + 2·slack with slack = 4 (E + 1e-9 S) + ROUNDING·S, more than r plus both errors
plus the rounding of the projections (a few ulps of 3 S): a separating gap beyond
``grow`` between the float sets is a gap beyond r between the exact sets.  The same
argument for the reference point against the whole mesh's box (the solid lies in the
hull of the vertices) certifies it outside (:func:`outside`).

For the balls, a float rotation stretches a length by at most 1 + ρ* (ρ* S <= E/8),
and a float point's distance to a float box measured in the box's frame errs by at
most ρ* times a length below 3 S: within the same room.  For two meshes
(:func:`meshes_apart`), the second is its own tight box (a box core c + R·(m + h')
whose points m + h' lie, to a few ulps, in the mesh's symmetric box, as E's vectors
do), placed in the first one's frame as above.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from graspcert.verifier.world.common import Floats, IntRows
from graspcert.verifier.world.urdf_mesh_read import MeshShape, float_above
from graspcert.verifier.world.urdf_pairs import POINT, SEGMENT

LEAF = 16  # triangles per leaf
SPAN = 3.0  # |x~ - c~| / S beyond which a row is not pruned
GROWTH = 2.0 ** -50  # the stored boxes' widening, relative to the reach

Mask = npt.NDArray[np.bool_]


@dataclass(frozen=True, eq=False)
class MeshIndex:
    """A mesh's boxes in its own frame, grown as the module docstring says."""

    shape: MeshShape
    mid: Floats  # (T, 3) each triangle's box: centre and half sides
    size: Floats
    leaves: IntRows  # (L, LEAF) triangle indices, -1 past a leaf's end
    leaf_mid: Floats  # (L, 3)
    leaf_size: Floats
    all_lo: Floats  # (3,) the whole mesh
    all_hi: Floats
    centre: Floats  # (3,) the tight box as a box core: centre and half sides
    half: Floats

    @staticmethod
    def of(shape: MeshShape) -> MeshIndex:
        v, t = shape.floats, shape.triangles
        pad = GROWTH * float_above(shape.reach)
        corners = v[t]  # (T, 3, 3)
        lo, hi = corners.min(axis=1) - pad, corners.max(axis=1) + pad
        leaves = _split(corners.mean(axis=1))
        safe = np.where(leaves >= 0, leaves, leaves[:, :1])
        leaf_lo, leaf_hi = lo[safe].min(axis=1), hi[safe].max(axis=1)
        all_lo, all_hi = v.min(axis=0), v.max(axis=0)
        return MeshIndex(shape, (lo + hi) / 2, (hi - lo) / 2 + pad, leaves,
                         (leaf_lo + leaf_hi) / 2, (leaf_hi - leaf_lo) / 2 + pad,
                         all_lo - pad, all_hi + pad,
                         (all_lo + all_hi) / 2, (all_hi - all_lo) / 2 + 2 * pad)


def _split(cent: Floats) -> IntRows:
    """Triangles in leaves of at most LEAF, by median splits of their centroids along
    the widest axis (any partition is sound; this one makes the leaves' boxes small)."""
    todo, done = [np.arange(len(cent), dtype=np.int64)], []
    while todo:
        idx = todo.pop()
        if len(idx) <= LEAF:
            done.append(idx)
            continue
        c = cent[idx]
        axis = int(np.argmax(c.max(axis=0) - c.min(axis=0)))
        order = idx[np.argpartition(c[:, axis], len(idx) // 2)]
        todo += [order[: len(order) // 2], order[len(order) // 2:]]
    out = np.full((len(done), LEAF), -1, dtype=np.int64)
    for k, idx in enumerate(done):
        out[k, : len(idx)] = idx
    return out


# a body in a mesh's frame, per row: its centre (E, 3), its reach along the frame's
# axes (E, 3), its own unit axes (E, 3, 3: axis k is [:, k]), its reach along each
# (E, 3), and which of them exist (E, 3)
Local = tuple[Floats, Floats, Floats, Floats, Mask]


def to_local(cen: Floats, half: Floats, rot: Floats, pos: Floats, scale: float) -> Local:
    """A parallelepiped per row, centre ``cen`` (E, 3) and half vectors ``half`` (E, 3, 3)
    (columns; a point's are 0), moved into the frames (``rot`` (E, 3, 3), ``pos``
    (E, 3)) as R~^T (x~ - c~); a row whose numbers are not finite, or farther than
    SPAN·S from the origin, gets NaN (nothing is dropped there)."""
    with np.errstate(all="ignore"):
        rel = cen - pos
        c = np.einsum("ni,nij->nj", rel, rot)
        h = np.einsum("nij,nik->njk", rot, half)
        far = ~(np.abs(rel).sum(axis=1) + np.abs(half).sum(axis=(1, 2)) <= SPAN * scale)
        bad = far | ~np.isfinite(c).all(axis=1) | ~np.isfinite(h).all(axis=(1, 2))
        c[bad] = math.nan
        norm = np.sqrt((h * h).sum(axis=1))  # (E, 3): each half vector's length
        ok = norm > 0
        u = h / np.where(ok, norm, 1.0)[:, None, :]
        rad = np.abs(np.einsum("nik,nij->nkj", u, h)).sum(axis=2)
    return c, np.abs(h).sum(axis=2), u, rad, ok


def core_local(kind: int, data: tuple[Floats, ...], rot: Floats, pos: Floats,
               scale: float) -> Local:
    """A core's data (as :func:`graspcert.verifier.world.urdf_mesh.batch_status` takes
    it: (p,), (a, d) or (c, R, h)) in the mesh's frame."""
    n = len(pos)
    if kind == POINT:
        return to_local(data[0], np.zeros((n, 3, 3)), rot, pos, scale)
    if kind == SEGMENT:
        half = np.zeros((n, 3, 3))
        half[:, :, 2] = data[1] / 2
        return to_local(data[0] + data[1] / 2, half, rot, pos, scale)
    return to_local(data[0], data[1] * data[2][:, None, :], rot, pos, scale)


def _apart(mid: Floats, size: Floats, body: Local, grow: float, own: bool = True) -> Mask:
    """Boxes (centre ``mid``, half sides ``size``, broadcasting (..., 3)) against the
    bodies apart by more than ``grow`` along one of the frame's axes or one of the
    body's own (``own``; separating axes: projections' gap; any axis is sound).  Formed
    coordinate by coordinate (three-term sums written out: the same roundings as a
    sum over the last axis, in its order)."""
    c, ext, u, rad, ok = body
    with np.errstate(invalid="ignore"):
        d = [c[..., i] - mid[..., i] for i in range(3)]
        s = [size[..., i] for i in range(3)]
        out: Mask = np.asarray((np.abs(d[0]) > ext[..., 0] + s[0] + grow)
                               | (np.abs(d[1]) > ext[..., 1] + s[1] + grow)
                               | (np.abs(d[2]) > ext[..., 2] + s[2] + grow))
        for k in range(3 if own and ok.any() else 0):
            n = [u[..., i, k] for i in range(3)]
            gap = (np.abs(n[0] * d[0] + n[1] * d[1] + n[2] * d[2]) - rad[..., k]
                   - (np.abs(n[0]) * s[0] + np.abs(n[1]) * s[1] + np.abs(n[2]) * s[2]))
            out |= ok[..., k] & (gap > grow)
    return out


def _sub(body: Local, rows: IntRows, extra: bool = False) -> Local:
    got = tuple(x[rows] for x in body)
    if extra:  # a broadcasting axis after the row's
        got = tuple(x[:, None] for x in got)
    return got  # type: ignore[return-value]


def balls_apart(ix: MeshIndex, kind: int, data: tuple[Floats, ...], rot: Floats,
                pos: Floats, grow: float) -> Mask:
    """Per row, before any move into the mesh's frame: the mesh's ball (about its
    tight box's placed centre) and the core's (about its centre: the segment's middle,
    a box: the ball against the box itself, in the box's frame) apart by more than
    ``grow``, in the base frame (module docstring: the exact mesh lies in the exact
    ball about the exact centre, which its float is within E of; a float box's
    distance measured in its frame errs by ρ* times a length below 3 S)."""
    with np.errstate(all="ignore"):
        mid = pos + np.einsum("nij,j->ni", rot, ix.centre)
        if kind == POINT:
            far = np.sqrt(((data[0] - mid) ** 2).sum(axis=1))
        elif kind == SEGMENT:
            d = data[1]
            far = (np.sqrt(((data[0] + d / 2 - mid) ** 2).sum(axis=1))
                   - np.sqrt((d * d).sum(axis=1)) / 2)
        else:  # the ball's centre in the box's frame: its distance to the box
            u = np.einsum("ni,nij->nj", mid - data[0], data[1])
            far = np.sqrt((np.maximum(np.abs(u) - data[2], 0.0) ** 2).sum(axis=1))
        out: Mask = np.asarray(far - float(np.sqrt(ix.half @ ix.half)) > grow)
    return out


def near_triangles(ix: MeshIndex, body: Local, grow: float
                   ) -> tuple[IntRows, IntRows, IntRows]:
    """The rows whose bodies are not apart from the whole mesh's box, then the (rows,
    triangles) whose boxes are not apart from them."""
    mid, size = (ix.all_lo + ix.all_hi) / 2, (ix.all_hi - ix.all_lo) / 2
    rows = np.flatnonzero(~_apart(mid, size, body, grow))
    if len(rows) == 0:
        return rows, rows, rows
    near = ~_apart(ix.leaf_mid[None], ix.leaf_size[None], _sub(body, rows, True), grow)
    er, lf = np.nonzero(near)
    tt = ix.leaves[lf]  # (pairs, LEAF): each near leaf's triangles, the body once a leaf
    safe = np.where(tt >= 0, tt, 0)
    keep = (tt >= 0) & ~_apart(ix.mid[safe], ix.size[safe], _sub(body, rows[er], True), grow)
    at, k = np.nonzero(keep)
    return rows, rows[er[at]], tt[at, k]


def outside(ix: MeshIndex, p: Floats, rot: Floats, pos: Floats, scale: float,
            grow: float) -> Mask:
    """Per row: the point p (E, 3) certified outside the mesh's solid (its box)."""
    mid, size = (ix.all_lo + ix.all_hi) / 2, (ix.all_hi - ix.all_lo) / 2
    return _apart(mid, size, to_local(p, np.zeros((len(p), 3, 3)), rot, pos, scale), grow)


def meshes_apart(one: MeshIndex, rot1: Floats, pos1: Floats, two: MeshIndex,
                 rot2: Floats, pos2: Floats, scale: float, grow: float) -> Mask:
    """Per row: two placed meshes certified apart, each one's tight box against the
    other's box in the other's frame."""
    out = np.zeros(len(pos1), dtype=bool)
    for a, ra, pa, b, rb, pb in ((one, rot1, pos1, two, rot2, pos2),
                                 (two, rot2, pos2, one, rot1, pos1)):
        with np.errstate(all="ignore"):
            cen = pb + np.einsum("nij,j->ni", rb, b.centre)
        body = to_local(cen, rb * b.half[None, None, :], ra, pa, scale)
        mid, size = (a.all_lo + a.all_hi) / 2, (a.all_hi - a.all_lo) / 2
        out |= _apart(mid, size, body, grow)
    return out
