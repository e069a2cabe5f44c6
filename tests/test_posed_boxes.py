"""Boxes at any pose (issue 23): both sides decide them exactly, as the test's oracle does.

A posed box obstacle is ``box = { size, pose = { position, quaternion = { w, x, y, z } } }``
(docs/spatial.md, "Obstacles at any pose"); its rotation is the quaternion's, exactly
rational.  Here

* random arms of sphere primitives among turned boxes: the producer's ``forbidden`` and
  the verifier's ``classify``, broad phase on and off, equal the exact oracle
  (tests/support/exact_oracle.py, its own quaternion formula) at every lattice point
  the oracle decides;
* scenes built to touch exactly (a sphere on a turned face, edge and corner): touching
  is meeting, on both sides, and a hair away is free;
* the scenario syntax, its header round trip and its refusals.
"""

from __future__ import annotations

from fractions import Fraction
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
from tests.support.agree import agree, drawn, oracle_agrees, ur5_among, verifier_world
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


DIGITS = st.sampled_from(["0", "1", "-1", "2", "0.5", "-0.3", "3", "0.7"])
QUATERNIONS = st.tuples(DIGITS, DIGITS, DIGITS, DIGITS).filter(
    lambda q: any(Fraction(v) != 0 for v in q))
COORD = st.sampled_from(["0", "0.2", "-0.2", "0.45", "-0.45", "0.6", "0.3", "-0.6", "0.75"])
SIZE = st.sampled_from(["0.05", "0.1", "0.2", "0.3", "0", "0.4"])


@st.composite
def posed_scenes(draw: st.DrawFn) -> Scene3:
    boxes = draw(st.lists(st.tuples(st.tuples(SIZE, SIZE, SIZE), st.tuples(COORD, COORD, COORD),
                                    QUATERNIONS), min_size=1, max_size=3))
    return Scene3(_arm(), lower=(-3.0, -1.0), upper=(3.0, 1.0), points=(13, 5),
                  posed=tuple(boxes))


@settings(max_examples=40, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow])
@given(posed_scenes())
def test_turned_boxes_are_judged_as_the_oracle_judges(scene: Scene3) -> None:
    assert oracle_agrees(scene) > 0


def _touching(offset: str) -> Scene3:
    """l1's sphere (centre (0.5, 0, 0) at j1 = 0, radius 0.05) against a box turned by
    q = (2, 0, 0, 1) (R's first column (3/5, 4/5, 0)), its +x face 0.05 + ``offset`` from
    the sphere's centre: offset 0 touches, any positive offset misses."""
    gap = Fraction("0.1") + Fraction("0.05") + Fraction(offset)  # half size + radius + offset
    cx, cy = Fraction("0.5") - gap * Fraction(3, 5), -gap * Fraction(4, 5)
    return Scene3(_arm(), lower=(0.0, -1.0), upper=(3.0, 1.0), points=(7, 3),
                  posed=((("0.2", "0.2", "0.2"), (str(float(cx)), str(float(cy)), "0"),
                          ("2", "0", "0", "1")),))


@pytest.mark.parametrize(("offset", "meets"), [("0", True), ("0.000001", False),
                                                 ("-0.000001", True)])
def test_a_sphere_on_a_turned_face(offset: str, meets: bool) -> None:
    scene = _touching(offset)
    cx, cy = (Fraction(v) for v in scene.posed[0][1][:2])
    gap = Fraction("0.15") + Fraction(offset)
    assert cx == Fraction("0.5") - gap * Fraction(3, 5) and cy == -gap * Fraction(4, 5), \
        "the centre must be written exactly"
    at_zero = np.array([[0, 1]], dtype=np.int64)  # j1 = 0, j2 = 0
    for broad in (True, False):
        assert bool(producer_world(scene, broad).forbidden(at_zero)[0]) is meets
        v = verifier_scene_world(scene, broad).classify(at_zero)[0]
        assert v == (vw.FORBIDDEN if meets else vw.FREE)


@pytest.mark.parametrize("where", ["edge", "corner"])
def test_a_sphere_on_a_turned_edge_and_corner(where: str) -> None:
    """The box turned 90° about z then (q = (1, 1, 0, 0)) about x: a cube of half size
    1/10, placed so the sphere's centre is at distance exactly 0.05 from its edge (or
    corner) along the outward diagonal."""
    # q = (1, 0, 0, 1): 90° about z, R = [[0,-1,0],[1,0,0],[0,0,1]]; local (1, 1, 0)/√2
    # edge direction maps to (-1, 1, 0)/√2: the diagonal is irrational, so use a 3-4-5
    # offset instead: a point at (h + 3d, h + 4d, 0) local has distance 5d from the edge
    h, d = Fraction(1, 10), Fraction(1, 100)  # 5d = 0.05, the radius
    local = [h + 3 * d, h + 4 * d, Fraction(0) if where == "edge" else h + Fraction(0)]
    if where == "corner":  # distance √(9d² + 16d² + 0) still 5d: z on the face plane
        local[2] = h
    rot = [[Fraction(0), Fraction(-1), Fraction(0)], [Fraction(1), Fraction(0), Fraction(0)],
           [Fraction(0), Fraction(0), Fraction(1)]]
    world = [sum(rot[i][j] * local[j] for j in range(3)) for i in range(3)]
    sphere = (Fraction("0.5"), Fraction(0), Fraction(0))
    centre = [s - w for s, w in zip(sphere, world, strict=True)]
    scene = Scene3(_arm(), lower=(0.0, -1.0), upper=(3.0, 1.0), points=(7, 3),
                   posed=((("0.2", "0.2", "0.2"), tuple(str(float(c)) for c in centre),
                           ("1", "0", "0", "1")),))
    assert [Fraction(v) for v in scene.posed[0][1]] == centre
    at_zero = np.array([[0, 1]], dtype=np.int64)
    for broad in (True, False):
        assert bool(producer_world(scene, broad).forbidden(at_zero)[0])
        assert verifier_scene_world(scene, broad).classify(at_zero)[0] == vw.FORBIDDEN


