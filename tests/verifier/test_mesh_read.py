"""The verifier's mesh reader (verifier/world/urdf_mesh_read.py) and the header's
``scenario.robot.meshes`` (verifier/world/spec.py), on meshes written by the tests
(tests/verifier/mesh_files.py): exact vertices in every format, merging, shells, every
refusal in one line, and the header entry's hash, inflation cap and URIs."""

from __future__ import annotations

import base64
import struct
import zlib
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from graspcert.verifier.fields import FormatError
from graspcert.verifier.world import urdf_mesh_read as mr
from tests.verifier.mesh_files import (
    CUBE_F,
    CUBE_V,
    TETRA_F,
    TETRA_V,
    ascii_stl,
    binary_stl,
    entry,
    obj,
)
from tests.verifier.mesh_scene import mesh_col, one_link, robot_field, typed

Q = Fraction
ONE = (Q(1), Q(1), Q(1))


def q3(v: tuple[float, float, float]) -> tuple[Fraction, Fraction, Fraction]:
    return (Q(v[0]), Q(v[1]), Q(v[2]))


@pytest.mark.parametrize(("data", "uri"), [
    (binary_stl(TETRA_V, TETRA_F), "package://m/t.stl"),
    (binary_stl(TETRA_V, TETRA_F, header=b"solid but binary"), "t.STL"),
    (ascii_stl(TETRA_V, TETRA_F), "meshes/t.stl"),
    (obj(TETRA_V, TETRA_F), "t.obj"),
    (obj(TETRA_V, TETRA_F, negative=True), "T.OBJ?x=1"),
])
def test_a_tetrahedron_in_every_format(data: bytes, uri: str) -> None:
    m = mr.read_mesh(data, uri, ONE)
    # in the order first met in the triangles (the first face is 0 2 1)
    assert m.vertices == tuple(q3(TETRA_V[k]) for k in (0, 2, 1, 3))
    assert sorted(tuple(sorted(t)) for t in m.triangles.tolist()) == \
        sorted(tuple(sorted(f)) for f in TETRA_F)
    assert m.refs == (0,) and not m.flat.any()
    assert m.half == ONE and m.reach == 1
    assert m.floats.tolist() == [list(TETRA_V[k]) for k in (0, 2, 1, 3)]


def test_a_cube_of_quads_is_fanned_and_closed() -> None:
    m = mr.read_mesh(obj(CUBE_V, CUBE_F), "c.obj", (Q(1, 2), Q(1, 2), Q(2)))
    assert len(m.vertices) == 8 and len(m.triangles) == 12
    assert m.half == (Q(1, 2), Q(1, 2), Q(2)) and m.reach == 3
    assert m.triangles.tolist()[:2] == [[0, 1, 2], [0, 2, 3]]  # the fan of (0 1 3 2)


def test_values_are_exact_as_written_and_as_float32() -> None:
    verts = [("0.1", "0", "0"), ("1e-3", "0", "0"), ("0", "1", "0"), ("0", "0", "-2.5")]
    asc = mr.read_mesh(ascii_stl(verts, TETRA_F), "t.stl", (Q("0.001"), Q(1), Q(1)))
    assert (Q(1, 10000), Q(0), Q(0)) in asc.vertices  # 0.1 * 0.001, exactly
    assert (Q(1, 1000000), Q(0), Q(0)) in asc.vertices
    assert (Q(0), Q(0), Q(-5, 2)) in asc.vertices
    fl = [(0.1, 0.0, 0.0), (0.001, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, -2.5)]
    binary = mr.read_mesh(binary_stl(fl, TETRA_F), "t.stl", ONE)
    assert binary.vertices[0][0] == Q(float(np.float32(0.1)))  # the float32, not 0.1
    assert binary.vertices[0][0] != Q(1, 10)


