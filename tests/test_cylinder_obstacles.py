"""Cylinder obstacles (issue 23): a solid cylinder at any pose, exactly (not its capsule),
decided by both sides as the test's own oracle decides it.

``cylinder = { radius, length, pose = { position, quaternion = { w, x, y, z } } }``
(docs/spatial.md, "Cylinder obstacles").  Here

* random arms of sphere primitives among turned cylinders: producer and verifier, broad
  phase on and off, equal the oracle of tests/support/cylinder_oracle.py (the textbook
  distance, with its square root) at every lattice point it decides;
* random arms of capsules and boxes among turned cylinders: the two sides agree;
* a table of exact touches, each also a hair away: a sphere on the side, on a cap, on a
  rim; a capsule along the side and one crossing over a rim (the exact path's Sturm
  count); a box flat on a cap and against the side; a mesh link flat on a cap;
* the scenario syntax, the header, the viewer and the refusals.
"""

from __future__ import annotations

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
from tests.support.agree import drawn, oracle_agrees, ur5_among
from tests.support.exact_oracle import Chain, Joint, Prim, Scene3
from tests.support.extreme_scenes import producer_world
from tests.support.extreme_scenes import verifier_world as verifier_scene_world


def _arm(first: Prim, second: Prim | None = None, reach: str = "0.5") -> Chain:
    """l1 turns about z and carries ``first`` ``reach`` out along x; l2 turns about y at
    its end and carries ``second`` (a sphere by default) a quarter further."""
    second = second or Prim("sphere", ("0.05",), ("0.25", "0", "0"))
    return Chain({"base": (), "l1": (first,), "l2": (second,)},
                 (Joint("j1", "revolute", "base", "l1", axis=("0", "0", "1"),
                        limits=("-3", "3")),
                  Joint("j2", "revolute", "l1", "l2", axis=("0", "1", "0"), limits=("-1", "1"),
                        xyz=(reach, "0", "0"))))


SPHERE = Prim("sphere", ("0.05",), ("0.5", "0", "0"))
CAPSULE = Prim("cylinder", ("0.04", "0.3"), ("0.5", "0", "0"))
BOX = Prim("box", ("0.1", "0.06", "0.2"), ("0.5", "0", "0"))

DIGITS = st.sampled_from(["0", "1", "-1", "2", "0.5", "-0.3", "3", "0.7"])
QUATERNIONS = st.tuples(DIGITS, DIGITS, DIGITS, DIGITS).filter(
    lambda q: any(Fraction(v) != 0 for v in q))
PLACES = st.sampled_from([("0.3", "0.4", "0"), ("0.45", "0.6", "0"), ("-0.5", "0", "0.05"),
                          ("0", "0.75", "0"), ("0.6", "-0.45", "-0.1"), ("-0.4", "-0.3", "0.2"),
                          ("0.7", "0.2", "0.3"), ("0", "0", "0.6"), ("-0.6", "0.2", "-0.3")])
RADII = st.sampled_from(["0.03", "0.05", "0.1", "0.2"])
LENGTHS = st.sampled_from(["0", "0.1", "0.3", "0.6"])


@st.composite
def cylinder_scenes(draw: st.DrawFn, first: Prim = SPHERE) -> Scene3:
    cyls = draw(st.lists(st.tuples(RADII, LENGTHS, PLACES, QUATERNIONS), min_size=2,
                         max_size=3))
    return Scene3(_arm(first), lower=(-3.0, -1.0), upper=(3.0, 1.0), points=(13, 5),
                  cylinders=tuple(cyls))


@settings(max_examples=20, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow])
@given(cylinder_scenes())
def test_turned_cylinders_are_judged_as_the_oracle_judges(scene: Scene3) -> None:
    assert oracle_agrees(scene) > 0


@settings(max_examples=15, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow])
@given(st.one_of(cylinder_scenes(CAPSULE), cylinder_scenes(BOX)))
def test_capsules_and_boxes_among_cylinders_are_judged_alike(scene: Scene3) -> None:
    pts = np.array(scene.rows(), dtype=np.int64)
    prod = producer_world(scene).forbidden(pts)
    ver = verifier_scene_world(scene).classify(pts)
    assert not (ver == vw.UNSURE).any()
    assert prod.tolist() == (ver == vw.FORBIDDEN).tolist(), scene


