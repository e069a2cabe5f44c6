"""The producer's URDF arms (reference/urdf.py): chain rules, conventions, built-ins.

Known poses come from the published parameters, recomputed here by the textbook
Denavit-Hartenberg products; conventions are checked on small hand-made URDFs.
"""

from __future__ import annotations

import math
import tomllib
from pathlib import Path

import numpy as np
import pytest

from graspcert.reference import urdf

ROOT = Path(__file__).resolve().parents[2]  # the repository
USER_URDF = ROOT / "tests" / "data" / "xacro_arm.urdf"
PI = math.pi


def rx(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1.0]])


def rz(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])


def ry(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0, s, 0], [0, 1, 0, 0], [-s, 0, c, 0], [0, 0, 0, 1.0]])


def tr(x: float, y: float, z: float) -> np.ndarray:
    m = np.eye(4)
    m[:3, 3] = (x, y, z)
    return m


# UR5, standard DH (d, a, alpha), as Universal Robots publish them
UR5_DH = [(0.089159, 0.0, PI / 2), (0.0, -0.425, 0.0), (0.0, -0.39225, 0.0),
          (0.10915, 0.0, PI / 2), (0.09465, 0.0, -PI / 2), (0.0823, 0.0, 0.0)]
# Panda, modified DH (a, d, alpha) of joints 1..7, then the flange, as Franka publish them
PANDA_MDH = [(0.0, 0.333, 0.0), (0.0, 0.0, -PI / 2), (0.0, 0.316, PI / 2),
             (0.0825, 0.0, PI / 2), (-0.0825, 0.384, -PI / 2), (0.0, 0.0, PI / 2),
             (0.088, 0.0, PI / 2)]


def ur5_dh(q: np.ndarray) -> np.ndarray:
    t = np.eye(4)
    for th, (d, a, al) in zip(q, UR5_DH, strict=True):
        t = t @ rz(th) @ tr(0, 0, d) @ tr(a, 0, 0) @ rx(al)
    return t


def panda_mdh(q: np.ndarray) -> np.ndarray:
    t = np.eye(4)
    for th, (a, d, al) in zip(q, PANDA_MDH, strict=True):
        t = t @ rx(al) @ tr(a, 0, 0) @ rz(th) @ tr(0, 0, d)
    flange = t @ tr(0, 0, 0.107)
    tcp: np.ndarray = flange @ rz(-PI / 4) @ tr(0, 0, 0.1034)  # the hand, then its TCP
    return tcp


def robot(body: str) -> str:
    return f'<?xml version="1.0"?>\n<robot name="t">\n{body}\n</robot>\n'


def link(name: str, collision: str = "") -> str:
    return f'<link name="{name}">{collision}</link>'


def joint(name: str, kind: str, parent: str, child: str, extra: str = "") -> str:
    lim = '<limit lower="-3" upper="3" effort="1" velocity="1"/>' \
        if kind in ("revolute", "prismatic") else ""
    return (f'<joint name="{name}" type="{kind}"><parent link="{parent}"/>'
            f'<child link="{child}"/>{extra}{lim}</joint>')


BOX = '<collision><geometry><box size="0.2 0.4 0.6"/></geometry></collision>'


# --- the built-in arms ------------------------------------------------------------

def test_ur5_tool_point_at_zero_is_where_the_dh_parameters_put_it() -> None:
    arm = urdf.builtin_arm("ur5")
    pose = arm.tip_poses(np.zeros(6))[0]
    # (a2 + a3, -(d4 + d6), d1 - d5)
    np.testing.assert_allclose(pose[:3, 3], [-0.81725, -0.19145, 0.089159 - 0.09465],
                               atol=1e-12)
    np.testing.assert_allclose(pose[:3, :3], [[1, 0, 0], [0, 0, -1], [0, 1, 0]], atol=1e-12)


