"""Regression tests for the review's findings A-F: each forged trace is built here from
traces/examples/*.jsonl (the logic of the reviewer's scripts) and must be rejected, or
answered quickly and cleanly.
"""

from __future__ import annotations

import copy
import json
import os
import subprocess
import sys
import warnings
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from graspcert import verifier
from graspcert.reference.scenario import subsample as reference_subsample
from graspcert.verifier import world as gt
from graspcert.verifier.header import subsample
from graspcert.verifier.lattice import Ball, Lattice
from graspcert.verifier.records import WorldSpec
from tests.support.traces import Record, invariants, produce, verify

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = ROOT / "traces" / "examples"


def load(name: str) -> list[Record]:
    with open(EXAMPLES / f"{name}.jsonl", encoding="utf-8") as f:
        return [json.loads(line) for line in f if line.strip()]


def checks(report: verifier.Report) -> set[tuple[str, str | None]]:
    return {(v.invariant, v.check) for v in report.violations}


def numbered(hdr: Record, events: list[Record]) -> list[Record]:
    for i, e in enumerate(events, 1):
        e["seq"] = i
    return [hdr, *events]


def run_cli(path: Path, *args: str) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    return subprocess.run([sys.executable, "-m", "graspcert.verifier", *args, str(path)],
                          capture_output=True, text=True, cwd=ROOT, env=env, timeout=20)


# ------------------------------------------------------------------ A: static world, visited


def sealed_in(memory: str = "persistent") -> list[Record]:
    """two-link-reach: the robot walks 6 moves, then a sense reports a point it walked
    through forbidden, sealing it in; every target is then 'proved' unreachable."""
    recs = load("two-link-reach")
    hdr = recs[0]
    hdr["scenario"]["options"]["memory"] = memory
    targets = [tuple(t) for t in hdr["targets"]]
    path = recs[5]["path"]
    ev = copy.deepcopy(recs[1:6])  # select, algorithm1, sense, procedure1, plan
    ev.append({"type": "moves", "points": path[1:7]})  # (30,31) .. (30,36)
    ev.append({"type": "blocked", "at": [30, 36], "next": [30, 37]})
    q = [[29, 36], [30, 35], [30, 37], [31, 36]]  # (30,35) was just walked through
    cert = {"contains": "start", "points": [[30, 36]]}
    ev += [{"type": "sense", "at": [30, 36], "forbidden": q},
           {"type": "procedure1", "removed": [], "n_bt": 3},
           {"type": "plan", "from": [30, 36], "to": list(targets[0]), "result": "unreachable",
            "certificate": cert, "expanded": 1},
           {"type": "procedure2", "removed": list(targets[0]), "n_bt": 2}]
    call = 1
    for i, t in enumerate(targets[1:], start=1):
        call += 1
        ev += [{"type": "select", "target": list(t), "index": 0, "n_bt": 3 - i},
               {"type": "algorithm1", "call": call, "from": [30, 36], "target": list(t)},
               {"type": "sense", "at": [30, 36], "forbidden": q},
               {"type": "procedure1", "removed": [], "n_bt": 3 - i},
               {"type": "plan", "from": [30, 36], "to": list(t), "result": "unreachable",
                "certificate": cert, "expanded": 1},
               {"type": "procedure2", "removed": list(t), "n_bt": 2 - i}]
    ev.append({"type": "end", "claim": "cannot-grasp", "grasp": None,
               "totals": {"moves": 6, "path_changes": 1, "sensor_calls": 4, "plans": 4,
                          "algorithm1_calls": 3, "known_forbidden": 4, "targets_left": 0}})
    return numbered(hdr, ev)


@pytest.mark.parametrize("memory", ["persistent", "per-call"])
def test_a_visited_point_reported_forbidden(memory: str) -> None:
    recs = sealed_in(memory)
    for world in (True, False):
        report = verify(recs, world=world)
        assert not report.accepted
        hits = [v for v in report.violations if (v.invariant, v.check) == ("static-world",
                                                                            "visited")]
        assert hits and hits[0].seq == 8 and hits[0].point == [30, 35]
        # every later sense reports it again: the set of visited points is never reset
        assert len(hits) == 3
    real = copy.deepcopy(recs)
    real[0]["scenario"]["robot"] = {"kind": "real-robot"}
    report = verify(real)
    assert not report.accepted and ("static-world", "visited") in checks(report)


