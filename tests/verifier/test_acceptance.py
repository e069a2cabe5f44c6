"""No false rejections: every trace the reference produces is accepted.

All built-in scenarios (with both memory modes and both target orders on the small
ones), the example traces, gzip traces, and hypothesis-generated random worlds.
"""

from __future__ import annotations

import gzip
import json
import shutil
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings

import graspcert
from graspcert import scenarios, verifier
from graspcert.reference.planner import PLANNERS
from graspcert.reference.scenario import DEFAULT_PLANNER
from tests.support import EXAMPLES
from tests.support.traces import (
    arm_worlds,
    builtin,
    cspace_worlds,
    drawn_scenario,
    explain,
    produce,
    read,
    scenario,
    verify,
)

SMALL = [n for n in scenarios.names() if n != "six-joint-giga"]


@pytest.mark.parametrize("name", scenarios.names())
def test_builtin_scenario_accepted(name: str, tmp_path: Path) -> None:
    """docs/accepted.md G1-G4 and C1-C5 hold of every honest run: no false rejection."""
    out = tmp_path / f"{name}.jsonl"
    res = graspcert.run(builtin(name), out)
    report = verifier.check(out)
    assert report.accepted, explain(report)
    assert report.events == res.events
    assert report.header is not None and report.header["scenario"]["name"] == name


@pytest.mark.parametrize("memory", ["persistent", "per-call"])
@pytest.mark.parametrize("order", ["first", "nearest"])
@pytest.mark.parametrize("name", SMALL)
def test_builtin_options_accepted(name: str, memory: str, order: str, tmp_path: Path) -> None:
    sc = builtin(name).with_options(memory=memory, target_order=order)
    produce(sc, tmp_path / "t.jsonl")
    report = verifier.check(tmp_path / "t.jsonl")
    assert report.accepted, explain(report)


OTHER_PLANNERS = [p for p in PLANNERS if p != DEFAULT_PLANNER]


@pytest.mark.parametrize("planner", OTHER_PLANNERS)
@pytest.mark.parametrize("name", scenarios.names())
def test_builtin_accepted_with_every_planner(name: str, planner: str, tmp_path: Path) -> None:
    """PI's choice changes no invariant: the trace of each planner is accepted (the
    default planner's are checked above), and its header names the planner."""
    sc = builtin(name).with_options(planner=planner)
    recs = produce(sc, tmp_path / "t.jsonl")
    report = verifier.check(tmp_path / "t.jsonl")
    assert report.accepted, explain(report)
    assert recs[0]["scenario"]["options"]["planner"] == planner


@pytest.mark.parametrize("planner", PLANNERS)
@pytest.mark.parametrize("name", ["walled-target", "sealed-start"])
def test_per_call_memory_accepted_with_every_planner(name: str, planner: str,
                                                     tmp_path: Path) -> None:
    """Per-call memory gives each Algorithm 1 call a new known set: the adaptive
    planner must drop what it learned (docs/model.md "PI")."""
    sc = builtin(name).with_options(planner=planner, memory="per-call")
    produce(sc, tmp_path / "t.jsonl")
    report = verifier.check(tmp_path / "t.jsonl")
    assert report.accepted, explain(report)


@pytest.mark.parametrize("path", sorted(EXAMPLES.glob("*.jsonl")),
                         ids=lambda p: p.stem)
def test_example_traces_accepted(path: Path) -> None:
    report = verifier.check(path)
    assert report.accepted, explain(report)


def test_gzip_trace_accepted(tmp_path: Path) -> None:
    out = tmp_path / "t.jsonl.gz"
    graspcert.run(graspcert.load_scenario("two-link-detour"), out)
    assert out.read_bytes()[:2] == b"\x1f\x8b"
    assert verifier.check(out).accepted
    plain = tmp_path / "plain.jsonl"  # gzip is recognised by its bytes, not its name
    with gzip.open(out, "rb") as src, open(plain, "wb") as dst:
        shutil.copyfileobj(src, dst)
    renamed = tmp_path / "t.jsonl"
    shutil.copy(out, renamed)
    assert verifier.check(renamed).accepted and verifier.check(plain).accepted


def test_check_lines_api_and_notes(tmp_path: Path) -> None:
    """docs/accepted.md C4: with --no-world the same claim is accepted, relative to the readings."""
    recs = produce(graspcert.load_scenario("sealed-start"), tmp_path / "t.jsonl")
    report = verify(recs)
    assert report.accepted and report.events == len(recs) - 1
    assert not any("skipped" in n for n in report.notes)
    blind = verify(recs, world=False)
    assert blind.accepted and any("--no-world" in n for n in blind.notes)


def test_trace_without_world_is_checked_without_ground_truth(tmp_path: Path) -> None:
    """docs/accepted.md G4, C5: another producer's robot kind (a real robot).

    With --no-world everything but ground truth is checked, and the trace is accepted
    relative to its sensor readings; without it, a world the verifier cannot judge is
    a violation (ground-truth, no-world), not an acceptance.
    """
    recs = produce(graspcert.load_scenario("two-link-detour"), tmp_path / "t.jsonl")
    recs[0]["scenario"]["robot"] = {"kind": "ur5-on-ros"}
    recs[0]["scenario"]["obstacles"] = []
    report = verify(recs, world=False)
    assert report.accepted, explain(report)
    assert not report.ground_truth and "ground truth skipped: --no-world" in report.notes
    judged = verify(recs)
    assert not judged.accepted
    assert [(v.invariant, v.check) for v in judged.violations] == [("ground-truth", "no-world")]
    assert "'ur5-on-ros'" in judged.violations[0].message
    assert any("no world (robot kind 'ur5-on-ros')" in n for n in judged.notes)


