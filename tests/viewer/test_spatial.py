"""The 3-D workspace of spatial (``urdf``) arms (docs/viewer.md): recordings read back.

The traces are hand-written (tests/viewer/spatial_traces.py): a header per
docs/spatial.md carrying the built-in Panda's or the tests' xacro arm's URDF text,
and a run with path changes.  Every posed body is checked against the verifier's own
kinematics (:mod:`graspcert.verifier.world.urdf_reader`) evaluated here at the lattice's joint
values, and the rotations against an independent quaternion-to-matrix formula.
"""

from __future__ import annotations

import copy
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from graspcert.cli import main
from graspcert.traces.io import read_all
from graspcert.verifier.world.urdf_reader import SpatialArm, parse_urdf
from graspcert.viewer.record import TraceViewer, ViewError, check_header, new_recording, save_rrd
from graspcert.viewer.spatial import quaternions, spread_joints
from tests.viewer import spatial_traces as T
from tests.viewer.test_recording import Expect, Rows, check_recording, count, last, read_rrd

Floats = npt.NDArray[np.float64]
Record = dict[str, Any]

pytestmark = pytest.mark.usefixtures("no_display")


def matrix(q: Floats) -> Floats:
    """Unit quaternions (k, 4) as x, y, z, w -> rotation matrices (k, 3, 3)."""
    x, y, z, w = (q[:, i] for i in range(4))
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], -1),
        np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], -1),
        np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], -1),
    ], axis=1)


def arm_of(h: Record) -> SpatialArm:
    r = h["scenario"]["robot"]
    return parse_urdf(r["urdf_text"], r["base"], r["tip"], r["fixed_joints"])


def joint_values(h: Record, k: Any) -> Floats:
    """lower + k * step, with the step (upper - lower) / (points - 1) of each joint."""
    sp = h["scenario"]["space"]
    lo, hi, p = (np.array(sp[key], dtype=np.float64) for key in ("lower", "upper", "points"))
    out: Floats = lo + np.asarray(k, dtype=np.float64) * (hi - lo) / (p - 1)
    return out


def trajectory(records: list[Record]) -> list[tuple[int, ...]]:
    out = [tuple(records[0]["q0"])]
    for r in records:
        if r.get("type") == "moves":
            out += [tuple(p) for p in r["points"]]
    return out


def convert(tmp_path: Path, records: list[Record], **kw: Any) -> tuple[Rows, TraceViewer]:
    trace = T.write(records, tmp_path / "spatial.jsonl")
    rrd = tmp_path / "spatial.rrd"
    viewer = save_rrd(trace, rrd, **kw)
    return read_rrd(rrd), viewer


def check_pose(rows: Rows, prefix: str, arm: SpatialArm, q: Floats, poses: int = 1) -> None:
    """The last row of ``prefix``/capsules, spheres, boxes holds the arm at q (rows (m, n))."""
    rot, pos = arm.body_frames(q)
    shapes = [b.shape for b in arm.bodies]
    sizes = [b.size for b in arm.bodies]
    cyl = [i for i, s in enumerate(shapes) if s == "cylinder"]
    sph = [i for i, s in enumerate(shapes) if s == "sphere"]
    box = [i for i, s in enumerate(shapes) if s == "box"]
    assert cyl and sph and box  # both arms have every kind
    # capsules: the first cap at start, the second at start + R e_z length; their
    # midpoint is the cylinder's centre, and R e_z its axis
    start = np.array(last(rows, f"{prefix}/capsules", "Capsules3D:translations"))
    quat = np.array(last(rows, f"{prefix}/capsules", "Capsules3D:quaternions"))
    length = np.array(last(rows, f"{prefix}/capsules", "Capsules3D:lengths"))
    radius = np.array(last(rows, f"{prefix}/capsules", "Capsules3D:radii"))
    assert len(start) == len(quat) == len(length) == poses * len(cyl)
    axis = matrix(quat)[:, :, 2]
    mid = start + axis * length[:, None] / 2
    np.testing.assert_allclose(mid, pos[:, cyl].reshape(-1, 3), atol=1e-5)
    np.testing.assert_allclose(axis, rot[:, cyl][:, :, :, 2].reshape(-1, 3), atol=1e-5)
    np.testing.assert_allclose(length, np.tile([sizes[i][1] for i in cyl], poses), rtol=1e-6)
    np.testing.assert_allclose(radius, np.tile([sizes[i][0] for i in cyl], poses), rtol=1e-6)
    # spheres: centre and radius
    centre = np.array(last(rows, f"{prefix}/spheres", "Ellipsoids3D:centers"))
    half = np.array(last(rows, f"{prefix}/spheres", "Ellipsoids3D:half_sizes"))
    np.testing.assert_allclose(centre, pos[:, sph].reshape(-1, 3), atol=1e-5)
    np.testing.assert_allclose(half[:, 0], np.tile([sizes[i][0] for i in sph], poses), rtol=1e-6)
    assert np.all(half == half[:, :1])
    # boxes: centre, half sizes and the full rotation
    centre = np.array(last(rows, f"{prefix}/boxes", "Boxes3D:centers"))
    half = np.array(last(rows, f"{prefix}/boxes", "Boxes3D:half_sizes"))
    quat = np.array(last(rows, f"{prefix}/boxes", "Boxes3D:quaternions"))
    np.testing.assert_allclose(centre, pos[:, box].reshape(-1, 3), atol=1e-5)
    np.testing.assert_allclose(2 * half, np.tile(np.array([sizes[i] for i in box]), (poses, 1)),
                               rtol=1e-6)
    np.testing.assert_allclose(matrix(quat), rot[:, box].reshape(-1, 3, 3), atol=1e-5)


