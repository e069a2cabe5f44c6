"""Collision meshes in the producer's world against an oracle: a closed mesh of a box
is the same solid as the URDF ``<box>`` it outlines (docs/spatial.md, "Meshes: which
set a mesh stands for"), so an arm of box links and the same arm with those boxes as
OBJ or STL meshes must forbid exactly the same lattice points, obstacles touching
included; and small shapes whose answer is known by hand."""

from __future__ import annotations

import struct
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, reject, settings
from hypothesis import strategies as st

from graspcert.reference.exact_trig import UndecidedSign
from graspcert.reference.lattice import Lattice
from graspcert.reference.spatial import ObstacleBox, ObstacleSphere, SpatialArmWorld
from graspcert.reference.urdf import URDFError, load_urdf, loads_urdf

# a box [-hx, hx] x [-hy, hy] x [0, l]: its 8 corners and 6 quads (OBJ, from 1)
QUADS = ((1, 4, 3, 2), (5, 6, 7, 8), (1, 2, 6, 5), (2, 3, 7, 6), (3, 4, 8, 7), (4, 1, 5, 8))


def corners(hx: float, hy: float, length: float,
            along: str = "z") -> list[tuple[float, float, float]]:
    """The box's corners, standing along z from 0 to ``length`` (or lying along x)."""
    out = [(-hx, -hy, 0.0), (hx, -hy, 0.0), (hx, hy, 0.0), (-hx, hy, 0.0),
           (-hx, -hy, length), (hx, -hy, length), (hx, hy, length), (-hx, hy, length)]
    if along == "x":
        out = [(z, y, -x) for x, y, z in out]
    return out


def box_obj(hx: float, hy: float, length: float, along: str = "z") -> str:
    lines = [f"v {x!r} {y!r} {z!r}" for x, y, z in corners(hx, hy, length, along)]
    lines += ["f " + " ".join(str(i) for i in q) for q in QUADS]
    return "\n".join(lines) + "\n"


def box_stl(hx: float, hy: float, length: float, along: str = "z") -> bytes:
    v = corners(hx, hy, length, along)
    tris = [(q[0], q[i], q[i + 1]) for q in QUADS for i in (1, 2)]
    out = bytearray(b"binary box".ljust(80, b" ") + struct.pack("<I", len(tris)))
    for t in tris:
        out += struct.pack("<3f", 0.0, 0.0, 0.0)
        for i in t:
            out += struct.pack("<3f", *v[i - 1])
        out += b"\0\0"
    return bytes(out)


LINKS = ((0.05, 0.04, 0.3), (0.04, 0.05, 0.25), (0.03, 0.03, 0.2))  # half x, half y, length
HALF_PI = "1.5707963267948966"


def arm_urdf(kind: str, turned: bool = False) -> str:
    """Three links along x, each a box (kind "box") or its mesh ("obj", "stl"): with
    ``turned`` the mesh stands along z and the collision origin lays it down (an rpy
    whose cosine is irrational), else its vertices lie along x already."""
    parts = ['<robot name="boxes">', '<link name="base"/>']
    parent, at = "base", 0.0
    for i, (hx, hy, ln) in enumerate(LINKS):
        name = f"l{i}"
        parts.append(f'<joint name="j{i}" type="revolute"><parent link="{parent}"/>'
                     f'<child link="{name}"/><origin xyz="{at!r} 0 0"/><axis xyz="0 0 1"/>'
                     '<limit lower="-3" upper="3"/></joint>')
        if kind == "box":
            geom = (f'<origin xyz="{ln / 2!r} 0 0"/>'
                    f'<geometry><box size="{ln!r} {2 * hy!r} {2 * hx!r}"/></geometry>')
        elif not turned:
            geom = f'<geometry><mesh filename="link{i}.{kind}"/></geometry>'
        else:
            # the mesh stands along its z axis; rpy (0, π/2, 0) lays it along x, so its
            # x extent becomes -z: hx is then the half height, hy the half width
            geom = (f'<origin xyz="0 0 0" rpy="0 {HALF_PI} 0"/><geometry>'
                    f'<mesh filename="link{i}.{kind}"/></geometry>')
        parts.append(f'<link name="{name}"><collision>{geom}</collision></link>')
        parent, at = name, ln
    parts.append(f'<joint name="jt" type="fixed"><parent link="{parent}"/><child link="tip"/>'
                 f'<origin xyz="{at!r} 0 0"/></joint><link name="tip"/></robot>')
    return "\n".join(parts)