def test_a_q0_reported_forbidden_later() -> None:
    recs = load("two-link-reach")
    hdr = recs[0]
    path = recs[5]["path"]
    q0 = hdr["q0"]
    ev = copy.deepcopy(recs[1:6])
    ev.append({"type": "moves", "points": [path[1]]})
    ev.append({"type": "blocked", "at": path[1], "next": path[2]})
    ev.append({"type": "sense", "at": path[1], "forbidden": sorted([q0, path[2]])})
    report = verify(numbered(hdr, ev), world=False)
    hits = [v for v in report.violations if (v.invariant, v.check) == ("static-world", "visited")]
    assert hits and hits[0].point == q0


def test_a_forbidden_point_never_entered() -> None:
    """The converse: a point reported forbidden may never be entered later (follow)."""
    recs = load("two-link-detour")
    i = next(k for k, r in enumerate(recs) if r.get("type") == "sense" and r["forbidden"])
    bad = recs[i]["forbidden"][0]
    j = next(k for k in range(i, len(recs)) if recs[k].get("type") == "moves")
    forged = copy.deepcopy(recs)
    forged[j]["points"] = [bad, *forged[j]["points"]]
    report = verify(forged, world=False)
    assert ("follow", "enters-known") in checks(report)


# ------------------------------------------------------------------ B: header.targets


def sealed_start_with(tspec: dict[str, Any]) -> list[Record]:
    recs = load("sealed-start")
    recs[0]["scenario"]["targets"] = tspec
    return recs


@pytest.mark.parametrize("tspec", [
    {"configurations": [[1.5, 1.6]], "max_targets": 1},  # B_T is not that subsample
    {},  # neither configurations nor object
    {"configurations": [[1.5, 1.6]], "max_targets": "lots"},
    {"configurations": [[1.5, 1.6]], "max_targets": True},
    {"configurations": [[1.5, 1.6]], "max_targets": 0},
    {"configurations": [[1.5, 1.6]], "object": [0.0, 0.0]},
    {"configurations": [[1.5, 1.6]], "weights": [1]},
    {"configurations": [[1.5, 1.6]]},  # the control: no max_targets
], ids=["max_targets", "empty", "str", "bool", "zero", "both", "unknown", "control"])
def test_b_header_targets_tied_to_scenario(tspec: dict[str, Any]) -> None:
    report = verify(sealed_start_with(tspec))
    assert not report.accepted
    assert ("format", "header-targets") in checks(report)


def test_b_max_targets_subsample() -> None:
    recs = load("sealed-start")
    configs = recs[0]["scenario"]["targets"]["configurations"]
    n = len(configs)
    for m in (n, n + 5):  # N <= m: the whole list
        report = verify(sealed_start_with({"configurations": configs, "max_targets": m}))
        assert report.accepted, [v.message for v in report.violations]
    if n >= 2:  # m < N: header.targets (the whole list) is not the subsample
        report = verify(sealed_start_with({"configurations": configs, "max_targets": n - 1}))
        assert ("format", "header-targets") in checks(report)
    for total in range(0, 30):
        pts = [(i, 0) for i in range(total)]
        for m in range(1, 12):
            assert subsample(pts, m) == reference_subsample(pts, m)


def test_b_object_targets_at_most_max_targets() -> None:
    recs = load("three-link-clutter")
    tspec = recs[0]["scenario"]["targets"]
    assert "object" in tspec and tspec["max_targets"] == len(recs[0]["targets"])
    assert verify(recs).accepted
    tspec["max_targets"] = len(recs[0]["targets"]) - 1
    report = verify(recs)
    assert not report.accepted and ("format", "header-targets") in checks(report)
    # an object's grasps are defined for a planar arm only
    cs = sealed_start_with({"object": [0.0, 0.0], "tolerance": 0.1})
    report = verify(cs)
    assert not report.accepted and ("format", "header-targets") in checks(report)


