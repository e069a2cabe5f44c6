"""Extreme but legal numbers on the producer's side (numbers near
the limits of float64: docs/spatial.md, "Numbers").

Every decision is exact in the model of docs/spatial.md and docs/model.md; the float
passes may only answer where a proven margin settles it.  Each test here is a number
that once made a float pass answer wrongly or crash: a URDF axis whose squares
overflow or underflow, an rpy angle far from its float, a held joint whose float value
overflows, a step, a radius or a tolerance beyond float64's squares.  The answers are
checked against the exact path (``forbidden_exact``) or against known geometry.
"""

from __future__ import annotations

import math
import warnings
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest
from flint import arb, ctx

from graspcert.api import run
from graspcert.reference.lattice import Lattice
from graspcert.reference.scenario import ScenarioError, load
from graspcert.reference.spatial import ObstacleBox, ObstacleSphere, SpatialArmWorld
from graspcert.reference.urdf import UrdfArm, URDFError, loads_urdf
from graspcert.reference.world import Ball, Circle, CSpaceWorld, PlanarArmWorld

SPHERE = ('<collision><origin xyz="0.5 0 0"/><geometry><sphere radius="0.05"/></geometry>'
          "</collision>")


def _two_joints(axis: str = "0 0 1", rpy: str | None = None,
                lower: str = "0", upper: str = "3") -> str:
    """base →j1 (revolute about ``axis``)→ l1 [→ f (fixed, ``rpy``)→ m] →j2 (about z)→
    l2, the tip; a sphere of radius 0.05 at x = 0.5 on l1 (or on m)."""
    holder = "l1" if rpy is None else "m"
    fixed = ("" if rpy is None else
             f'<link name="m">{SPHERE}</link><joint name="f" type="fixed"><parent link="l1"/>'
             f'<child link="m"/><origin rpy="{rpy}"/></joint>')
    return (f'<?xml version="1.0"?><robot name="t"><link name="base"/>'
            f'<link name="l1">{SPHERE if rpy is None else ""}</link><link name="l2"/>'
            f'<joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>'
            f'<axis xyz="{axis}"/><limit lower="{lower}" upper="{upper}"/></joint>{fixed}'
            f'<joint name="j2" type="revolute"><parent link="{holder}"/><child link="l2"/>'
            f'<axis xyz="0 0 1"/><limit lower="-1" upper="1"/></joint></robot>')


def _arm(axis: str = "0 0 1", rpy: str | None = None) -> UrdfArm:
    return loads_urdf(_two_joints(axis, rpy), "base", "l2")


LATTICE = Lattice((0.0, -1.0), (3.0, 1.0), (7, 3))  # j1 in steps of 0.5, j2 of 1
EVERY = np.array([(i, j) for i in range(7) for j in range(3)], dtype=np.int64)
FLOOR = ObstacleBox((-1.0, -1.0, -1.0), (1.0, 1.0, -0.3))

SCENARIO = """
name = "extreme"
[space]
lower = [0.0, -1.0]
upper = [3.0, 1.0]
points = [7, 3]
[robot]
kind = "urdf"
urdf = "arm.urdf"
base = "base"
tip = "l2"
self_collision = false
[[obstacles]]
box = { lower = [-1.0, -1.0, -1.0], upper = [1.0, 1.0, -0.3] }
[sensor]
radius = 1.0
[start]
q = [0.0, 0.0]
[targets]
configurations = [[3.0, 0.0]]
"""


def _scenario(tmp_path: Path, urdf: str, toml: str = SCENARIO) -> Path:
    (tmp_path / "arm.urdf").write_text(urdf)
    (tmp_path / "s.toml").write_text(toml)
    return tmp_path / "s.toml"


def _world(arm: UrdfArm, **kw: object) -> SpatialArmWorld:
    return SpatialArmWorld(LATTICE, arm, self_collision=False, **kw)  # type: ignore[arg-type]


def _agrees(w: SpatialArmWorld) -> list[bool]:
    """Every lattice point, with the float pass and by the exact path alone: the same."""
    got = w.forbidden(EVERY).tolist()
    assert got == w.forbidden_exact(EVERY).tolist()
    return list(got)


# --------------------------------------------------------------------------------------
# the urdf world


