"""The mutation suite for the urdf world: a header whose world was changed
after the run is REJECTED, with the invariant (and the check) it breaks.

The honest traces are the stored examples of the two UR5 built-ins: `ur5-enclosed`
(a crate of six boxes the arm bumps into) and `ur5-self-collision` (the wrist folds
into the forearm). Each mutation edits the header only, as a producer that misstates
its world would; where it edits the URDF it also puts the new text's SHA-256 in the
header, so the change is not caught by the hash but by ground truth. The producer's
own world (``explain``) is used here only to pick a primitive or a pair that matters.
"""

from __future__ import annotations

import copy
import hashlib
import re
from collections.abc import Callable

import pytest

import graspcert
from graspcert.reference.spatial import SpatialArmWorld
from tests.support.traces import Record, checks, example, explain, invariants, verify

Edit = Callable[[list[Record]], None]


def _robot(records: list[Record]) -> dict[str, object]:
    robot: dict[str, object] = records[0]["scenario"]["robot"]
    return robot


def _set_text(records: list[Record], text: str) -> None:
    robot = _robot(records)
    robot["urdf_text"] = text
    robot["urdf_sha256"] = hashlib.sha256(text.encode("utf-8")).hexdigest()


def _first_reported(records: list[Record], scenario: str, pattern: str) -> re.Match[str]:
    """The producer's explanation of the first reported forbidden point that matches."""
    world = graspcert.load_scenario(scenario).world
    assert isinstance(world, SpatialArmWorld)
    for r in records:
        if r["type"] == "sense":
            for p in r["forbidden"]:
                why = world.explain(tuple(p))
                m = re.search(pattern, why or "")
                if m:
                    return m
    raise AssertionError(f"no reported forbidden point is explained by {pattern!r}")


def move_obstacle(records: list[Record]) -> None:
    box = records[0]["scenario"]["obstacles"][0]["box"]  # the crate's near wall
    box["lower"][0] += 0.3
    box["upper"][0] += 0.3


def shorten_forearm(records: list[Record]) -> None:
    text = str(_robot(records)["urdf_text"])
    assert 'xyz="-0.39225 0 0"' in text
    _set_text(records, text.replace('xyz="-0.39225 0 0"', 'xyz="-0.30 0 0"', 1))


def drop_primitives(records: list[Record]) -> None:
    link = _first_reported(records, "ur5-enclosed", r"link '([^']+)' meets obstacle").group(1)
    text = str(_robot(records)["urdf_text"])
    block = re.search(rf'<link name="{re.escape(link)}">.*?</link>', text, re.S)
    assert block is not None
    bare = re.sub(r"<collision>.*?</collision>", "", block.group(0), flags=re.S)
    _set_text(records, text.replace(block.group(0), bare))


def hide_self_pair(records: list[Record]) -> None:
    m = _first_reported(records, "ur5-self-collision", r"links '([^']+)' and '([^']+)' meet")
    robot = _robot(records)
    pairs = [tuple(p) for p in robot["allowed_pairs"]]  # type: ignore[attr-defined]
    pairs.append(tuple(sorted((m.group(1), m.group(2)))))
    robot["allowed_pairs"] = [list(p) for p in sorted(set(pairs))]


def self_collision_off(records: list[Record]) -> None:
    _robot(records)["self_collision"] = False


def move_tool(records: list[Record]) -> None:
    _robot(records)["tool"] = [0.0, 0.0, 0.2]


GROUND_TRUTH: list[tuple[str, str, Edit, set[str]]] = [
    ("ur5-enclosed", "an obstacle moved", move_obstacle, {"sensor-false", "sensor-misses"}),
    ("ur5-enclosed", "a link shortened", shorten_forearm,
     {"sensor-false", "sensor-misses", "grasp-target", "grasp-missing"}),
    ("ur5-enclosed", "a link's collision primitives dropped", drop_primitives,
     {"sensor-false"}),
    ("ur5-enclosed", "the tool point moved", move_tool, {"grasp-target", "grasp-missing"}),
    ("ur5-self-collision", "a self-collision pair hidden", hide_self_pair, {"sensor-false"}),
    ("ur5-self-collision", "self-collision switched off", self_collision_off,
     {"sensor-false"}),
]