def test_ur5_matches_the_standard_dh_product() -> None:
    arm = urdf.builtin_arm("ur5")
    q = np.random.default_rng(5).uniform(-2 * PI, 2 * PI, (200, 6))
    got = arm.tip_poses(q)
    for i in range(len(q)):
        np.testing.assert_allclose(got[i], ur5_dh(q[i]), atol=1e-12)


def test_panda_matches_the_modified_dh_product() -> None:
    arm = urdf.builtin_arm("panda")
    lo = np.array([j.limits[0] for j in arm.joints if j.limits])
    hi = np.array([j.limits[1] for j in arm.joints if j.limits])
    q = np.random.default_rng(7).uniform(lo, hi, (200, 7))
    got = arm.tip_poses(q)
    for i in range(len(q)):
        np.testing.assert_allclose(got[i], panda_mdh(q[i]), atol=1e-12)
    # zero configuration: the tool centre point straight below the flange at 0.926 m
    np.testing.assert_allclose(arm.tip_poses(np.zeros(7))[0][:3, 3],
                               [0.088, 0.0, 0.333 + 0.316 + 0.384 - 0.107 - 0.1034],
                               atol=1e-12)


def test_builtin_joints_and_published_limits() -> None:
    ur5 = urdf.builtin_arm("ur5")
    assert [j.name for j in ur5.joints] == [
        "shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint", "wrist_1_joint",
        "wrist_2_joint", "wrist_3_joint"]
    assert all(j.kind == "revolute" and j.limits == (-2 * PI, 2 * PI) for j in ur5.joints)
    panda = urdf.builtin_arm("panda")
    assert [j.name for j in panda.joints] == [f"panda_joint{i}" for i in range(1, 8)]
    assert [j.limits for j in panda.joints] == [
        (-2.8973, 2.8973), (-1.7628, 1.7628), (-2.8973, 2.8973), (-3.0718, -0.0698),
        (-2.8973, 2.8973), (-0.0175, 3.7525), (-2.8973, 2.8973)]
    assert dict(panda.held) == {"panda_finger_joint1": 0.0, "panda_finger_joint2": 0.0}
    for arm in (ur5, panda):
        assert {p.shape for p in arm.primitives} <= {"sphere", "box", "cylinder"}
        assert len({p.link for p in arm.primitives if p.after > 0}) >= arm.n


def test_builtin_urdfs_ship_as_package_data() -> None:
    for name in urdf.BUILTIN_ARMS:
        path = urdf.builtin_path(name)
        assert path.is_file() and path.parent.name == "robots"
    cfg = tomllib.loads((ROOT / "pyproject.toml").read_text("utf-8"))
    assert "robots/*.urdf" in cfg["tool"]["setuptools"]["package-data"]["graspcert.reference"]
    with pytest.raises(urdf.URDFError, match="unknown built-in arm"):
        urdf.builtin_arm("kuka")


def test_yourdfpy_agrees_on_the_builtins_and_the_user_urdf() -> None:
    """A third opinion: the library's own scene-graph kinematics, one configuration at
    a time, against the batch."""
    import yourdfpy  # type: ignore[import-untyped]

    cases = [(urdf.builtin_path("ur5"), "base_link", "tool0"),
             (urdf.builtin_path("panda"), "panda_link0", "panda_hand_tcp"),
             (USER_URDF, "world", "arm_tool0")]
    for path, base, tip in cases:
        arm = urdf.load_urdf(path, base, tip)
        lib = yourdfpy.URDF.load(str(path), load_meshes=False, load_collision_meshes=False)
        q = np.random.default_rng(3).uniform(-1.5, 1.5, (20, arm.n))
        links = arm.link_poses(q)
        names = [j.name for j in arm.joints]
        for i in range(len(q)):
            cfg = dict(zip(names, q[i], strict=True))
            lib.update_cfg([cfg.get(n, 0.0) for n in lib.actuated_joint_names])
            for k, name in enumerate(arm.links):
                np.testing.assert_allclose(links[i, k], lib.get_transform(name, base),
                                           atol=1e-12)


# --- conventions on hand-made URDFs -------------------------------------------------