# ------------------------------------------------------------------ the Panda


@pytest.fixture(scope="module")
def panda() -> list[Record]:
    return T.panda_records()


def test_panda_recording_reads_back(tmp_path: Path, panda: list[Record]) -> None:
    rows, viewer = convert(tmp_path, panda)
    h = panda[0]
    x = Expect.of(panda)
    check_recording(rows, x, world=False, arm=False)
    assert viewer.warnings == []
    arm = arm_of(h)
    traj = trajectory(panda)
    assert len(traj) == x.moves + 1 == 12
    # the bodies: one row for the start and one per move, each with every primitive
    for kind, shape in (("capsules", "cylinder"), ("spheres", "sphere"), ("boxes", "box")):
        entity = f"/workspace/arm/{kind}"
        col = {"capsules": "Capsules3D:translations", "spheres": "Ellipsoids3D:centers",
               "boxes": "Boxes3D:centers"}[kind]
        assert count(rows, entity, col) == x.moves + 1, entity
        per = sum(b.shape == shape for b in arm.bodies)
        assert all(len(r[col]) == per for r in rows[entity] if r.get(col) is not None)
        assert max(r.get("move") or 0 for r in rows[entity]) == x.moves
    check_pose(rows, "/workspace/arm", arm, joint_values(h, [traj[-1]]))
    # the tool point and its trail, from the verifier's tip frame and the header's tool
    tool = np.array(h["scenario"]["robot"]["tool"])
    r_tip, p_tip = arm.tip_frame(joint_values(h, traj))
    expect = p_tip + r_tip @ tool
    strip = np.array(last(rows, "/workspace/tool_trail", "LineStrips3D:strips")[0])
    assert count(rows, "/workspace/tool_trail", "LineStrips3D:strips") == x.moves_events
    np.testing.assert_allclose(strip, expect, atol=1e-5)
    np.testing.assert_allclose(last(rows, "/workspace/tool", "Points3D:positions")[0],
                               expect[-1], atol=1e-5)
    # a ghost of the arm at each path-changing point: its own entity, one row, at its event
    stops = [r for r in panda if r.get("type") == "blocked"]
    ghosts = sorted({e.split("/")[3] for e in rows if e.startswith("/workspace/ghosts/")})
    assert len(stops) == 2 and ghosts == ["0001", "0002"]
    for stop, g in zip(stops, ghosts, strict=True):
        check_pose(rows, f"/workspace/ghosts/{g}", arm, joint_values(h, [stop["at"]]))
        for kind in ("capsules", "spheres", "boxes", "tool"):
            assert [r["event"] for r in rows[f"/workspace/ghosts/{g}/{kind}"]] == [stop["seq"]]
    # the arm at q^T, once per select
    check_pose(rows, "/workspace/target_arm", arm, joint_values(h, [h["targets"][0]]))


def test_only_the_latest_ghosts_stay(tmp_path: Path) -> None:
    """Issue 22: the ghosts piled up.  At each path change past the third, the ghost
    three before it is cleared (recursively, at that change's event), so at most three
    are drawn at any time."""
    from graspcert.viewer import style as S

    records = T.panda_records(stops=(1, 1, 1, 1, 1))
    rows, _ = convert(tmp_path, records)
    stops = [r["seq"] for r in records if r.get("type") == "blocked"]
    assert len(stops) == 5 and S.GHOSTS_SHOWN == 3
    for k in range(1, 6):
        cleared = [r["event"] for r in rows.get(f"/workspace/ghosts/{k:04d}", [])
                   if r.get("Clear:is_recursive") is not None]
        assert cleared == ([stops[k + 2]] if k + 3 <= 5 else []), (k, cleared)


