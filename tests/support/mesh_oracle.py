"""The exact oracle's convex mesh obstacles (tests only; shares no code with either side).

A mesh obstacle of :class:`tests.support.exact_oracle.Scene3` is a *convex* closed mesh
written with its triangles wound outward: (vertices as decimals, triangles, position,
quaternion w x y z).  Its solid is the intersection of its faces' inner half-spaces, so
a ball of centre p and radius r meets it iff p lies in every half-space, or some
triangle is within r of p (for p outside a convex solid, the nearest point of the solid
is on its boundary).  The placed vertices are exact rationals (the quaternion's rotation
divided by |q|², plus the position); only p is an interval.
"""

from __future__ import annotations

from collections.abc import Sequence
from fractions import Fraction

from tests.support.exact_oracle import V3, Iv, Tri, all3, any3, dec

Q3 = tuple[Fraction, Fraction, Fraction]
MeshObstacle = tuple[tuple[tuple[str, str, str], ...], tuple[tuple[int, int, int], ...],
                     tuple[str, str, str], tuple[str, str, str, str]]


def placed(ob: MeshObstacle) -> tuple[list[Q3], Sequence[tuple[int, int, int]]]:
    """The mesh's vertices in the base frame, exactly, and its triangles."""
    verts, tris, at, quat = ob
    w, x, y, z = (dec(v) for v in quat)
    n = w * w + x * x + y * y + z * z
    rows = [[1 - 2 * (y * y + z * z) / n, 2 * (x * y - z * w) / n, 2 * (x * z + y * w) / n],
            [2 * (x * y + z * w) / n, 1 - 2 * (x * x + z * z) / n, 2 * (y * z - x * w) / n],
            [2 * (x * z - y * w) / n, 2 * (y * z + x * w) / n, 1 - 2 * (x * x + y * y) / n]]
    c = [dec(v) for v in at]
    out = []
    for v in verts:
        q = [dec(t) for t in v]
        out.append((sum(rows[0][j] * q[j] for j in range(3)) + c[0],
                    sum(rows[1][j] * q[j] for j in range(3)) + c[1],
                    sum(rows[2][j] * q[j] for j in range(3)) + c[2]))
    return out, tris


def _sub(a: Q3, b: Q3) -> Q3:
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def _cross(a: Q3, b: Q3) -> Q3:
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def _dot(a: Sequence[Iv], b: Q3) -> Iv:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def _clamp01(t: Iv) -> Iv:
    return 1 - (1 - t.pos()).pos()


def _edge_d2(p: V3, a: Q3, b: Q3) -> Iv:
    """|p − nearest point of the segment ab|², the nearest at the clamped projection (an
    interval t holding the exact one gives an interval holding the distance)."""
    d = _sub(b, a)
    pa = [p[k] - a[k] for k in range(3)]
    t = _clamp01(_dot(pa, d) / (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]))
    return sum(((pa[k] - t * d[k]).sq() for k in range(3)), Iv.of(0, p[0].prec))


def _triangle_within(p: V3, a: Q3, b: Q3, c: Q3, r: Fraction) -> Tri:
    """dist(p, triangle abc) ≤ r: the plane's distance where p projects inside the
    triangle, else the nearest edge's; while inside is unknown the truth lies between
    the plane's (a lower bound) and the edges' (an upper bound)."""
    n = _cross(_sub(b, a), _sub(c, a))
    nn = n[0] * n[0] + n[1] * n[1] + n[2] * n[2]
    pa = [p[k] - a[k] for k in range(3)]
    plane = _dot(pa, n).sq() / nn - r * r
    edges = any3((_edge_d2(p, u, v) - r * r).le0() for u, v in ((a, b), (b, c), (c, a)))
    inside = all3((-_dot([p[k] - u[k] for k in range(3)], _cross(n, _sub(v, u)))).le0()
                  for u, v in ((a, b), (b, c), (c, a)))
    if inside is True:
        return plane.le0()
    if inside is False or edges is True:
        return edges
    return False if plane.le0() is False else None


def ball_vs_convex_mesh(p: V3, r: Fraction, ob: MeshObstacle) -> Tri:
    """A closed ball against the convex solid of the mesh."""
    verts, tris = placed(ob)
    inside = all3(_dot([p[k] - verts[a][k] for k in range(3)],
                       _cross(_sub(verts[b], verts[a]), _sub(verts[c], verts[a]))).le0()
                  for a, b, c in tris)
    if inside is True:
        return True
    near = any3(_triangle_within(p, verts[a], verts[b], verts[c], r) for a, b, c in tris)
    return near if inside is False or near is True else None
