"""Mesh obstacles (issue 23): a closed mesh at any pose is its solid, decided exactly by
both sides, as the test's own oracle decides it.

``mesh = { file, scale, pose = { position, quaternion = { w, x, y, z } } }``
(docs/spatial.md, "Mesh obstacles").  Here

* random arms of sphere primitives among turned convex meshes: the producer's
  ``forbidden`` and the verifier's ``classify``, broad phase on and off, equal the
  oracle of tests/support/mesh_oracle.py at every lattice point it decides;
* scenes built to touch exactly (a sphere on a turned face, on an edge; a sphere deep
  inside the solid, near no triangle), and a hair away;
* a UR5 among a two-shell mesh: both sides agree at every lattice point;
* the scenario syntax, the header (the bytes and their hash), the verifier's check of
  them, the viewer, and the refusals, one line each.
"""

from __future__ import annotations

import json
import subprocess
import sys
from fractions import Fraction
from pathlib import Path
from typing import Any

import jsonschema
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import graspcert
from graspcert import verifier
from graspcert.reference.scenario import ScenarioError
from graspcert.traces.io import read_all, schema
from graspcert.verifier import world as vw
from tests.support.agree import agree, drawn, oracle_agrees, ur5_among
from tests.support.exact_oracle import Chain, Joint, Prim, Scene3
from tests.support.extreme_scenes import producer_world
from tests.support.extreme_scenes import verifier_world as verifier_scene_world


def _arm(reach: str = "0.5", radius: str = "0.05") -> Chain:
    """Two joints: l1 turns about z and carries a sphere ``reach`` out along x; l2 turns
    about y at its end and carries a second sphere half as far again."""
    return Chain({"base": (), "l1": (Prim("sphere", (radius,), (reach, "0", "0")),),
                  "l2": (Prim("sphere", (radius,), ("0.25", "0", "0")),)},
                 (Joint("j1", "revolute", "base", "l1", axis=("0", "0", "1"),
                        limits=("-3", "3")),
                  Joint("j2", "revolute", "l1", "l2", axis=("0", "1", "0"), limits=("-1", "1"),
                        xyz=(reach, "0", "0"))))


# convex solids, unit sized, every triangle wound outward (checked in _outward)
CUBE = (((-1, -1, -1), (1, -1, -1), (1, 1, -1), (-1, 1, -1),
         (-1, -1, 1), (1, -1, 1), (1, 1, 1), (-1, 1, 1)),
        ((0, 2, 1), (0, 3, 2), (4, 5, 6), (4, 6, 7), (0, 1, 5), (0, 5, 4),
         (1, 2, 6), (1, 6, 5), (2, 3, 7), (2, 7, 6), (3, 0, 4), (3, 4, 7)))
OCTAHEDRON = (((1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)),
              ((0, 2, 4), (2, 1, 4), (1, 3, 4), (3, 0, 4), (2, 0, 5), (1, 2, 5), (3, 1, 5),
               (0, 3, 5)))
TETRAHEDRON = (((1, 1, 1), (1, -1, -1), (-1, 1, -1), (-1, -1, 1)),
               ((0, 1, 2), (0, 3, 1), (0, 2, 3), (1, 3, 2)))
SOLIDS = (CUBE, OCTAHEDRON, TETRAHEDRON)


def _outward(verts: Any, tris: Any) -> bool:
    """Every face's normal points away from the centroid (a convex solid's winding)."""
    q = [[Fraction(c) for c in v] for v in verts]
    mid = [sum(v[k] for v in q) / len(q) for k in range(3)]
    for a, b, c in tris:
        u = [q[b][k] - q[a][k] for k in range(3)]
        w = [q[c][k] - q[a][k] for k in range(3)]
        n = (u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0])
        if sum(n[k] * (q[a][k] - mid[k]) for k in range(3)) <= 0:
            return False
    return True


def _solid(shape: Any, sizes: tuple[str, str, str], at: tuple[str, str, str],
           quat: tuple[str, str, str, str]) -> Any:
    """A Scene3 mesh obstacle: the unit solid stretched by ``sizes``, written as
    decimals, at ``at`` turned by ``quat``."""
    verts = tuple(tuple(_times(c, s) for c, s in zip(v, sizes, strict=True)) for v in shape[0])
    return (verts, shape[1], at, quat)


