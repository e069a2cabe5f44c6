"""Mesh primitives in the verifier's urdf world (verifier/world/urdf_mesh.py and its
float kernels, urdf_mesh_float.py), from headers built by hand (tests/verifier/
mesh_scene.py): known answers on a tetrahedron and a cube touching boxes, spheres,
capsules and each other exactly and 1e-12 apart, a box or sphere wholly inside a mesh,
two shells with a gap, a flat mesh, the float pass off, the broad phase; and the
verdicts against oracles in exact Fractions (Fourier-Motzkin for two convex solids,
the distance to a box for spheres) at random."""

from __future__ import annotations

from fractions import Fraction
from itertools import pairwise, product

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from graspcert.verifier.world import urdf as sp
from tests.verifier.mesh_files import (
    CUBE_F,
    CUBE_V,
    TETRA_F,
    TETRA_V,
    binary_stl,
    obj,
    triangles,
)
from tests.verifier.mesh_scene import (
    LATTICE,
    box,
    geo_col,
    mesh_col,
    one_link,
    robot_field,
    sphere,
    two_links,
    typed,
    verdict,
    world,
)

Q = Fraction
TET = "package://m/t.stl"
CUBE = "package://m/c.obj"
FILES = {TET: binary_stl(TETRA_V, TETRA_F), CUBE: obj(CUBE_V, CUBE_F)}
ROWS = np.array([[0], [1], [2]], dtype=np.int64)  # q = -1, 0, 1
FORBIDDEN, FREE, UNSURE = sp.FORBIDDEN, sp.FREE, sp.UNSURE

TETRA_AT = one_link(mesh_col(TET, xyz="0.5 0 0"))  # the tetrahedron at x in [0.5, 1.5]
CUBE_AT = one_link(mesh_col(CUBE, xyz="0.5 0 0", scale="0.5 0.5 0.5"))  # [0, 1] x [-.5, .5]^2


# ------------------------------------------------------------ known answers at q = 0


def test_a_tetrahedron_touching_a_box_at_a_vertex_and_a_face() -> None:
    for obstacle, want in [(box((1.5, -1, -1), (2, 1, 1)), FORBIDDEN),  # its corner (1.5, 0, 0)
                           (box((1.500000000001, -1, -1), (2, 1, 1)), FREE),
                           (box((-1, -1, -1), (3, 1, 0)), FORBIDDEN),  # its face z = 0
                           (box((-1, -1, -1), (3, 1, -1e-12)), FREE),
                           (box((0.5, 0.5, 0.5), (2, 2, 2)), FORBIDDEN),  # on x-.5+y+z=1
                           (box((0.500000000001, 0.5, 0.5), (2, 2, 2)), FREE),
                           (box((0.5, 0.25, 0.25), (2, 2, 2)), FORBIDDEN)]:  # through it
        w = world(TETRA_AT, {TET: FILES[TET]}, [obstacle])
        assert verdict(w) == want, obstacle
        assert w.undecided_count == 0


def test_a_box_wholly_inside_a_closed_mesh_meets_it() -> None:
    w = world(CUBE_AT, {CUBE: FILES[CUBE]}, [box((0.4, -0.1, -0.1), (0.6, 0.1, 0.1))])
    assert w.classify(ROWS).tolist() == [FORBIDDEN] * 3  # turned by 1 rad, still around it
    assert w.exact_decided == 0  # the float pass: no triangle near, the centre inside


def test_a_sphere_inside_a_cube_touching_it_and_just_apart() -> None:
    r = 0.1 * 3 ** 0.5  # the corner (1, .5, .5) is sqrt(0.03) from (1.1, .6, .6)
    corner = FORBIDDEN if Q(repr(r)) ** 2 >= Q(3, 100) else FREE
    cases = [(sphere((0.5, 0, 0), 0.1), FORBIDDEN), (sphere((1.2, 0, 0), 0.2), FORBIDDEN),
             (sphere((1.200000000001, 0, 0), 0.2), FREE), (sphere((3, 0, 0.5), 0.2), FREE),
             (sphere((1.1, 0.6, 0.6), r), corner),
             (sphere((1.1, 0.6, 0.6), 0.1732), FREE), (sphere((1.1, 0.6, 0.6), 0.1733),
                                                       FORBIDDEN)]
    for obstacle, want in cases:
        w = world(CUBE_AT, {CUBE: FILES[CUBE]}, [obstacle])
        assert verdict(w) == want, obstacle
        assert w.undecided_count == 0


def test_inconsistent_winding_is_the_same_solid() -> None:
    flipped = [f if i % 2 else tuple(reversed(f)) for i, f in enumerate(CUBE_F)]
    files = {CUBE: obj(CUBE_V, flipped)}
    for obstacle, want in [(sphere((0.5, 0, 0), 0.1), FORBIDDEN),
                           (sphere((1.2, 0, 0), 0.2), FORBIDDEN),
                           (sphere((1.3, 0, 0), 0.2), FREE)]:
        assert verdict(world(CUBE_AT, files, [obstacle])) == want