# ------------------------------------------------------------------ exact touches

R = Fraction(1, 10)  # the obstacle's radius
H = Fraction(1, 5)  # half its length
G = Fraction(1, 20)  # a sphere's radius, a capsule's


def _slider(prim: Prim) -> Chain:
    """One prismatic joint along x (values 0, 0.1, 0.2: exact), carrying ``prim``."""
    return Chain({"base": (), "l1": (prim,)},
                 (Joint("j1", "prismatic", "base", "l1", axis=("1", "0", "0"),
                        limits=("0", "0.2")),), tip="l1")


def _at(x: Fraction) -> str:
    s = str(float(x))
    assert Fraction(s) == x, "every position is written exactly"
    return s


def _verdict(prim: Prim, quat: tuple[str, str, str, str] = ("1", "0", "0", "0")) -> list[bool]:
    """Both sides at j1 = 0 against the cylinder of radius R, length 2H at the origin,
    turned by ``quat``, broad phase on and off."""
    scene = Scene3(_slider(prim), lower=(0.0,), upper=(0.2,), points=(3,),
                   cylinders=((_at(R), _at(2 * H), ("0", "0", "0"), quat),))
    row = np.array([[0]], dtype=np.int64)
    out = []
    for broad in (True, False):
        out.append(bool(producer_world(scene, broad).forbidden(row)[0]))
        v = verifier_scene_world(scene, broad).classify(row)[0]
        assert v != vw.UNSURE
        out.append(bool(v == vw.FORBIDDEN))
    return out


def _sphere(x: Fraction, y: Fraction, z: Fraction) -> Prim:
    return Prim("sphere", (_at(G),), (_at(x), _at(y), _at(z)))


EPS = Fraction(1, 10 ** 6)
TOUCHES = {
    # the side: ρ = R + G; the cap: z = H + G over the disc; the rim: (3G/5, 4G/5) off it
    "sphere on the side": lambda e: _sphere((R + G + e) * Fraction(3, 5),
                                            (R + G + e) * Fraction(4, 5), Fraction(0)),
    "sphere on the cap": lambda e: _sphere(Fraction(3, 100), Fraction(4, 100), H + G + e),
    "sphere on the rim": lambda e: _sphere(R + 3 * G / 5 + e, Fraction(0), H + 4 * G / 5),
    # a capsule along the axis at ρ = R + G (its axis is its frame's z)
    "capsule along the side": lambda e: Prim("cylinder", (_at(G), "0.2"),
                                             (_at(R + G + e), "0", "0")),
    # a box flat on the cap, and a box against the side
    "box on the cap": lambda e: Prim("box", ("0.1", "0.1", "0.1"), ("0", "0", _at(H + G + e))),
    "box against the side": lambda e: Prim("box", ("0.1", "0.1", "0.1"),
                                           (_at(R + G + e), "0", "0")),
}


@pytest.mark.parametrize("name", sorted(TOUCHES))
def test_an_exact_touch_meets_and_a_hair_away_does_not(name: str) -> None:
    assert _verdict(TOUCHES[name](Fraction(0))) == [True] * 4, name
    assert _verdict(TOUCHES[name](EPS)) == [False] * 4, name
    assert _verdict(TOUCHES[name](-EPS)) == [True] * 4, name


def test_a_capsule_crossing_over_a_rim_touches_it_at_one_inner_point() -> None:
    """The obstacle turned so its axis is the base's x (q = (1, 0, 1, 0)); a vertical
    capsule at x = H + 4G/5, y = R + 3G/5 comes nearest the rim circle at its middle,
    exactly G away: a double root of the exact path's quartic, found by Sturm's count."""
    turn = ("1", "0", "1", "0")
    for e, want in ((Fraction(0), True), (EPS, False)):
        prim = Prim("cylinder", (_at(G), "0.2"), (_at(H + 4 * G / 5), _at(R + 3 * G / 5 + e),
                                                  "0"))
        assert _verdict(prim, turn) == [want] * 4


# ------------------------------------------------------------------ the scenario


