"""The producer's and the verifier's URDF arms agree: the same joints, limits, body
and held values, and forward kinematics equal to 1e-12 on random configurations of
both built-in arms and of the xacro-style user URDF; and they refuse the same files.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from graspcert.reference import urdf as ru
from graspcert.verifier.world import urdf_reader as vu
from tests.support.urdf_text import joint as _j
from tests.support.urdf_text import link as _l
from tests.support.urdf_text import robot as _doc

ROOT = Path(__file__).resolve().parent.parent
USER_URDF = ROOT / "tests" / "data" / "xacro_arm.urdf"

CASES = [
    ("ur5", ru.builtin_path("ur5"), "base_link", "tool0", None),
    ("panda", ru.builtin_path("panda"), "panda_link0", "panda_hand_tcp", None),
    ("panda-open", ru.builtin_path("panda"), "panda_link0", "panda_hand_tcp",
     {"panda_finger_joint1": 0.035}),
    ("panda-flange", ru.builtin_path("panda"), "panda_link0", "panda_link8", None),
    ("user-world", USER_URDF, "world", "arm_tool0", None),
    ("user-base", USER_URDF, "arm_base_link", "arm_camera_link",
     {"gripper_finger_left_joint": 0.01}),
]


def _sample(arm: ru.UrdfArm, count: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    cols = []
    for j in arm.joints:
        lo, hi = j.limits if j.limits is not None else (-2 * math.pi, 2 * math.pi)
        cols.append(rng.uniform(lo, hi, count))
    inside = np.stack(cols, axis=1)
    outside = rng.uniform(-10.0, 10.0, (count // 4, arm.n))  # kinematics needs no limits
    return np.concatenate([inside, outside])


@pytest.mark.parametrize(("name", "path", "base", "tip", "fixed"), CASES,
                         ids=[c[0] for c in CASES])
def test_same_arm_and_same_kinematics(name: str, path: Path, base: str, tip: str,
                                      fixed: dict[str, float] | None) -> None:
    prod = ru.load_urdf(path, base, tip, fixed)
    ver = vu.read_urdf(path, base, tip, fixed)
    assert prod.robot == ver.robot
    assert [(j.name, j.kind, j.axis, j.limits) for j in prod.joints] == \
        [(j.name, j.kind, j.axis, j.limits) for j in ver.joints]
    assert prod.links == ver.links
    assert [(p.link, p.index, p.shape, p.size, p.after) for p in prod.primitives] == \
        [(b.link, b.index, b.shape, b.size, b.after) for b in ver.bodies]
    assert dict(prod.held) == dict(ver.held)

    q = _sample(prod, 2000, seed=len(name))
    poses = prod.primitive_poses(q)
    rot, pos = ver.body_frames(q)
    assert np.max(np.abs(poses[..., :3, :3] - rot)) <= 1e-12
    assert np.max(np.abs(poses[..., :3, 3] - pos)) <= 1e-12
    np.testing.assert_array_equal(poses[..., 3, :], np.broadcast_to([0, 0, 0, 1.0],
                                                                     poses[..., 3, :].shape))
    links = prod.link_poses(q)
    lrot, lpos = ver.link_frames(q)
    assert np.max(np.abs(links[..., :3, :3] - lrot)) <= 1e-12
    assert np.max(np.abs(links[..., :3, 3] - lpos)) <= 1e-12
    tip_pose = prod.tip_poses(q)
    trot, tpos = ver.tip_frame(q)
    assert np.max(np.abs(tip_pose[:, :3, :3] - trot)) <= 1e-12
    assert np.max(np.abs(tip_pose[:, :3, 3] - tpos)) <= 1e-12


ROT = '<axis xyz="0.3 -0.5 0.8"/><origin xyz="0.1 0.2 0.3" rpy="0.4 -1.2 2.9"/>'
SHAPES = ('<collision><origin xyz="0 0 0.2" rpy="1 2 3"/><geometry><cylinder radius="0.1" '
          'length="0.4"/></geometry></collision><collision><geometry><sphere radius="0.2"/>'
          '</geometry></collision><collision><origin rpy="0.1 0.2 0.3"/><geometry>'
          '<box size="0.1 0.2 0.3"/></geometry></collision>')
HAND_MADE = {
    "tilted-axes": (_doc(_l("a", SHAPES) + _l("b", SHAPES) + _l("c", SHAPES) + _l("d")
                         + _j("j1", "revolute", "a", "b", ROT)
                         + _j("j2", "prismatic", "b", "c", ROT)
                         + _j("f", "fixed", "c", "d", '<origin rpy="3 2 1"/>')), "a", "d"),
    "mimic-of-chain": (_doc(_l("a") + _l("b", SHAPES) + _l("c", SHAPES)
                            + _j("j", "continuous", "a", "b", ROT)
                            + _j("m", "prismatic", "b", "c",
                                 ROT + '<mimic joint="j" multiplier="0.5" offset="-0.2"/>')),
                       "a", "b"),
}


@pytest.mark.parametrize("key", sorted(HAND_MADE))
def test_hand_made_conventions_agree(key: str) -> None:
    text, base, tip = HAND_MADE[key]
    prod = ru.loads_urdf(text, base, tip)
    ver = vu.parse_urdf(text, base, tip)
    q = np.random.default_rng(1).uniform(-3, 3, (500, prod.n))
    poses = prod.primitive_poses(q)
    rot, pos = ver.body_frames(q)
    assert np.max(np.abs(poses[..., :3, :3] - rot)) <= 1e-12
    assert np.max(np.abs(poses[..., :3, 3] - pos)) <= 1e-12


MESH = '<collision><geometry><mesh filename="package://p/m.stl"/></geometry></collision>'
REFUSED = {
    "mesh": (_doc(_l("a") + _l("hand", MESH) + _j("j", "revolute", "a", "hand")),
             "a", "hand", None, "link 'hand'"),
    "mimic-on-chain": (_doc(_l("a") + _l("b") + _l("c") + _j("j", "revolute", "a", "b")
                            + _j("k", "revolute", "b", "c", '<mimic joint="j"/>')),
                       "a", "c", None, "joint 'k'"),
    "not-below": (_doc(_l("a") + _l("b") + _j("j", "revolute", "a", "b")), "b", "a", None,
                  "not below"),
    "no-joint": (_doc(_l("a") + _l("b") + _j("j", "fixed", "a", "b")), "a", "b", None,
                 "no actuated joint"),
    "hold-chain": (_doc(_l("a") + _l("b") + _j("j", "revolute", "a", "b")), "a", "b",
                   {"j": 0.5}, "is a joint of the chain"),
    "hold-outside": (_doc(_l("a") + _l("b") + _l("c") + _j("j", "revolute", "a", "b")
                          + _j("k", "revolute", "a", "c")), "a", "b", {"k": 2.0},
                     "outside the joint's limits"),
    "no-limit": (_doc(_l("a") + _l("b") + '<joint name="j" type="prismatic"><parent '
                      'link="a"/><child link="b"/></joint>'), "a", "b", None, "<limit>"),
    "zero-size": (_doc(_l("a") + _l("b", '<collision><geometry><box size="1 0 1"/>'
                                         '</geometry></collision>')
                       + _j("j", "revolute", "a", "b")), "a", "b", None, "positive"),
}


@pytest.mark.parametrize("key", sorted(REFUSED))
def test_both_refuse(key: str) -> None:
    text, base, tip, fixed, match = REFUSED[key]
    with pytest.raises(ru.URDFError, match=match):
        ru.loads_urdf(text, base, tip, fixed)
    with pytest.raises(vu.UrdfRefused, match=match):
        vu.parse_urdf(text, base, tip, fixed)