# ------------------------------------------------------------------ C: huge ball, no hang


def test_c_huge_ball_answers_quickly(tmp_path: Path) -> None:
    recs = load("sealed-start")
    hdr = recs[0]
    big = 2**31
    hdr["scenario"]["space"] = {"lower": [0.0, 0.0], "upper": [float(big - 1)] * 2,
                                "points": [big, big], "adjacency": "axis"}
    hdr["scenario"]["sensor"]["radius"] = 1e12
    hdr["scenario"]["obstacles"] = []
    hdr["scenario"]["start"]["q"] = [15.0, 15.0]
    hdr["scenario"]["targets"] = {"configurations": [[35.0, 35.0]]}
    hdr["stencil"] = [[-1, 0], [0, -1], [0, 0], [0, 1], [1, 0]]
    hdr["targets"] = [[35, 35]]
    path = tmp_path / "c.jsonl"
    path.write_text(json.dumps(hdr) + "\n" + json.dumps(
        {"seq": 1, "type": "select", "target": [35, 35], "index": 0, "n_bt": 1}) + "\n")
    res = run_cli(path)
    assert res.returncode in (1, 2) and "Traceback" not in res.stderr
    assert "header.stencil: not the whole ball" in res.stderr
    # and the ball itself answers within its limit
    lat = Lattice((0.0, 0.0), (float(big - 1),) * 2, (big, big), "axis")
    ball = Ball.of(lat, 1e12)
    assert ball.count(5) is None
    assert ball.first_missing({(0, 0)}, 6) is not None


# ------------------------------------------------------------------ D: a step that underflows


def test_d_zero_float_step_does_not_crash() -> None:
    recs = load("sealed-start")
    hdr = recs[0]
    sc = hdr["scenario"]
    sc["space"] = {"lower": [0.0], "upper": [5e-324], "points": [4], "adjacency": "axis"}
    sc["sensor"]["radius"] = 5e-324
    sc["obstacles"] = []
    sc["start"]["q"] = [0.0]
    sc["targets"] = {"configurations": [[5e-324]]}
    hdr["stencil"] = [[-3], [-2], [-1], [0], [1], [2], [3]]
    hdr["q0"] = [0]
    hdr["targets"] = [[3]]
    report = verify([hdr, {"seq": 1, "type": "select", "target": [3], "index": 0, "n_bt": 1}])
    # the exact snap finds q0 and the target; only the missing end record is wrong
    assert checks(report) == {("format", "truncated")}


def test_d_tiny_steps_sensor_ball_exact() -> None:
    """Steps of 1e-170: squares underflow in float64, so ball membership must be exact.

    (2,1) is outside Y((0,0)) (5 > 4 steps squared); a float test that underflows to 0
    would call it inside and report a false 'stays-allowed'.
    """
    recs = load("sealed-start")
    hdr = recs[0]
    sc = hdr["scenario"]
    sc["space"] = {"lower": [0.0, 0.0], "upper": [5e-170, 5e-170], "points": [6, 6],
                   "adjacency": "axis"}
    sc["sensor"]["radius"] = 2e-170
    sc["obstacles"] = []
    sc["start"]["q"] = [0.0, 0.0]
    sc["targets"] = {"configurations": [[5e-170, 5e-170]]}
    hdr["stencil"] = sorted([dx, dy] for dx in range(-2, 3) for dy in range(-2, 3)
                            if dx * dx + dy * dy <= 4)
    hdr["q0"] = [0, 0]
    hdr["targets"] = [[5, 5]]
    first = [[0, 0], [0, 1], [1, 1], [2, 1], [3, 1], [4, 1], [5, 1], [5, 2], [5, 3], [5, 4],
             [5, 5]]
    second = [[1, 1], [1, 2], [2, 2], [3, 2], [4, 2], [5, 2], [5, 3], [5, 4], [5, 5]]
    ev = [{"type": "select", "target": [5, 5], "index": 0, "n_bt": 1},
          {"type": "algorithm1", "call": 1, "from": [0, 0], "target": [5, 5]},
          {"type": "sense", "at": [0, 0], "forbidden": []},
          {"type": "procedure1", "removed": [], "n_bt": 1},
          {"type": "plan", "from": [0, 0], "to": [5, 5], "result": "path", "path": first},
          {"type": "moves", "points": first[1:3]},
          {"type": "blocked", "at": [1, 1], "next": [2, 1]},
          {"type": "sense", "at": [1, 1], "forbidden": [[2, 1]]},
          {"type": "procedure1", "removed": [], "n_bt": 1},
          {"type": "plan", "from": [1, 1], "to": [5, 5], "result": "path", "path": second},
          {"type": "moves", "points": second[1:]},
          {"type": "end", "claim": "grasped", "grasp": [5, 5],
           "totals": {"moves": 10, "path_changes": 1, "sensor_calls": 2, "plans": 2,
                      "algorithm1_calls": 1, "known_forbidden": 1, "targets_left": 1}}]
    report = verify(numbered(hdr, ev), world=False)
    assert report.accepted, [v.message for v in report.violations]
    # and a point truly inside the earlier ball is still caught
    ev[7]["forbidden"] = [[1, 0], [2, 1]]
    report = verify(numbered(hdr, ev), world=False)
    assert ("static-world", "stays-allowed") in checks(report)