def _ur5(*obstacles: dict[str, Any]) -> dict[str, Any]:
    return ur5_among("cylinders", *obstacles)


POLE = {"cylinder": {"radius": 0.12, "length": 0.6, "pose": {
    "position": [0.45, 0.2, 0.25], "quaternion": {"w": 2.0, "x": 1.0, "y": 0.0, "z": 1.0}}}}


def test_a_ur5_near_a_cylinder_runs_and_is_accepted(tmp_path: Path) -> None:
    from tests.support.agree import agree

    sc = graspcert.scenario_from_dict(_ur5(POLE))
    rows = np.array(np.meshgrid(*(range(n) for n in sc.lattice.points), indexing="ij"),
                    dtype=np.int64).reshape(sc.lattice.dim, -1).T
    agree(sc, rows)
    forbidden = sc.world.forbidden(rows)
    assert forbidden.any() and not forbidden.all()
    trace = tmp_path / "t.jsonl"
    graspcert.run(sc, trace)
    records = read_all(trace)
    assert records[0]["scenario"]["obstacles"] == [POLE]
    validator = jsonschema.Draft202012Validator(schema())
    for r in records:
        validator.validate(r)
    assert verifier.check(trace).accepted


def test_the_viewer_draws_the_cylinder(tmp_path: Path) -> None:
    sc = graspcert.scenario_from_dict(_ur5(POLE))
    found = drawn(sc, tmp_path, "/workspace/obstacles/cylinders", "Cylinders3D")
    assert found["Cylinders3D:centers"] == [pytest.approx([0.45, 0.2, 0.25])]
    assert found["Cylinders3D:lengths"] == [pytest.approx(0.6)]
    assert found["Cylinders3D:radii"] == [pytest.approx(0.12)]
    n = 6 ** 0.5
    assert found["Cylinders3D:quaternions"] == [pytest.approx([1 / n, 0, 1 / n, 2 / n])]


@pytest.mark.parametrize(("body", "message"), [
    ({"radius": 0.1, "pose": POLE["cylinder"]["pose"]}, "obstacles[0].cylinder.length: missing"),
    ({"radius": 0.1, "length": -0.2, "pose": POLE["cylinder"]["pose"]},
     "obstacles[0].cylinder.length: must be ≥ 0"),
    ({"radius": 0.0, "length": 0.2, "pose": POLE["cylinder"]["pose"]},
     "obstacles[0].cylinder.radius: must be > 0"),
    ({"radius": 0.1, "length": 0.2}, "obstacles[0].cylinder.pose: missing"),
    ({"radius": 0.1, "length": 0.2, "pose": {"position": [0, 0, 0], "quaternion": {
        "w": 0, "x": 0, "y": 0, "z": 0}}}, "a quaternion of norm 0"),
    ({"radius": 0.1, "length": 0.2, "height": 1, "pose": POLE["cylinder"]["pose"]},
     "obstacles[0].cylinder.height: unknown key"),
])
def test_a_bad_cylinder_is_one_line(body: dict[str, Any], message: str) -> None:
    with pytest.raises(ScenarioError) as e:
        graspcert.scenario_from_dict(_ur5({"cylinder": body}))
    assert message in str(e.value) and "\n" not in str(e.value), str(e.value)


CUBE_OBJ = """v -0.05 -0.05 -0.05
v 0.05 -0.05 -0.05
v 0.05 0.05 -0.05
v -0.05 0.05 -0.05
v -0.05 -0.05 0.05
v 0.05 -0.05 0.05
v 0.05 0.05 0.05
v -0.05 0.05 0.05
f 1 3 2
f 1 4 3
f 5 6 7
f 5 7 8
f 1 2 6
f 1 6 5
f 2 3 7
f 2 7 6
f 3 4 8
f 3 8 7
f 4 1 5
f 4 5 8
"""


