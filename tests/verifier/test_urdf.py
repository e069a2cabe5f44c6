"""The verifier's own URDF reader and kinematics (verifier/world/urdf_reader.py), on its own.

Nothing here uses the producer: the built-in files are read as files, and known
poses are recomputed by the textbook Denavit-Hartenberg products.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from graspcert.verifier.world import urdf_reader as vu
from tests.support.urdf_text import joint
from tests.support.urdf_text import link as lk
from tests.support.urdf_text import robot as doc

ROOT = Path(__file__).resolve().parents[2]  # the repository
UR5 = ROOT / "reference" / "robots" / "ur5.urdf"
PANDA = ROOT / "reference" / "robots" / "panda.urdf"
USER_URDF = ROOT / "tests" / "data" / "xacro_arm.urdf"
PI = math.pi


def rot_x(a: float) -> np.ndarray:
    return np.array([[1, 0, 0], [0, math.cos(a), -math.sin(a)], [0, math.sin(a), math.cos(a)]])


def rot_y(a: float) -> np.ndarray:
    return np.array([[math.cos(a), 0, math.sin(a)], [0, 1, 0], [-math.sin(a), 0, math.cos(a)]])


def rot_z(a: float) -> np.ndarray:
    return np.array([[math.cos(a), -math.sin(a), 0], [math.sin(a), math.cos(a), 0], [0, 0, 1]])


def jt(name: str, kind: str, parent: str, child: str, inner: str = "") -> str:
    return joint(name, kind, parent, child, inner, limits=(-3.0, 3.0))


SPHERE = "<collision><geometry><sphere radius='0.05'/></geometry></collision>"


def test_ur5_at_zero_and_against_standard_dh() -> None:
    arm = vu.read_urdf(UR5, "base_link", "tool0")
    rot, pos = arm.tip_frame(np.zeros(6))
    np.testing.assert_allclose(pos[0], [-0.81725, -0.19145, -0.005491], atol=1e-12)
    np.testing.assert_allclose(rot[0], [[1, 0, 0], [0, 0, -1], [0, 1, 0]], atol=1e-12)
    dh = [(0.089159, 0.0, PI / 2), (0.0, -0.425, 0.0), (0.0, -0.39225, 0.0),
          (0.10915, 0.0, PI / 2), (0.09465, 0.0, -PI / 2), (0.0823, 0.0, 0.0)]
    q = np.random.default_rng(11).uniform(-2 * PI, 2 * PI, (100, 6))
    rot, pos = arm.tip_frame(q)
    for i in range(len(q)):
        r, p = np.eye(3), np.zeros(3)
        for th, (d, a, al) in zip(q[i], dh, strict=True):
            r = r @ rot_z(th)
            p = p + r @ [a, 0.0, d]
            r = r @ rot_x(al)
        np.testing.assert_allclose(rot[i], r, atol=1e-12)
        np.testing.assert_allclose(pos[i], p, atol=1e-12)


def test_panda_against_modified_dh() -> None:
    arm = vu.read_urdf(PANDA, "panda_link0", "panda_link8")
    mdh = [(0.0, 0.333, 0.0), (0.0, 0.0, -PI / 2), (0.0, 0.316, PI / 2),
           (0.0825, 0.0, PI / 2), (-0.0825, 0.384, -PI / 2), (0.0, 0.0, PI / 2),
           (0.088, 0.0, PI / 2)]
    q = np.random.default_rng(12).uniform(-2.8, 2.8, (100, 7))
    rot, pos = arm.tip_frame(q)
    for i in range(len(q)):
        r, p = np.eye(3), np.zeros(3)
        for th, (a, d, al) in zip(q[i], mdh, strict=True):
            r = r @ rot_x(al)
            p = p + r @ [a, 0.0, 0.0]
            r = r @ rot_z(th)
            p = p + r @ [0.0, 0.0, d]
        p = p + r @ [0.0, 0.0, 0.107]
        np.testing.assert_allclose(rot[i], r, atol=1e-12)
        np.testing.assert_allclose(pos[i], p, atol=1e-12)
    assert [j.limits for j in arm.joints][3] == (-3.0718, -0.0698)


def test_rpy_axis_box_conventions() -> None:
    r, p, y = -0.4, 0.9, 2.2
    text = doc(lk("a") + lk("b") + lk("c", "<collision><origin rpy='0 0 0.5'/><geometry>"
                                            "<box size='1 2 3'/></geometry></collision>")
               + jt("j", "revolute", "a", "b")  # no <axis>: x
               + jt("f", "fixed", "b", "c", f"<origin xyz='1 2 3' rpy='{r} {p} {y}'/>"))
    arm = vu.parse_urdf(text, "a", "c")
    assert arm.joints[0].axis == (1.0, 0.0, 0.0)
    assert arm.bodies[0].size == (1.0, 2.0, 3.0)
    rot, pos = arm.tip_frame([0.0])
    np.testing.assert_allclose(rot[0], rot_z(y) @ rot_y(p) @ rot_x(r), atol=1e-15)
    np.testing.assert_allclose(pos[0], [1, 2, 3], atol=1e-15)
    brot, _ = arm.body_frames([0.0])
    np.testing.assert_allclose(brot[0, 0], rot_z(y) @ rot_y(p) @ rot_x(r) @ rot_z(0.5),
                               atol=1e-15)
    rot, pos = arm.tip_frame([0.7])  # the x axis turns the whole subtree
    np.testing.assert_allclose(rot[0], rot_x(0.7) @ rot_z(y) @ rot_y(p) @ rot_x(r),
                               atol=1e-15)
    np.testing.assert_allclose(pos[0], rot_x(0.7) @ [1, 2, 3], atol=1e-15)


def test_prismatic_and_a_scaled_axis() -> None:
    text = doc(lk("a") + lk("b") + jt("s", "prismatic", "a", "b",
                                      "<origin rpy='0 0 1.5707963267948966'/>"
                                      "<axis xyz='3 0 0'/>"))
    _, pos = vu.parse_urdf(text, "a", "b").tip_frame([0.5])
    np.testing.assert_allclose(pos[0], [0, 0.5, 0], atol=1e-15)


def test_fixed_joints_folded_and_fingers_held() -> None:
    arm = vu.read_urdf(USER_URDF, "world", "arm_tool0")
    assert [j.name for j in arm.joints] == ["arm_joint_1", "arm_joint_2", "arm_joint_3",
                                            "arm_joint_4"]
    assert [j.kind for j in arm.joints] == ["continuous", "revolute", "revolute",
                                            "continuous"]
    assert dict(arm.held) == {"gripper_finger_left_joint": 0.0,
                              "gripper_finger_right_joint": 0.0}
    opened = vu.read_urdf(USER_URDF, "world", "arm_tool0",
                          {"gripper_finger_left_joint": 0.03})
    assert dict(opened.held) == {"gripper_finger_left_joint": 0.03,
                                 "gripper_finger_right_joint": 0.03}
    names = [b.link for b in arm.bodies]
    q = np.random.default_rng(2).uniform(-1, 1, (3, 4))
    rot0, pos0 = arm.body_frames(q)
    _, pos1 = opened.body_frames(q)
    palm = names.index("gripper_palm")
    for side, sign in (("gripper_finger_left", 1.0), ("gripper_finger_right", -1.0)):
        k = names.index(side)
        np.testing.assert_allclose(pos1[:, k] - pos0[:, k], sign * 0.03 * rot0[:, palm, :, 1],
                                   atol=1e-15)
    assert arm.bodies[names.index("gripper_finger_left")].after == 4


def test_the_user_urdf_as_tools_write_it() -> None:
    arm = vu.read_urdf(USER_URDF, "arm_base_link", "arm_tool0")
    assert arm.robot == "cell"
    assert "pedestal" not in {b.link for b in arm.bodies}  # above base: not the arm's
    _, pos = arm.tip_frame(np.zeros(4))
    np.testing.assert_allclose(pos[0], [0.71, 0.0, 0.3], atol=1e-12)


MESH = "<collision><geometry><mesh filename='package://p/m.stl'/></geometry></collision>"


@pytest.mark.parametrize(("text", "base", "tip", "held", "match"), [
    (doc(lk("a") + lk("gripper", MESH) + jt("j", "revolute", "a", "gripper")),
     "a", "gripper", None,
     "link 'gripper': mesh 'package://p/m.stl' has no entry in scenario.robot.meshes"),
    (doc(lk("a") + lk("b") + lk("c") + jt("j", "revolute", "a", "b")
         + jt("k", "prismatic", "b", "c", "<mimic joint='j' multiplier='2'/>")),
     "a", "c", None, "joint 'k' on the chain .* is a mimic joint"),
    (doc(lk("a") + lk("b", "<collision><geometry><capsule radius='1' length='1'/>"
                           "</geometry></collision>") + jt("j", "revolute", "a", "b")),
     "a", "b", None, "not a sphere, box, cylinder or mesh"),
    (doc(lk("a") + lk("b", "<collision><geometry><box size='1 1'/></geometry></collision>")
         + jt("j", "revolute", "a", "b")), "a", "b", None, "expected 3 numbers"),
    (doc(lk("a") + lk("b") + jt("j", "revolute", "a", "b", "<origin xyz='0 0 nan'/>")),
     "a", "b", None, "not finite"),
    (doc(lk("a") + lk("b") + jt("j", "revolute", "a", "b", "<axis xyz='0 0 0'/>")),
     "a", "b", None, "zero vector"),
    (doc(lk("a") + lk("b") + jt("j", "planar", "a", "b")), "a", "b", None, "planar"),
    (doc(lk("a") + lk("b") + lk("c") + jt("j", "revolute", "a", "b")
         + jt("k", "revolute", "c", "b")), "a", "b", None, "child of two joints"),
    (doc(lk("a") + lk("b") + jt("j", "revolute", "a", "b") + jt("k", "revolute", "b", "a")),
     "a", "b", None, "cycle"),
    (doc(lk("a") + lk("b") + lk("c") + lk("d") + jt("j", "revolute", "a", "b")
         + jt("m", "revolute", "a", "c", "<mimic joint='n'/>")
         + jt("n", "revolute", "a", "d", "<mimic joint='m'/>")),
     "a", "b", None, "cycle"),
    (doc(lk("a") + lk("b") + jt("j", "revolute", "a", "b")), "a", "b", {"j": 1.0},
     "is a joint of the chain"),
    ("<robot><link name='a'>", "a", "a", None, "not well-formed XML"),
    ("<model/>", "a", "a", None, "not <robot>"),
])
def test_refusals(text: str, base: str, tip: str, held: dict[str, float] | None,
                  match: str) -> None:
    with pytest.raises(vu.UrdfRefused, match=match) as info:
        vu.parse_urdf(text, base, tip, held)
    assert "\n" not in str(info.value)


def test_meshes_in_visuals_and_above_base_are_not_the_body() -> None:
    visual = "<visual><geometry><mesh filename='meshes/v.obj'/></geometry></visual>"
    text = doc(lk("world", MESH) + lk("a", visual) + lk("b", visual + SPHERE)
               + jt("w", "fixed", "world", "a") + jt("j", "continuous", "a", "b"))
    arm = vu.parse_urdf(text, "a", "b")
    assert [(b.link, b.shape, b.size) for b in arm.bodies] == [("b", "sphere", (0.05,))]
    with pytest.raises(vu.UrdfRefused, match="link 'world'"):
        vu.parse_urdf(text, "world", "b")


def test_no_body_and_shapes() -> None:
    text = doc(lk("a") + lk("b") + jt("j", "continuous", "a", "b"))
    arm = vu.parse_urdf(text, "a", "b")
    rot, pos = arm.body_frames(np.zeros((4, 1)))
    assert rot.shape == (4, 0, 3, 3) and pos.shape == (4, 0, 3)
    with pytest.raises(ValueError, match="shape"):
        arm.tip_frame(np.zeros((2, 3)))