def test_rpy_is_fixed_axis_roll_pitch_yaw() -> None:
    r, p, y = 0.3, -0.7, 1.1
    text = robot(link("a") + link("b") + link("c")
                 + joint("j", "revolute", "a", "b", '<axis xyz="0 0 1"/>')
                 + joint("f", "fixed", "b", "c", f'<origin xyz="1 2 3" rpy="{r} {p} {y}"/>'))
    arm = urdf.loads_urdf(text, "a", "c")
    np.testing.assert_allclose(arm.tip_poses(np.zeros(1))[0],
                               tr(1, 2, 3) @ rz(y) @ ry(p) @ rx(r), atol=1e-15)
    # roll then pitch about the fixed axes: y goes to z, then z to x
    text = robot(link("a") + link("b") + link("c")
                 + joint("j", "revolute", "a", "b", '<axis xyz="0 0 1"/>')
                 + joint("f", "fixed", "b", "c", f'<origin rpy="{PI / 2} {PI / 2} 0"/>'))
    rot = urdf.loads_urdf(text, "a", "c").tip_poses(np.zeros(1))[0][:3, :3]
    np.testing.assert_allclose(rot @ [0, 1, 0], [1, 0, 0], atol=1e-15)


def test_axis_defaults_to_x_and_is_normalised() -> None:
    plain = robot(link("a") + link("b") + joint("j", "revolute", "a", "b"))
    arm = urdf.loads_urdf(plain, "a", "b")
    assert arm.joints[0].axis == (1.0, 0.0, 0.0)
    np.testing.assert_allclose(arm.tip_poses([PI / 2])[0][:3, :3] @ [0, 1, 0], [0, 0, 1],
                               atol=1e-15)
    long = robot(link("a") + link("b") + joint("j", "continuous", "a", "b",
                                               '<axis xyz="0 0 2"/>'))
    arm = urdf.loads_urdf(long, "a", "b")
    assert arm.joints[0].axis == (0.0, 0.0, 1.0) and arm.joints[0].limits is None
    np.testing.assert_allclose(arm.tip_poses([0.4])[0], rz(0.4), atol=1e-15)


def test_prismatic_slides_along_its_axis_in_the_joint_frame() -> None:
    text = robot(link("a") + link("b") + joint(
        "j", "prismatic", "a", "b", '<origin xyz="0 0 1" rpy="0 0 1.5707963267948966"/>'
                                    '<axis xyz="1 0 0"/>'))
    pose = urdf.loads_urdf(text, "a", "b").tip_poses([0.25])[0]
    np.testing.assert_allclose(pose[:3, 3], [0, 0.25, 1], atol=1e-15)


def test_box_sizes_are_full_side_lengths_and_shapes_keep_their_origin() -> None:
    col = ('<collision><origin xyz="0.5 0 0" rpy="0 1.5707963267948966 0"/>'
           '<geometry><cylinder radius="0.1" length="0.8"/></geometry></collision>')
    text = robot(link("a", BOX) + link("b", col + BOX) + joint(
        "j", "revolute", "a", "b", '<axis xyz="0 0 1"/>'))
    arm = urdf.loads_urdf(text, "a", "b")
    assert [(p.link, p.index, p.shape, p.size, p.after) for p in arm.primitives] == [
        ("a", 0, "box", (0.2, 0.4, 0.6), 0), ("b", 0, "cylinder", (0.1, 0.8), 1),
        ("b", 1, "box", (0.2, 0.4, 0.6), 1)]
    poses = arm.primitive_poses([PI / 2])[0]
    np.testing.assert_allclose(poses[1][:3, 3], [0, 0.5, 0], atol=1e-15)
    # the cylinder's axis (its frame's z) lies along the link: along y after the turn
    np.testing.assert_allclose(poses[1][:3, 2], [0, 1, 0], atol=1e-15)


