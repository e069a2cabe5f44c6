"""Rerun viewing (docs/viewer.md): every .rrd is read back and checked against its trace.

No viewer is started here (DISPLAY is removed for every test); the headless render
test is tests/viewer/test_headless.py.
"""

from __future__ import annotations

import gzip
import json
import sys
import types
from collections import defaultdict
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from rerun.chunk import RrdReader

import graspcert
from graspcert.cli import main
from graspcert.reference.algorithm import header_fields
from graspcert.traces.io import BadLine, header_record, read_all, scan_trace, write_all
from graspcert.verifier import world as vw
from graspcert.viewer import style as S
from graspcert.viewer.record import (
    Projection,
    TraceViewer,
    ViewError,
    app_id,
    check_header,
    new_recording,
    parse_joints,
    save_rrd,
)
from graspcert.viewer.sinks import headless_command, serve_command, spawn_command
from graspcert.viewer.truth import rebuild
from tests.support import EXAMPLES

ROW_ID = "rerun.controls.RowId"

# Never open a viewer from these tests: without a display --save is the default.
pytestmark = pytest.mark.usefixtures("no_display")


# ------------------------------------------------------------------ reading an .rrd


Rows = dict[str, list[dict[str, Any]]]


def read_rrd(path: Path) -> Rows:
    """Every row of every entity (recording store), in logging order."""
    rows: Rows = defaultdict(list)
    for ch in RrdReader(path).stream().to_chunks():
        batch = ch.to_record_batch()
        cols = {name: batch.column(name).to_pylist() for name in batch.schema.names}
        for i in range(batch.num_rows):
            rows[ch.entity_path].append({k: v[i] for k, v in cols.items()})
    for entity in rows:
        rows[entity].sort(key=lambda r: r[ROW_ID])
    return dict(rows)


def last(rows: Rows, entity: str, component: str) -> Any:
    values = [r[component] for r in rows[entity] if r.get(component) is not None]
    assert values, f"{entity} has no {component}"
    return values[-1]


def count(rows: Rows, entity: str, component: str = "Scalars:scalars") -> int:
    """Rows of an entity that hold ``component`` (static style rows do not count)."""
    return sum(r.get(component) is not None for r in rows[entity])


def events(records: list[dict[str, Any]], kind: str) -> list[dict[str, Any]]:
    return [r for r in records if r.get("type") == kind]


@dataclass
class Expect:
    """What the recording must hold, counted from the trace itself."""

    records: list[dict[str, Any]]
    n: int = 0
    senses: int = 0
    path_plans: int = 0
    unreachable: int = 0
    plans: int = 0
    moves: int = 0
    moves_events: int = 0
    known: int = 0
    pruned: int = 0
    dropped: int = 0
    grasped: int = 0
    end: dict[str, Any] = field(default_factory=dict)

    @classmethod
    def of(cls, records: list[dict[str, Any]]) -> Expect:
        e = cls(records)
        e.n = len(records[0]["q0"])
        e.senses = len(events(records, "sense"))
        plans = events(records, "plan")
        e.plans = len(plans)
        e.path_plans = sum(p["result"] == "path" for p in plans)
        e.unreachable = e.plans - e.path_plans
        e.moves = sum(len(m["points"]) for m in events(records, "moves"))
        e.moves_events = len(events(records, "moves"))
        known: set[tuple[int, ...]] = set()
        for s in events(records, "sense"):
            known.update(tuple(p) for p in s["forbidden"])
        e.known = len(known)
        e.pruned = sum(len(p["removed"]) for p in events(records, "procedure1"))
        e.dropped = len(events(records, "procedure2"))
        e.end = events(records, "end")[-1]
        e.grasped = int(e.end["claim"] == "grasped")
        return e


def check_recording(rows: Rows, x: Expect, *, world: bool, arm: bool) -> None:
    """The recording matches its trace: entities, rows per entity, final state."""
    tot = x.end["totals"]
    assert (x.senses, x.plans, x.moves) == (tot["sensor_calls"], tot["plans"], tot["moves"])
    for entity in ("/cspace/known", "/cspace/sensed", "/cspace/sensor/current",
                   "/cspace/sensor/balls", "/cspace/path_changes", "/cspace/targets",
                   "/cspace/robot", "/cspace/bounds", "/events", "/stats/known_q",
                   "/stats/n_bt", "/stats/moves", "/stats/plans", "/stats/path_changes"):
        assert entity in rows, entity
    # one row per sensor call
    for entity in ("/cspace/known", "/cspace/sensed", "/cspace/sensor/current",
                   "/cspace/path_changes"):
        assert len(rows[entity]) == x.senses, entity
    # every count at every record, the header included (tests/viewer/test_plots.py)
    for key in ("known_q", "n_bt", "moves", "plans", "path_changes"):
        assert count(rows, f"/stats/{key}") == len(x.records), key
    # every planned path is its own entity; every certificate too
    plans = [e for e in rows if e.startswith("/cspace/plans/")]
    certs = [e for e in rows if e.startswith("/cspace/certificates/")]
    assert (len(plans), len(certs)) == (x.path_plans, x.unreachable)
    assert all(len(rows[e]) == 1 for e in plans + certs)
    # one row per move (and one for the start)
    assert len(rows["/cspace/robot"]) == x.moves + 1
    assert len(rows.get("/cspace/trajectory", [])) == x.moves_events
    for j in range(x.n):
        assert count(rows, f"/joints/q{j}") == x.moves + 1  # the start, then each move
    # the event log: the header and at least one line per event
    assert len(rows["/events"]) >= len(x.records)
    # the final known-Q size
    assert last(rows, "/stats/known_q", "Scalars:scalars") == [tot["known_forbidden"]]
    if x.n <= 3:
        assert len(last(rows, "/cspace/known", _pos(x.n))) == tot["known_forbidden"] == x.known
    # target states at the end
    cls = last(rows, "/cspace/targets", _cls(x.n))
    assert len(cls) == len(x.records[0]["targets"])
    assert cls.count(S.GRASPED) == x.grasped
    assert cls.count(S.PRUNED) == x.pruned
    assert cls.count(S.DROPPED) == x.dropped
    assert cls.count(S.ACTIVE) == tot["targets_left"] - x.grasped
    # timelines: the event sequence number and the move count, nothing else
    for entity in ("/cspace/robot", "/cspace/known", "/events"):
        for r in rows[entity]:
            assert set(r) - {ROW_ID} >= {"event", "move"}
            assert "log_time" not in r and "log_tick" not in r
    assert max(r["event"] for r in rows["/events"]) == x.end["seq"]
    assert max(r["move"] for r in rows["/cspace/robot"]) == x.moves
    # ground truth and workspace
    assert ("/cspace/truth" in rows) == world
    for entity in ("/workspace/arm", "/workspace/joints"):
        assert (entity in rows) == arm
        if arm:
            assert len(rows[entity]) == x.moves + 1
    if arm:
        assert "/workspace/obstacles/fill" in rows