def test_two_shells_with_a_gap_between() -> None:
    far = [(x + 3.0, y, z) for x, y, z in TETRA_V]
    files = {TET: binary_stl(TETRA_V + far, TETRA_F + [tuple(k + 4 for k in f)
                                                         for f in TETRA_F])}
    text = one_link(mesh_col(TET))
    # in the mesh's box, in neither solid: free; inside the second shell: forbidden
    assert verdict(world(text, files, [sphere((2.0, 0.2, 0.2), 0.1)])) == FREE
    assert verdict(world(text, files, [sphere((3.2, 0.2, 0.2), 0.05)])) == FORBIDDEN
    assert verdict(world(text, files, [box((3.1, 0.1, 0.1), (3.2, 0.2, 0.2))])) == FORBIDDEN


def test_a_flat_closed_mesh_is_its_segment() -> None:
    flat = "package://m/flat.obj"
    files = {flat: obj([(0.0, 0.0, 0.0), (1.0, 0.0, 0.0), (3.0, 0.0, 0.0)],
                       [(0, 1, 2), (0, 2, 1)])}
    text = one_link(mesh_col(flat))
    assert verdict(world(text, files, [sphere((3.5, 0, 0), 0.5)])) == FORBIDDEN  # its end
    assert verdict(world(text, files, [sphere((3.500000000001, 0, 0), 0.5)])) == FREE
    assert verdict(world(text, files, [box((2, 0, -1), (4, 1, 1))])) == FORBIDDEN
    assert verdict(world(text, files, [box((1, 1e-12, -1), (4, 1, 1))])) == FREE


# ------------------------------------------------------------ self-collision


def _self(first: str, second: str, at: str, files: dict[str, bytes] = FILES) -> list[int]:
    w = world(two_links(first, second, at), files, self_collision=True)
    assert w.self_pairs == 1
    got: list[int] = w.classify(ROWS).tolist()
    assert w.undecided_count == 0
    return got


HALF_CUBE = mesh_col(CUBE, scale="0.5 0.5 0.5")  # [-0.5, 0.5]^3 about its link


def test_mesh_against_mesh_touching_apart_and_inside() -> None:
    tet = mesh_col(TET)
    assert _self(tet, HALF_CUBE, "1.5 0 0") == [FREE, FORBIDDEN, FREE]  # corner on face
    assert _self(tet, HALF_CUBE, "1.500000000001 0 0") == [FREE, FREE, FREE]
    small = mesh_col(TET, xyz="0.1 0.1 0.1", scale="0.5 0.5 0.5")
    assert _self(small, mesh_col(CUBE, scale="3 3 3"), "0 0 0") == [FORBIDDEN] * 3


def test_capsule_box_and_sphere_links_against_a_mesh_link() -> None:
    cyl = '<cylinder radius="0.1" length="1"/>'
    assert _self(geo_col(cyl, xyz="0.9 0 0"), HALF_CUBE, "1.5 0 0") == [FREE, FORBIDDEN, FREE]
    assert _self(geo_col(cyl, xyz="0.899999999999 0 0"), HALF_CUBE, "1.5 0 0") == [FREE] * 3
    # the capsule through the cube, its ends outside: its axis crosses two faces
    assert _self(geo_col('<cylinder radius="0.01" length="4"/>', xyz="1.5 0 0"), HALF_CUBE,
                 "1.5 0 0") == [FREE, FORBIDDEN, FREE]
    cube_box = '<box size="0.2 0.2 0.2"/>'
    assert _self(geo_col(cube_box, xyz="0.8 0 0"), HALF_CUBE, "1.4 0 0") == \
        [FREE, FORBIDDEN, FREE]
    assert _self(geo_col(cube_box, xyz="0.8 0 0"), HALF_CUBE, "1.400000000001 0 0") == \
        [FREE] * 3
    assert _self(geo_col('<sphere radius="0.1"/>', xyz="0.8 0 0"),
                 mesh_col(CUBE, scale="2 2 2"), "0 0 0") == [FORBIDDEN] * 3


# ------------------------------------------------------------ irrational poses, float off


def test_irrational_poses_are_decided_by_intervals_and_an_exact_touch_is_unsure() -> None:
    # at q = +-1 the cube turns about z: a sphere 1e-9 off the turned corner's reach
    w = world(CUBE_AT, {CUBE: FILES[CUBE]}, [sphere((0.0, 0.0, 1.0), 0.5)])  # on the top
    assert w.classify(ROWS).tolist() == [UNSURE, FORBIDDEN, UNSURE]
    assert w.undecided_count == 2  # resting on the face z = 0.5 of an irrational pose
    w = world(CUBE_AT, {CUBE: FILES[CUBE]}, [sphere((0.0, 0.0, 1.000000001), 0.5)])
    assert w.classify(ROWS).tolist() == [FREE, FREE, FREE]
    assert w.undecided_count == 0