def test_fixed_joints_are_folded_and_carry_their_links() -> None:
    text = robot(link("a") + link("b") + link("c", BOX) + link("d") + link("e", BOX)
                 + joint("j1", "revolute", "a", "b", '<axis xyz="0 0 1"/>')
                 + joint("f1", "fixed", "b", "c", '<origin xyz="1 0 0"/>')
                 + joint("j2", "revolute", "c", "d", '<axis xyz="0 0 1"/>')
                 + joint("f2", "fixed", "d", "e", '<origin xyz="1 0 0"/>'))
    arm = urdf.loads_urdf(text, "a", "e")
    assert [j.name for j in arm.joints] == ["j1", "j2"]
    assert [p.after for p in arm.primitives] == [1, 2]
    poses = arm.primitive_poses([PI / 2, PI / 2])[0]
    np.testing.assert_allclose(poses[0][:3, 3], [0, 1, 0], atol=1e-15)
    np.testing.assert_allclose(poses[1][:3, 3], [-1, 1, 0], atol=1e-15)


def test_a_finger_off_the_chain_is_held_at_its_fixed_value() -> None:
    q = np.zeros((1, 4))
    arm = urdf.load_urdf(USER_URDF, "arm_base_link", "arm_tool0")
    assert dict(arm.held) == {"gripper_finger_left_joint": 0.0,
                              "gripper_finger_right_joint": 0.0}
    names = [p.link for p in arm.primitives]
    left, right = names.index("gripper_finger_left"), names.index("gripper_finger_right")
    palm = names.index("gripper_palm")
    closed = arm.primitive_poses(q)[0]
    opened = urdf.load_urdf(USER_URDF, "arm_base_link", "arm_tool0",
                            {"gripper_finger_left_joint": 0.02})
    assert dict(opened.held) == {"gripper_finger_left_joint": 0.02,
                                 "gripper_finger_right_joint": 0.02}  # the mimic rule
    wide = opened.primitive_poses(q)[0]
    palm_y = closed[palm][:3, 1]  # the palm's y axis, in the base frame
    np.testing.assert_allclose(wide[left][:3, 3] - closed[left][:3, 3], 0.02 * palm_y,
                               atol=1e-15)
    np.testing.assert_allclose(wide[right][:3, 3] - closed[right][:3, 3], -0.02 * palm_y,
                               atol=1e-15)
    # an explicit value beats the mimic rule
    both = urdf.load_urdf(USER_URDF, "arm_base_link", "arm_tool0",
                          {"gripper_finger_left_joint": 0.02,
                           "gripper_finger_right_joint": 0.0})
    np.testing.assert_allclose(both.primitive_poses(q)[0][right], closed[right], atol=1e-15)


def test_a_mimic_rule_may_follow_a_chain_joint() -> None:
    text = robot(link("a") + link("b") + link("c", BOX)
                 + joint("j", "revolute", "a", "b", '<axis xyz="0 0 1"/>')
                 + joint("m", "continuous", "a", "c",
                         '<axis xyz="0 0 1"/><mimic joint="j" multiplier="-2" offset="0.1"/>'))
    arm = urdf.loads_urdf(text, "a", "b")
    assert dict(arm.held) == {}
    np.testing.assert_allclose(arm.primitive_poses([0.3])[0][0], rz(-0.5), atol=1e-15)


def test_the_user_urdf_loads() -> None:
    """xacro output: comments, a world link, package:// and relative visual meshes,
    continuous joints, a camera and a tool frame on fixed joints, transmissions."""
    arm = urdf.load_urdf(USER_URDF, "world", "arm_tool0")
    assert arm.robot == "cell"
    assert [(j.name, j.kind) for j in arm.joints] == [
        ("arm_joint_1", "continuous"), ("arm_joint_2", "revolute"),
        ("arm_joint_3", "revolute"), ("arm_joint_4", "continuous")]
    assert [j.limits for j in arm.joints] == [None, (-2.0, 2.0), (-2.5, 2.5), None]
    assert "arm_camera_link" in {p.link for p in arm.primitives}
    assert arm.primitives[0].link == "pedestal" and arm.primitives[0].after == 0
    # the tool frame at zero: pedestal 0.4, base 0.1, link 1 0.2, then along x 0.3 +
    # 0.25 (link 2 turned so that its x is the base's x), link 4 0.06, tool 0.1
    pose = arm.tip_poses(np.zeros(4))[0]
    np.testing.assert_allclose(pose[:3, 3], [0.5, -0.25 + 0.55 + 0.16, 0.7], atol=1e-12)