# ------------------------------------------------------------------ E: full adjacency, many joints


def full_adjacency(n: int) -> list[Record]:
    recs = load("sealed-start")
    hdr = recs[0]
    sc = hdr["scenario"]
    sc["space"] = {"lower": [0.0] * n, "upper": [1.0] * n, "points": [2] * n,
                   "adjacency": "full"}
    sc["sensor"]["radius"] = 1.0
    sc["obstacles"] = []
    sc["start"]["q"] = [0.0] * n
    sc["targets"] = {"configurations": [[1.0] * n]}
    z, o = [0] * n, [1] * n
    hdr["stencil"] = [z]  # wrong
    hdr["q0"] = z
    hdr["targets"] = [o]
    ev = [{"type": "select", "target": o, "index": 0, "n_bt": 1},
          {"type": "algorithm1", "call": 1, "from": z, "target": o},
          {"type": "sense", "at": z, "forbidden": []},
          {"type": "procedure1", "removed": [], "n_bt": 1},
          {"type": "plan", "from": z, "to": o, "result": "unreachable",
           "certificate": {"contains": "start", "points": [z]}, "expanded": 0}]
    return numbered(hdr, ev)


def test_e_full_adjacency_many_joints(tmp_path: Path) -> None:
    path = tmp_path / "e.jsonl"
    path.write_text("".join(json.dumps(r) + "\n" for r in full_adjacency(18)))
    res = run_cli(path)
    assert res.returncode == 1 and "Traceback" not in res.stderr
    report = verify(full_adjacency(18))
    assert ("format", "header-adjacency") in checks(report)
    assert any("semantic checks stopped at the header" in n for n in report.notes)
    # no semantic check ran on the events: only the header and the missing end
    assert all(v.seq is None for v in report.violations)
    # 11 joints (177,146 moves) is within the limit; its bad stencil still ends the checks
    report = verify(full_adjacency(11))
    assert ("format", "header-adjacency") not in checks(report)
    assert ("sensor", "stencil") in checks(report)
    assert all(v.seq is None for v in report.violations)


# ------------------------------------------------------------------ F: non-finite geometry