@pytest.mark.parametrize(("lift", "scale", "meets"), [
    ("0.25", "1", True), ("0.250001", "1", False), ("0.249999", "1", True),
    ("0", "1", True),  # the cube inside the cylinder: its triangles are
    ("0", "10", True),  # the cylinder inside the cube: its centre is in the solid
])
def test_a_mesh_link_flat_on_a_cap(tmp_path: Path, lift: str, scale: str, meets: bool) -> None:
    """A cube mesh of half size 0.05 (times ``scale``) on a slider, its bottom face at
    z = lift − 0.05 over the cap z = 0.2 of the cylinder (radius 0.1): flat on it at 0.25."""
    (tmp_path / "cube.obj").write_text(CUBE_OBJ)
    (tmp_path / "arm.urdf").write_text(
        '<robot name="slider"><link name="base"/><link name="l1"><collision>'
        f'<origin xyz="0 0 {lift}"/><geometry><mesh filename="cube.obj" '
        f'scale="{scale} {scale} {scale}"/></geometry>'
        '</collision></link><joint name="j1" type="prismatic"><parent link="base"/>'
        '<child link="l1"/><axis xyz="1 0 0"/><limit lower="0" upper="2"/></joint>'
        '</robot>')
    data = {"name": "cube-on-a-cap", "space": {"lower": [0.0], "upper": [2.0], "points": [3]},
            "robot": {"kind": "urdf", "urdf": str(tmp_path / "arm.urdf"), "base": "base",
                      "tip": "l1"},
            "obstacles": [{"cylinder": {"radius": 0.1, "length": 0.4, "pose": {
                "position": [0.0, 0.0, 0.0], "quaternion": {"w": 1, "x": 0, "y": 0, "z": 0}}}}],
            "sensor": {"radius": 1.5}, "start": {"q": [2.0]},
            "targets": {"configurations": [[1.0]]}}
    sc = graspcert.scenario_from_dict(data)
    from tests.support.agree import verifier_world

    world, _ = verifier_world(sc)
    row = np.array([[0]], dtype=np.int64)
    assert bool(sc.world.forbidden(row)[0]) is meets
    assert bool(sc.world.forbidden_exact(row)[0]) is meets
    assert world.classify(row)[0] == (vw.FORBIDDEN if meets else vw.FREE)


def test_a_header_whose_cylinder_was_changed_is_rejected_by_ground_truth(tmp_path: Path) -> None:
    """The run sensed the pole as written; a header claiming a fatter pole disagrees with
    what the sensor readings say is free, and ground truth names it."""
    import json

    sc = graspcert.scenario_from_dict(_ur5(POLE))
    trace = tmp_path / "t.jsonl"
    graspcert.run(sc, trace)
    lines = trace.read_text().splitlines()
    head = json.loads(lines[0])
    head["scenario"]["obstacles"][0]["cylinder"]["radius"] = 0.3
    forged = tmp_path / "forged.jsonl"
    forged.write_text("\n".join([json.dumps(head), *lines[1:]]) + "\n")
    report = verifier.check(forged)
    assert not report.accepted
    assert {v.invariant for v in report.violations} == {"ground-truth"}, report.violations


ENDS = [  # a capsule touching the cylinder exactly at an end of its segment, or at t = 1/2
    ((0, 0, 1), (0, 0, 1), Fraction(1, 2)),  # on the cap, at t = 0
    ((0, 0, 1), (1, 0, 1), Fraction(1, 2)),
    ((1, 0, 0), (1, 0, 0), Fraction(1, 2)),  # on the side
    ((2, 0, 0), (-1, 0, 0), Fraction(1, 2)),  # at t = 1
    ((-1, 1, 0), (2, 0, 0), Fraction(1, 2)),  # at t = 1/2
]