def test_without_a_float_bound_every_test_is_exact() -> None:
    big = one_link(mesh_col(TET, scale="1e61 1e61 1e61"))
    w = world(big, {TET: FILES[TET]}, [box((1e61, -1, -1), (2e61, 1, 1))])
    assert not w.float_ok
    assert verdict(w) == FORBIDDEN
    w = world(big, {TET: FILES[TET]}, [box((1.0000000001e61, -1, -1), (2e61, 1, 1))])
    assert verdict(w) == FREE


def test_the_broad_phase_keeps_the_verdicts() -> None:
    rng = np.random.default_rng(3)
    obstacles = []
    for _ in range(40):
        lo = rng.uniform(-2, 2, 3)
        obstacles.append(box(lo.tolist(), (lo + rng.uniform(0.01, 0.3, 3)).tolist()))
    obstacles += [sphere(rng.uniform(-2, 2, 3).tolist(), 0.1) for _ in range(20)]
    text = two_links(mesh_col(TET, xyz="0.2 0 0"), HALF_CUBE, "-1 0 0")
    spec = typed(robot_field(text, FILES, self_collision=True), obstacles)  # both meshes
    assert spec.arm is not None
    rows = np.arange(21, dtype=np.int64)[:, None]
    from graspcert.verifier.lattice import Lattice
    lat = Lattice((-1.0,), (1.0,), (21,), "axis")
    got = []
    for broad in (True, False):
        w = sp.SpatialWorld(spec.arm, lat, tool=(0.0, 0.0, 0.0),
                            boxes=[(tuple(lo), tuple(hi)) for lo, hi in spec.boxes],
                            spheres=[(tuple(c), r) for c, r in spec.balls],
                            self_collision=True, allowed_pairs=[], broad_phase=broad)
        got.append(w.classify(rows).tolist())
    assert got[0] == got[1]
    assert LATTICE.n == 1


# ------------------------------------------------------------ oracles, in Fractions

Ineq = tuple[tuple[Fraction, Fraction, Fraction], Fraction]  # a . x <= b


def _feasible(ineqs: list[Ineq]) -> bool:
    """Fourier-Motzkin: does some x satisfy every a . x <= b (closed sets)?"""
    rows = [(list(a), b) for a, b in ineqs]
    for k in range(3):
        pos = [r for r in rows if r[0][k] > 0]
        neg = [r for r in rows if r[0][k] < 0]
        out = [r for r in rows if r[0][k] == 0]
        for (a1, b1), (a2, b2) in product(pos, neg):
            s, t = -a2[k], a1[k]
            out.append(([s * x + t * y for x, y in zip(a1, a2, strict=True)], s * b1 + t * b2))
        seen: dict[tuple[Fraction, ...], Fraction] = {}
        for a, b in out:  # keep one row per direction, the tightest
            m = max(abs(x) for x in a) or Fraction(1)
            key = tuple(x / m for x in a)
            seen[key] = min(seen.get(key, b / m), b / m)
        rows = [(list(a), b) for a, b in seen.items()]
    return all(b >= 0 for _, b in rows)


def _solid(verts: list[tuple[Fraction, ...]], faces: list[tuple[int, int, int]]) -> list[Ineq]:
    """A convex mesh's solid as half-spaces (each face's plane, facing away from the
    centroid)."""
    g = [sum(v[k] for v in verts) / len(verts) for k in range(3)]
    out: list[Ineq] = []
    for i, j, k in faces:
        a, b, c = verts[i], verts[j], verts[k]
        u = [b[m] - a[m] for m in range(3)]
        v = [c[m] - a[m] for m in range(3)]
        n = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]]
        if sum(n[m] * (g[m] - a[m]) for m in range(3)) > 0:
            n = [-x for x in n]
        out.append(((n[0], n[1], n[2]), sum(n[m] * a[m] for m in range(3))))
    return out


def _box(lo: list[Fraction], hi: list[Fraction]) -> list[Ineq]:
    out: list[Ineq] = []
    for k in range(3):
        e = [Fraction(0)] * 3
        e[k] = Fraction(1)
        out.append(((e[0], e[1], e[2]), hi[k]))
        out.append(((-e[0], -e[1], -e[2]), -lo[k]))
    return out


def _placed(verts: list[tuple[float, float, float]], scale: tuple[str, ...],
            at: tuple[str, ...]) -> list[tuple[Fraction, ...]]:
    return [tuple(Q(repr(x)) * Q(s) + Q(o) for x, s, o in zip(v, scale, at, strict=True))
            for v in verts]


EIGHTHS = st.integers(-8, 16).map(lambda k: Fraction(k, 8))
TETRA_SCALE, TETRA_XYZ = ("0.5", "0.75", "1.25"), ("0.25", "-0.5", "0.125")
TETRA_TEXT = one_link(mesh_col(TET, xyz=" ".join(TETRA_XYZ), scale=" ".join(TETRA_SCALE)))
TETRA_SOLID = _solid(_placed(TETRA_V, TETRA_SCALE, TETRA_XYZ), triangles(TETRA_F))