def test_batches_and_shapes() -> None:
    arm = urdf.builtin_arm("panda")
    assert arm.primitive_poses(np.zeros(7)).shape == (1, len(arm.primitives), 4, 4)
    assert arm.link_poses(np.zeros((5, 7))).shape == (5, len(arm.links), 4, 4)
    with pytest.raises(ValueError, match="shape"):
        arm.tip_poses(np.zeros((2, 6)))


# --- refusals -----------------------------------------------------------------------

MESH = '<collision><geometry><mesh filename="package://x/m.stl"/></geometry></collision>'
VISUAL = '<visual><geometry><mesh filename="package://x/m.dae"/></geometry></visual>'


@pytest.mark.parametrize(("text", "base", "tip", "fixed", "match"), [
    (robot(link("a") + link("arm", MESH) + joint("j", "revolute", "a", "arm")),
     "a", "arm", None, "link 'arm': mesh 'package://x/m.stl': no folder to find it from"),
    (robot(link("a") + link("b") + link("c")
           + joint("j", "revolute", "a", "b")
           + joint("k", "revolute", "b", "c", '<mimic joint="j"/>')),
     "a", "c", None, "joint 'k' on the chain .* is a mimic joint"),
    (robot(link("a") + link("b") + joint("j", "revolute", "a", "b")),
     "b", "a", None, "not below base"),
    (robot(link("a") + link("b") + joint("j", "fixed", "a", "b")),
     "a", "b", None, "no actuated joint"),
    (robot(link("a") + link("b") + joint("j", "floating", "a", "b")),
     "a", "b", None, "floating"),
    (robot(link("a") + link("b") + '<joint name="j" type="revolute"><parent link="a"/>'
           '<child link="b"/></joint>'), "a", "b", None, "needs a <limit>"),
    (robot(link("a") + link("b") + joint("j", "revolute", "a", "b")),
     "a", "nowhere", None, "no link named 'nowhere'"),
    (robot(link("a") + link("b") + link("c")
           + joint("j", "revolute", "a", "b") + joint("f", "prismatic", "a", "c")),
     "a", "b", {"f": 7.0}, "outside the joint's limits"),
    (robot(link("a") + link("b") + joint("j", "revolute", "a", "b")),
     "a", "b", {"j": 0.0}, "is a joint of the chain"),
    (robot(link("a") + link("b") + joint("j", "revolute", "a", "b")),
     "a", "b", {"nope": 0.0}, "no joint of that name"),
    (robot(link("a") + link("b", '<collision><geometry><sphere radius="0"/></geometry>'
                                 '</collision>') + joint("j", "revolute", "a", "b")),
     "a", "b", None, "positive"),
    ("<robot><link name='a'>", "a", "a", None, "not readable XML"),
])
def test_refusals_are_one_line(text: str, base: str, tip: str,
                               fixed: dict[str, float] | None, match: str) -> None:
    with pytest.raises(urdf.URDFError, match=match) as info:
        urdf.loads_urdf(text, base, tip, fixed)
    assert "\n" not in str(info.value)


def test_visual_meshes_and_meshes_off_the_body_do_not_stop_loading() -> None:
    text = robot(link("world", MESH) + link("a", VISUAL) + link("b", VISUAL + BOX)
                 + joint("w", "fixed", "world", "a") + joint("j", "revolute", "a", "b"))
    arm = urdf.loads_urdf(text, "a", "b")  # world (with its mesh) is above base
    assert [p.link for p in arm.primitives] == ["b"]
    with pytest.raises(urdf.URDFError, match="link 'world'"):
        urdf.loads_urdf(text, "world", "b")