def write_arm(folder: Path, kind: str, turned: bool = False) -> Path:
    along = "z" if turned else "x"
    for i, (hx, hy, ln) in enumerate(LINKS):
        if kind == "obj":
            (folder / f"link{i}.obj").write_text(box_obj(hx, hy, ln, along))
        elif kind == "stl":
            (folder / f"link{i}.stl").write_bytes(box_stl(hx, hy, ln, along))
    path = folder / f"arm_{kind}.urdf"
    path.write_text(arm_urdf(kind, turned))
    return path


LAT = Lattice((-1.5, -1.5, -1.5), (1.5, 1.5, 1.5), (7, 7, 7))
POINTS = np.array([(i, j, k) for i in range(7) for j in range(7) for k in range(7)])


def worlds(tmp: Path, boxes: tuple[ObstacleBox, ...], spheres: tuple[ObstacleSphere, ...],
           self_collision: bool = True, turned: bool = False) -> list[SpatialArmWorld]:
    out = []
    for kind in ("box", "obj", "stl"):
        arm = load_urdf(write_arm(tmp, kind, turned), "base", "tip")
        out.append(SpatialArmWorld(LAT, arm, boxes=boxes, spheres=spheres,
                                   self_collision=self_collision))
    return out


def test_the_mesh_of_a_box_has_the_box_s_rotation_right(tmp_path: Path) -> None:
    """The box links and the mesh links are the same solids at the zero pose: an
    obstacle touching the first link's top face (z = hx... its half height) meets
    all three, one 1e-9 above meets none."""
    hx = LINKS[0][0]
    for gap, meets in ((0.0, True), (1e-9, False)):
        lo = (0.1, -0.01, hx + gap)
        box = ObstacleBox(lo, (0.12, 0.01, hx + gap + 0.01))
        ws = worlds(tmp_path, (box,), (), self_collision=False, turned=True)
        zero = np.array([[3, 3, 3]])
        got = [bool(w.forbidden(zero)[0]) for w in ws]
        assert got == [meets] * 3, (gap, got)


coord = st.integers(-40, 40).map(lambda k: k / 80)  # multiples of 1/80 m: touches happen
size = st.integers(1, 12).map(lambda k: k / 80)


@st.composite
def obstacles(draw: st.DrawFn) -> tuple[tuple[ObstacleBox, ...], tuple[ObstacleSphere, ...]]:
    boxes = []
    for _ in range(draw(st.integers(0, 2))):
        lo = (draw(coord), draw(coord), draw(coord))
        boxes.append(ObstacleBox(lo, tuple(v + draw(size) for v in lo)))  # type: ignore[arg-type]
    spheres = [ObstacleSphere((draw(coord), draw(coord), draw(coord)), draw(size))
               for _ in range(draw(st.integers(0, 2)))]
    return tuple(boxes), tuple(spheres)


@settings(max_examples=12, deadline=None)
@given(obstacles())
def test_box_meshes_forbid_what_the_boxes_forbid(tmp_path_factory: pytest.TempPathFactory,
                                                 obs: tuple[tuple[ObstacleBox, ...],
                                                            tuple[ObstacleSphere, ...]]) -> None:
    tmp = tmp_path_factory.mktemp("arm")
    box, obj, stl = worlds(tmp, *obs)
    try:
        want = box.forbidden(POINTS)
    except UndecidedSign:  # an exact touch at an irrational pose: the boxes' own world
        reject()  # leaves it undecided (docs/spatial.md), so there is nothing to compare
    assert np.array_equal(obj.forbidden(POINTS), want)
    assert np.array_equal(stl.forbidden(POINTS), want)