def test_f_overflowing_planar_arm() -> None:
    recs = load("two-link-reach")
    hdr = recs[0]
    sc = hdr["scenario"]
    sc["space"] = {"lower": [0.0, 0.0], "upper": [1.0, 1.0], "points": [2, 2],
                   "adjacency": "axis"}
    sc["robot"] = {"kind": "planar-arm", "links": [1e308, 1e308], "base": [0.0, 0.0],
                   "self_collision": True}
    sc["obstacles"] = [{"circle": {"center": [1.5e308, 0.0], "radius": 1e306}}]
    sc["sensor"]["radius"] = 1.0
    sc["start"]["q"] = [0.0, 0.0]
    sc["targets"] = {"configurations": [[0.0, 0.0]]}
    hdr["stencil"] = [[-1, 0], [0, -1], [0, 0], [0, 1], [1, 0]]
    hdr["q0"] = [0, 0]
    hdr["targets"] = [[0, 0]]
    ev = [{"type": "select", "target": [0, 0], "index": 0, "n_bt": 1},
          {"type": "algorithm1", "call": 1, "from": [0, 0], "target": [0, 0]},
          {"type": "sense", "at": [0, 0], "forbidden": []},
          {"type": "procedure1", "removed": [], "n_bt": 1},
          {"type": "plan", "from": [0, 0], "to": [0, 0], "result": "path", "path": [[0, 0]],
           "expanded": 0},
          {"type": "end", "claim": "grasped", "grasp": [0, 0],
           "totals": {"moves": 0, "path_changes": 0, "sensor_calls": 1, "plans": 1,
                      "algorithm1_calls": 1, "known_forbidden": 0, "targets_left": 1}}]
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no numpy RuntimeWarning either
        report = verify(numbered(hdr, ev))
    assert not report.accepted
    assert ("format", "header") in checks(report)
    assert any("links[0]" in v.message for v in report.violations)
    assert "ground truth skipped: the header's world is malformed" in report.notes


def test_f_non_finite_geometry_is_decided_exactly(monkeypatch: pytest.MonkeyPatch) -> None:
    """Float geometry overflows here (the arm reaches 2e308); the exact path decides it:
    the straight arm runs through the circle's centre.  Without the exact path (cap
    below the first precision) the answer is UNSURE, never FREE."""
    lat = Lattice((0.0, 0.0), (1.0, 1.0), (2, 2), "axis")
    spec = WorldSpec("planar-arm", circles=(((1.5e308, 0.0), 1e306),), links=(1e308, 1e308))
    off = WorldSpec("planar-arm", circles=(((1.5e308, 2e306), 1e306),), links=(1e308, 1e308))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert gt.build(spec, lat).classify(np.array([[0, 0]])).tolist() == [gt.FORBIDDEN]
        assert gt.build(off, lat).classify(np.array([[0, 0]])).tolist() == [gt.FREE]
        monkeypatch.setattr(gt, "PRECISION_CAP", 0)
        w = gt.build(spec, lat)
        assert w.classify(np.array([[0, 0]], dtype=np.int64)).tolist() == [gt.UNSURE]
        assert isinstance(w, gt.PlanarArmWorld) and w.undecided == [(0, 0)]


# ------------------------------------------------------------------ header objects strict


@pytest.mark.parametrize("where", ["producer", "scenario"])
def test_unknown_header_keys_rejected(where: str) -> None:
    recs = load("two-link-reach")
    recs[0][where]["colour"] = "blue"
    report = verify(recs)
    assert not report.accepted and ("format", "header") in checks(report)
    assert invariants(report) == {"format"}


# ------------------------------------------- G: the second review (false "cannot grasp")

NEAR_TOUCH = """
name = "near-touch"
[space]
lower = [-1.0, -3.0]
upper = [1.0, 3.0]
points = [21, 61]
[robot]
kind = "planar-arm"
links = [1.0, 0.5]
[[obstacles]]
circle = { center = [1.2000000005, 0.0], radius = 0.2 }
%s
[sensor]
radius = 0.15
[start]
q = [-0.5, 2.5]
[targets]
configurations = [[0.5, 2.5]]
"""


def run_toml(tmp_path: Path, name: str, text: str) -> list[Record]:
    """Run the reference on a scenario given as TOML text; the trace's records."""
    import graspcert

    sc = tmp_path / f"{name}.toml"
    sc.write_text(text, "utf-8")
    return produce(graspcert.load_scenario(sc), tmp_path / f"{name}.jsonl")