def _pos(n: int) -> str:
    return "Points3D:positions" if n >= 3 else "Points2D:positions"


def _cls(n: int) -> str:
    return "Points3D:class_ids" if n >= 3 else "Points2D:class_ids"


def convert(tmp_path: Path, trace: Path, **kw: Any) -> tuple[Rows, TraceViewer]:
    rrd = tmp_path / (trace.name + ".rrd")
    viewer = save_rrd(trace, rrd, **kw)
    return read_rrd(rrd), viewer


# ------------------------------------------------------------------ files


@pytest.mark.parametrize("name, world, arm", [
    ("two-link-detour", True, True),
    ("two-link-reach", True, True),
    ("walled-target", True, True),
    ("colliding-object", True, True),
    ("sealed-start", True, False),
    ("three-link-clutter", True, True),
    ("four-joint-maze", False, False),
])
def test_rrd_matches_trace(tmp_path: Path, name: str, world: bool, arm: bool) -> None:
    trace = EXAMPLES / f"{name}.jsonl"
    rows, viewer = convert(tmp_path, trace)
    assert viewer.problems == 0
    x = Expect.of(read_all(trace))
    check_recording(rows, x, world=world, arm=arm)
    # the robot ends where the trace says; a grasp is drawn on the grasped target
    proj = viewer.proj
    runs = events(x.records, "moves")
    end_point = runs[-1]["points"][-1] if runs else x.records[0]["q0"]
    if x.grasped:
        assert end_point == x.end["grasp"]
    got = last(rows, "/cspace/robot", _pos(min(x.n, 3)))[-1]
    assert np.allclose(got, proj(np.asarray([end_point]))[0])


def test_trajectory_and_paths_are_the_trace_points(tmp_path: Path) -> None:
    trace = EXAMPLES / "two-link-detour.jsonl"
    rows, viewer = convert(tmp_path, trace)
    recs = read_all(trace)
    proj = viewer.proj
    traj = [recs[0]["q0"]] + [p for m in events(recs, "moves") for p in m["points"]]
    strip = last(rows, "/cspace/trajectory", "LineStrips2D:strips")[0]
    assert np.allclose(strip, proj(np.asarray(traj)))
    for k, plan in enumerate(events(recs, "plan"), start=1):
        got = rows[f"/cspace/plans/{k:04d}"][0]["LineStrips2D:strips"][0]
        assert np.allclose(got, proj(np.asarray(plan["path"])))
        assert rows[f"/cspace/plans/{k:04d}"][0]["event"] == plan["seq"]
    # the path-changing points are the sensor positions, blocked arrows one per stop
    pcs = last(rows, "/cspace/path_changes", "Points2D:positions")
    assert np.allclose(pcs, proj(np.asarray([s["at"] for s in events(recs, "sense")])))
    assert len(last(rows, "/cspace/blocked", "Arrows2D:vectors")) == len(events(recs, "blocked"))


def test_truth_image_matches_the_world(tmp_path: Path) -> None:
    """2 joints: the image is the lattice, truly forbidden pixels in the faint colour."""
    trace = EXAMPLES / "sealed-start.jsonl"
    rows, viewer = convert(tmp_path, trace)
    sc = graspcert.load_scenario("sealed-start")
    lat = sc.lattice
    row = rows["/cspace/truth"][0]
    fmt = row["Image:format"][0]
    width, height = fmt["width"], fmt["height"]
    assert (width, height) == lat.points
    img = np.frombuffer(bytes(row["Image:buffer"][0]), dtype=np.uint8).reshape(height, width, 4)
    known = [p for s in events(read_all(trace), "sense") for p in s["forbidden"]]
    for p in known:  # every sensed point is truly forbidden: the truth colour at its pixel
        x, y = viewer.proj(np.asarray([p]))[0] - 0.5
        assert tuple(img[int(y), int(x)]) == S.TRUTH
    free = np.asarray(sc.q0)
    x, y = viewer.proj(free[None, :])[0] - 0.5
    assert tuple(img[int(y), int(x)]) == S.FREE