def test_panda_static_scene(tmp_path: Path, panda: list[Record]) -> None:
    rows, _ = convert(tmp_path, panda)
    sc = panda[0]["scenario"]
    box = sc["obstacles"][0]["box"]
    sphere = sc["obstacles"][1]["sphere"]
    lo, hi = np.array(box["lower"]), np.array(box["upper"])
    np.testing.assert_allclose(last(rows, "/workspace/obstacles/boxes", "Boxes3D:centers"),
                               [(lo + hi) / 2], atol=1e-6)
    np.testing.assert_allclose(last(rows, "/workspace/obstacles/boxes", "Boxes3D:half_sizes"),
                               [(hi - lo) / 2], atol=1e-6)
    np.testing.assert_allclose(last(rows, "/workspace/obstacles/spheres", "Ellipsoids3D:centers"),
                               [sphere["center"]], atol=1e-6)
    np.testing.assert_allclose(
        last(rows, "/workspace/obstacles/spheres", "Ellipsoids3D:half_sizes"),
        [[sphere["radius"]] * 3], rtol=1e-6)
    np.testing.assert_allclose(last(rows, "/workspace/object", "Points3D:positions"),
                               [sc["targets"]["object"]], atol=1e-6)
    np.testing.assert_allclose(last(rows, "/workspace/tolerance", "Ellipsoids3D:half_sizes"),
                               [[sc["targets"]["tolerance"]] * 3], rtol=1e-6)
    for entity in ("/workspace/obstacles/boxes", "/workspace/object", "/workspace/tolerance"):
        assert all("event" not in r for r in rows[entity]), entity  # static
    # the verifier builds the urdf world, but 7 joints are shown projected on 3 of them,
    # where true obstacles are not drawn (a projection of a 7-D set would mislead)
    log = [t for r in rows["/events"] for t in r.get("TextLog:text") or []]
    assert "/cspace/truth" not in rows
    assert any("the true obstacles are not drawn" in t for t in log)
    assert any("collision primitives" in t for t in log)


def test_default_projection_is_the_joints_that_move_most(tmp_path: Path,
                                                          panda: list[Record]) -> None:
    h = panda[0]
    assert spread_joints(h["q0"], h["targets"]) == (1, 3, 5)
    rows, viewer = convert(tmp_path, panda)
    assert viewer.proj.axes == (1, 3, 5)
    end = trajectory(panda)[-1]
    assert last(rows, "/cspace/robot", "Points3D:positions")[-1] == [end[1], end[3], end[5]]


@pytest.mark.parametrize("joints, dims", [("0,2,6", 3), ("1,3", 2)])
def test_joints_option(tmp_path: Path, panda: list[Record], joints: str, dims: int,
                       capsys: pytest.CaptureFixture[str]) -> None:
    trace = T.write(panda, tmp_path / "panda.jsonl")
    rrd = tmp_path / "panda.rrd"
    assert main(["view", str(trace), "--save", str(rrd), "--joints", joints]) == 0
    assert "events drawn" in capsys.readouterr().out
    rows = read_rrd(rrd)
    axes = [int(j) for j in joints.split(",")]
    end = trajectory(panda)[-1]
    pos = last(rows, "/cspace/robot", f"Points{dims}D:positions")[-1]
    if dims == 3:
        assert pos == [end[a] for a in axes]
    else:  # the middle of the pixel, the second joint upwards (docs/viewer.md)
        assert pos == [end[axes[0]] + 0.5, 9 - 1 - end[axes[1]] + 0.5]
    assert count(rows, "/workspace/arm/capsules", "Capsules3D:translations") == \
        len(trajectory(panda))


def test_live_run_draws_the_same_arm(tmp_path: Path, panda: list[Record]) -> None:
    """A live run (the header handed over first, records observed one by one) records the
    same arm rows as the file conversion."""
    rrd = tmp_path / "live.rrd"
    rec = new_recording()
    rec.save(rrd)
    viewer = TraceViewer(rec, header=panda[0])
    for r in panda:
        viewer.observe(r)
    viewer.finish()
    rec.flush()
    rec.disconnect()
    live = read_rrd(rrd)
    filed, _ = convert(tmp_path, panda)
    for entity in ("/workspace/arm/capsules", "/workspace/tool"):
        key = next(k for r in live[entity] for k in r
                   if k.endswith(("translations", "positions", "centers")))
        assert count(live, entity, key) > 1
        assert [r.get(key) for r in live[entity]] == [r.get(key) for r in filed[entity]]
    ghosts = [e for e in live if e.startswith("/workspace/ghosts/")]
    assert len(ghosts) == 8 and sorted(ghosts) == sorted(e for e in filed
                                                         if e.startswith("/workspace/ghosts/"))
    for entity in ghosts:
        key = next(k for r in live[entity] for k in r
                   if k.endswith(("translations", "positions", "centers")))
        assert [r.get(key) for r in live[entity]] == [r.get(key) for r in filed[entity]]