@settings(max_examples=40, deadline=None)
@given(st.lists(st.tuples(EIGHTHS, EIGHTHS).map(sorted), min_size=3, max_size=3))
def test_tetrahedron_against_boxes_as_fourier_motzkin_says(sides) -> None:  # type: ignore[no-untyped-def]
    lo, hi = [s[0] for s in sides], [s[1] for s in sides]
    w = world(TETRA_TEXT, {TET: FILES[TET]}, [box([float(x) for x in lo],
                                                  [float(x) for x in hi])])
    want = FORBIDDEN if _feasible(TETRA_SOLID + _box(lo, hi)) else FREE
    assert verdict(w) == want
    assert w.undecided_count == 0


@settings(max_examples=30, deadline=None)
@given(st.tuples(EIGHTHS, EIGHTHS, EIGHTHS))
def test_tetrahedron_against_a_cube_link_as_fourier_motzkin_says(at) -> None:  # type: ignore[no-untyped-def]
    cube_scale = ("0.25", "0.375", "0.5")
    text = two_links(mesh_col(TET, xyz=" ".join(TETRA_XYZ), scale=" ".join(TETRA_SCALE)),
                     mesh_col(CUBE, scale=" ".join(cube_scale)),
                     " ".join(str(float(x)) for x in at))
    w = world(text, FILES, self_collision=True)
    cube = _placed(CUBE_V, cube_scale, tuple(str(float(x)) for x in at))
    lo = [min(v[k] for v in cube) for k in range(3)]
    hi = [max(v[k] for v in cube) for k in range(3)]
    want = FORBIDDEN if _feasible(TETRA_SOLID + _box(lo, hi)) else FREE
    assert verdict(w) == want
    assert w.undecided_count == 0


@settings(max_examples=40, deadline=None)
@given(st.tuples(EIGHTHS, EIGHTHS, EIGHTHS), st.integers(1, 8).map(lambda k: Fraction(k, 8)))
def test_spheres_against_a_cube_as_the_distance_says(c, r) -> None:  # type: ignore[no-untyped-def]
    w = world(CUBE_AT, {CUBE: FILES[CUBE]}, [sphere([float(x) for x in c], float(r))])
    lo, hi = (Q(0), Q(-1, 2), Q(-1, 2)), (Q(1), Q(1, 2), Q(1, 2))
    d2 = sum(max(lo[k] - c[k], Q(0), c[k] - hi[k]) ** 2 for k in range(3))
    assert verdict(w) == (FORBIDDEN if d2 <= r * r else FREE)
    assert w.undecided_count == 0


# ------------------------------------------------------------ the float bound holds

MAGNITUDE = st.sampled_from(["1e-30", "0.05", "1.5", "1e3", "1e30"])
ANGLE = st.sampled_from(["0", "0.3", "-2.5", "1e5"])


@settings(max_examples=30, deadline=None)
@given(MAGNITUDE, MAGNITUDE, ANGLE, ANGLE, ANGLE, MAGNITUDE)
def test_every_float_mesh_vertex_is_within_the_bound(off: str, sc: str, a1: str, a2: str,
                                                     a3: str, joint_at: str) -> None:
    from graspcert.verifier.lattice import Lattice
    from graspcert.verifier.world import urdf_numbers as sn
    from graspcert.verifier.world.common import joint_values
    from graspcert.verifier.world.urdf_mesh import place
    from tests.support.urdf_text import joint, link, robot
    text = robot(link("base") + link("l1", mesh_col(CUBE, xyz=f"{off} -{off} 0.5",
                                                    rpy=f"{a1} {a2} {a3}",
                                                    scale=f"{sc} 0.5 {sc}"))
                 + joint("j", "revolute", "base", "l1",
                         f'<origin xyz="{joint_at} 0 1" rpy="{a3} 0 {a1}"/>'
                         '<axis xyz="0 0.6 0.8"/>', limits=(-3.0, 3.0)))
    spec = typed(robot_field(text, {CUBE: FILES[CUBE]}))
    assert spec.arm is not None
    lat = Lattice((-3.0,), (3.0,), (5,), "axis")
    w = sp.SpatialWorld(spec.arm, lat, tool=(0.0, 0.0, 0.0), boxes=[], spheres=[],
                        self_collision=False, allowed_pairs=[])
    assert w.float_ok
    bound = w.margin - sp.TOLERANCE * w.scale
    rows = np.arange(5, dtype=np.int64)[:, None]
    rot, pos = spec.arm.body_frames(joint_values(lat, rows))
    shape = spec.arm.bodies[0].mesh
    assert shape is not None
    for r, row in enumerate(rows.tolist()):
        fm = place(shape, rot[r, 0], pos[r, 0])
        _, em, _ = sp.ExactPoses(w, row, 2048).core(0, 0)
        for i in range(len(shape.vertices)):
            gap = max(abs(float(sn.mid(e)) - f) for e, f in zip(em.v(i), fm.world[i],
                                                                strict=True))
            assert gap <= bound, (row, i, gap, bound)


# ------------------------------------------------------------ a self pair below the base


