"""Invariant 1, ``format``, at the header (docs/invariants.md; docs/accepted.md A1): the
header is the scenario's, and one the verifier cannot use safely is refused, not a crash.

Forged headers built from traces/examples/*.jsonl: B_T tied to the scenario's targets
spec (``header-targets``, ``max_targets``), a step that underflows float64
(``header-q0``), full adjacency on many joints (``header-adjacency``), planar-arm
numbers that overflow float64, unknown keys and integers without a float64
(``header``).
"""

from __future__ import annotations

import json
import warnings
from pathlib import Path
from typing import Any

import pytest

from graspcert.reference.scenario import subsample as reference_subsample
from graspcert.verifier.header import subsample
from tests.support.traces import (
    Record,
    checks,
    example,
    invariants,
    renumber,
    verify,
    verify_cli,
)


def sealed_start_with(tspec: dict[str, Any]) -> list[Record]:
    recs = example("sealed-start")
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
def test_header_targets_tied_to_the_scenario(tspec: dict[str, Any]) -> None:
    """B_T is the list the scenario's targets spec forms, and the spec is well formed:
    each forged spec (and the control, whose B_T is not that list) is
    (format, header-targets)."""
    report = verify(sealed_start_with(tspec))
    assert not report.accepted
    assert ("format", "header-targets") in checks(report)


def test_max_targets_takes_the_subsample_of_configurations() -> None:
    """With max_targets = m >= N, B_T is the whole list; with m < N the subsample at
    ranks floor(i*N/m), which the verifier computes as the producer does."""
    recs = example("sealed-start")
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


def test_object_targets_at_most_max_targets() -> None:
    """An object's B_T holds at most max_targets grasps; and an object is a target spec
    of a planar arm only."""
    recs = example("three-link-clutter")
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


def test_underflowing_step_snaps_q0_and_targets_exactly() -> None:
    """A step that underflows to 0 in float64 (upper = 5e-324 over 4 points) does not
    crash the header checks: q0 and the targets are snapped exactly."""
    recs = example("sealed-start")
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


def full_adjacency(n: int) -> list[Record]:
    recs = example("sealed-start")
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
    return renumber([hdr, *ev])


def test_full_adjacency_beyond_the_move_limit_is_refused(tmp_path: Path) -> None:
    """Full adjacency on 18 joints (3^18 - 1 moves) is refused at the header
    (header-adjacency), quickly and without a traceback, and no semantic check runs on
    the events; 11 joints is within the limit."""
    path = tmp_path / "e.jsonl"
    path.write_text("".join(json.dumps(r) + "\n" for r in full_adjacency(18)))
    res = verify_cli(str(path), timeout=20)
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


def test_overflowing_planar_arm_is_refused() -> None:
    """Planar-arm numbers near 1e308 (derived float64 quantities would overflow) are
    refused at the header, with no numpy warning, and ground truth is skipped."""
    recs = example("two-link-reach")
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
        report = verify(renumber([hdr, *ev]))
    assert not report.accepted
    assert ("format", "header") in checks(report)
    assert any("links[0]" in v.message for v in report.violations)
    assert "ground truth skipped: the header's world is malformed" in report.notes


@pytest.mark.parametrize("where", ["producer", "scenario"])
def test_unknown_header_keys_rejected(where: str) -> None:
    """The header objects are strict: an unknown key in ``producer`` or ``scenario`` is
    a (format, header) violation and the only invariant broken."""
    recs = example("two-link-reach")
    recs[0][where]["colour"] = "blue"
    report = verify(recs)
    assert not report.accepted and ("format", "header") in checks(report)
    assert invariants(report) == {"format"}


def test_integer_without_a_float64_is_refused() -> None:
    """An integer no float64 stands for (2^53 + 1) is refused at the header."""
    recs = example("sealed-start")
    recs[0]["scenario"]["space"]["upper"][0] = 2**53 + 1
    report = verify(recs)
    assert ("format", "header") in checks(report)
    assert any("has no exact float64 value" in v.message for v in report.violations)