def _times(c: int, s: str) -> str:
    return "0" if c == 0 else (s if c > 0 else f"-{s}")


def test_the_solids_are_wound_outward() -> None:
    assert all(_outward(*s) for s in SOLIDS)


DIGITS = st.sampled_from(["0", "1", "-1", "2", "0.5", "-0.3", "3", "0.7"])
QUATERNIONS = st.tuples(DIGITS, DIGITS, DIGITS, DIGITS).filter(
    lambda q: any(Fraction(v) != 0 for v in q))
# near the spheres' paths (l1's circle of radius 0.5 in z = 0, l2's up to 0.75 out), or not
PLACES = st.sampled_from([("0.3", "0.4", "0"), ("0.45", "0.6", "0"), ("-0.5", "0", "0.05"),
                          ("0", "0.75", "0"), ("0.6", "-0.45", "-0.1"), ("-0.4", "-0.3", "0.2"),
                          ("0.7", "0.2", "0.3"), ("0", "0", "0.6"), ("-0.6", "0.2", "-0.3")])
SIZE = st.sampled_from(["0.05", "0.1", "0.15", "0.2", "0.3"])


@st.composite
def mesh_scenes(draw: st.DrawFn) -> Scene3:
    meshes = draw(st.lists(st.builds(_solid, st.sampled_from(SOLIDS),
                                     st.tuples(SIZE, SIZE, SIZE), PLACES,
                                     QUATERNIONS), min_size=2, max_size=3))
    return Scene3(_arm(), lower=(-3.0, -1.0), upper=(3.0, 1.0), points=(13, 5),
                  meshes=tuple(meshes))


@settings(max_examples=20, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow])
@given(mesh_scenes())
def test_turned_meshes_are_judged_as_the_oracle_judges(scene: Scene3) -> None:
    assert oracle_agrees(scene) > 0


def _at_zero(scene: Scene3) -> list[bool]:
    """Both sides' verdicts at j1 = 0, j2 = 0 (l1's sphere at (0.5, 0, 0)), broad phase
    on and off; they must be one answer."""
    row = np.array([[0, 1]], dtype=np.int64)
    out = []
    for broad in (True, False):
        out.append(bool(producer_world(scene, broad).forbidden(row)[0]))
        v = verifier_scene_world(scene, broad).classify(row)[0]
        assert v != vw.UNSURE
        out.append(bool(v == vw.FORBIDDEN))
    return out


def _cube_at(local: list[Fraction], half: str = "0.1") -> Scene3:
    """A cube mesh of half size ``half`` turned by q = (2, 0, 0, 1) (R's first column
    (3/5, 4/5, 0), its second (−4/5, 3/5, 0)), placed so that l1's sphere centre lies
    at ``local`` in the cube's frame."""
    rot = [[Fraction(3, 5), Fraction(-4, 5), Fraction(0)], [Fraction(4, 5), Fraction(3, 5),
                                                            Fraction(0)],
           [Fraction(0), Fraction(0), Fraction(1)]]
    sphere = (Fraction("0.5"), Fraction(0), Fraction(0))
    centre = [sphere[i] - sum(rot[i][j] * local[j] for j in range(3)) for i in range(3)]
    at = tuple(str(float(c)) for c in centre)
    assert [Fraction(v) for v in at] == centre, "the centre must be written exactly"
    return Scene3(_arm(), lower=(0.0, -1.0), upper=(3.0, 1.0), points=(7, 3),
                  meshes=(_solid(CUBE, (half, half, half), at, ("2", "0", "0", "1")),))


@pytest.mark.parametrize(("offset", "meets"), [("0", True), ("0.000001", False),
                                                 ("-0.000001", True)])
def test_a_sphere_on_a_turned_face_of_a_mesh(offset: str, meets: bool) -> None:
    gap = Fraction("0.1") + Fraction("0.05") + Fraction(offset)  # half size + radius
    assert _at_zero(_cube_at([gap, Fraction(0), Fraction(0)])) == [meets] * 4


@pytest.mark.parametrize(("d", "meets"), [("0.01", True), ("0.0100001", False)])
def test_a_sphere_on_a_turned_edge_of_a_mesh(d: str, meets: bool) -> None:
    """Centre at (h + 3d, h + 4d, 0) in the cube's frame: 5d from its edge; the radius
    is 0.05, so d = 0.01 touches exactly."""
    h, dd = Fraction("0.1"), Fraction(d)
    assert _at_zero(_cube_at([h + 3 * dd, h + 4 * dd, Fraction(0)])) == [meets] * 4