@pytest.mark.parametrize(("a", "d", "grow"), ENDS)
def test_a_capsule_touching_at_a_piece_end_is_never_called_apart(
        a: tuple[int, ...], d: tuple[int, ...], grow: Fraction) -> None:
    """Both sides' segment kernels, on the cylinder r = h = 1/2: exact Fractions say
    meets; balls and intervals may not tell (the touch is a point) but must not say
    apart.  (The producer's pieces once lost their width to a float underflow after a
    thousand halvings and called such a touch apart.)"""
    from flint import ctx

    from graspcert.reference import spatial_cylinder as producer
    from graspcert.reference.spatial_geometry import Field
    from graspcert.verifier.world import urdf_cylinder as checker
    from graspcert.verifier.world.common import mpi_of
    from graspcert.verifier.world.urdf_numbers import IV

    half = Fraction(1, 2)
    qa, qd = [Fraction(x) for x in a], [Fraction(x) for x in d]
    assert producer._segment_exact(tuple(qa), tuple(qd), half, half, grow) is True
    assert checker._segment_rational(qa, qd, half, half, grow) == 1
    with ctx.workprec(128):
        f = Field(False)
        got = producer._segment_balls(f, tuple(f.num(x) for x in qa),
                                      tuple(f.num(x) for x in qd), f.num(half), f.num(half),
                                      f.num(grow))
    assert got in (True, None)

    def iv(x: Fraction) -> IV:
        return IV(mpi_of(x, 128), 128)

    assert checker._segment_pieces([iv(x) for x in qa], [iv(x) for x in qd], iv(half),
                                   iv(half), iv(grow)) in (1, None)


def test_a_polytope_whose_heights_are_uncertain_is_not_judged_as_exact() -> None:
    """The verifier's polytope test: the corners' xy are exact zeros but one corner's z
    is an interval round the cap's height 1/2.  Its projected points are all Fractions,
    yet the part in the slab is not known: the answer must be open, not 'meets' (the
    exact branch once looked at the projected points only)."""
    from mpmath.libmp import from_rational, round_ceiling, round_floor

    from graspcert.verifier.world import urdf_cylinder as checker
    from graspcert.verifier.world.urdf_numbers import IV

    lo, hi = Fraction(1, 2) - Fraction(1, 2 ** 100), Fraction(1, 2) + Fraction(1, 2 ** 100)
    z = IV((from_rational(lo.numerator, lo.denominator, 128, round_floor),
            from_rational(hi.numerator, hi.denominator, 128, round_ceiling)), 128)
    zero = Fraction(0)
    assert checker.polytope_test([[zero, zero, z], [zero, zero, Fraction(1)]], [(0, 1)],
                                 Fraction(1), Fraction(1, 2)) is None
    above = Fraction(1, 2) + Fraction(1, 2 ** 101)
    assert checker.polytope_test([[zero, zero, above], [zero, zero, Fraction(1)]], [(0, 1)],
                                 Fraction(1), Fraction(1, 2)) == 0


def test_a_polytope_with_corners_on_a_caps_plane_is_found_to_meet_in_balls() -> None:
    """A box as tall as the cylinder (its corners on the caps' planes, at heights not exact
    in binary) overlapping it deeply, and a segment from a cap's rim plane down through
    it: meeting is shown in balls and intervals, not only by the rational step (the
    witness is sought in a slab a hair thinner)."""
    from flint import ctx

    from graspcert.reference import spatial_cylinder as producer
    from graspcert.reference.spatial_geometry import Field
    from graspcert.verifier.world import urdf_cylinder as checker
    from graspcert.verifier.world.common import mpi_of
    from graspcert.verifier.world.urdf_numbers import IV

    box = [(x, y, z) for x in (Fraction(0), Fraction(3, 5)) for y in (Fraction(-1, 10),
                                                                   Fraction(1, 10))
           for z in (Fraction(-7, 20), Fraction(7, 20))]
    edges = [(i, j) for i in range(8) for j in range(i + 1, 8)
             if sum(a != b for a, b in zip(box[i], box[j], strict=True)) == 1]
    rod = [(Fraction(0), Fraction(0), Fraction(7, 10)), (Fraction(2), Fraction(0),
                                                          Fraction(-5, 4))]
    cases = [(box, edges, Fraction(1, 2), Fraction(7, 20)),
             (rod, [(0, 1)], Fraction(2, 3), Fraction(7, 10))]
    for corners, es, r, h in cases:
        with ctx.workprec(128):
            f = Field(False)
            assert producer.polytope_meets(f, [tuple(f.num(c) for c in p) for p in corners],
                                           es, f.num(r), f.num(h)) is True
        ivs = [[IV(mpi_of(c, 128), 128) for c in p] for p in corners]
        assert checker.polytope_test(ivs, es, IV(mpi_of(r, 128), 128),
                                     IV(mpi_of(h, 128), 128)) == 1