def test_gzip_trace_and_projection(tmp_path: Path) -> None:
    recs = read_all(EXAMPLES / "four-joint-maze.jsonl")
    gz = tmp_path / "maze.jsonl.gz"
    write_all(gz, recs)
    assert gz.read_bytes()[:2] == b"\x1f\x8b"
    rows, viewer = convert(tmp_path, gz, joints=(1, 3))
    assert viewer.proj.axes == (1, 3) and not viewer.proj.is3d
    assert "/cspace/truth" not in rows  # a projection of the truth would mislead
    x = Expect.of(recs)
    assert len(rows["/cspace/known"]) == x.senses
    known = {tuple(p) for s in events(recs, "sense") for p in s["forbidden"]}
    shown = last(rows, "/cspace/known", "Points2D:positions")
    assert len(shown) == len({(p[1], p[3]) for p in known})


def test_six_joints_default_projection(tmp_path: Path) -> None:
    sc = graspcert.load_scenario("six-joint-giga")
    trace = tmp_path / "giga.jsonl"
    res = graspcert.run(sc, trace)
    rows, viewer = convert(tmp_path, trace)
    assert viewer.proj.axes == (0, 1, 2) and viewer.proj.is3d
    assert len(rows["/cspace/robot"]) == res.counts.moves + 1
    assert len(rows["/cspace/known"]) == res.counts.sensor_calls
    assert all(f"/joints/q{j}" in rows for j in range(6))


# ------------------------------------------------------------------ live


def test_live_run_equals_file_conversion(tmp_path: Path) -> None:
    """The observer of a live run and the file conversion give the same recording."""
    sc = graspcert.load_scenario("walled-target")
    live = tmp_path / "live.rrd"
    header = header_record(header_fields(sc))
    rec = new_recording(app_id(header["scenario"]))
    rec.save(live)
    viewer = TraceViewer(rec, header=header)
    graspcert.run(sc, tmp_path / "w.jsonl", observers=[viewer.observe])
    rec.flush()
    rec.disconnect()
    live_rows = read_rrd(live)
    file_rows, _ = convert(tmp_path, tmp_path / "w.jsonl")
    assert set(live_rows) == set(file_rows)
    assert {e: len(r) for e, r in live_rows.items()} == {e: len(r) for e, r in file_rows.items()}
    check_recording(live_rows, Expect.of(read_all(tmp_path / "w.jsonl")), world=True, arm=True)


def test_per_call_memory_shows_the_forgotten_points(tmp_path: Path) -> None:
    sc = graspcert.load_scenario("walled-target").with_options(memory="per-call")
    trace = tmp_path / "pc.jsonl"
    graspcert.run(sc, trace)
    rows, _ = convert(tmp_path, trace)
    assert len(rows["/cspace/forgotten"]) == len(events(read_all(trace), "sense"))


# ------------------------------------------------------------------ other producers, bad input


def test_header_given_up_front(tmp_path: Path) -> None:
    """A live viewer takes the header dict: checked at once, its truth rebuilt once."""
    header = read_all(EXAMPLES / "two-link-detour.jsonl")[0]
    with pytest.raises(ViewError, match="version"):
        TraceViewer(new_recording(), header={**header, "version": 2})
    rec = new_recording()
    rec.save(tmp_path / "x.rrd")
    viewer = TraceViewer(rec, header=header)
    early = viewer._early
    assert early is not None and early[1] is not None
    viewer.observe(header)
    assert viewer.truth is early[1]  # the same object: not rebuilt
    other = TraceViewer(new_recording(), header=header)
    changed = {**header, "scenario": {**header["scenario"], "obstacles": []}}
    other.observe(changed)  # the header drawn is the one observed
    assert other.truth is not None and other.truth.circles() == ()
    rec.disconnect()


def test_truth_is_the_verifiers_world() -> None:
    """The ground truth comes from the verifier's parser and world, not the producer."""
    header = read_all(EXAMPLES / "two-link-detour.jsonl")[0]
    truth, note = rebuild(header)
    assert truth is not None and note == ""
    assert isinstance(truth.world, vw.PlanarArmWorld) and truth.arm is truth.world
    grid = truth.forbidden_grid((0, 1))
    assert grid is not None and grid.shape == (61, 61)
    rows = np.argwhere(np.ones((61, 61), dtype=bool)).astype(np.int64)
    assert np.array_equal(grid.ravel(), truth.world.classify(rows) != vw.FREE)
    poses = truth.arm_joints(np.asarray([[30, 30]]))
    assert poses is not None and poses.shape == (1, 3, 2)
    assert np.allclose(poses[0, 0], (0.0, 0.0))  # the base
    assert np.isclose(float(np.hypot(*poses[0, -1])), 1.8)  # straight arm: 1.0 + 0.8
    bad = {**header, "scenario": {**header["scenario"], "obstacles": [
        {"polygon": [[0, 0], [1, 1], [1, 0], [0, 1]]}]}}  # a bow tie: not simple
    truth, note = rebuild(bad)
    assert truth is None and "does not rebuild" in note and "not simple" in note