def test_an_axis_whose_squares_overflow_is_the_unit_axis(tmp_path: Path) -> None:
    """``0 1e154 1e154`` is the axis (0, 1, 1)/√2: the sphere dips into the floor for
    j1 ∈ {1, 1.5, 2}, a wall between the start and the target (the first case that gave a
    false ACCEPTED: the float axis was (0, 0, 0) and the run claimed a grasp)."""
    arm = _arm("0 1e154 1e154")
    assert arm.joints[0].axis == pytest.approx((0.0, math.sqrt(0.5), math.sqrt(0.5)),
                                               abs=1e-16)
    wall = [i in (2, 3, 4) for i in range(7) for _ in range(3)]
    assert _agrees(_world(arm, boxes=(FLOOR,))) == wall
    assert _agrees(_world(_arm("0 1 1"), boxes=(FLOOR,))) == wall
    result = run(load(_scenario(tmp_path, _two_joints("0 1e154 1e154"))))
    assert result.claim == "cannot-grasp"


def test_an_axis_whose_squares_underflow_is_the_unit_axis() -> None:
    """``0 3e-162 3e-162``: its squares are subnormal, and the float "unit" axis once
    had length 0.954; the sphere 2.5 mm inside the box at j1 = 1.5 was judged clear
    (case 2)."""
    arm = _arm("0 3e-162 3e-162")
    assert math.isclose(float(np.linalg.norm(arm.joints[0].axis)), 1.0, rel_tol=1e-15)
    bottom = -0.5 * math.sin(1.5) / math.sqrt(2.0) - 0.05  # the sphere's lowest z at 1.5
    top = round(bottom + 0.0025, 6)
    w = _world(arm, boxes=(ObstacleBox((-1.0, -1.0, -1.0), (1.0, 1.0, top)),))
    assert _agrees(w) == [i == 3 for i in range(7) for _ in range(3)]
    assert w.forbidden(np.array([[3, 1]])).tolist() == [True]


def test_the_grasp_with_an_axis_whose_squares_overflow() -> None:
    """With the axis ``0 1e154 1e154`` the tool point (0.5, 0, 0) of l2 is at the
    object (0.5, 0, 0) only at j1 = 0; the B_T walk and the grasp test once took every
    j2 = 0 configuration for a grasp, tool points up to 0.5 away (case 3)."""
    obj = (0.5, 0.0, 0.0)
    for axis in ("0 1e154 1e154", "0 1 1"):
        w = _world(_arm(axis), tool=(0.5, 0.0, 0.0))
        assert w.grasp_targets(obj, 0.01) == [(0, 1)]
        assert w.grasps(EVERY, obj, 0.01).tolist() == [k == (0, 1) for k in
                                                      map(tuple, EVERY.tolist())]
        far = w.tool_points(np.array([[3, 1]]))[0]
        assert math.dist(far, obj) > 0.3


def test_an_axis_beyond_the_float_squares_does_not_crash(tmp_path: Path) -> None:
    """``0 1e200 0`` is the y axis: j1 turns the sphere down into the floor for
    j1 ∈ [0.524, 2.618] (sin ≥ 0.5); no crash, and the verdict of ``0 1 0``
    (case 4)."""
    want = [i in (2, 3, 4, 5) for i in range(7) for _ in range(3)]
    assert _agrees(_world(_arm("0 1e200 0"), boxes=(FLOOR,))) == want
    assert _agrees(_world(_arm("0 1 0"), boxes=(FLOOR,))) == want
    result = run(load(_scenario(tmp_path, _two_joints("0 1e200 0"))))
    assert result.claim == "cannot-grasp"


def test_a_fixed_rpy_far_from_its_float() -> None:
    """rpy ``0 0 10000000000.3``: the decimal and its float64 differ by 7.6e-7 rad, so
    the sphere's float centre is 3.8e-7 m from the exact one.  An obstacle sphere at
    0.0999999 from the exact centre (the radii sum to 0.1: they meet) is 0.1000003 from
    the float one; the float pass once wrote FREE (case 5)."""
    arm = _arm("0 0 1", rpy="0 0 10000000000.3")
    other = (0.5098662549446303, -0.006034915671589619, 0.0)
    with ctx.workprec(200):
        psi = arb(100000000003) / 10
        exact = (0.5 * psi.cos(), 0.5 * psi.sin())
        gap = ((arb(other[0]) - exact[0]) ** 2 + (arb(other[1]) - exact[1]) ** 2).sqrt()
        assert gap < arb("0.09999991") and gap > arb("0.09999989")
    loose = (0.5 * math.cos(1e10 + 0.3), 0.5 * math.sin(1e10 + 0.3))
    assert math.dist(loose, other[:2]) > 0.1000002  # what the float angle gives
    rot = arm.steps[arm.links.index("m")].origin[:3, :3]
    with ctx.workprec(200):
        c, s = float(psi.cos().mid()), float(psi.sin().mid())
    assert np.allclose(rot, [[c, -s, 0], [s, c, 0], [0, 0, 1]], rtol=0, atol=2e-16)
    w = _world(arm, spheres=(ObstacleSphere(other, 0.05),))
    row = np.array([[0, 1]])
    assert w.forbidden(row).tolist() == [True]
    assert w.forbidden_exact(row).tolist() == [True]