def test_equal_vertices_merge_and_degenerate_triangles_drop() -> None:
    # the tetrahedron written with a repeated vertex and a triangle with two equal corners
    verts = [*TETRA_V, TETRA_V[1]]
    faces = [(0, 2, 4), (0, 1, 3), (0, 3, 2), (4, 2, 3), (0, 1, 4)]
    m = mr.read_mesh(obj(verts, faces), "t.obj", ONE)
    assert len(m.vertices) == 4 and len(m.triangles) == 4
    # a scale of 0 on an axis flattens everything onto a plane: corners merge
    with pytest.raises(mr.MeshRefused, match=r"open|no triangle"):
        mr.read_mesh(obj(CUBE_V, CUBE_F), "c.obj", (Q(0), Q(1), Q(1)))


def test_shells_and_their_reference_vertices() -> None:
    far = [(x + 5.0, y, z) for x, y, z in TETRA_V]
    faces = TETRA_F + [tuple(k + 4 for k in f) for f in TETRA_F]
    m = mr.read_mesh(obj(TETRA_V + far, faces), "two.obj", ONE)
    assert m.refs == (0, 4)
    # written second first: the indices follow the file, the references too
    m2 = mr.read_mesh(obj(far + TETRA_V, faces), "two.obj", ONE)
    assert m2.refs == (0, 4) and m2.vertices[0] == (Q(5), Q(0), Q(0))


def test_a_flat_closed_mesh_is_its_segment() -> None:
    # two copies of a triangle with collinear corners: every edge in two triangles
    verts = [(0.0, 0.0, 0.0), (1.0, 0.0, 0.0), (3.0, 0.0, 0.0)]
    m = mr.read_mesh(obj(verts, [(0, 1, 2), (0, 2, 1)]), "flat.obj", ONE)
    assert m.flat.tolist() == [True, True]
    assert sorted(m.ends[0].tolist()) == [0, 2]


@pytest.mark.parametrize(("data", "uri", "match"), [
    (b"", "e.stl", "the file is empty"),
    (b"   \n", "e.obj", "the file is empty"),
    (b"<COLLADA/>", "hand.dae", r"a \.dae mesh is not read \(read: STL, OBJ\)"),
    (b"x", "hand", "suffix-less"),
    (b"\0" * 40, "s.stl", "too short for a binary STL"),
    (binary_stl(TETRA_V, TETRA_F)[:-10], "s.stl", "needs 284 bytes"),
    (b"\0" * 80 + struct.pack("<I", 2_000_001), "s.stl", "more than the 2,000,000"),
    (binary_stl([(float("inf"), 0.0, 0.0), *TETRA_V[1:]], TETRA_F), "s.stl", "not finite"),
    (ascii_stl([("nan", 0, 0), *TETRA_V[1:]], TETRA_F), "s.stl", "not finite"),
    (ascii_stl([("1e-99999", 0, 0), *TETRA_V[1:]], TETRA_F), "s.stl", "exponent"),
    (ascii_stl([("0x1", 0, 0), *TETRA_V[1:]], TETRA_F), "s.stl", "not a number"),
    (b"solid x\nvertex 0 0 0\nvertex 1 0 0\nendloop\n", "s.stl", "facet 0 has 2 vertices"),
    (b"solid x\nvertex 0 0\n", "s.stl", "expected 'vertex x y z'"),
    (b"v 0 0 0\nf 1 2 3\n", "m.obj", "face names vertex 2, and 1 are defined"),
    (b"v 0 0 0\nv 1 0 0\nf 1 2\n", "m.obj", "at least 3 vertices"),
    (b"v 0 0 0\nf 1 x 3\n", "m.obj", "'x' is not a vertex index"),
    (b"v 0 0\n", "m.obj", "expected 'v x y z'"),
    (b"v 0 0 0\nv 0 0 0\nv 0 0 0\nf 1 2 3\n", "m.obj", "no triangle with three distinct"),
    (obj(TETRA_V, TETRA_F[:3]), "open.obj", r"mesh 'open.obj' is open: 3 edges not in "
                                            "exactly two triangles"),
    (obj(TETRA_V, [*TETRA_F, TETRA_F[0]]), "fin.obj", "is open: 3 edges"),
    (b"\xff\xfe solid", "m.obj", "not UTF-8"),
])
def test_refusals_are_one_line(data: bytes, uri: str, match: str) -> None:
    with pytest.raises(mr.MeshRefused, match=match) as info:
        mr.read_mesh(data, uri, ONE)
    assert "\n" not in str(info.value)