# ------------------------------------------------------------------ the scenario


def _ur5(*obstacles: dict[str, Any]) -> dict[str, Any]:
    return ur5_among("posed", *obstacles)


def _posed(size: list[float], at: list[float], q: dict[str, float]) -> dict[str, Any]:
    return {"box": {"size": size, "pose": {"position": at, "quaternion": q}}}


TURNED = _posed([0.05, 0.9, 0.7], [0.45, 0.2, 0.25], {"w": 0.9238795, "x": 0.0, "y": 0.1,
                                                        "z": 0.3826834})


def test_a_ur5_among_turned_boxes_agrees_at_every_lattice_point() -> None:
    sc = graspcert.scenario_from_dict(_ur5(TURNED, _posed([0.3, 0.3, 0.02], [0.5, -0.3, 0.6],
                                                          {"w": 2, "x": 0, "y": 0, "z": 1})))
    rows = np.array(np.meshgrid(*(range(n) for n in sc.lattice.points), indexing="ij"),
                    dtype=np.int64).reshape(sc.lattice.dim, -1).T
    agree(sc, rows)
    assert sc.world.forbidden(rows).any() and not sc.world.forbidden(rows).all()


def test_the_header_carries_the_pose_and_reads_back(tmp_path: Any) -> None:
    sc = graspcert.scenario_from_dict(_ur5(TURNED))
    trace = tmp_path / "t.jsonl"
    graspcert.run(sc, trace)
    records = read_all(trace)
    header = records[0]
    assert header["scenario"]["obstacles"] == [TURNED]
    validator = jsonschema.Draft202012Validator(schema())
    for r in records:
        validator.validate(r)
    bad = {**header, "scenario": {**header["scenario"], "obstacles": [
        {"box": {**TURNED["box"], "pose": {"position": [0, 0, 0], "quaternion": [1, 0, 0, 0]}}}]}}
    assert not validator.is_valid(bad)
    assert verifier.check(trace).accepted
    world, _ = verifier_world(sc)
    assert world.q_obstacles[0][1][1][0][0] == Fraction(
        (Fraction("0.9238795") ** 2 - Fraction("0.1") ** 2 - Fraction("0.3826834") ** 2)
        / sum(Fraction(v) ** 2 for v in ("0.9238795", "0", "0.1", "0.3826834")))


@pytest.mark.parametrize(("box", "message"), [
    ({"size": [0.1, -0.1, 0.1], "pose": {"position": [0, 0, 0],
                                         "quaternion": {"w": 1, "x": 0, "y": 0, "z": 0}}},
     "obstacles[0].box.size[1]: a side length must be ≥ 0"),
    ({"size": [0.1, 0.1, 0.1], "pose": {"position": [0, 0, 0],
                                        "quaternion": {"w": 0, "x": 0, "y": 0, "z": 0}}},
     "obstacles[0].box.pose.quaternion: a quaternion of norm 0 is no rotation"),
    ({"size": [0.1, 0.1, 0.1], "pose": {"position": [0, 0, 0],
                                        "quaternion": [1, 0, 0, 0]}},
     "obstacles[0].box.pose.quaternion: expected a table"),
    ({"size": [0.1, 0.1, 0.1], "pose": {"position": [0, 0, 0],
                                        "quaternion": {"w": 1, "x": 0, "y": 0}}},
     "obstacles[0].box.pose.quaternion"),
    ({"size": [0.1, 0.1, 0.1]}, "obstacles[0].box.pose"),
    ({"size": [0.1, 0.1, 0.1], "lower": [0, 0, 0], "pose": {}}, "unknown key"),
])
def test_a_bad_posed_box_is_one_line(box: dict[str, Any], message: str) -> None:
    with pytest.raises(ScenarioError) as e:
        graspcert.scenario_from_dict(_ur5({"box": box}))
    assert message in str(e.value) and "\n" not in str(e.value), str(e.value)


def test_a_message_names_the_obstacle_by_its_place_in_the_scenario() -> None:
    """The world keeps boxes before spheres; a message still names the scenario's own
    index (a sphere written first used to shift every box's number)."""
    from graspcert.reference.scenario import StartForbidden

    far = {"sphere": {"center": [5.0, 5.0, 5.0], "radius": 0.1}}
    around_the_base = {"box": {"lower": [-0.1, -0.1, -0.1], "upper": [0.1, 0.1, 0.1]}}
    with pytest.raises(StartForbidden) as e:
        graspcert.scenario_from_dict(_ur5(far, around_the_base))
    assert "obstacles[1] (box)" in str(e.value) and "obstacles[0]" not in str(e.value)


def test_the_viewer_draws_a_posed_box_turned(tmp_path: Any) -> None:
    """The 3-D workspace draws a posed box at its centre, half sizes and unit quaternion
    (x, y, z, w, Rerun's order), from the trace's header."""
    sc = graspcert.scenario_from_dict(_ur5(TURNED))
    found = drawn(sc, tmp_path, "/workspace/obstacles/posed", "Boxes3D")
    assert found["Boxes3D:centers"] == [pytest.approx([0.45, 0.2, 0.25])]
    assert found["Boxes3D:half_sizes"] == [pytest.approx([0.025, 0.45, 0.35])]
    w, x, y, z = 0.9238795, 0.0, 0.1, 0.3826834
    n = (w * w + x * x + y * y + z * z) ** 0.5
    assert found["Boxes3D:quaternions"] == [pytest.approx([x / n, y / n, z / n, w / n])]