def _siblings(offset: str) -> str:
    """base --(j about z)--> l1; l1 --(fixed)--> a (the cube [-.5, .5]^3) and b (a
    sphere of 1e-14 at (offset, 0, 0)): a and b meet in l1's frame, not the base's."""
    from tests.support.urdf_text import joint, link, robot
    return robot(link("base") + link("l1") + link("a", HALF_CUBE)
                 + link("b", geo_col('<sphere radius="1e-14"/>', xyz=f"{offset} 0 0"))
                 + joint("j", "revolute", "base", "l1", '<axis xyz="0 0 1"/>')
                 + joint("fa", "fixed", "l1", "a") + joint("fb", "fixed", "l1", "b"))


def test_a_self_pair_judged_in_its_common_frame() -> None:
    inside = world(_siblings("0.4999999999999"), FILES, self_collision=True)
    assert inside.classify(ROWS).tolist() == [FORBIDDEN] * 3  # 1e-13 inside a face
    outside = world(_siblings("0.5000000000001"), FILES, self_collision=True)
    assert outside.classify(ROWS).tolist() == [FREE] * 3
    assert inside.undecided_count == outside.undecided_count == 0
    assert outside.exact_decided == 3  # the face 1e-13 from the centre: exactly, in l1


def test_a_ray_in_another_frame_starts_afresh() -> None:
    from graspcert.verifier.world.urdf_mesh import Plan, Ray, exact_decide
    from graspcert.verifier.world.urdf_mesh_exact import ExactMesh
    from graspcert.verifier.world.urdf_mesh_read import read_mesh
    one = Q(1)
    shape = read_mesh(FILES[CUBE], CUBE, (one, one, one))
    eye = [[one, Q(0), Q(0)], [Q(0), one, Q(0)], [Q(0), Q(0), one]]
    m = ExactMesh(shape, eye, [Q(0), Q(0), Q(0)])
    far = (sp.POINT, [Q(5), Q(0), Q(0)], Q(1, 10))
    empty = np.zeros(0, dtype=np.int64)
    forged = Plan(-1, empty, [Ray(0, -1, 0, 1, empty)])  # "odd, nothing left": inside
    assert exact_decide(forged, m, far) == 1  # taken as the float pass certified it
    assert exact_decide(forged, m, far, same_frame=False) == 0  # recounted: outside
    centre = (sp.POINT, [Q(0), Q(0), Q(0)], Q(1, 10))
    assert exact_decide(Plan(-1, empty, [Ray(0, -1, 0, 0, empty)]), m, centre,
                        same_frame=False) == 1


# ------------------------------------------------------------ the exact kernels, at random

HALVES = st.integers(0, 4).map(lambda k: Fraction(k, 2))
POINT3 = st.tuples(HALVES, HALVES, HALVES)


def _cross3(u: list[Fraction], v: list[Fraction]) -> list[Fraction]:
    return [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]]


def _sub3(a: tuple[Fraction, ...], b: tuple[Fraction, ...]) -> list[Fraction]:
    return [a[k] - b[k] for k in range(3)]


def _dot3(a: list[Fraction], b: list[Fraction]) -> Fraction:
    return sum((a[k] * b[k] for k in range(3)), Fraction(0))


def _triangle(t: tuple[tuple[Fraction, ...], ...]) -> list[Ineq]:
    """A non-flat triangle as a system: its plane (two inequalities), three edges."""
    a, b, c = t
    n = _cross3(_sub3(b, a), _sub3(c, a))
    out: list[Ineq] = [((n[0], n[1], n[2]), _dot3(n, list(a))),
                       ((-n[0], -n[1], -n[2]), -_dot3(n, list(a)))]
    for p, q, r in ((a, b, c), (b, c, a), (c, a, b)):
        m = _cross3(n, _sub3(q, p))
        if _dot3(m, _sub3(r, p)) < 0:
            m = [-x for x in m]
        out.append(((-m[0], -m[1], -m[2]), -_dot3(m, list(p))))  # m . (x - p) >= 0
    return out


def _non_flat(t: tuple[tuple[Fraction, ...], ...]) -> bool:
    return any(_cross3(_sub3(t[1], t[0]), _sub3(t[2], t[0])))


TRIANGLE = st.tuples(POINT3, POINT3, POINT3).filter(_non_flat)


@settings(max_examples=50, deadline=None)
@given(TRIANGLE, TRIANGLE)
def test_triangle_pairs_by_separating_axes_as_fourier_motzkin_says(t1, t2) -> None:  # type: ignore[no-untyped-def]
    from graspcert.verifier.world.urdf_mesh_exact import e_tri_tri
    want = int(_feasible(_triangle(t1) + _triangle(t2)))
    assert e_tri_tri([list(v) for v in t1], [list(v) for v in t2]) == want


