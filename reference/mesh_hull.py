"""The convex hull of a mesh's vertices, exactly: for a mesh obstacle written with
``hull = true`` (docs/spatial.md, "Mesh obstacles"), whose file need not be closed.

The vertices are the file's exact rationals; multiplied by one common denominator they
are integers, and every orientation test is an exact integer determinant.  The hull is
built incrementally: a tetrahedron of four points not in one plane, then each further
point that lies strictly outside some face's plane replaces the faces it sees strictly
(a connected patch, for a convex polytope) by the cone from it to the patch's horizon.
A point on or inside the hull is left out.  Coplanar faces stay triangles of one plane;
three collinear points make a flat triangle, which the mesh machinery allows.  The
result is closed (every edge in two triangles) and wound outward.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from fractions import Fraction

from graspcert.reference.meshes import Mesh, MeshError

HULL_CAP = 20_000  # vertices a hull is built from at most (each step scans the faces)

IntPoint = tuple[int, int, int]


def _integers(vertices: Sequence[Sequence[Fraction]]) -> list[IntPoint]:
    den = 1
    for v in vertices:
        for c in v:
            den = den * c.denominator // math.gcd(den, c.denominator)
    return [(int(v[0] * den), int(v[1] * den), int(v[2] * den)) for v in vertices]


def _orient(a: IntPoint, b: IntPoint, c: IntPoint, p: IntPoint) -> int:
    """The sign of det(b − a, c − a, p − a): > 0 when p is on the side the normal
    (b − a) × (c − a) points to."""
    ux, uy, uz = b[0] - a[0], b[1] - a[1], b[2] - a[2]
    vx, vy, vz = c[0] - a[0], c[1] - a[1], c[2] - a[2]
    wx, wy, wz = p[0] - a[0], p[1] - a[1], p[2] - a[2]
    d = ux * (vy * wz - vz * wy) - uy * (vx * wz - vz * wx) + uz * (vx * wy - vy * wx)
    return (d > 0) - (d < 0)


def _start(pts: list[IntPoint], name: str) -> list[int]:
    """Four points not in one plane (indices), or MeshError."""
    a = 0
    b = next((i for i in range(len(pts)) if pts[i] != pts[a]), None)
    if b is None:
        raise MeshError(f"{name}: hull: every vertex is the same point")

    def cross(i: int) -> IntPoint:
        u = [pts[b][k] - pts[a][k] for k in range(3)]
        w = [pts[i][k] - pts[a][k] for k in range(3)]
        return (u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0])

    c = next((i for i in range(len(pts)) if cross(i) != (0, 0, 0)), None)
    if c is None:
        raise MeshError(f"{name}: hull: the vertices lie on one line (no solid)")
    d = next((i for i in range(len(pts)) if _orient(pts[a], pts[b], pts[c], pts[i]) != 0),
             None)
    if d is None:
        raise MeshError(f"{name}: hull: the vertices lie in one plane (no solid)")
    return [a, b, c, d]


def convex_hull(mesh: Mesh, name: str) -> Mesh:
    """The mesh of the convex hull of ``mesh``'s vertices (its triangles are not used),
    its vertices those on the hull, in their order in ``mesh``."""
    verts = mesh.vertices
    if len(verts) > HULL_CAP:
        raise MeshError(f"{name}: hull: {len(verts):,} vertices, more than {HULL_CAP:,} "
                        "(simplify the mesh first)")
    pts = _integers(verts)
    a, b, c, d = _start(pts, name)
    if _orient(pts[a], pts[b], pts[c], pts[d]) > 0:
        b, c = c, b  # d behind the face a b c: its normal points away from d
    faces: set[tuple[int, int, int]] = {(a, b, c), (a, d, b), (b, d, c), (c, d, a)}
    for i in range(len(pts)):
        if i in (a, b, c, d):
            continue
        seen = [f for f in faces if _orient(pts[f[0]], pts[f[1]], pts[f[2]], pts[i]) > 0]
        if not seen:
            continue  # on or inside the hull so far
        edges = {(u, v) for f in seen for u, v in ((f[0], f[1]), (f[1], f[2]), (f[2], f[0]))}
        faces.difference_update(seen)
        for u, v in edges:
            if (v, u) not in edges:  # a horizon edge: its other face is not seen
                faces.add((u, v, i))
    used = sorted({k for f in faces for k in f})
    where = {k: n for n, k in enumerate(used)}
    tris = tuple(sorted((where[f[0]], where[f[1]], where[f[2]]) for f in faces))
    return Mesh(tuple(verts[k] for k in used), tris)