def test_unknown_robot_kind_draws_without_truth(tmp_path: Path) -> None:
    recs = read_all(EXAMPLES / "two-link-detour.jsonl")
    recs[0]["scenario"]["robot"] = {"kind": "ur5-on-a-cart"}
    recs[0]["producer"] = {"name": "someone-else", "version": "9"}
    trace = tmp_path / "other.jsonl"
    write_all(trace, recs)
    rows, viewer = convert(tmp_path, trace)
    assert viewer.truth is None and "ur5-on-a-cart" in viewer.truth_note
    check_recording(rows, Expect.of(recs), world=False, arm=False)
    assert not any(e.startswith("/workspace") for e in rows)
    texts = [r["TextLog:text"][0] for r in rows["/events"]]
    assert any("no ground truth" in t for t in texts)


def test_malformed_events_are_logged_not_fatal(tmp_path: Path) -> None:
    recs = read_all(EXAMPLES / "two-link-reach.jsonl")
    recs.insert(3, {"seq": 3, "type": "sense", "at": [1, 2, 3], "forbidden": "nope"})
    recs.insert(4, {"seq": 4, "type": "teleport"})
    trace = tmp_path / "bad.jsonl"
    write_all(trace, recs)
    rows, viewer = convert(tmp_path, trace)
    assert viewer.problems == 2
    warn = [r["TextLog:text"][0] for r in rows["/events"] if r["TextLog:level"] == ["WARN"]]
    assert any("sense event not drawn" in t for t in warn)
    assert any("teleport" in t for t in warn)


def test_viewer_needs_a_header() -> None:
    rec = new_recording()
    with pytest.raises(ViewError):
        TraceViewer(rec, blueprint=False).observe({"seq": 1, "type": "select"})
    with pytest.raises(ViewError):
        TraceViewer(rec, blueprint=False).observe({"type": "header", "scenario": {}})


def test_projection_and_joint_choice() -> None:
    p = Projection((61, 41), (0, 1))
    assert p.full and not p.is3d
    assert p(np.array([[0, 0], [60, 40]])).tolist() == [[0.5, 40.5], [60.5, 0.5]]
    q = Projection((5, 6, 7, 8), (3, 1, 0))
    assert q.is3d and not q.full
    assert q(np.array([[1, 2, 3, 4]])).tolist() == [[4, 2, 1]]
    assert parse_joints("0,1,2", 6) == (0, 1, 2)
    for bad in ("0", "0,0", "0,1,2,3", "a,b", "0,6"):
        with pytest.raises(ViewError):
            parse_joints(bad, 6)
    assert app_id({"name": "two link/detour"}, (0, 2)) == "graspcert-two-link-detour-joints-0-2"


def test_servers_bind_localhost_only() -> None:
    for cmd in (serve_command("rerun", 1, 2), spawn_command("rerun", 3),
                headless_command("rerun", 4, (10, 10))):
        assert cmd[cmd.index("--bind") + 1] == "127.0.0.1"


# ------------------------------------------------------------------ the command line