@settings(max_examples=50, deadline=None)
@given(TRIANGLE, POINT3, POINT3)
def test_triangle_and_box_by_separating_axes_as_fourier_motzkin_says(t, c1, c2) -> None:  # type: ignore[no-untyped-def]
    from graspcert.verifier.world.urdf_mesh_exact import e_tri_box
    lo = [min(x, y) for x, y in zip(c1, c2, strict=True)]
    hi = [max(x, y) for x, y in zip(c1, c2, strict=True)]
    want = int(_feasible(_triangle(t) + _box(lo, hi)))
    eye = [[Q(1), Q(0), Q(0)], [Q(0), Q(1), Q(0)], [Q(0), Q(0), Q(1)]]
    got = e_tri_box(*[list(v) for v in t], [(x + y) / 2 for x, y in zip(lo, hi, strict=True)],
                    eye, [(y - x) / 2 for x, y in zip(lo, hi, strict=True)])
    assert got == want


@settings(max_examples=50, deadline=None)
@given(TRIANGLE, POINT3, POINT3)
def test_triangle_distances_are_exact_at_the_minimiser(t, p, e) -> None:  # type: ignore[no-untyped-def]
    from graspcert.verifier.world.urdf_mesh_exact import e_tri_point, e_tri_seg
    a, b, c = ([*v] for v in t)
    lo, hi = e_tri_point(a, b, c, list(p))
    assert lo == hi  # Fractions: the solver's point is the minimiser
    samples = [(Q(i, 6), Q(j, 6)) for i in range(7) for j in range(7 - i)]
    for s, u in samples:  # no point of the triangle is nearer
        x = [a[k] + s * (b[k] - a[k]) + u * (c[k] - a[k]) for k in range(3)]
        assert hi <= _dot3(_sub3(tuple(x), p), _sub3(tuple(x), p))
    d = _sub3(e, p)
    if any(d):
        lo, hi = e_tri_seg(a, b, c, list(p), d)
        assert lo == hi
        meets = _feasible(_triangle(t) + _segment(p, e))
        assert (hi == 0) == meets


def _segment(p: tuple[Fraction, ...], q: tuple[Fraction, ...]) -> list[Ineq]:
    """The segment pq as a system: on its line (two planes, twice each), between."""
    d = _sub3(q, p)
    out: list[Ineq] = []
    k = max(range(3), key=lambda i: abs(d[i]))
    for j in range(3):
        if j == k:
            continue
        # d_k (x_j - p_j) - d_j (x_k - p_k) = 0
        a = [Fraction(0)] * 3
        a[j], a[k] = d[k], -d[j]
        b = d[k] * p[j] - d[j] * p[k]
        out += [((a[0], a[1], a[2]), b), ((-a[0], -a[1], -a[2]), -b)]
    out.append(((-d[0], -d[1], -d[2]), -_dot3(d, list(p))))  # d . x >= d . p
    out.append(((d[0], d[1], d[2]), _dot3(d, list(q))))  # d . x <= d . q
    return out


def _segment_box_d2(a: list[Fraction], b: list[Fraction], lo: list[Fraction],
                    hi: list[Fraction]) -> Fraction:
    """The squared distance from segment ab to the box [lo, hi], exactly: on each piece
    between the parameters where a coordinate crosses a face, the squared distance is a
    quadratic in t; its least value on the piece is at an end or at its vertex."""
    d = [b[k] - a[k] for k in range(3)]
    ts = {Fraction(0), Fraction(1)}
    for k in range(3):
        if d[k]:
            ts |= {t for t in ((lo[k] - a[k]) / d[k], (hi[k] - a[k]) / d[k]) if 0 < t < 1}
    order = sorted(ts)

    def f(t: Fraction) -> Fraction:
        x = [a[k] + t * d[k] for k in range(3)]
        return sum((max(lo[k] - x[k], Fraction(0), x[k] - hi[k]) ** 2 for k in range(3)),
                   Fraction(0))

    best = min(f(t) for t in order)
    for t0, t1 in pairwise(order):
        tm = (t0 + t1) / 2  # the piece's quadratic: which coordinates are outside, where
        x = [a[k] + tm * d[k] for k in range(3)]
        aa = bb = Fraction(0)
        for k in range(3):
            if x[k] < lo[k]:
                aa, bb = aa + d[k] * d[k], bb + d[k] * (a[k] - lo[k])
            elif x[k] > hi[k]:
                aa, bb = aa + d[k] * d[k], bb + d[k] * (a[k] - hi[k])
        if aa and t0 < -bb / aa < t1:
            best = min(best, f(-bb / aa))
    return best


@settings(max_examples=40, deadline=None)
@given(st.tuples(EIGHTHS, EIGHTHS, EIGHTHS), st.integers(1, 16).map(lambda k: Fraction(k, 8)),
       st.integers(1, 4).map(lambda k: Fraction(k, 8)))