def test_a_sphere_deep_inside_the_solid_meets_it() -> None:
    """No triangle is within the radius (the cube's faces are 0.5 away): only the solid's
    parity says the sphere is inside."""
    assert _at_zero(_cube_at([Fraction(0), Fraction("0.1"), Fraction(0)], "0.6")) == [True] * 4


# ------------------------------------------------------------------ the scenario


def _obj(*shapes: tuple[Any, tuple[str, str, str], tuple[float, float, float]]) -> str:
    """An OBJ file of the solids (each stretched by its sizes and moved by its offset)."""
    lines: list[str] = []
    base = 0
    for shape, sizes, offset in shapes:
        for v in shape[0]:
            lines.append("v " + " ".join(str(float(Fraction(_times(c, s))) + o)
                                         for c, s, o in zip(v, sizes, offset, strict=True)))
        lines += [f"f {a + base + 1} {b + base + 1} {c + base + 1}" for a, b, c in shape[1]]
        base += len(shape[0])
    return "\n".join(lines) + "\n"


TWO_SHELLS = _obj((CUBE, ("0.05", "0.3", "0.2"), (0.0, 0.0, 0.0)),
                  (OCTAHEDRON, ("0.1", "0.1", "0.15"), (0.0, 0.0, 0.45)))
POSE = {"position": [0.45, 0.2, 0.25], "quaternion": {"w": 0.9238795, "x": 0.0, "y": 0.1,
                                                      "z": 0.3826834}}


def _ur5(*obstacles: dict[str, Any]) -> dict[str, Any]:
    return ur5_among("meshes", *obstacles)


@pytest.fixture
def rock(tmp_path: Path) -> Path:
    path = tmp_path / "rock.obj"
    path.write_text(TWO_SHELLS)
    return path


def _mesh(path: Path, **more: Any) -> dict[str, Any]:
    return {"mesh": {"file": str(path), "pose": POSE, **more}}


def test_a_ur5_among_a_two_shell_mesh_agrees_at_every_lattice_point(rock: Path) -> None:
    sc = graspcert.scenario_from_dict(_ur5(_mesh(rock, scale=[1.5, 1.0, 1.2])))
    rows = np.array(np.meshgrid(*(range(n) for n in sc.lattice.points), indexing="ij"),
                    dtype=np.int64).reshape(sc.lattice.dim, -1).T
    agree(sc, rows)
    forbidden = sc.world.forbidden(rows)
    assert forbidden.any() and not forbidden.all()
    assert (sc.world.forbidden_exact(rows[::7]) == forbidden[::7]).all()


def test_the_header_carries_the_bytes_and_the_verifier_checks_them(rock: Path,
                                                                   tmp_path: Path) -> None:
    sc = graspcert.scenario_from_dict(_ur5(_mesh(rock)))
    trace = tmp_path / "t.jsonl"
    graspcert.run(sc, trace)
    records = read_all(trace)
    entry = records[0]["scenario"]["obstacles"][0]["mesh"]
    assert entry["file"] == str(rock) and entry["scale"] == [1.0, 1.0, 1.0]
    assert entry["pose"] == POSE and set(entry) == {"file", "scale", "pose", "sha256", "zlib"}
    validator = jsonschema.Draft202012Validator(schema())
    for r in records:
        validator.validate(r)
    assert verifier.check(trace).accepted
    # the scenario read back from its own header needs no file
    rock.unlink()
    again = graspcert.scenario_from_dict(records[0]["scenario"])
    rows = np.array([[0, 0, 0, 0, 0, 0], [3, 1, 1, 1, 1, 1], [6, 2, 2, 1, 1, 1]])
    assert (again.world.forbidden(rows) == sc.world.forbidden(rows)).all()
    # a changed mesh with its old hash is refused by the verifier
    import base64
    import zlib
    other = zlib.compress(TWO_SHELLS.replace("0.45", "0.55").encode())
    lines = trace.read_text().splitlines()
    forged = json.loads(lines[0])
    forged["scenario"]["obstacles"][0]["mesh"]["zlib"] = base64.b64encode(other).decode()
    bad = tmp_path / "forged.jsonl"
    bad.write_text("\n".join([json.dumps(forged), *lines[1:]]) + "\n")
    report = verifier.check(bad)
    assert not report.accepted
    assert any("obstacles[0].mesh" in str(v) and "sha256" in str(v) for v in report.violations)