def test_cannot_grasp_needs_no_search(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """docs/accepted.md C5: "cannot be grasped" rests on the local proof alone.

    Every reading was decided exactly by the world, so the claim stands without a
    full-knowledge search: accepted with the search limit at 10 points as at 2·10⁶, and
    the search is never called.
    """
    recs = produce(graspcert.load_scenario("sealed-start"), tmp_path / "t.jsonl")
    assert recs[-1]["claim"] == "cannot-grasp"
    from graspcert.verifier.world import search

    def no_search(*args: object, **kwargs: object) -> None:
        raise AssertionError("the verifier searched")

    monkeypatch.setattr(search, "MAX_SEARCH", 10)
    monkeypatch.setattr(search, "reachable_targets", no_search)
    report = verify(recs)
    assert report.accepted and not any("search" in n for n in report.notes)


def test_json_output_of_accepted_trace(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "t.jsonl"
    graspcert.run(graspcert.load_scenario("two-link-reach"), out)
    from graspcert.verifier.cli import main

    assert main(["--json", str(out)]) == 0
    obj = json.loads(capsys.readouterr().out)
    assert obj["status"] == "ACCEPTED" and obj["accepted"] is True
    assert obj["violations"] == [] and obj["events"] == len(read(out)) - 1


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(spec=cspace_worlds())
def test_random_cspace_worlds_accepted(spec: dict[str, object], tmp_path_factory:
                                       pytest.TempPathFactory) -> None:
    recs = produce(drawn_scenario(spec), tmp_path_factory.mktemp("w") / "t.jsonl")
    report = verify(recs)
    assert report.accepted, explain(report)


@settings(max_examples=10, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(spec=arm_worlds())
def test_random_arm_worlds_accepted(spec: dict[str, object], tmp_path_factory:
                                    pytest.TempPathFactory) -> None:
    recs = produce(drawn_scenario(spec), tmp_path_factory.mktemp("w") / "t.jsonl")
    report = verify(recs)
    # docs/accepted.md G4, C5: every configuration is decided exactly (exact touching,
    # say a link lying along a polygon's edge at angle 0, which the generator makes
    # often, included), so an honest run is never "not proved"
    assert report.accepted, explain(report)


def test_touching_cannot_grasp_is_proved(tmp_path: Path) -> None:
    """docs/accepted.md C5: a "cannot be grasped" that rests on an exactly touching
    configuration is decided, not left unproved.

    The case hypothesis found: the only target puts link 1 along a triangle's edge
    (angle 0, edge on y = 0). The producer's closed obstacle makes it forbidden and the
    claim is "cannot grasp"; float geometry cannot tell touching from missing by 1e-9,
    but the verifier's exact path can (the link touches the edge): accepted."""
    spec = {"name": "touching", "space": {"lower": [-3.0, -3.0], "upper": [3.0, 3.0],
                                          "points": [11, 11]},
            "robot": {"kind": "planar-arm", "links": [0.5, 0.5], "self_collision": False},
            "obstacles": [{"polygon": [[0.1, 0.0], [0.2, 0.0], [0.15, 0.1]]}],
            "sensor": {"radius": 0.61}, "start": {"q": [-3.0, -3.0]},
            "targets": {"configurations": [[0.0, -3.0]]}}
    recs = produce(scenario(spec), tmp_path / "t.jsonl")
    assert recs[-1]["claim"] == "cannot-grasp"
    assert verify(recs).accepted, explain(verify(recs))
    assert verify(recs, world=False).accepted


def test_graspcert_verify_subcommand(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """``graspcert verify`` passes everything, options first or last, to graspcert-verify."""
    from graspcert.cli import main

    out = tmp_path / "t.jsonl"
    graspcert.run(graspcert.load_scenario("two-link-reach"), out)
    assert main(["verify", "--json", str(out)]) == 0
    assert json.loads(capsys.readouterr().out)["accepted"] is True
    assert main(["verify", str(out), "--no-world"]) == 0
    assert capsys.readouterr().out.startswith("ACCEPTED")
    assert main(["verify"]) == 2


def test_far_polygon_vertex_is_decided_exactly(tmp_path: Path) -> None:
    """docs/accepted.md G4: a triangle with a vertex at 2147483648 reaches into the arm's
    workspace. Its edges' float margin is about 2 distance units (1e-9 of their
    coordinates), so nearly every configuration near it is left to the exact path; the
    honest run is accepted and the note says how many configurations were decided
    exactly, none undecided."""
    spec = {"name": "far-vertex", "space": {"lower": [-3.0, -3.0], "upper": [3.0, 3.0],
                                            "points": [25, 25]},
            "robot": {"kind": "planar-arm", "links": [1.0, 0.8], "self_collision": False},
            "obstacles": [{"polygon": [[1.2, -0.3], [2147483648.0, 0.0], [1.2, 0.3]]}],
            "sensor": {"radius": 0.26}, "start": {"q": [3.0, 0.0]},
            "targets": {"configurations": [[0.0, 0.0], [-1.0, 2.0]]}}
    recs = produce(scenario(spec), tmp_path / "t.jsonl")
    report = verify(recs)
    assert report.accepted, explain(report)
    note = next(n for n in report.notes if n.startswith("planar-arm geometry decided exactly"))
    decided = int(note.split("interval arithmetic (")[1].split(" ")[0])
    assert decided > 0 and "; 0 undecided" in note