# ------------------------------------------------------------ the header's entries


def test_an_entry_gives_its_bytes() -> None:
    data = binary_stl(TETRA_V, TETRA_F)
    assert mr.entry_bytes(entry(data)) == data
    assert mr.INFLATE_CAP == 2 ** 30


@pytest.mark.parametrize(("change", "match"), [
    (lambda e: {**e, "zlib": base64.b64encode(zlib.compress(b"other")).decode()}, "sha256"),
    (lambda e: {**e, "sha256": e["sha256"].upper()}, "64 lowercase hex"),
    (lambda e: {**e, "zlib": "not base64!"}, "not base64"),
    (lambda e: {**e, "zlib": base64.b64encode(b"not zlib").decode()}, "does not inflate"),
    (lambda e: {**e, "zlib": base64.b64encode(zlib.compress(b"x")[:-3]).decode()},
     "incomplete"),
    (lambda e: {**e, "zlib": base64.b64encode(zlib.compress(b"x") + b"junk").decode()},
     "after the end"),
    (lambda e: {"sha256": e["sha256"]}, "exactly sha256 and zlib"),
    (lambda e: {**e, "extra": 1}, "exactly sha256 and zlib"),
    (lambda e: [e], "exactly sha256 and zlib"),
])
def test_a_bad_entry_is_refused(change, match: str) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(mr.MeshRefused, match=match):
        mr.entry_bytes(change(entry(b"solid x\n")))


def test_a_byte_changed_with_the_hash_kept_is_refused() -> None:
    data = bytearray(binary_stl(TETRA_V, TETRA_F))
    good = entry(bytes(data))
    data[100] ^= 1
    forged = {"sha256": good["sha256"], "zlib": entry(bytes(data))["zlib"]}
    with pytest.raises(mr.MeshRefused, match="not the SHA-256 of the inflated bytes"):
        mr.entry_bytes(forged)


def test_a_zlib_bomb_stops_at_the_cap() -> None:
    bomb = entry(b"\0" * 3_000_000)  # 3 MB from a few kB
    assert len(bomb["zlib"]) < 10_000
    with pytest.raises(mr.MeshRefused, match="inflates to more than 1,000,000 bytes"):
        mr.entry_bytes(bomb, cap=1_000_000)
    assert len(mr.entry_bytes(bomb, cap=3_000_000)) == 3_000_000


URI = "package://m/t.stl"
TEXT = one_link(mesh_col(URI, xyz="0.5 0 0"))
FILES = {URI: binary_stl(TETRA_V, TETRA_F)}


def test_the_header_carries_the_meshes() -> None:
    spec = typed(robot_field(TEXT, FILES))
    assert spec.arm is not None
    (body,) = spec.arm.bodies
    assert body.shape == "mesh" and body.mesh is not None and body.mesh.uri == URI
    assert body.size == (2.0, 2.0, 2.0)  # the symmetric box about the frame: |v_k| <= 1


@pytest.mark.parametrize(("meshes", "match"), [
    ({}, "scenario.robot.meshes: expected absent"),
    ({URI: entry(FILES[URI]), "package://m/other.stl": entry(FILES[URI])},
     r"scenario.robot.meshes.package://m/other.stl: no collision mesh of the arm's body"),
    ({"package://m/T.stl": entry(FILES[URI])}, "mesh 'package://m/t.stl' has no entry"),
    ({URI: {**entry(FILES[URI]), "sha256": "0" * 64}},
     r"scenario.robot.meshes.package://m/t.stl: sha256: not the SHA-256"),
    ({URI: "bytes"}, "expected an object with exactly sha256 and zlib"),
    ([], "scenario.robot.meshes: expected an object"),
])
def test_wrong_missing_and_extra_entries_are_format_violations(meshes, match: str) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(FormatError, match=match):
        typed(robot_field(TEXT, FILES, meshes=meshes))