def test_the_viewer_draws_the_mesh_at_its_pose(rock: Path, tmp_path: Path) -> None:
    sc = graspcert.scenario_from_dict(_ur5(_mesh(rock)))
    found = drawn(sc, tmp_path, "/workspace/obstacles/meshes/0", "Mesh3D")
    verts = np.array(found["Mesh3D:vertex_positions"])
    assert len(verts) == 14 and len(found["Mesh3D:triangle_indices"]) == 20
    w, x, y, z = 0.9238795, 0.0, 0.1, 0.3826834
    n = (w * w + x * x + y * y + z * z) ** 0.5
    w, x, y, z = w / n, x / n, y / n, z / n
    rot = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                    [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                    [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
    corner = rot @ np.array([-0.05, -0.3, -0.2]) + np.array([0.45, 0.2, 0.25])
    assert np.abs(verts - corner).max(axis=1).min() < 1e-6


OPEN = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 2 4\nf 1 3 4\n"


@pytest.mark.parametrize(("text", "more", "message"), [
    (OPEN, {}, "is open: 3 edges not in exactly two triangles"),
    (TWO_SHELLS, {"scale": [1.0, 0.0, 1.0]}, "obstacles[0].mesh.scale[1]: a scale of 0"),
    (TWO_SHELLS, {"pose": {"position": [0, 0, 0],
                           "quaternion": {"w": 0, "x": 0, "y": 0, "z": 0}}},
     "obstacles[0].mesh.pose.quaternion: a quaternion of norm 0"),
    (TWO_SHELLS, {"colour": "red"}, "obstacles[0].mesh.colour: unknown key"),
    ("v 0 0 0\nf 1 2 3\n", {}, "obstacles[0].mesh"),
])
def test_a_bad_mesh_obstacle_is_one_line(tmp_path: Path, text: str, more: dict[str, Any],
                                         message: str) -> None:
    path = tmp_path / "m.obj"
    path.write_text(text)
    with pytest.raises(ScenarioError) as e:
        graspcert.scenario_from_dict(_ur5(_mesh(path, **more)))
    assert message in str(e.value) and "\n" not in str(e.value), str(e.value)


def test_a_missing_mesh_file_is_one_line_and_exit_2(tmp_path: Path) -> None:
    path = tmp_path / "s.toml"
    path.write_text("""name = "missing"
[space]
lower = [0.0, -1.5, 0.3, -2.4, -1.8, -0.3]
upper = [3.6, -0.3, 1.5, -1.2, -1.2, 0.3]
points = [7, 3, 3, 2, 2, 2]
[robot]
kind = "urdf"
urdf = "ur5"
[[obstacles]]
mesh = { file = "nowhere.stl" }
[sensor]
radius = 1.3
[start]
q = [0.0, -0.9, 0.9, -2.4, -1.8, -0.3]
[targets]
configurations = [[3.6, -0.3, 1.5, -1.2, -1.2, 0.3]]
""")
    out = subprocess.run([sys.executable, "-m", "graspcert", "run", str(path), "-o",
                          str(tmp_path / "t.jsonl")], capture_output=True, text=True)
    assert out.returncode == 2, out.stderr
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and "obstacles[0].mesh" in lines[0] and "nowhere.stl" in lines[0]
    assert not (tmp_path / "t.jsonl").exists()


CLOSED_TETRA = ("v 0 0 0\nv 0.3 0 0\nv 0 0.3 0\nv 0 0 0.3\n"
                "f 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n")
POINTS = ("v 0 0 0\nv 0.3 0 0\nv 0 0.3 0\nv 0 0 0.3\nv 0.05 0.05 0.05\n"
          "f 1 2 3\nf 1 2 4\nf 1 3 4\nf 5 2 3\n")  # open; the fifth corner is inside


def test_hull_true_takes_the_convex_hull_of_an_open_file(tmp_path: Path) -> None:
    """``hull = true``: the solid is the convex hull of the file's vertices, built
    exactly by each side (reference/mesh_hull.py, verifier/world/urdf_mesh_hull.py), of
    the corners of its triangles.  An open file of four triangles and five corners, one
    inside, is the tetrahedron: judged exactly as the closed tetrahedron at every
    lattice point, by both sides."""
    (tmp_path / "tetra.obj").write_text(CLOSED_TETRA)
    (tmp_path / "points.obj").write_text(POINTS)
    pose = {"position": [0.35, 0.1, 0.2], "quaternion": {"w": 2.0, "x": 0.0, "y": 1.0,
                                                         "z": 1.0}}
    closed = graspcert.scenario_from_dict(_ur5({"mesh": {"file": str(tmp_path / "tetra.obj"),
                                                         "pose": pose}}))
    hulled = graspcert.scenario_from_dict(_ur5({"mesh": {"file": str(tmp_path / "points.obj"),
                                                         "pose": pose, "hull": True}}))
    rows = np.array(np.meshgrid(*(range(n) for n in hulled.lattice.points), indexing="ij"),
                    dtype=np.int64).reshape(hulled.lattice.dim, -1).T
    forbidden = hulled.world.forbidden(rows)
    assert forbidden.tolist() == closed.world.forbidden(rows).tolist()
    assert forbidden.any() and not forbidden.all()
    agree(hulled, rows)
    trace = tmp_path / "t.jsonl"
    graspcert.run(hulled, trace)
    header = read_all(trace)[0]
    assert header["scenario"]["obstacles"][0]["mesh"]["hull"] is True
    assert verifier.check(trace).accepted
    with pytest.raises(ScenarioError, match="is open"):  # the same file without hull
        graspcert.scenario_from_dict(_ur5({"mesh": {"file": str(tmp_path / "points.obj"),
                                                    "pose": pose}}))


def test_hull_of_a_flat_file_is_one_line(tmp_path: Path) -> None:
    (tmp_path / "flat.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 2 4 3\n")
    with pytest.raises(ScenarioError) as e:
        graspcert.scenario_from_dict(_ur5({"mesh": {"file": str(tmp_path / "flat.obj"),
                                                    "hull": True}}))
    assert "hull: the vertices lie in one plane" in str(e.value) and "\n" not in str(e.value)
    with pytest.raises(ScenarioError) as e:
        graspcert.scenario_from_dict(_ur5({"mesh": {"file": str(tmp_path / "flat.obj"),
                                                    "hull": "yes"}}))
    assert "obstacles[0].mesh.hull: expected true or false" in str(e.value)


@settings(max_examples=60, deadline=None, derandomize=True)
@given(st.lists(st.tuples(*(st.integers(-4, 4),) * 3), min_size=4, max_size=30),
       st.sampled_from([1, 2, 3, 10]))
def test_both_hulls_are_closed_outward_and_hold_every_point(
        raw: list[tuple[int, int, int]], den: int) -> None:
    """Each side's exact hull of a point set (many of them coplanar or collinear: small
    integers): closed, every face with every point on or behind it, and the two sides
    keep the same points as the hull's vertices."""
    from graspcert.reference.mesh_hull import convex_hull
    from graspcert.reference.meshes import Mesh, MeshError, open_edges
    from graspcert.verifier.world.urdf_mesh_hull import HullRefused, hull_of

    pts = list(dict.fromkeys(tuple(Fraction(c, den) for c in p) for p in raw))
    try:
        mine = convex_hull(Mesh(tuple(pts), ()), "points")
    except MeshError:
        with pytest.raises(HullRefused):
            hull_of(pts, "points")
        return
    kept, tris = hull_of(pts, "points")
    assert not open_edges(mine)
    for verts, faces in ((mine.vertices, mine.triangles), ([pts[k] for k in kept], tris)):
        edges: dict[tuple[int, int], int] = {}
        for a, b, c in faces:
            for u, v in ((a, b), (b, c), (c, a)):
                edges[(u, v)] = edges.get((u, v), 0) + 1
        assert all(edges.get((v, u)) == 1 and n == 1 for (u, v), n in edges.items())
        for a, b, c in faces:
            pa, pb, pc = verts[a], verts[b], verts[c]
            n = np.cross(np.array(pb, dtype=object) - pa, np.array(pc, dtype=object) - pa)
            assert all((np.array(p, dtype=object) - pa) @ n <= 0 for p in pts)
    assert set(mine.vertices) == {pts[k] for k in kept}