def near_touch_forgery(tmp_path: Path) -> list[Record]:
    """A trace run with an extra tiny circle on the near-touching column, its header's
    world put back to the honest one, claiming 'cannot grasp'."""
    recs = run_toml(tmp_path, "blocked", NEAR_TOUCH % "[[obstacles]]\ncircle = { center = "
                    "[0.5, 0.0], radius = 0.001 }")
    assert recs[-1]["claim"] == "cannot-grasp"
    recs[0]["scenario"]["obstacles"] = recs[0]["scenario"]["obstacles"][:1]
    return recs


def test_g_near_touch_is_decided_exactly(tmp_path: Path) -> None:
    """The first link's tip clears a circle by 5e-10 along the column k_0 = 10, which
    float geometry cannot judge but the exact path can: the honest run is accepted, and
    the forgery (that column reported forbidden, 'cannot grasp') is caught."""
    honest = run_toml(tmp_path, "honest", NEAR_TOUCH % "")
    assert honest[-1]["claim"] == "grasped"
    assert verify(honest).accepted
    report = verify(near_touch_forgery(tmp_path))
    # the forged reading is caught where it is made; the claim needs no search
    assert checks(report) == {("ground-truth", "sensor-false")}


def test_g_cannot_grasp_through_unsure_points_is_not_proved(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """The same traces with the exact path switched off (precision cap 0), so that the
    near-touching column stays UNSURE, as a sign undecided at the cap would: a
    'cannot grasp' true only if the unsure points are forbidden is not proved."""
    monkeypatch.setattr(gt, "PRECISION_CAP", 0)
    honest = run_toml(tmp_path, "honest", NEAR_TOUCH % "")
    assert honest[-1]["claim"] == "grasped"
    # the honest run walks along that column: its grasp is not proved either (strict:
    # the robot stood where float geometry cannot tell free from touching)
    assert checks(verify(honest)) == {("ground-truth", "unsure-trajectory")}
    assert verify(honest, world=False).accepted
    recs = near_touch_forgery(tmp_path)
    report = verify(recs)
    assert not report.accepted
    assert ("ground-truth", "cannot-grasp-unsure") in checks(report)
    hit = next(v for v in report.violations if v.check == "cannot-grasp-unsure")
    assert hit.seq == recs[-1]["seq"]  # named at the end record, not the header
    # without ground truth the trace is a correct run on its own sensor readings
    assert verify(recs, world=False).accepted


OBJECT = """
name = "object"
[space]
lower = [-3.0, -3.0]
upper = [3.0, 3.0]
points = [61, 61]
[robot]
kind = "planar-arm"
links = [1.0, 0.8]
[[obstacles]]
circle = { center = [0.45, 0.95], radius = 0.15 }
[sensor]
radius = 0.25
[start]
q = [0.0, 0.0]
[targets]
%s
"""


def test_g_object_targets_must_be_every_grasp(tmp_path: Path) -> None:
    """The object has three grasps and the arm reaches one; a run given only the two
    sealed-off ones as explicit configurations, relabelled as the object's B_T, claims
    'cannot grasp': rejected because B_T leaves a grasp out."""
    honest = run_toml(tmp_path, "full", OBJECT % "object = [1.2, 0.8]\ntolerance = 0.06")
    assert honest[-1]["claim"] == "grasped"
    assert len(honest[0]["targets"]) == 3 and verify(honest).accepted
    recs = run_toml(tmp_path, "part", OBJECT % "configurations = [[1.1, -1.2], [1.2, -1.4]]")
    assert recs[-1]["claim"] == "cannot-grasp"
    recs[0]["scenario"]["targets"] = {"object": [1.2, 0.8], "tolerance": 0.06}
    report = verify(recs)
    assert not report.accepted and ("ground-truth", "grasp-missing") in checks(report)
    missing = next(v for v in report.violations if v.check == "grasp-missing")
    assert missing.point is not None and missing.point not in [tuple(t) for t in recs[0]["targets"]]


def test_g_object_targets_subsample_and_order() -> None:
    """With max_targets, B_T must be the subsample of the scanned grasps; and the grasps
    of an object are listed in lattice order."""
    recs = load("two-link-detour")
    hdr = recs[0]
    assert "object" in hdr["scenario"]["targets"] and len(hdr["targets"]) == 4
    assert verify(recs).accepted
    sub = copy.deepcopy(recs)
    sub[0]["scenario"]["targets"]["max_targets"] = 2
    want = subsample([tuple(t) for t in hdr["targets"]], 2)
    sub[0]["targets"] = [list(t) for t in want]
    assert ("ground-truth", "grasp-subsample") not in checks(verify(sub))
    wrong = copy.deepcopy(sub)
    wrong[0]["targets"] = [hdr["targets"][1], hdr["targets"][3]]
    assert ("ground-truth", "grasp-subsample") in checks(verify(wrong))
    swapped = copy.deepcopy(recs)
    swapped[0]["targets"] = [hdr["targets"][1], hdr["targets"][0], hdr["targets"][2]]
    assert ("format", "header-targets") in checks(verify(swapped))


def test_g_huge_stencil_offset_is_rejected_not_a_crash() -> None:
    for k in (10**30, -(10**30), 2**63):
        recs = load("two-link-detour")
        recs[0]["stencil"] = sorted([*recs[0]["stencil"], [k, 0]])  # a set, in order
        report = verify(recs)
        assert not report.accepted and ("sensor", "stencil") in checks(report)


# ------------------------------------ H: the third review (what ground truth leaves open)


def test_h_unjudged_points_without_the_search(tmp_path: Path,
                                              monkeypatch: pytest.MonkeyPatch) -> None:
    """Where the full-knowledge search is skipped (a large lattice), 'cannot grasp' must
    not rest on a point reported forbidden that ground truth cannot confirm (modelled
    with the exact path switched off)."""
    recs = near_touch_forgery(tmp_path)
    monkeypatch.setattr(gt, "MAX_SEARCH", 10)
    monkeypatch.setattr(gt, "PRECISION_CAP", 0)
    report = verify(recs)
    hit = [v for v in report.violations if v.check == "cannot-grasp-unsure"]
    assert hit and "reported forbidden" in hit[0].message and "skipped" in hit[0].message
    assert any("search skipped" in n for n in report.notes)


def test_h_object_grasps_unscanned_leave_cannot_grasp_unproved(
        monkeypatch: pytest.MonkeyPatch) -> None:
    recs = load("colliding-object")
    assert recs[-1]["claim"] == "cannot-grasp" and verify(recs).accepted
    monkeypatch.setattr(gt, "MAX_SEARCH", 10)
    assert verify(recs).accepted  # every point it rests on is judged, all grasps in B_T
    monkeypatch.setattr(gt, "MAX_GRASP_SCAN", 10)
    report = verify(recs)
    assert checks(report) == {("ground-truth", "cannot-grasp-unsure")}
    assert "not scanned" in report.violations[0].message


def scaled(recs: list[Record], k: float) -> list[Record]:
    """The same trace in a workspace scaled by k: the joint lattice is unchanged, so an
    honest trace stays honest."""
    out = copy.deepcopy(recs)
    sc = out[0]["scenario"]
    sc["robot"]["links"] = [x * k for x in sc["robot"]["links"]]
    sc["robot"]["base"] = [x * k for x in sc["robot"]["base"]]
    for ob in sc["obstacles"]:
        if "circle" in ob:
            ob["circle"] = {"center": [x * k for x in ob["circle"]["center"]],
                            "radius": ob["circle"]["radius"] * k}
        else:
            ob["polygon"] = [[x * k, y * k] for x, y in ob["polygon"]]
    sc["targets"]["object"] = [x * k for x in sc["targets"]["object"]]
    sc["targets"]["tolerance"] *= k
    return out


@pytest.mark.parametrize("k", [1e-10, 1e-40, 1e6, 1e40])
def test_h_margin_is_relative_to_the_scene(k: float) -> None:
    """A 1e-9 margin in absolute units made a scene of 1e-10 links all UNSURE, so any
    reading passed; scaled by k, an honest trace is accepted and a sensor reading
    that drops a forbidden point is caught."""
    recs = scaled(load("two-link-detour"), k)
    assert verify(recs).accepted
    forged = copy.deepcopy(recs)
    i = next(i for i, r in enumerate(forged) if r.get("type") == "sense" and r["forbidden"])
    forged[i]["forbidden"] = forged[i]["forbidden"][1:]
    assert ("ground-truth", "sensor-misses") in checks(verify(forged))


def test_h_grasp_at_the_tolerance_is_decided(monkeypatch: pytest.MonkeyPatch) -> None:
    """The tolerance set to the grasp's own float tip distance: float geometry cannot
    tell whether the tip is inside, the exact path can (checked here against mpmath at
    200 digits); with the exact path off (precision cap 0) 'grasped' is not proved."""
    import mpmath

    recs = load("two-link-reach")
    hdr = recs[0]
    grasp = recs[-1]["grasp"]
    robot, tspec = hdr["scenario"]["robot"], hdr["scenario"]["targets"]
    spec = WorldSpec("planar-arm", links=tuple(robot["links"]), base=tuple(robot["base"]),
                     grasp_object=tuple(tspec["object"]))
    sp = hdr["scenario"]["space"]
    lat = Lattice(tuple(sp["lower"]), tuple(sp["upper"]), tuple(sp["points"]), "axis")
    w = gt.PlanarArmWorld(spec, lat)
    gap = float(w.tip_gaps(np.array([grasp], dtype=np.int64), spec.grasp_object)[0])
    edge = copy.deepcopy(recs)
    edge[0]["scenario"]["targets"]["tolerance"] = gap
    with mpmath.workdps(200):
        theta = mpmath.mpf(0)
        x, y = mpmath.mpf(repr(robot["base"][0])), mpmath.mpf(repr(robot["base"][1]))
        for i, k in enumerate(grasp):
            lo, hi, n = (mpmath.mpf(repr(sp["lower"][i])), mpmath.mpf(repr(sp["upper"][i])),
                         sp["points"][i])
            theta += lo + k * (hi - lo) / (n - 1)
            x += mpmath.mpf(repr(robot["links"][i])) * mpmath.cos(theta)
            y += mpmath.mpf(repr(robot["links"][i])) * mpmath.sin(theta)
        ox, oy = (mpmath.mpf(repr(c)) for c in tspec["object"])
        inside = (x - ox) ** 2 + (y - oy) ** 2 <= mpmath.mpf(repr(gap)) ** 2
    want = set() if inside else {("ground-truth", "grasp-target")}
    assert checks(verify(edge)) == want
    monkeypatch.setattr(gt, "PRECISION_CAP", 0)
    assert ("ground-truth", "unsure-grasp") in checks(verify(edge))


def test_h_integer_without_a_float64_is_refused() -> None:
    recs = load("sealed-start")
    recs[0]["scenario"]["space"]["upper"][0] = 2**53 + 1
    report = verify(recs)
    assert ("format", "header") in checks(report)
    assert any("has no exact float64 value" in v.message for v in report.violations)


def test_h_max_targets_note_says_the_object_can_be_grasped(tmp_path: Path) -> None:
    """With max_targets the claim is about the subsample; when a grasp it left out is
    reachable, the verdict says so (the third review's scene: the one grasp kept is
    elbow-up and a small circle makes it forbidden; the elbow-down grasps are free)."""
    recs = run_toml(tmp_path, "sub", """
name = "subsample-cannot-grasp"
[space]
lower = [-3.0, -3.0]
upper = [3.0, 3.0]
points = [121, 121]
[robot]
kind = "planar-arm"
links = [1.0, 1.0]
[[obstacles]]
circle = { center = [0.98, -0.18], radius = 0.1 }
[sensor]
radius = 0.25
[start]
q = [0.0, 0.0]
[targets]
object = [1.2, 0.8]
tolerance = 0.06
max_targets = 1
""")

    assert recs[-1]["claim"] == "cannot-grasp"
    report = verify(recs)
    assert report.accepted, report.violations[:2]
    assert any("holds for B_T only" in n and "max_targets = 1" in n for n in report.notes)
    whole = copy.deepcopy(recs)
    del whole[0]["scenario"]["targets"]["max_targets"]  # B_T must then be every grasp
    assert ("ground-truth", "grasp-missing") in checks(verify(whole))
