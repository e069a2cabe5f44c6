"""The verifier's own convex hull of a mesh file's vertices (docs/spatial.md, "Mesh
obstacles": ``hull = true``), exact: the file's rationals scaled to integers by their
common denominator, every side test an integer 3x3 determinant.

Incremental, as the textbook has it: four vertices not in one plane make a
tetrahedron, faces wound so that the hull's inside is behind each; each further vertex
strictly in front of at least one face removes every face it is strictly in front of
and joins itself to the boundary of that patch (the edges of removed faces whose
reversed edge was not removed).  A vertex in front of no face is inside or on the hull
and is dropped.  What is left is a closed surface wound outward, coplanar faces as
triangles of their plane, a vertex between two others on an edge line as a flat
triangle (which the mesh kernels judge as its segment).  Refused, one line: more than
HULL_LIMIT vertices, or vertices that are one point, on one line or in one plane.
"""

from __future__ import annotations

from collections.abc import Sequence
from fractions import Fraction
from math import lcm

HULL_LIMIT = 20_000

P3 = tuple[int, int, int]


def _side(a: P3, b: P3, c: P3, p: P3) -> int:
    """+1 when p is in front of the face a, b, c (along (b - a) x (c - a)), 0 on its
    plane, -1 behind."""
    m = [[b[k] - a[k] for k in range(3)], [c[k] - a[k] for k in range(3)],
         [p[k] - a[k] for k in range(3)]]
    det = (m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
           - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
           + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]))
    return (det > 0) - (det < 0)


class HullRefused(ValueError):
    """Vertices whose hull bounds no solid, or too many; one line."""


def hull_of(vertices: Sequence[tuple[Fraction, Fraction, Fraction]], where: str
            ) -> tuple[list[int], list[tuple[int, int, int]]]:
    """(the indices of the vertices on the hull, in order; its triangles, as indices
    into that list), wound outward."""
    n = len(vertices)
    if n > HULL_LIMIT:
        raise HullRefused(f"{where}: hull: {n:,} vertices, more than {HULL_LIMIT:,}")
    den = lcm(*(c.denominator for v in vertices for c in v)) if n else 1
    pts: list[P3] = [(int(v[0] * den), int(v[1] * den), int(v[2] * den)) for v in vertices]
    first = 0
    second = next((i for i in range(n) if pts[i] != pts[first]), -1)
    if second < 0:
        raise HullRefused(f"{where}: hull: the vertices are one point")
    third = next((i for i in range(n) if any(
        x != 0 for x in _cross(_minus(pts[second], pts[first]), _minus(pts[i], pts[first])))),
        -1)
    if third < 0:
        raise HullRefused(f"{where}: hull: the vertices lie on one line")
    fourth = next((i for i in range(n)
                   if _side(pts[first], pts[second], pts[third], pts[i]) != 0), -1)
    if fourth < 0:
        raise HullRefused(f"{where}: hull: the vertices lie in one plane")
    a, b, c, d = first, second, third, fourth
    if _side(pts[a], pts[b], pts[c], pts[d]) == 1:
        a, b = b, a  # the base's front away from the fourth vertex
    faces = {(a, b, c), (b, a, d), (c, b, d), (a, c, d)}
    for i in range(n):
        if i in (a, b, c, d):
            continue
        front = [f for f in faces if _side(pts[f[0]], pts[f[1]], pts[f[2]], pts[i]) == 1]
        if not front:
            continue
        rim = [e for f in front for e in ((f[0], f[1]), (f[1], f[2]), (f[2], f[0]))]
        removed = set(rim)
        faces -= set(front)
        faces |= {(u, v, i) for u, v in rim if (v, u) not in removed}
    kept = sorted({k for f in faces for k in f})
    at = {k: j for j, k in enumerate(kept)}
    return kept, sorted((at[f[0]], at[f[1]], at[f[2]]) for f in faces)


def _minus(p: P3, q: P3) -> P3:
    return (p[0] - q[0], p[1] - q[1], p[2] - q[2])


def _cross(u: P3, w: P3) -> P3:
    return (u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0])