def test_a_missing_meshes_field_and_an_open_mesh_are_format_violations() -> None:
    with pytest.raises(FormatError, match=r"has no entry in scenario\.robot\.meshes"):
        typed(robot_field(TEXT, {}))
    open_files = {URI: binary_stl(TETRA_V, TETRA_F[:3])}
    with pytest.raises(FormatError, match=r"scenario\.robot\.urdf_text: link 'l1': mesh "
                                          r"'package://m/t\.stl' is open: 3 edges"):
        typed(robot_field(TEXT, open_files))


def test_meshes_off_the_body_need_no_entry() -> None:
    # a link above base is not the arm's: its mesh is not read, and needs no entry
    from tests.support.urdf_text import joint, link, robot
    text = robot(link("top", mesh_col("package://m/x.stl")) + link("base") + link(
        "l1", '<collision><geometry><sphere radius="0.1"/></geometry></collision>')
        + joint("up", "fixed", "top", "base")
        + joint("j", "revolute", "base", "l1", '<axis xyz="0 0 1"/>'))
    spec = typed(robot_field(text, {}))
    assert spec.arm is not None and spec.arm.bodies[0].shape == "sphere"


# ------------------------------------------------------------ exact values, at random

DEC = st.decimals(min_value=-1000, max_value=1000, places=4, allow_nan=False,
                  allow_infinity=False)


@settings(max_examples=40, deadline=None)
@given(st.lists(st.tuples(DEC, DEC, DEC), min_size=4, max_size=4, unique=True),
       st.tuples(DEC, DEC, DEC))
def test_vertices_are_the_decimals_times_the_scale(verts, scale) -> None:  # type: ignore[no-untyped-def]
    sc = tuple(Q(str(s)) for s in scale)
    try:
        m = mr.read_mesh(obj(verts, TETRA_F), "t.obj", sc)  # type: ignore[arg-type]
    except mr.MeshRefused as exc:  # only when scaling merges corners
        assert "open" in str(exc) or "no triangle" in str(exc)
        assert 0 in sc
        return
    want = {tuple(Q(str(x)) * s for x, s in zip(v, sc, strict=True)) for v in verts}
    assert set(m.vertices) == want


@settings(max_examples=40, deadline=None)
@given(st.lists(st.tuples(*[st.floats(-1e6, 1e6, width=32)] * 3), min_size=4, max_size=4,
                unique=True))
def test_binary_vertices_are_the_float32s(verts) -> None:  # type: ignore[no-untyped-def]
    data = binary_stl(verts, TETRA_F)
    try:
        m = mr.read_mesh(data, "t.stl", ONE)
    except mr.MeshRefused:
        assert len({q3(v) for v in verts}) < 4  # -0.0 and 0.0 are one vertex
        return
    assert set(m.vertices) == {q3(v) for v in verts}


def test_the_trace_schema_allows_the_meshes_and_their_shape() -> None:
    import json
    from pathlib import Path

    import jsonschema
    root = json.loads((Path(__file__).resolve().parents[2] / "traces" /
                       "trace.schema.json").read_text("utf-8"))
    schema = {"$schema": root["$schema"], "$defs": root["$defs"],
              "$ref": "#/$defs/urdf_robot"}
    good = robot_field(TEXT, FILES)
    jsonschema.validate(good, schema)
    for bad in ({URI: {**good["meshes"][URI], "size": 3}},
                {URI: {"sha256": "A" * 64, "zlib": ""}}, {URI: {"zlib": ""}}, {}):
        with pytest.raises(jsonschema.ValidationError):
            jsonschema.validate({**good, "meshes": bad}, schema)