def one_link(folder: Path, mesh_name: str, text: str | bytes, origin: str = "") -> Path:
    """A one-joint arm whose link's collision body is the given mesh file."""
    path = folder / mesh_name
    if isinstance(text, bytes):
        path.write_bytes(text)
    else:
        path.write_text(text)
    urdf = folder / "one.urdf"
    urdf.write_text(
        '<robot name="one"><link name="base"/><joint name="j" type="revolute">'
        '<parent link="base"/><child link="l"/><axis xyz="0 0 1"/>'
        '<limit lower="-1" upper="1"/></joint><link name="l"><collision>'
        f'{origin}<geometry><mesh filename="{mesh_name}"/></geometry></collision></link>'
        '</robot>')
    return urdf


TETRA = "v 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nv 0 0 0.1\nf 1 3 2\nf 1 2 4\nf 2 3 4\nf 3 1 4\n"
ZERO = np.array([[1]])  # joint value 0 on the lattice -1, 0, 1


def verdict(urdf: Path, boxes: tuple[ObstacleBox, ...] = (),
            spheres: tuple[ObstacleSphere, ...] = ()) -> tuple[bool, bool]:
    """(forbidden at q = 0 by the float-then-exact path, by the exact path alone)."""
    w = SpatialArmWorld(Lattice((-1.0,), (1.0,), (3,)), load_urdf(urdf, "base", "l"),
                        boxes=boxes, spheres=spheres)
    return bool(w.forbidden(ZERO)[0]), bool(w.forbidden_exact(ZERO)[0])


@pytest.mark.parametrize(("gap", "meets"), [(0.0, True), (1e-12, False), (-1e-12, True)])
def test_a_tetrahedron_touching_a_box_face(tmp_path: Path, gap: float, meets: bool) -> None:
    """The tetrahedron's corner (0.1, 0, 0) against a box whose face is x = 0.1 + gap:
    touching is meeting, decided exactly; 10⁻¹² apart is apart."""
    urdf = one_link(tmp_path, "t.obj", TETRA)
    box = ObstacleBox((0.1 + gap, -0.05, -0.05), (0.2, 0.05, 0.05))
    assert verdict(urdf, (box,)) == (meets, meets)


RADII = [float(np.sqrt(0.04 / 3)) + d for d in (-1e-12, 0.0, 1e-12)]
RADII += [float(np.nextafter(RADII[1], np.inf)), float(np.nextafter(RADII[1], -np.inf))]


@pytest.mark.parametrize("r", RADII)
def test_a_tetrahedron_face_against_a_sphere(tmp_path: Path, r: float) -> None:
    """The slanted face x + y + z = 0.1 against a ball centred at (0.1, 0.1, 0.1), whose
    foot (1/30, 1/30, 1/30) lies inside the face: they meet iff r² ≥ (0.2/√3)² = 4/300,
    r being the decimal of its float (exactly, an ulp either side)."""
    urdf = one_link(tmp_path, "t.obj", TETRA)
    want = Fraction(repr(r)) ** 2 >= Fraction(4, 300)
    assert verdict(urdf, (), (ObstacleSphere((0.1, 0.1, 0.1), r),)) == (want, want)


def test_a_box_wholly_inside_a_closed_mesh_meets_it(tmp_path: Path) -> None:
    """No triangle of the cube meets the small box inside it: it meets by parity."""
    urdf = one_link(tmp_path, "c.obj", box_obj(0.1, 0.1, 0.3))
    inner = ObstacleBox((-0.01, -0.01, 0.1), (0.01, 0.01, 0.12))
    outer = ObstacleBox((0.2, -0.01, 0.1), (0.22, 0.01, 0.12))
    assert verdict(urdf, (inner,)) == (True, True)
    assert verdict(urdf, (outer,)) == (False, False)
    ball = ObstacleSphere((0.0, 0.0, 0.15), 0.02)
    assert verdict(urdf, (), (ball,)) == (True, True)


