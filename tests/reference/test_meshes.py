"""Collision meshes read exactly (reference/meshes.py): STL binary and ASCII, OBJ with
polygons fan-triangulated, exact float32 and decimal values times an exact scale,
closedness by edge count, and one line for every bad file."""

from __future__ import annotations

import struct
from decimal import Decimal
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from graspcert.reference.meshes import (
    MAX_TRIANGLES,
    MeshError,
    open_edges,
    parse_scale,
    read_mesh,
)

# a tetrahedron, outward faces: closed
TET_V = [(0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1)]
TET_F = [(0, 2, 1), (0, 1, 3), (0, 3, 2), (1, 2, 3)]


def _binary(tris: list[list[tuple[float, float, float]]], header: bytes = b"") -> bytes:
    out = header.ljust(80, b" ")[:80] + struct.pack("<I", len(tris))
    for t in tris:
        out += struct.pack("<3f", 0, 0, 0) + b"".join(struct.pack("<3f", *v) for v in t)
        out += b"\0\0"
    return out


def _ascii(tris: list[list[tuple[float, float, float]]]) -> bytes:
    lines = ["solid t"]
    for t in tris:
        lines += ["facet normal 0 0 0", " outer loop"]
        lines += ["  vertex " + " ".join(str(Decimal(c)) for c in v) for v in t]
        lines += [" endloop", "endfacet"]
    return ("\n".join([*lines, "endsolid t"]) + "\n").encode()


def _tet_tris(vs: list[tuple[float, float, float]] = TET_V) -> list[list[tuple[float, ...]]]:  # type: ignore[assignment]
    return [[vs[i] for i in f] for f in TET_F]


@pytest.mark.parametrize("kind", ["binary", "binary-solid-header", "ascii", "obj"])
def test_a_closed_tetrahedron_in_every_format(kind: str) -> None:
    tris = _tet_tris()
    data = {"binary": lambda: _binary(tris),
            "binary-solid-header": lambda: _binary(tris, b"solid but binary"),
            "ascii": lambda: _ascii(tris),
            "obj": lambda: ("".join(f"v {x} {y} {z}\n" for x, y, z in TET_V) +
                            "".join(f"f {a + 1} {b + 1} {c + 1}\n" for a, b, c in TET_F)
                            ).encode()}[kind]()
    mesh = read_mesh(data, "t.obj" if kind == "obj" else "t.STL")
    assert len(mesh.vertices) == 4 and len(mesh.triangles) == 4
    assert set(mesh.vertices) == {tuple(Fraction(c) for c in v) for v in TET_V}
    assert open_edges(mesh) == []
    assert mesh.bounds() == ((0, 0, 0), (1, 1, 1))


def test_float32_values_are_exact_and_the_scale_is_an_exact_decimal() -> None:
    v = (0.1, -2.5, 1e-3)
    tris = [[v, (1.0, 0.0, 0.0), (0.0, 1.0, 0.0)]]
    mesh = read_mesh(_binary(tris), "m.stl", parse_scale("0.001 2 1e-3"))
    f32 = [Fraction(float(np.float32(c))) for c in v]
    assert f32[0] != Fraction(1, 10)  # the file's float32, not the decimal it came from
    assert mesh.vertices[0] == (f32[0] * Fraction(1, 1000), f32[1] * 2, f32[2] / 1000)
    # an ASCII file's decimals are exact decimals
    mesh = read_mesh(b"v 0.1 0 0\nv 0 0.1 0\nv 0 0 0.1\nf 1 2 3\n", "m.obj")
    assert mesh.vertices[0] == (Fraction(1, 10), 0, 0)