def test_capsules_against_a_cube_link_as_the_distance_says(c, length, r) -> None:  # type: ignore[no-untyped-def]
    cyl = f'<cylinder radius="{float(r)}" length="{float(length)}"/>'
    text = two_links(geo_col(cyl, xyz=" ".join(str(float(x)) for x in c)),
                     mesh_col(CUBE, scale="0.5 0.25 0.375"), "0.5 0 0")
    w = world(text, FILES, self_collision=True)
    a = [c[0], c[1], c[2] - length / 2]
    b = [c[0], c[1], c[2] + length / 2]
    lo, hi = [Q(0), Q(-1, 4), Q(-3, 8)], [Q(1), Q(1, 4), Q(3, 8)]
    want = FORBIDDEN if _segment_box_d2(a, b, lo, hi) <= r * r else FREE
    assert verdict(w) == want
    assert w.undecided_count == 0


# ------------------------------------------------------------ the float pass, against none

COORD = st.integers(-4, 12).map(lambda k: k / 8)


@settings(max_examples=25, deadline=None)
@given(st.tuples(COORD, COORD, COORD), st.tuples(COORD, COORD, COORD),
       st.sampled_from(["box", "sphere", "capsule", "mesh"]))
def test_the_float_pass_agrees_with_the_exact_path_alone(p1, p2, kind) -> None:  # type: ignore[no-untyped-def]
    """Every row at q = -1, 0, 1 (turned by an irrational angle at +-1) judged with the
    float pass and without it: the same verdict wherever the exact path alone decides."""
    tet = mesh_col(TET, xyz="0.25 0 0", scale="0.75 0.5 1")
    if kind == "box":
        text, files = one_link(tet), {TET: FILES[TET]}
        obstacles = [box([min(a, b) for a, b in zip(p1, p2, strict=True)],
                         [max(a, b) for a, b in zip(p1, p2, strict=True)])]
    elif kind == "sphere":
        text, files, obstacles = one_link(tet), {TET: FILES[TET]}, [sphere(p1, 0.25)]
    elif kind == "capsule":
        cyl = geo_col('<cylinder radius="0.125" length="1.5"/>')
        text, files, obstacles = two_links(tet, cyl, "{} {} {}".format(*p1)), FILES, []
    else:
        text = two_links(tet, HALF_CUBE, "{} {} {}".format(*p2))
        files, obstacles = FILES, []
    fast = world(text, files, obstacles, self_collision=True)
    slow = world(text, files, obstacles, self_collision=True)
    slow.float_ok = False
    got, want = fast.classify(ROWS).tolist(), slow.classify(ROWS).tolist()
    assert slow.exact_decided + slow.undecided_count == 3  # every row, exactly
    for g, x in zip(got, want, strict=True):
        assert x == UNSURE or g == x, (got, want)


# ------------------------------------------------------------ a concave mesh

L_CAP = [(1.0, 1.0), (1.0, 2.0), (0.0, 2.0), (0.0, 0.0), (2.0, 0.0), (2.0, 1.0)]  # from the
# reflex corner, so that its fan stays inside the L
L_V = [(x, y, 0.0) for x, y in L_CAP] + [(x, y, 1.0) for x, y in L_CAP]
L_F = [(0, 5, 4, 3, 2, 1), tuple(range(6, 12))] + [  # both caps fanned from the corner
    (i, (i + 1) % 6, (i + 1) % 6 + 6, i + 6) for i in range(6)]
L_URI = "package://m/l.obj"
L_TEXT = one_link(mesh_col(L_URI))
L_BOXES = [((Q(0), Q(0), Q(0)), (Q(2), Q(1), Q(1))), ((Q(0), Q(0), Q(0)), (Q(1), Q(2), Q(1)))]


def _box_d2(c: tuple[Fraction, ...], lo: tuple[Fraction, ...], hi: tuple[Fraction, ...]
            ) -> Fraction:
    return sum((max(lo[k] - c[k], Q(0), c[k] - hi[k]) ** 2 for k in range(3)), Q(0))


def test_a_concave_mesh_against_spheres_in_and_out_of_its_notch() -> None:
    files = {L_URI: obj(L_V, L_F)}
    assert verdict(world(L_TEXT, files, [sphere((1.5, 1.5, 0.5), 0.2)])) == FREE
    assert verdict(world(L_TEXT, files, [sphere((1.5, 1.5, 0.5), 0.5)])) == FORBIDDEN
    assert verdict(world(L_TEXT, files, [sphere((0.5, 0.5, 0.5), 0.1)])) == FORBIDDEN
    assert verdict(world(L_TEXT, files, [box((1.25, 1.25, 0.25), (1.75, 1.75, 0.75))])) == FREE


@settings(max_examples=40, deadline=None)
@given(st.tuples(EIGHTHS, EIGHTHS, EIGHTHS), st.integers(1, 6).map(lambda k: Fraction(k, 8)),
       st.lists(st.tuples(EIGHTHS, EIGHTHS).map(sorted), min_size=3, max_size=3))