# ------------------------------------------------------------------ a user's URDF


def test_xacro_arm_with_held_fingers(tmp_path: Path) -> None:
    records = T.xacro_records()
    h = records[0]
    rows, viewer = convert(tmp_path, records)
    check_recording(rows, Expect.of(records), world=False, arm=False)
    assert viewer.proj.axes == (0, 1, 2)  # spread 2, 1, 2, 0
    arm = arm_of(h)
    assert arm.held  # the fingers are held (one given, its mimic follows)
    traj = trajectory(records)
    check_pose(rows, "/workspace/arm", arm, joint_values(h, [traj[-1]]))
    _, p_tip = arm.tip_frame(joint_values(h, traj[-1:]))  # the tool is the tip's origin
    np.testing.assert_allclose(
        last(rows, "/workspace/tool_trail", "LineStrips3D:strips")[0][-1], p_tip[0], atol=1e-5)


# ------------------------------------------------------------------ bad headers


def _broken(records: list[Record], edit: str) -> list[Record]:
    out = copy.deepcopy(records)
    h = out[0]
    robot = h["scenario"]["robot"]
    if edit == "xml":
        robot["urdf_text"] = robot["urdf_text"][:200]
    elif edit == "tip":
        robot["tip"] = "no_such_link"
    elif edit == "text":
        robot["urdf_text"] = None
    elif edit == "count":
        robot["tip"] = "panda_link6"  # a chain of 6 joints on a 7-joint lattice
        robot["joints"] = robot["joints"][:6]
    elif edit == "joints":
        robot["joints"] = robot["joints"][::-1]
    elif edit == "obstacle":
        h["scenario"]["obstacles"].append({"cylinder": {"radius": 1}})
    elif edit == "sphere":
        h["scenario"]["obstacles"][1]["sphere"]["center"] = [0.0, "x", 0.0]
    elif edit == "object":
        h["scenario"]["targets"]["object"] = [0.1, 0.2]
    return out


@pytest.mark.parametrize("edit, words", [
    ("xml", "not well-formed XML"), ("tip", "no link named 'no_such_link'"),
    ("text", "urdf_text"), ("count", "has 6 joints, the lattice 7"),
    ("joints", "scenario.robot.joints"), ("obstacle", "scenario.obstacles[2]"),
    ("sphere", "scenario.obstacles[1].sphere.center[1]"), ("object", "scenario.targets.object"),
])
def test_a_urdf_header_without_a_drawable_arm_is_exit_2(
        tmp_path: Path, panda: list[Record], edit: str, words: str,
        capsys: pytest.CaptureFixture[str]) -> None:
    records = _broken(panda, edit)
    with pytest.raises(ViewError, match="the urdf arm"):
        check_header(records[0])
    trace = T.write(records, tmp_path / "bad.jsonl")
    rrd = tmp_path / "bad.rrd"
    assert main(["view", str(trace), "--save", str(rrd)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and words in err, err
    assert "Traceback" not in err
    assert not rrd.exists()
    with pytest.raises(ViewError):
        TraceViewer(new_recording(), header=records[0])


# ------------------------------------------------------------------ rotations


@settings(max_examples=60, deadline=None)
@given(st.lists(st.floats(-1.0, 1.0), min_size=4, max_size=4).filter(
    lambda v: sum(x * x for x in v) > 1e-3))
def test_quaternions_invert_the_rotation(v: list[float]) -> None:
    q = np.array(v) / np.linalg.norm(v)
    r = matrix(q[None, :])
    back = quaternions(r)[0]
    assert back[3] >= 0
    np.testing.assert_allclose(matrix(back[None, :]), r, atol=1e-9)
    assert min(np.abs(back - q).max(), np.abs(back + q).max()) < 1e-6


def test_run_view_takes_joints(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """``run --rrd … --joints 1,0`` draws configuration space with the joints swapped;
    ``--joints`` without a recording, or naming a missing joint, is exit 2."""
    rrd = tmp_path / "swapped.rrd"
    trace = tmp_path / "detour.jsonl"
    assert main(["run", "two-link-detour", "-o", str(trace), "--rrd", str(rrd),
                 "--joints", "1,0"]) == 0
    rows = read_rrd(rrd)
    end = trajectory(read_all(trace))[-1]
    assert last(rows, "/cspace/robot", "Points2D:positions")[-1] == \
        [end[1] + 0.5, 61 - 1 - end[0] + 0.5]
    capsys.readouterr()
    assert main(["run", "two-link-detour", "-o", str(trace), "--joints", "1,0"]) == 2
    assert main(["run", "two-link-detour", "-o", str(trace), "--rrd", str(rrd),
                 "--joints", "0,5"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 2 and "--joints" in err[0] and "joint 5 does not exist" in err[1], err