def _mimic(multiplier: str, offset: str = "0", second: str | None = None,
           lower: str = "0", upper: str = "1") -> str:
    """base →j1 (continuous)→ l1, the tip; l1 →jm (revolute, mimic of j1)→ fm with a
    sphere at its origin, 0.5 along l1's x; optionally fm →jn (mimic of jm)→ fn."""
    extra = ("" if second is None else
             '<link name="fn"/><joint name="jn" type="revolute"><parent link="fm"/>'
             '<child link="fn"/><axis xyz="0 0 1"/><limit lower="-1" upper="1"/>'
             f'<mimic joint="jm" multiplier="{second}"/></joint>')
    return ('<?xml version="1.0"?><robot name="t"><link name="base"/><link name="l1"/>'
            '<link name="fm"><collision><geometry><sphere radius="0.05"/></geometry>'
            '</collision></link>'
            '<joint name="j1" type="continuous"><parent link="base"/><child link="l1"/>'
            '<axis xyz="0 0 1"/></joint>'
            '<joint name="jm" type="revolute"><parent link="l1"/><child link="fm"/>'
            f'<origin xyz="0.5 0 0"/><axis xyz="0 0 1"/><limit lower="{lower}" '
            f'upper="{upper}"/><mimic joint="j1" multiplier="{multiplier}" '
            f'offset="{offset}"/></joint>{extra}</robot>')


@pytest.mark.parametrize("multiplier, offset, second, name", [
    ("1e301", "0", None, "jm"),
    ("1", "-2e300", None, "jm"),
    ("1e200", "0", "1e200", "jn"),  # composed: 1e400
])
def test_a_mimic_rule_beyond_1e300_is_refused(multiplier: str, offset: str,
                                              second: str | None, name: str) -> None:
    with pytest.raises(URDFError) as info:
        loads_urdf(_mimic(multiplier, offset, second), "base", "l1")
    assert str(info.value) == (f"joint '{name}': its value through <mimic> is beyond the "
                               "numbers judged (|multiplier| or |offset| above 1e300)")


def test_a_mimic_rule_of_1e300_is_judged() -> None:
    """At the limit the rule is taken: fm turns by 1e300·q, whose float overflows for
    q = 1e9 (cos(inf) is NaN, and its sphere's float centre NaN); the float pass once
    took a NaN distance for "apart".  The sphere sits 0.5 along l1 at angle q."""
    arm = loads_urdf(_mimic("1e300"), "base", "l1")
    lat = Lattice((0.0,), (2e9,), (3,))
    # (0.5 cos 1e9, 0.5 sin 1e9) = (0.431, 0.253) is in the box, the others are not
    box = ObstacleBox((0.3, 0.1, -0.1), (0.6, 0.4, 0.1))
    w = SpatialArmWorld(lat, arm, boxes=(box,), self_collision=False)
    rows = np.array([[0], [1], [2]])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert w.forbidden(rows).tolist() == [False, True, False]
    assert w.forbidden_exact(rows).tolist() == [False, True, False]


@pytest.mark.parametrize("origin", ['xyz="1e400 0 0"', 'rpy="0 nan 0"'])
def test_an_origin_beyond_float64_is_refused_in_one_line(origin: str) -> None:
    """A number that is no finite float64 is refused as before, naming the joint;
    reading the decimals once raised a ValueError first."""
    text = _two_joints().replace('<axis xyz="0 0 1"/><limit lower="0"',
                                 f'<origin {origin}/><axis xyz="0 0 1"/><limit lower="0"', 1)
    with pytest.raises(URDFError, match=r"^joint 'j1': <origin> needs finite xyz and rpy"):
        loads_urdf(text, "base", "l2")