def test_cli_view_default_saves_without_display(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                                capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.chdir(tmp_path)
    assert main(["view", str(EXAMPLES / "two-link-detour.jsonl")]) == 0
    out = capsys.readouterr().out
    assert (tmp_path / "two-link-detour.rrd").exists() and "rerun two-link-detour.rrd" in out
    check_recording(read_rrd(tmp_path / "two-link-detour.rrd"),
                    Expect.of(read_all(EXAMPLES / "two-link-detour.jsonl")), world=True, arm=True)


def test_cli_view_save_and_joints(tmp_path: Path) -> None:
    rrd = tmp_path / "m.rrd"
    assert main(["view", str(EXAMPLES / "four-joint-maze.jsonl"), "--save", str(rrd),
                 "--joints", "0,2,3"]) == 0
    rows = read_rrd(rrd)
    assert "Points3D:positions" in rows["/cspace/known"][0]


@pytest.mark.parametrize("content", [b"", b"not json\n", b"\x1f\x8b\x08garbage", b"[1,2]\n",
                                     b'{"type":"header","format":"other"}\n'])
def test_cli_view_unreadable_exits_2_with_one_line(tmp_path: Path, content: bytes,
                                                   capsys: pytest.CaptureFixture[str]) -> None:
    bad = tmp_path / "bad.jsonl"
    bad.write_bytes(content)
    assert main(["view", str(bad), "--save", str(tmp_path / "x.rrd")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("graspcert: error: ") and err.count("\n") == 1
    assert not (tmp_path / "x.rrd").exists()


@pytest.mark.parametrize("args", [
    ["view", "/no/such/trace.jsonl"],
    ["view", str(EXAMPLES / "four-joint-maze.jsonl"), "--joints", "0,7"],
    ["view", str(EXAMPLES / "two-link-reach.jsonl"), "--save", "/no/such/folder/x.rrd"],
    ["view", str(EXAMPLES / "two-link-reach.jsonl"), "--spawn"],  # no display, no viewer
    ["run", "two-link-reach", "--view", "two-link-reach"],
    ["view", str(EXAMPLES / "two-link-reach.jsonl"), "--save",
     str(EXAMPLES / "two-link-reach.jsonl")],  # would overwrite the trace
])
def test_cli_view_bad_input(args: list[str], capsys: pytest.CaptureFixture[str]) -> None:
    assert main(args) == 2
    err = capsys.readouterr().err
    assert err.startswith("graspcert: error: ") and err.count("\n") == 1


def test_cli_run_view_streams_to_an_rrd(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    trace, rrd = tmp_path / "t.jsonl", tmp_path / "live.rrd"
    assert main(["run", "two-link-detour", "-o", str(trace), "--view", "save", "--rrd", str(rrd),
                 "--json"]) == 0
    out = capsys.readouterr()
    assert json.loads(out.out)["trace"] == str(trace)  # stdout stays one JSON object
    assert "live.rrd" in out.err
    check_recording(read_rrd(rrd), Expect.of(read_all(trace)), world=True, arm=True)
    # --view alone, without a display: the .rrd goes next to the trace
    assert main(["run", "sealed-start", "-o", str(tmp_path / "s.jsonl.gz"), "--view"]) == 0
    assert (tmp_path / "s.rrd").exists()


def test_cli_demo_writes_the_rrd(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["demo", "--dir", str(tmp_path / "d")]) == 0
    out = capsys.readouterr().out
    rrd = tmp_path / "d" / "two-link-detour.rrd"
    assert rrd.exists() and f"rerun {rrd}" in out
    trace = tmp_path / "d" / "two-link-detour.trace.jsonl"
    check_recording(read_rrd(rrd), Expect.of(read_all(trace)), world=True, arm=True)


# ------------------------------------------------------------------ --verify


@dataclass
class FakeViolation:
    invariant: str
    seq: int | None
    message: str
    point: list[int] | None = None
    context: dict[str, Any] | None = None


@dataclass
class FakeReport:
    accepted: bool
    violations: list[FakeViolation]


def fake_verifier(report: FakeReport | None) -> types.ModuleType:
    mod = types.ModuleType("graspcert.verifier")

    class UnusableTrace(ValueError):
        pass

    def check(path: Any, *, world: bool = True) -> FakeReport:
        if report is None:
            raise UnusableTrace(f"{path}: not a trace")
        return report

    mod.UnusableTrace = UnusableTrace  # type: ignore[attr-defined]
    mod.check = check  # type: ignore[attr-defined]
    return mod


def violation_rows(rows: Rows) -> list[tuple[int, str]]:
    return [(r["event"], r["TextLog:text"][0]) for r in rows.get("/verify/violations", [])]


def test_verify_marks_each_violation(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                     capsys: pytest.CaptureFixture[str]) -> None:
    report = FakeReport(False, [
        FakeViolation("plan", 10, "path point [29,27] is known forbidden", [29, 27], {"index": 1}),
        FakeViolation("claim", None, "the totals disagree"),
    ])
    monkeypatch.setitem(sys.modules, "graspcert.verifier", fake_verifier(report))
    rrd = tmp_path / "v.rrd"
    assert main(["view", str(EXAMPLES / "two-link-detour.jsonl"), "--verify", "--save",
                 str(rrd)]) == 0
    assert "REJECTED, 2 violations (claim, plan)" in capsys.readouterr().out
    rows = read_rrd(rrd)
    texts = violation_rows(rows)
    assert (10, texts[0][1]) == texts[0] and "plan" in texts[0][1] and "[29,27]" in texts[0][1]
    last = read_all(EXAMPLES / "two-link-detour.jsonl")[-1]["seq"]
    assert texts[1][0] == last and "claim" in texts[1][1]  # no seq: marked at the end
    marker = rows["/cspace/violations"]
    assert marker[0]["event"] == 10 and marker[0]["Points2D:labels"] == ["plan"]
    assert marker[0]["Points2D:colors"][0] == int.from_bytes(bytes(S.VIOLATION), "big")
    assert "/workspace/violations" in rows
    assert "REJECTED" in rows["/verify/summary"][0]["TextLog:text"][0]


def test_verify_unusable_trace_exits_2(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                       capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.setitem(sys.modules, "graspcert.verifier", fake_verifier(None))
    assert main(["view", str(EXAMPLES / "two-link-detour.jsonl"), "--verify", "--save",
                 str(tmp_path / "v.rrd")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("graspcert: error: --verify: ") and err.count("\n") == 1


def corrupt_plan(src: Path, dst: Path) -> tuple[int, list[int]]:
    """Route the second plan through a point the robot has just sensed forbidden."""
    recs = read_all(src)
    plans = events(recs, "plan")
    first, second = plans[0], plans[1]
    blocked = events(recs, "blocked")[0]
    assert blocked["next"] in first["path"]
    i = first["path"].index(blocked["at"])
    second["path"] = first["path"][i:]  # goes straight through blocked["next"]
    write_all(dst, recs)
    return second["seq"], blocked["next"]


def test_verify_real_verifier_marks_the_plan_violation(tmp_path: Path,
                                                       capsys: pytest.CaptureFixture[str]) -> None:
    bad = tmp_path / "corrupt.jsonl"
    seq, point = corrupt_plan(EXAMPLES / "two-link-detour.jsonl", bad)
    rrd = tmp_path / "v.rrd"
    assert main(["view", str(bad), "--verify", "--save", str(rrd)]) == 0
    assert "REJECTED" in capsys.readouterr().out
    rows = read_rrd(rrd)
    plan_rows = [(s, t) for s, t in violation_rows(rows) if "VIOLATION plan" in t]
    assert plan_rows and plan_rows[0][0] == seq
    markers = [r for r in rows["/cspace/violations"] if "plan" in r["Points2D:labels"]]
    assert markers and markers[0]["event"] == seq
    # and the good trace is accepted, with no marker
    good = tmp_path / "good.rrd"
    assert main(["view", str(EXAMPLES / "two-link-detour.jsonl"), "--verify", "--save",
                 str(good)]) == 0
    rows = read_rrd(good)
    assert "/cspace/violations" not in rows and "ACCEPTED" in rows["/verify/summary"][0][
        "TextLog:text"][0]
    _ = point


def test_gzip_helper_roundtrip(tmp_path: Path) -> None:
    """write_all/read_trace keep gzip traces readable by the viewer (used above)."""
    p = tmp_path / "x.jsonl.gz"
    write_all(p, read_all(EXAMPLES / "two-link-reach.jsonl"))
    with gzip.open(p, "rt") as f:
        assert json.loads(f.readline())["type"] == "header"


def test_truncated_trace_still_draws(tmp_path: Path) -> None:
    """A run that stopped early (no end record) is drawn as far as it went."""
    recs = read_all(EXAMPLES / "two-link-detour.jsonl")[:20]
    trace = tmp_path / "cut.jsonl"
    write_all(trace, recs)
    rows, viewer = convert(tmp_path, trace)
    assert not viewer.ended and viewer.problems == 0
    assert len(rows["/cspace/known"]) == len(events(recs, "sense"))
    assert max(r["event"] for r in rows["/events"]) == recs[-1]["seq"]


def test_header_that_does_not_rebuild_draws_without_truth(tmp_path: Path) -> None:
    recs = read_all(EXAMPLES / "sealed-start.jsonl")
    recs[0]["scenario"]["obstacles"] = [{"box": "garbage"}]
    del recs[0]["scenario"]["sensor"]
    recs[0]["producer"] = "not an object"
    trace = tmp_path / "odd.jsonl"
    write_all(trace, recs)
    rows, viewer = convert(tmp_path, trace)
    assert viewer.truth is None and "does not rebuild" in viewer.truth_note
    assert viewer.half_sizes.tolist() == [1.5, 1.5]  # from the stencil's extent (1) + 1/2
    check_recording(rows, Expect.of(recs), world=False, arm=False)


# ------------------------------------------------------------------ damaged traces (review)

DETOUR = EXAMPLES / "two-link-detour.jsonl"


def warn_texts(rows: Rows) -> list[tuple[int, str]]:
    return [(r["event"], r["TextLog:text"][0]) for r in rows["/events"]
            if r["TextLog:level"] == ["WARN"]]


def with_lines(dst: Path, lines: dict[int, str], src: Path = DETOUR) -> Path:
    """The lines of ``src`` with some replaced (index -> raw text, without newline)."""
    text = src.read_text().splitlines()
    for i, raw in lines.items():
        text[i] = raw
    dst.write_text("\n".join(text) + "\n")
    return dst


BIG = [
    ("moves", "points", [[2**63, 0]]),
    ("moves", "points", [[-(2**63) - 1, 0]]),
    ("moves", "points", [[2**64 + 5, 1]]),
    ("sense", "at", [2**63, 1]),
    ("sense", "forbidden", [[1, 2**70]]),
    ("plan", "path", [[0, 2**63]]),
    ("plan", "from", [True, 1]),
    ("blocked", "next", [1.5, 2]),
    ("blocked", "at", ["3", 2]),
    ("select", "n_bt", 2**64),
    ("select", "n_bt", float("inf")),
    ("procedure1", "n_bt", -1),
    ("end", "grasp", [2**63, 0]),
    ("end", "claim", {"a": 1}),
]


@pytest.mark.parametrize(("kind", "key", "value"), BIG,
                         ids=[f"{k}.{f}={v!r:.20}" for k, f, v in BIG])
def test_event_value_beyond_int64_or_of_the_wrong_type_is_skipped(
        tmp_path: Path, kind: str, key: str, value: Any,
        capsys: pytest.CaptureFixture[str]) -> None:
    """Review item 1: such events crashed `view` (OverflowError); now a WARN line each."""
    recs = read_all(DETOUR)
    target = events(recs, kind)[0]
    target[key] = value
    trace = tmp_path / "big.jsonl"
    trace.write_text("".join(json.dumps(r) + "\n" for r in recs))  # allows inf
    rrd = tmp_path / "big.rrd"
    assert main(["view", str(trace), "--save", str(rrd)]) == 0
    err = capsys.readouterr().err
    assert "Traceback" not in err
    assert f"{kind} event not drawn (seq {target['seq']})" in err
    warns = warn_texts(read_rrd(rrd))
    assert any(s == target["seq"] and f"{kind} event not drawn" in t for s, t in warns)


def test_a_number_too_long_to_read_is_an_unreadable_line(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """A 5000-digit number (beyond Python's int-string limit) in `end`: line skipped."""
    lines = DETOUR.read_text().splitlines()
    trace = with_lines(tmp_path / "long.jsonl",
                       {len(lines) - 1: lines[-1].replace('"moves":', '"moves":' + "9" * 5000
                                                           + ',"x":')})
    rrd = tmp_path / "long.rrd"
    assert main(["view", str(trace), "--save", str(rrd)]) == 0
    out = capsys.readouterr()
    assert f"line {len(lines)}: not valid JSON (a number too long to read): skipped" in out.err
    assert "1 unreadable line skipped" in out.out and "no end record" in out.out


JSON = st.recursive(
    st.none() | st.booleans() | st.floats(allow_nan=True, allow_infinity=True)
    | st.integers() | st.integers(min_value=2**62, max_value=2**66)
    | st.integers(min_value=-(2**66), max_value=-(2**62)) | st.text(max_size=8),
    lambda inner: st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=6), inner,
                                                                 max_size=4),
    max_leaves=12,
)
FIELDS = ["seq", "type", "target", "index", "n_bt", "call", "from", "at", "forbidden",
          "removed", "to", "result", "path", "certificate", "points", "next", "claim",
          "grasp", "totals"]


@settings(max_examples=150, deadline=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(data=st.data())
def test_fuzz_any_json_value_in_any_event_field(data: st.DataObject) -> None:
    """The viewer survives any JSON value in any field of any event: it draws or warns."""
    recs = read_all(EXAMPLES / "two-link-reach.jsonl")
    for _ in range(data.draw(st.integers(1, 3))):
        i = data.draw(st.integers(1, len(recs) - 1))
        key = data.draw(st.sampled_from(sorted(recs[i]) + FIELDS))
        recs[i] = {**recs[i], key: data.draw(JSON)}
    if data.draw(st.booleans()):
        recs.insert(data.draw(st.integers(1, len(recs))), data.draw(
            st.dictionaries(st.sampled_from(FIELDS), JSON, max_size=5)))
    rec = new_recording()
    rec.memory_recording()
    viewer = TraceViewer(rec, blueprint=False)
    viewer.feed(recs)  # never raises
    viewer.finish()
    odd: Any = FakeViolation("x", None, "m")
    odd.seq, odd.point = data.draw(JSON), data.draw(JSON)
    viewer.mark_report(FakeReport(False, [odd]))


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(key=st.sampled_from(["q0", "targets", "stencil", "version", "scenario", "producer"]),
       sub=st.sampled_from([None, "space", "sensor", "name", "options", "robot", "points"]),
       value=JSON)
def test_fuzz_header_draws_or_is_a_view_error(key: str, sub: str | None, value: Any) -> None:
    header = read_all(EXAMPLES / "two-link-reach.jsonl")[0]
    if sub is None or key != "scenario":
        header[key] = value
    elif sub == "points":
        header["scenario"]["space"]["points"] = value
    else:
        header["scenario"][sub] = value
    rec = new_recording()
    rec.memory_recording()
    try:
        check_header(header)
    except ViewError:
        with pytest.raises(ViewError):
            TraceViewer(rec, blueprint=False).observe(header)
        return
    TraceViewer(rec).observe(header)


def test_second_header_is_skipped_not_fatal(tmp_path: Path) -> None:
    recs = read_all(DETOUR)
    recs.insert(5, dict(recs[0]))
    trace = tmp_path / "two-headers.jsonl"
    write_all(trace, recs)
    rows, viewer = convert(tmp_path, trace)
    assert viewer.problems == 1 and viewer.ended
    assert any("a second header record" in t for _, t in warn_texts(rows))


def test_unreadable_line_mid_trace_is_skipped(tmp_path: Path,
                                              capsys: pytest.CaptureFixture[str]) -> None:
    """Review item 3: a deeply nested line (RecursionError) no longer refuses the trace."""
    trace = with_lines(tmp_path / "deep.jsonl", {5: "[" * 100_000 + "]" * 100_000, 9: "{oops"})
    rrd = tmp_path / "deep.rrd"
    assert main(["view", str(trace), "--save", str(rrd)]) == 0
    out = capsys.readouterr()
    assert "line 6: not valid JSON (nested too deeply): skipped" in out.err
    assert "line 10: not valid JSON: skipped" in out.err
    assert "Traceback" not in out.err and "2 unreadable lines skipped" in out.out
    rows = read_rrd(rrd)
    warns = warn_texts(rows)
    assert (4, "line 6: not valid JSON (nested too deeply): skipped") in warns
    assert max(r["event"] for r in rows["/events"]) == read_all(DETOUR)[-1]["seq"]  # to the end


def test_non_utf8_line_mid_trace_is_skipped(tmp_path: Path) -> None:
    raw = DETOUR.read_bytes().split(b"\n")
    raw[3] = b'{"seq":3,"type":"sense","at":"\xff\xfe"}'
    trace = tmp_path / "bin.jsonl"
    trace.write_bytes(b"\n".join(raw))
    items = list(scan_trace(trace))
    assert BadLine(4, "unreadable (binary or not UTF-8)") in items
    assert sum(not isinstance(i, BadLine) for i in items) == len(read_all(DETOUR)) - 1


def gz_bytes(records: list[dict[str, Any]], tmp_path: Path) -> bytes:
    p = tmp_path / "whole.jsonl.gz"
    write_all(p, records)
    return p.read_bytes()


def test_truncated_gzip_ends_the_recording_with_a_warning(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    recs = read_all(DETOUR)
    data = gz_bytes(recs, tmp_path)
    cut = tmp_path / "cut.jsonl.gz"
    cut.write_bytes(data[: len(data) - 40])  # the trailer and the last records' bytes
    items = list(scan_trace(cut))
    assert isinstance(items[-1], BadLine) and items[-1].fatal
    assert "truncated" in items[-1].reason
    rrd = tmp_path / "cut.rrd"
    assert main(["view", str(cut), "--save", str(rrd)]) == 0
    out = capsys.readouterr()
    assert "the trace is truncated there" in out.err and "truncated" in out.out
    warns = warn_texts(read_rrd(rrd))
    assert any("the trace is truncated there" in t for _, t in warns)


def test_gzip_with_a_bad_checksum_gives_every_record_before_it(tmp_path: Path) -> None:
    """As an interrupted writer left it: all data there, the CRC wrong."""
    recs = read_all(DETOUR)
    data = bytearray(gz_bytes(recs, tmp_path))
    data[-8] ^= 0xFF  # the CRC32 of the trailer
    bad = tmp_path / "crc.jsonl.gz"
    bad.write_bytes(bytes(data))
    items = list(scan_trace(bad))
    assert items[:-1] == recs
    assert isinstance(items[-1], BadLine) and items[-1].fatal and "checksum" in items[-1].reason
    # and a gzip file of two members (appended) reads as one trace
    two = tmp_path / "two.jsonl.gz"
    half = len(recs) // 2
    two.write_bytes(gz_bytes(recs[:half], tmp_path) + gz_bytes(recs[half:], tmp_path))
    assert list(scan_trace(two)) == recs


def test_unfinished_last_line_is_a_truncation(tmp_path: Path) -> None:
    text = DETOUR.read_text()
    cut = tmp_path / "cut.jsonl"
    cut.write_text(text[: len(text) - 30])
    items = list(scan_trace(cut))
    assert isinstance(items[-1], BadLine) and items[-1].fatal
    _, viewer = convert(tmp_path, cut)
    assert viewer.truncated and not viewer.ended


def test_trace_without_end_says_so(tmp_path: Path) -> None:
    recs = read_all(DETOUR)[:20]
    trace = tmp_path / "cut.jsonl"
    write_all(trace, recs)
    rows, viewer = convert(tmp_path, trace)
    assert viewer.problems == 0
    assert (19, "the trace stops after event 19 without an end record: the run did not "
            "finish (a truncated trace proves nothing)") in warn_texts(rows)


def _view_bad_header(tmp_path: Path, capsys: pytest.CaptureFixture[str], key: str,
                     value: object) -> tuple[Path, str]:
    """``view --save`` of the detour trace with one header field changed: it must exit 2
    and leave an existing .rrd alone (refused before the recording is opened)."""
    recs = read_all(DETOUR)
    recs[0][key] = value
    trace = tmp_path / f"{key}.jsonl"
    write_all(trace, recs)
    rrd = tmp_path / f"{key}.rrd"
    rrd.write_bytes(b"keep")
    assert main(["view", str(trace), "--save", str(rrd)]) == 2
    assert rrd.read_bytes() == b"keep"
    return trace, capsys.readouterr().err


def test_version_2_header_names_the_version(tmp_path: Path,
                                            capsys: pytest.CaptureFixture[str]) -> None:
    trace, err = _view_bad_header(tmp_path, capsys, "version", 2)
    assert err == (f"graspcert: error: {trace}: line 1: trace format version 2 is not one "
                   "this viewer reads (version 1)\n")


def test_header_that_cannot_be_drawn_leaves_the_rrd(tmp_path: Path,
                                                    capsys: pytest.CaptureFixture[str]) -> None:
    _, err = _view_bad_header(tmp_path, capsys, "q0", [2**64, 0])
    assert err.count("\n") == 1 and "line 1: the header cannot be drawn: q0" in err


def test_default_rrd_path_that_is_a_folder(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                           capsys: pytest.CaptureFixture[str]) -> None:
    """Review item 2: the default .rrd names went to Rerun unchecked (RuntimeError)."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "detour.jsonl").write_bytes(DETOUR.read_bytes())
    (tmp_path / "detour.rrd").mkdir()
    assert main(["view", "detour.jsonl"]) == 2
    err = capsys.readouterr().err
    assert err == ("graspcert: error: detour.rrd (the default recording; give another with "
                   "--save FILE.rrd): is a directory\n")
    (tmp_path / "two-link-reach.trace.rrd").mkdir()
    assert main(["run", "two-link-reach", "--view"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "two-link-reach.trace.rrd (the default recording" in err
    assert not (tmp_path / "two-link-reach.trace.jsonl").exists()  # refused before the run
    (tmp_path / "graspcert-demo" / "two-link-detour.rrd").mkdir(parents=True)
    assert main(["demo"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "is a directory" in err
    assert not (tmp_path / "graspcert-demo" / "two-link-detour.trace.jsonl").exists()


def test_rerun_save_failure_is_one_line(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                        capsys: pytest.CaptureFixture[str]) -> None:
    import rerun as rr

    def fail(path: str) -> None:
        raise RuntimeError("Failed to create file: Permission denied (os error 13)")

    monkeypatch.setattr(rr, "FileSink", fail)
    rrd = tmp_path / "x.rrd"
    assert main(["view", str(DETOUR), "--save", str(rrd)]) == 2
    assert capsys.readouterr().err == (f"graspcert: error: {rrd}: cannot write the recording "
                                       "(Failed to create file: Permission denied (os error "
                                       "13))\n")


def test_verify_unusable_message_names_the_trace(tmp_path: Path,
                                                 monkeypatch: pytest.MonkeyPatch,
                                                 capsys: pytest.CaptureFixture[str]) -> None:
    mod = fake_verifier(None)

    def check(path: Any, *, world: bool = True) -> FakeReport:
        raise mod.UnusableTrace("line 1: NaN is not a JSON number")

    mod.check = check  # type: ignore[attr-defined]
    monkeypatch.setitem(sys.modules, "graspcert.verifier", mod)
    assert main(["view", str(DETOUR), "--verify", "--save", str(tmp_path / "v.rrd")]) == 2
    assert capsys.readouterr().err == (f"graspcert: error: --verify: {DETOUR}: line 1: NaN is "
                                       "not a JSON number\n")


def test_app_id_has_only_what_rerun_keeps() -> None:
    """Rerun 0.41 renames (and warns about) an application id with a '.' in it."""
    assert app_id({"name": "../../x/y.z é"}) == "graspcert-------x-y-z--"