def test_a_mesh_inside_a_non_adjacent_link_s_mesh_meets_it(tmp_path: Path) -> None:
    """Self-collision of two meshes with no triangle meeting: link l2's small cube sits
    inside l0's big one (l1 between them is adjacent to both)."""
    (tmp_path / "big.obj").write_text(box_obj(0.2, 0.2, 0.6))
    (tmp_path / "small.obj").write_text(box_obj(0.02, 0.02, 0.04))
    urdf = tmp_path / "nested.urdf"
    urdf.write_text(
        '<robot name="n"><link name="base"/>'
        '<joint name="j0" type="revolute"><parent link="base"/><child link="l0"/>'
        '<axis xyz="0 0 1"/><limit lower="-1" upper="1"/></joint>'
        '<link name="l0"><collision><geometry><mesh filename="big.obj"/></geometry>'
        '</collision></link>'
        '<joint name="j1" type="revolute"><parent link="l0"/><child link="l1"/>'
        '<origin xyz="0 0 0.1"/><axis xyz="0 0 1"/><limit lower="-1" upper="1"/></joint>'
        '<link name="l1"/>'
        '<joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>'
        '<origin xyz="0 0 0.1"/><axis xyz="0 0 1"/><limit lower="-1" upper="1"/></joint>'
        '<link name="l2"><collision><geometry><mesh filename="small.obj"/></geometry>'
        '</collision></link></robot>')
    arm = load_urdf(urdf, "base", "l2")
    w = SpatialArmWorld(Lattice((-1.0,) * 3, (1.0,) * 3, (3, 3, 3)), arm)
    pts = np.array([(i, j, k) for i in range(3) for j in range(3) for k in range(3)])
    assert w.forbidden(pts).all()
    assert w.forbidden_exact(pts[::5]).all()
    off = SpatialArmWorld(Lattice((-1.0,) * 3, (1.0,) * 3, (3, 3, 3)), arm,
                          allowed_pairs=frozenset({frozenset({"l0", "l2"})}))
    assert not off.forbidden(pts).any()


def test_an_open_mesh_is_refused_naming_the_link_and_uri(tmp_path: Path) -> None:
    urdf = one_link(tmp_path, "open.obj", TETRA.rsplit("f", 1)[0])
    with pytest.raises(URDFError) as e:
        load_urdf(urdf, "base", "l")
    msg = str(e.value)
    assert "\n" not in msg and "link 'l'" in msg and "'open.obj' is open: 3 edges" in msg


def test_collada_and_missing_meshes_are_one_line(tmp_path: Path) -> None:
    urdf = one_link(tmp_path, "arm.dae", "<COLLADA/>")
    with pytest.raises(URDFError, match=r"a \.dae mesh is not read \(read: STL, OBJ\)"):
        load_urdf(urdf, "base", "l")
    (tmp_path / "arm.dae").unlink()
    with pytest.raises(URDFError, match=r"arm\.dae"):
        load_urdf(urdf, "base", "l")
    with pytest.raises(URDFError, match="no folder to find it from"):
        loads_urdf(urdf.read_text(), "base", "l")


def test_nan_vertices_are_refused(tmp_path: Path) -> None:
    urdf = one_link(tmp_path, "n.obj", TETRA.replace("v 0.1 0 0", "v nan 0 0"))
    with pytest.raises(URDFError, match="not finite"):
        load_urdf(urdf, "base", "l")


@settings(max_examples=8, deadline=None)
@given(obstacles())
def test_the_float_pass_agrees_with_the_exact_path(tmp_path_factory: pytest.TempPathFactory,
                                                   obs: tuple[tuple[ObstacleBox, ...],
                                                              tuple[ObstacleSphere, ...]]) -> None:
    """On the meshed arm, the float-then-exact answers equal the exact path's alone."""
    tmp = tmp_path_factory.mktemp("arm")
    arm = load_urdf(write_arm(tmp, "obj"), "base", "tip")
    w = SpatialArmWorld(LAT, arm, boxes=obs[0], spheres=obs[1])
    some = POINTS[::11]
    try:
        exact = w.forbidden_exact(some)
    except UndecidedSign:  # an exact touch at an irrational pose (docs/spatial.md)
        reject()
    assert np.array_equal(w.forbidden(some), exact)