def test_a_tolerance_beyond_the_float_squares() -> None:
    """The grasp test squares the tolerance: 1e200 once raised OverflowError."""
    w = _world(_arm())
    assert w.grasps(EVERY, (0.0, 0.0, 0.0), 1e200).all()
    assert not w.grasps(EVERY, (1e200, 0.0, 0.0), 1e199).any()


def test_space_bounds_defaulting_to_limits_beyond_1e100_are_refused(tmp_path: Path) -> None:
    """The space defaults to the URDF's limits ±1e300, beyond what a header may carry
    (the verifier's GEOMETRY_LIMIT): refused naming the joint, as the verifier would."""
    toml = "\n".join(line for line in SCENARIO.splitlines()
                     if not line.startswith(("lower", "upper")))
    path = _scenario(tmp_path, _two_joints(lower="-1e300", upper="1e300"), toml)
    with pytest.raises(ScenarioError, match=r"space\.lower: missing, and the limit -1e\+300 "
                                            r"of joint 'j1' .* give space\.lower\[0\]"):
        load(path)


def test_a_lattice_move_beyond_float64_squares_is_refused_in_one_line(tmp_path: Path) -> None:
    """A move of 2e100 that the sensor radius must cover: the message once crashed
    squaring such a move in float."""
    toml = SCENARIO.replace("lower = [0.0, -1.0]", "lower = [-1e100, -1.0]").replace(
        "upper = [3.0, 1.0]", "upper = [1e100, 1.0]").replace(
        "points = [7, 3]", "points = [2, 3]").replace("[[3.0, 0.0]]", "[[1e100, 0.0]]")
    path = _scenario(tmp_path, _two_joints(lower="-1e300", upper="1e300"), toml)
    with pytest.raises(ScenarioError, match=r"sensor\.radius: 1\.0 is less than one lattice "
                                            r"move .*use at least 2e\+100"):
        load(path)


# --------------------------------------------------------------------------------------
# configuration space and the planar arm: magnitudes beyond float64's squares


def test_cspace_balls_beyond_the_float_squares() -> None:
    lat = Lattice((0.0,), (4.0,), (5,))
    every = np.arange(5)[:, None]
    for broad in (True, False):
        big = CSpaceWorld(lat, balls=(Ball((0.0,), 1e200),), broad_phase=broad)
        assert big.forbidden(every).all()  # r² once raised OverflowError
        far = CSpaceWorld(lat, balls=(Ball((1e300,), 1e300),), broad_phase=broad)
        assert far.forbidden(every).all()  # its boundary passes through 0
        short = CSpaceWorld(lat, balls=(Ball((1e300,), 1e300 * (1 - 2.0**-52)),),
                            broad_phase=broad)
        assert not short.forbidden(every).any()


def test_cspace_step_beyond_float64() -> None:
    """upper − lower = 2e308: the float step is inf and the float values inf or NaN;
    the broad phase once dropped the ball for a NaN, and steps_f raised."""
    lat = Lattice((-1e308,), (1e308,), (2,))
    assert lat.steps == (Fraction(2 * 10**308),)
    for broad in (True, False):
        w = CSpaceWorld(lat, balls=(Ball((1e308,), 1.0),), broad_phase=broad)
        assert w.forbidden(np.array([[0], [1]])).tolist() == [False, True]


def test_planar_numbers_beyond_the_float_squares() -> None:
    lat = Lattice((0.0, 0.0), (1.0, 1.0), (3, 3))
    every = np.array([(i, j) for i in range(3) for j in range(3)], dtype=np.int64)
    w = PlanarArmWorld(lat, links=(1.0, 1.0), circles=(Circle((0.0, 0.0), 1e200),))
    assert w.forbidden(every).all()  # r² = 1e400 once raised OverflowError
    w = PlanarArmWorld(lat, links=(1.0, 1.0), circles=(Circle((1e300, 0.0), 1e300),))
    assert w.forbidden(every).all()  # the base lies on its boundary
    w = PlanarArmWorld(lat, links=(1.0, 1.0))
    assert w.grasps(every, (0.0, 0.0), 1e200).all()
    assert not w.grasps(every, (1e300, 0.0), 1e299).any()
    big = Lattice((-1e308, 0.0), (1e308, 1.0), (2, 3))
    w = PlanarArmWorld(big, links=(1.0, 1.0), circles=(Circle((1.5, 0.0), 0.1),))
    rows = np.array([(i, j) for i in range(2) for j in range(3)], dtype=np.int64)
    assert w.forbidden(rows).tolist() == w.forbidden_exact(rows).tolist()