def test_a_concave_mesh_as_its_two_boxes_say(c, r, sides) -> None:  # type: ignore[no-untyped-def]
    files = {L_URI: obj(L_V, L_F)}
    w = world(L_TEXT, files, [sphere([float(x) for x in c], float(r))])
    near = min(_box_d2(c, lo, hi) for lo, hi in L_BOXES) <= r * r
    assert verdict(w) == (FORBIDDEN if near else FREE)
    lo, hi = [s[0] for s in sides], [s[1] for s in sides]
    w = world(L_TEXT, files, [box([float(x) for x in lo], [float(x) for x in hi])])
    meets = any(all(lo[k] <= b[1][k] and b[0][k] <= hi[k] for k in range(3)) for b in L_BOXES)
    assert verdict(w) == (FORBIDDEN if meets else FREE)
    assert w.undecided_count == 0


# ------------------------------------------------------------ one row, or many at once


@settings(max_examples=20, deadline=None)
@given(st.tuples(COORD, COORD, COORD), st.sampled_from(["sphere", "capsule", "box"]))
def test_the_batched_float_pass_never_contradicts_the_single_one(p, kind) -> None:  # type: ignore[no-untyped-def]
    from graspcert.verifier.lattice import Lattice
    from graspcert.verifier.world.common import joint_values
    from graspcert.verifier.world.urdf_mesh import batch_status, float_plan, place
    shapes = {"sphere": '<sphere radius="0.25"/>', "box": '<box size="0.5 0.25 0.75"/>',
              "capsule": '<cylinder radius="0.125" length="1.5"/>'}
    text = two_links(mesh_col(TET, scale="0.75 0.5 1"), geo_col(shapes[kind]),
                     "{} {} {}".format(*p))
    spec = typed(robot_field(text, {TET: FILES[TET]}, self_collision=True))
    assert spec.arm is not None
    lat = Lattice((-3.0,), (3.0,), (41,), "axis")
    w = sp.SpatialWorld(spec.arm, lat, tool=(0.0, 0.0, 0.0), boxes=[], spheres=[],
                        self_collision=True, allowed_pairs=[])
    rows = np.arange(41, dtype=np.int64)[:, None]
    cen, rot = w._cores(joint_values(lat, rows))
    slack = 4 * w.margin + sp.ROUNDING * w.scale
    ns = np.arange(41)
    data = w._gather(cen, rot, ns, np.full(41, 1), np.full(41, 1), int(w.kind[1]))
    shape = spec.arm.bodies[0].mesh
    assert shape is not None
    many = batch_status(shape, rot[:, 0], cen[:, 0], int(w.kind[1]), data,
                        float(w.radius[1]), slack, w.scale)
    for n in range(41):
        core = (int(w.kind[1]), tuple(x[n] for x in data), float(w.radius[1]))
        one = float_plan(place(shape, rot[n, 0], cen[n, 0]), core, slack).status
        assert {int(many[n]), one} != {0, 1}, (n, many[n], one)
    assert len(set(many.tolist())) >= 1


# ------------------------------------------------------------ a whole trace


def _ur5_with_a_mesh(scale: str, meshes: dict[str, dict[str, str]] | None = None
                     ) -> list[dict[str, object]]:
    """The stored ur5-enclosed trace, its wrist's capsule joined by a tetrahedron mesh of
    ``scale`` in the same frame, the header's text and hash and meshes to match."""
    import hashlib
    import re

    from tests.support.traces import example
    records = example("ur5-enclosed")
    robot_ = records[0]["scenario"]["robot"]
    text = robot_["urdf_text"]
    m = re.search(r'<collision>\s*(<origin[^>]*/>)\s*<geometry><cylinder radius="0.046" '
                  r'length="0.125"/></geometry>\s*</collision>', text)
    assert m is not None
    mesh = (f'<collision>{m.group(1)}<geometry><mesh filename="{TET}" scale="{scale}"/>'
            '</geometry></collision>')
    text = text.replace(m.group(0), m.group(0) + mesh, 1)
    robot_["urdf_text"] = text
    robot_["urdf_sha256"] = hashlib.sha256(text.encode()).hexdigest()
    robot_["meshes"] = meshes if meshes is not None else {TET: entry_of(FILES[TET])}
    return records


def entry_of(data: bytes) -> dict[str, str]:
    from tests.verifier.mesh_files import entry
    return entry(data)


def test_a_whole_trace_with_a_mesh_in_its_header() -> None:
    from tests.support.traces import checks, explain, verify
    inside = verify(_ur5_with_a_mesh("0.01 0.01 0.01"))  # within the wrist's capsule
    assert inside.accepted, explain(inside)
    assert "10 primitives" in " ".join(inside.notes)
    bigger = verify(_ur5_with_a_mesh("0.3 0.3 0.3"))  # beyond it: more is forbidden
    assert not bigger.accepted and {v.invariant for v in bigger.violations} == {"ground-truth"}
    forged = bytearray(FILES[TET])
    forged[90] ^= 4
    bad = {TET: {"sha256": entry_of(FILES[TET])["sha256"],
                 "zlib": entry_of(bytes(forged))["zlib"]}}
    refused = verify(_ur5_with_a_mesh("0.01 0.01 0.01", bad))
    assert ("format", "header") in checks(refused)
    assert "sha256: not the SHA-256" in explain(refused)