def test_obj_polygons_are_fans_and_negative_and_slashed_indices_work() -> None:
    # a unit cube: 6 quads, some written with texture/normal indices and negative indices
    cube = [(x, y, z) for x in (0, 1) for y in (0, 1) for z in (0, 1)]
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4),
             (1, 5, 7, 3)]
    text = "# a cube\n" + "".join(f"v {x} {y} {z}\n" for x, y, z in cube)
    text += "vn 0 0 1\n"
    for i, q in enumerate(quads):
        ids = [f"{k + 1}/1/1" if i % 2 else str(k - 8) for k in q]
        text += "f " + " ".join(ids) + "\n"
    mesh = read_mesh(text.encode(), "cube.obj")
    assert len(mesh.triangles) == 12 and len(mesh.vertices) == 8
    assert open_edges(mesh) == []


def test_an_open_mesh_has_its_open_edges_listed() -> None:
    tris = _tet_tris()[:3]  # one face missing: its three edges are open
    mesh = read_mesh(_ascii(tris), "open.stl")
    assert len(open_edges(mesh)) == 3
    # an edge in three triangles is not closed either
    extra = [*_tet_tris(), [(0, 0, 0), (1, 0, 0), (0.5, -1, 0)]]
    assert open_edges(read_mesh(_binary(extra), "fin.stl"))


def test_equal_vertices_merge_and_degenerate_triangles_go() -> None:
    tris = [*_tet_tris(), [(0, 0, 0), (0, 0, 0), (1, 0, 0)]]
    mesh = read_mesh(_binary(tris), "d.stl")
    assert len(mesh.vertices) == 4 and len(mesh.triangles) == 4


@pytest.mark.parametrize(("data", "name", "needle"), [
    (b"", "e.stl", "e.stl: the file is empty"),
    (b"   \n", "e.obj", "e.obj: the file is empty"),
    (b"x" * 10, "m.dae", "a .dae mesh is not read (read: STL, OBJ)"),
    (b"x" * 10, "m", "a suffix-less mesh is not read"),
    (_binary(_tet_tris())[:-30], "t.stl", "needs 284 bytes, the file has 254"),
    (b"\0" * 40, "t.stl", "too short for a binary STL (40 bytes)"),
    (_binary([[(float("nan"), 0, 0), (1, 0, 0), (0, 1, 0)]]), "n.stl",
     "triangle 0 has a coordinate that is not finite"),
    (b"solid x\nfacet\nouter loop\nvertex 0 0 inf\n", "i.stl", "'inf' is not finite"),
    (b"solid x\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nendloop\n", "f.stl",
     "a facet with 2 vertices"),
    (b"v 0 0 0\nv 1 0 0\nf 1 2 3\n", "m.obj", "face names vertex 3, and 2 are defined"),
    (b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n", "m.obj", "a face needs at least 3 vertices"),
    (b"v 0 0 zero\n", "m.obj", "'zero' is not a number"),
    (b"v 0 0 0\nv 0 0 0\nv 0 0 0\nf 1 2 3\n", "m.obj", "no triangle with three distinct"),
    (b"\xff\xfe v", "m.obj", "not UTF-8 text"),
    (b"\0" * 80 + struct.pack("<I", MAX_TRIANGLES + 1), "big.stl", "more than the"),
])
def test_bad_mesh_files_are_one_line(data: bytes, name: str, needle: str) -> None:
    with pytest.raises(MeshError) as e:
        read_mesh(data, name)
    assert needle in str(e.value) and "\n" not in str(e.value), str(e.value)


@pytest.mark.parametrize(("text", "needle"), [("1 2", "expected three numbers"),
                                              ("1 nan 1", "'nan' is not finite")])
def test_a_bad_scale_is_one_line(text: str, needle: str) -> None:
    with pytest.raises(MeshError, match=needle):
        parse_scale(text)


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(*[st.floats(-2.0**100, 2.0**100, width=32)] * 3), min_size=4, max_size=4,
                unique=True))
def test_binary_and_ascii_stl_give_the_same_exact_mesh(vs: list[tuple[float, float, float]]
                                                       ) -> None:
    """The same float32 vertices, written as binary and as ASCII (each value's exact
    decimal expansion), read to the same rationals."""
    tris = _tet_tris(vs)
    a = read_mesh(_binary(tris), "a.stl")
    b = read_mesh(_ascii(tris), "b.stl")
    assert a == b