@pytest.mark.parametrize(("scenario", "what", "edit", "expected"), GROUND_TRUTH,
                         ids=[g[1] for g in GROUND_TRUTH])
def test_changed_world_is_rejected_by_ground_truth(scenario: str, what: str, edit: Edit,
                                                   expected: set[str]) -> None:
    honest = example(scenario)
    assert verify(honest).accepted
    records = copy.deepcopy(honest)
    edit(records)
    report = verify(records)
    assert not report.accepted, what
    found = {c for inv, c in checks(report) if inv == "ground-truth"}
    assert found & expected, f"{what}: {explain(report)}"


def _edit_text_keep_hash(records: list[Record]) -> None:
    robot = _robot(records)
    robot["urdf_text"] = str(robot["urdf_text"]).replace('radius="0.076"', 'radius="0.01"')


def _reorder_joints(records: list[Record]) -> None:
    joints = _robot(records)["joints"]
    assert isinstance(joints, list)
    joints[0], joints[1] = joints[1], joints[0]


def _broken_xml(records: list[Record]) -> None:
    _set_text(records, str(_robot(records)["urdf_text"]).replace("</robot>", ""))


def _mesh(records: list[Record]) -> None:
    text = str(_robot(records)["urdf_text"])
    _set_text(records, text.replace('<cylinder radius="0.046" length="0.125"/>',
                                    '<mesh filename="package://ur/wrist3.stl"/>', 1))


def _beyond_limits(records: list[Record]) -> None:
    text = str(_robot(records)["urdf_text"])
    _set_text(records, text.replace('lower="-6.283185307179586"', 'lower="0.5"', 1))


def _unknown_pair(records: list[Record]) -> None:
    _robot(records)["allowed_pairs"] = [["base_link", "no_such_link"]]


def _sphere_2d(records: list[Record]) -> None:
    records[0]["scenario"]["obstacles"][0] = {"sphere": {"center": [0.1, 0.2],
                                                         "radius": 0.1}}


FORMAT: list[tuple[str, Edit, str]] = [
    ("urdf_text changed, hash kept", _edit_text_keep_hash, "urdf_sha256"),
    ("joints out of chain order", _reorder_joints, "robot.joints"),
    ("urdf_text not well-formed", _broken_xml, "urdf_text"),
    ("a mesh collision element", _mesh, "mesh"),
    ("X beyond a joint's limit", _beyond_limits, "limit"),
    ("an allowed pair names no link", _unknown_pair, "allowed_pairs"),
    ("a 2-D sphere", _sphere_2d, "center"),
]


@pytest.mark.parametrize(("what", "edit", "needle"), FORMAT, ids=[f[0] for f in FORMAT])
def test_malformed_urdf_world_is_a_format_violation(what: str, edit: Edit, needle: str) -> None:
    records = example("ur5-enclosed")
    edit(records)
    report = verify(records)
    assert not report.accepted, what
    assert "format" in invariants(report), explain(report)
    assert any(needle in v.message for v in report.violations if v.invariant == "format"), \
        explain(report)
    # the world cannot be judged, so ground truth refuses to accept it without --no-world
    assert ("ground-truth", "no-world") in checks(report), explain(report)


def test_examples_reach_their_claims_in_the_verifier_world() -> None:
    """The honest traces behind the mutations are accepted, and their readings non-empty."""
    for name in ("ur5-enclosed", "ur5-self-collision"):
        records = example(name)
        report = verify(records)
        assert report.accepted, explain(report)
        reported = sum(len(r["forbidden"]) for r in records if r["type"] == "sense")
        assert reported > 0
