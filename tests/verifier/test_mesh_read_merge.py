"""The verifier's mesh reader merges corners as read and scales only the distinct ones
(verifier/world/urdf_mesh_read.py ``read_mesh``); against the plain way: scale every
corner exactly, merge the scaled corners, test collinearity in Fractions."""

from __future__ import annotations

import struct
from fractions import Fraction

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from graspcert.verifier.world.urdf_mesh_read import MeshRefused, read_mesh

TETRA = ((0, 2, 1), (0, 1, 3), (1, 2, 3), (2, 0, 3))
COORD = st.sampled_from([0.0, -0.0, 1.0, 2.0, 0.5, -3.0, 1e-30, 3e30, 0.1])
SCALE = st.sampled_from([Fraction(1), Fraction(1, 1000), Fraction(5, 2), Fraction(0)])


def stl(verts: list[tuple[float, float, float]]) -> bytes:
    out = [b"\0" * 80, struct.pack("<I", len(TETRA))]
    for face in TETRA:  # closed: every edge in exactly two faces
        out.append(struct.pack("<12fH", 0, 0, 0, *(c for i in face for c in verts[i]), 0))
    return b"".join(out)


def plain(data: bytes, scale: tuple[Fraction, Fraction, Fraction]) -> tuple[list, list, list]:
    index: dict[tuple[Fraction, ...], int] = {}
    tris = []
    for rec in struct.iter_unpack("<12fH", data[84:]):
        ids = [index.setdefault(tuple(Fraction(x) * s for x, s in zip(rec[3 + 3 * k:6 + 3 * k],
                                                                       scale, strict=True)),
                                len(index)) for k in range(3)]
        if len(set(ids)) == 3:
            tris.append(tuple(ids))
    verts = list(index)
    flat = []
    for a, b, c in tris:
        u = [verts[b][k] - verts[a][k] for k in range(3)]
        v = [verts[c][k] - verts[a][k] for k in range(3)]
        flat.append(u[1] * v[2] == u[2] * v[1] and u[2] * v[0] == u[0] * v[2]
                    and u[0] * v[1] == u[1] * v[0])
    return verts, tris, flat


@settings(max_examples=200, deadline=None)
@given(st.lists(st.tuples(COORD, COORD, COORD), min_size=4, max_size=4),
       st.tuples(SCALE, SCALE, SCALE))
def test_merging_as_read_is_merging_scaled(verts: list[tuple[float, float, float]],
                                           scale: tuple[Fraction, Fraction, Fraction]) -> None:
    data = stl(verts)
    try:
        got = read_mesh(data, "t.stl", scale)
    except MeshRefused as e:  # open (some corners merged) or no triangle left: so is the plain
        vs, tris, _ = plain(data, scale)
        assert not tris or "open" in str(e)
        return
    vs, tris, flat = plain(data, scale)
    assert list(got.vertices) == vs
    assert got.triangles.tolist() == [list(t) for t in tris]
    assert got.flat.tolist() == flat
    assert np.array_equal(got.floats, np.array([[float(x) for x in v] for v in vs]))


def test_the_comparison_reads_closed_meshes() -> None:
    """The property above compares meshes, not only refusals: a tetrahedron with a
    flat face reads, and its flat face is found."""
    got = read_mesh(stl([(0.0, 0.0, 0.0), (1.0, 0.0, 0.0), (2.0, 0.0, 0.0), (0.0, 0.0, 1.0)]),
                    "t.stl", (Fraction(1), Fraction(1, 1000), Fraction(5, 2)))
    assert got.flat.tolist() == [True, False, False, False]
