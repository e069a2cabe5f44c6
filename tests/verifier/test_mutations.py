"""The mutation suite: every corrupted trace is rejected, with the invariant it breaks.

One table, :data:`MUTANTS`: each row names a mutant (a function below that corrupts a
trace) and the invariant it breaks.  For each row the test takes valid reference
traces, lets hypothesis pick the event and the corruption, and asserts that the
verifier names the expected invariant among its violations (a corruption may break more
than one rule; the expected one must be there).
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import graspcert
from tests.support.traces import (
    Record,
    ball,
    checks,
    clone,
    explain,
    invariants,
    produce,
    renumber,
    replay,
    verify,
)

BASES = ["two-link-detour", "colliding-object", "walled-target", "sealed-start",
         "three-link-clutter", "four-joint-maze", "two-link-reach"]
VARIANTS = [("sealed-start", "per-call", "first"), ("walled-target", "per-call", "nearest"),
            ("colliding-object", "persistent", "nearest")]

Traces = dict[str, list[Record]]
Mutant = Callable[[list[Record], st.DataObject], list[Record] | None]

MUTATION = settings(max_examples=15, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow,
                                           HealthCheck.function_scoped_fixture])


@pytest.fixture(scope="module")
def traces(tmp_path_factory: pytest.TempPathFactory) -> Traces:
    folder = tmp_path_factory.mktemp("mutations")
    out: Traces = {}
    for name in BASES:
        out[name] = produce(graspcert.load_scenario(name), folder / f"{name}.jsonl")
    for name, memory, order in VARIANTS:
        sc = graspcert.load_scenario(name).with_options(memory=memory, target_order=order)
        out[f"{name}/{memory}/{order}"] = produce(sc, folder / f"{name}-{memory}-{order}.jsonl")
    return out


def where(recs: list[Record], pred: Callable[[int, Record], bool]) -> list[int]:
    return [i for i, r in enumerate(recs) if i > 0 and pred(i, r)]


def mutate_and_check(traces: Traces, data: st.DataObject, mutant: Mutant, expected: str,
                     world: bool = True) -> None:
    """Draw a base trace the mutant applies to, corrupt it, check the verdict."""
    names = sorted(traces)
    order = data.draw(st.permutations(names))
    for name in order:
        recs = mutant(clone(traces[name]), data)
        if recs is None:
            continue
        report = verify(recs, world=world)
        assert not report.accepted, f"{name}: mutant accepted"
        assert expected in invariants(report), (
            f"{name}: expected {expected}, got "
            + explain(report, 4))
        return
    pytest.fail("no base trace fits this mutation")


# ------------------------------------------------------------------------ plan
# docs/accepted.md A2, C3 (the known set the plans avoid)


def path_point_into_known(recs: list[Record], data: st.DataObject) -> list[Record] | None:
    states = replay(recs)
    idx = where(recs, lambda i, r: r["type"] == "plan" and r["result"] == "path"
                and len(r["path"]) >= 3 and bool(states[i]["known"]))
    if not idx:
        return None
    i = data.draw(st.sampled_from(idx))
    j = data.draw(st.integers(1, len(recs[i]["path"]) - 2))
    q = data.draw(st.sampled_from(sorted(states[i]["known"])))
    recs[i]["path"][j] = list(q)
    return recs


def path_jumps(recs: list[Record], data: st.DataObject) -> list[Record] | None:
    idx = where(recs, lambda i, r: r["type"] == "plan" and r["result"] == "path"
                and len(r["path"]) >= 3)
    if not idx:
        return None
    i = data.draw(st.sampled_from(idx))
    j = data.draw(st.integers(1, len(recs[i]["path"]) - 2))
    del recs[i]["path"][j]
    return recs


# ------------------------------------------------------------------------ sensor
# docs/accepted.md A1, A2, G4, C5 (readings at the robot, within Y, true)


def drop_sense(recs: list[Record], data: st.DataObject) -> list[Record] | None:
    idx = where(recs, lambda i, r: r["type"] == "sense")
    i = data.draw(st.sampled_from(idx))
    del recs[i]
    return renumber(recs)


def shrink_reading(recs: list[Record], data: st.DataObject) -> list[Record] | None:
    idx = where(recs, lambda i, r: r["type"] == "sense" and bool(r["forbidden"]))
    if not idx:
        return None
    i = data.draw(st.sampled_from(idx))
    del recs[i]["forbidden"][data.draw(st.integers(0, len(recs[i]["forbidden"]) - 1))]
    return recs


def flip_reading(recs: list[Record], data: st.DataObject) -> list[Record] | None:
    def free_in_y(r: Record) -> list[list[int]]:
        return [p for p in ball(recs, r["at"]) if p not in r["forbidden"] and p != r["at"]]

    idx = where(recs, lambda i, r: r["type"] == "sense" and bool(free_in_y(r)))
    i = data.draw(st.sampled_from(idx))
    p = data.draw(st.sampled_from(free_in_y(recs[i])))
    recs[i]["forbidden"] = sorted([*recs[i]["forbidden"], p])
    return recs


def forget_known_point(recs: list[Record], data: st.DataObject) -> list[Record] | None:
    """A later reading leaves out a point an earlier one reported forbidden."""
    states = replay(recs)
    cands = []
    for i, r in enumerate(recs):
        if r.get("type") == "sense":
            old = [p for p in r["forbidden"] if tuple(p) in states[i]["learned"]]
            if old:
                cands.append((i, old))
    if not cands:
        return None
    i, old = data.draw(st.sampled_from(cands))
    recs[i]["forbidden"].remove(data.draw(st.sampled_from(old)))
    return recs


def stencil_shrunk(recs: list[Record], data: st.DataObject) -> list[Record] | None:
    st_ = recs[0]["stencil"]
    del st_[data.draw(st.integers(0, len(st_) - 1))]
    return recs


def sense_elsewhere(recs: list[Record], data: st.DataObject) -> list[Record] | None:
    idx = where(recs, lambda i, r: r["type"] == "sense")
    i = data.draw(st.sampled_from(idx))
    at = recs[i]["at"]
    recs[i]["at"] = [at[0] + (1 if at[0] == 0 else -1), *at[1:]]
    recs[i]["forbidden"] = [p for p in recs[i]["forbidden"]
                            if [a - b for a, b in zip(p, recs[i]["at"], strict=True)]
                            in recs[0]["stencil"]]
    return recs


# ------------------------------------------------------------------------ bounds
# docs/accepted.md A2 (inequality (1))


def point_outside_x(recs: list[Record], data: st.DataObject) -> list[Record] | None:
    dims = recs[0]["scenario"]["space"]["points"]
    idx = where(recs, lambda i, r: r["type"] in ("moves", "plan", "sense", "blocked"))
    i = data.draw(st.sampled_from(idx))
    r = recs[i]
    bad = data.draw(st.sampled_from([-1, dims[0], dims[0] + 7, 10**30]))
    if r["type"] == "moves":
        r["points"][-1][0] = bad
    elif r["type"] == "plan":
        r["to"][0] = bad
    elif r["type"] == "sense":
        r["at"][0] = bad
    else:
        r["next"][0] = bad
    return recs


# ------------------------------------------------------------------------ follow
# docs/accepted.md G2, G3 (the trajectory from q0)


def skip_move(recs: list[Record], data: st.DataObject) -> list[Record] | None:
    idx = where(recs, lambda i, r: r["type"] == "moves" and len(r["points"]) >= 2)
    i = data.draw(st.sampled_from(idx))
    del recs[i]["points"][data.draw(st.integers(0, len(recs[i]["points"]) - 2))]
    return recs


def leave_plan(recs: list[Record], data: st.DataObject) -> list[Record] | None:
    states = replay(recs)
    idx = where(recs, lambda i, r: r["type"] == "moves")
    i = data.draw(st.sampled_from(idx))
    pts = recs[i]["points"]
    j = data.draw(st.integers(0, len(pts) - 1))
    here = list(states[i]["robot"]) if j == 0 else pts[j - 1]
    dims = recs[0]["scenario"]["space"]["points"]
    options = []
    for axis in range(len(here)):
        for d in (-1, 1):
            q = list(here)
            q[axis] += d
            if 0 <= q[axis] < dims[axis] and q != pts[j]:
                options.append(q)
    pts[j] = data.draw(st.sampled_from(options))
    return recs


def blocked_unsensed(recs: list[Record], data: st.DataObject) -> list[Record] | None:
    """The stop is reported, but the next sensor reading does not contain the blocked point."""
    idx = where(recs, lambda i, r: r["type"] == "blocked")
    if not idx:
        return None
    i = data.draw(st.sampled_from(idx))
    nxt = recs[i]["next"]
    recs[i + 1]["forbidden"] = [p for p in recs[i + 1]["forbidden"] if p != nxt]
    return recs


# ------------------------------------------------------------------------ distinct
# docs/accepted.md A2, C1 (termination)


def repeat_turn(recs: list[Record], data: st.DataObject) -> list[Record] | None:
    """Stop again at the same path-changing point, re-sense, re-plan.

    The loop the proof excludes."""
    idx = [i for i in where(recs, lambda i, r: r["type"] == "blocked")
           if i + 3 < len(recs) and recs[i + 2]["type"] == "procedure1"
           and not recs[i + 2]["removed"] and recs[i + 3]["type"] == "plan"
           and recs[i + 3]["result"] == "path" and len(recs[i + 3]["path"]) >= 2]
    if not idx:
        return None
    i = data.draw(st.sampled_from(idx))
    at = recs[i]["at"]
    plan = recs[i + 3]
    again = [{"seq": 0, "type": "blocked", "at": at, "next": plan["path"][1]},
             dict(recs[i + 1]), dict(recs[i + 2]), dict(plan)]
    recs[i + 4:i + 4] = again
    return renumber(recs)


# ------------------------------------------------------------------------ pruning
# docs/accepted.md C2 (every target dropped for a reason)


def prune_without_cause(recs: list[Record], data: st.DataObject) -> list[Record] | None:
    states = replay(recs)
    cands = []
    for i, r in enumerate(recs):
        if r.get("type") == "procedure1":
            q = {tuple(p) for p in recs[i - 1]["forbidden"]}
            innocent = [t for t in states[i]["B_T"] if t not in q]
            if innocent:
                cands.append((i, innocent))
    i, innocent = data.draw(st.sampled_from(cands))
    victim = data.draw(st.sampled_from(innocent))
    bt = states[i]["B_T"]
    gone = {tuple(p) for p in recs[i]["removed"]} | {victim}
    recs[i]["removed"] = [list(t) for t in bt if t in gone]
    recs[i]["n_bt"] = len(bt) - len(gone)
    return recs


def keep_sensed_target(recs: list[Record], data: st.DataObject) -> list[Record] | None:
    idx = where(recs, lambda i, r: r["type"] == "procedure1" and bool(r["removed"]))
    if not idx:
        return None
    i = data.draw(st.sampled_from(idx))
    del recs[i]["removed"][data.draw(st.integers(0, len(recs[i]["removed"]) - 1))]
    recs[i]["n_bt"] += 1
    return recs


def drop_without_failed_plan(recs: list[Record], data: st.DataObject) -> list[Record] | None:
    states = replay(recs)
    idx = where(recs, lambda i, r: r["type"] == "plan" and r["result"] == "path")
    i = data.draw(st.sampled_from(idx))
    s = states[i]
    recs.insert(i, {"seq": 0, "type": "procedure2", "removed": list(s["q_T"]),
                    "n_bt": len(s["B_T"]) - 1})
    return renumber(recs)


def wrong_target_chosen(recs: list[Record], data: st.DataObject) -> list[Record] | None:
    states = replay(recs)
    idx = where(recs, lambda i, r: r["type"] == "select" and len(states[i]["B_T"]) >= 2)
    if not idx:
        return None
    i = data.draw(st.sampled_from(idx))
    bt = states[i]["B_T"]
    other = [t for t in bt if list(t) != recs[i]["target"]]
    t = data.draw(st.sampled_from(other))
    recs[i]["target"], recs[i]["index"] = list(t), bt.index(t)
    recs[i + 1]["target"] = list(t)
    return recs


# ------------------------------------------------------------------------ certificate
# docs/accepted.md C3 (every failure of PI proved)


def certificate_leak(recs: list[Record], data: st.DataObject) -> list[Record] | None:
    idx = where(recs, lambda i, r: r["type"] == "plan" and r["result"] == "unreachable"
                and len(r["certificate"]["points"]) >= 2)
    if not idx:
        return None
    i = data.draw(st.sampled_from(idx))
    c = recs[i]["certificate"]
    inner = recs[i]["from"] if c["contains"] == "start" else recs[i]["to"]
    others = [p for p in c["points"] if p != inner]
    c["points"].remove(data.draw(st.sampled_from(others)))
    return recs


def certificate_both_ends(recs: list[Record], data: st.DataObject) -> list[Record] | None:
    idx = where(recs, lambda i, r: r["type"] == "plan" and r["result"] == "unreachable")
    if not idx:
        return None
    i = data.draw(st.sampled_from(idx))
    c = recs[i]["certificate"]
    outer = recs[i]["to"] if c["contains"] == "start" else recs[i]["from"]
    c["points"] = sorted([*c["points"], outer])
    return recs


# ------------------------------------------------------------------------ claim
# docs/accepted.md G2, C1 (the final message)


def grasp_elsewhere(recs: list[Record], data: st.DataObject) -> list[Record] | None:
    end = recs[-1]
    if end["claim"] != "grasped":
        return None
    states = replay(recs)
    hdr = recs[0]
    choices = [list(t) for t in states[-1]["B_T"] if list(t) != end["grasp"]]  # unreached
    choices.append(hdr["q0"] if hdr["q0"] not in hdr["targets"] else [0] * len(hdr["q0"]))
    end["grasp"] = data.draw(st.sampled_from(choices))
    return recs


def cannot_grasp_with_targets_left(recs: list[Record], data: st.DataObject) -> list[Record] | None:
    end = recs[-1]
    if end["claim"] != "grasped":
        return None
    end["claim"], end["grasp"] = "cannot-grasp", None
    return recs


def totals_altered(recs: list[Record], data: st.DataObject) -> list[Record] | None:
    totals = recs[-1]["totals"]
    key = data.draw(st.sampled_from(sorted(totals)))
    totals[key] += data.draw(st.integers(1, 1000))
    return recs


def cannot_grasp_early(recs: list[Record], data: st.DataObject) -> list[Record] | None:
    """Stop the run after some event and claim 'cannot grasp' with the right totals."""
    if len(recs) < 5:
        return None
    i = data.draw(st.integers(2, len(recs) - 3))
    cut = recs[:i + 1]
    cut.append({"seq": i + 1, "type": "end", "claim": "cannot-grasp", "grasp": None,
                "totals": recs[-1]["totals"]})
    return cut


# ------------------------------------------------------------------------ format
# docs/accepted.md A1 (a complete, well-formed record)


def reorder(recs: list[Record], data: st.DataObject) -> list[Record] | None:
    i = data.draw(st.integers(1, len(recs) - 2))
    recs[i], recs[i + 1] = recs[i + 1], recs[i]
    return recs


def duplicate(recs: list[Record], data: st.DataObject) -> list[Record] | None:
    i = data.draw(st.integers(1, len(recs) - 1))
    recs.insert(i + 1, dict(recs[i]))
    return recs


def delete(recs: list[Record], data: st.DataObject) -> list[Record] | None:
    i = data.draw(st.integers(1, len(recs) - 2))
    del recs[i]
    return recs


def drop_end(recs: list[Record], data: st.DataObject) -> list[Record] | None:
    return recs[:-1]


def truncate(recs: list[Record], data: st.DataObject) -> list[Record] | None:
    return recs[:data.draw(st.integers(1, len(recs) - 1))]


def ill_typed(recs: list[Record], data: st.DataObject) -> list[Record] | None:
    i = data.draw(st.integers(1, len(recs) - 1))
    r = recs[i]
    key = data.draw(st.sampled_from(sorted(k for k in r if k != "type")))
    bad: list[Any] = [None, "x", 1.5, True, {"a": 1}, [[1.5]], [[]]]
    r[key] = data.draw(st.sampled_from([v for v in bad if v != r[key]]))
    return recs


# ------------------------------------------------------------------------ the table


@dataclass(frozen=True)
class Row:
    """One mutation: its test id, the mutant, the invariant the verifier must name among
    its violations, and whether ground truth is on."""

    id: str
    mutant: Mutant
    expected: str
    world: bool = True


MUTANTS = [
    # plan (docs/accepted.md A2, C3: the known set the plans avoid)
    Row("path_point_moved_into_known_q", path_point_into_known, "plan"),
    Row("path_that_jumps_is_rejected", path_jumps, "plan"),
    # sensor (A1, A2, G4, C5: readings at the robot, within Y, true)
    Row("sensor_call_dropped", drop_sense, "sensor"),
    Row("sensor_reading_shrunk", shrink_reading, "ground-truth"),
    Row("sensor_reading_flipped", flip_reading, "ground-truth"),
    # without the world, the static-world invariant alone catches it
    Row("reading_that_forgets_a_forbidden_point", forget_known_point, "static-world", world=False),
    Row("header_stencil_not_the_ball", stencil_shrunk, "sensor"),
    Row("sensor_call_away_from_the_robot", sense_elsewhere, "sensor", world=False),
    # bounds (A2: inequality (1))
    Row("point_outside_x", point_outside_x, "bounds"),
    # follow (G2, G3: the trajectory from q0)
    Row("move_that_skips_a_plan_point", skip_move, "follow"),
    Row("move_that_leaves_the_plan", leave_plan, "follow"),
    Row("stop_whose_blocked_point_is_not_sensed", blocked_unsensed, "follow", world=False),
    # distinct (A2, C1: termination)
    Row("path_changing_point_repeated", repeat_turn, "distinct"),
    # pruning (C2: every target dropped for a reason)
    Row("target_pruned_without_cause", prune_without_cause, "pruning"),
    Row("target_kept_when_sensed_forbidden", keep_sensed_target, "pruning"),
    Row("target_dropped_without_a_failed_plan", drop_without_failed_plan, "pruning"),
    Row("target_chosen_against_the_rule", wrong_target_chosen, "pruning"),
    # certificate (C3: every failure of PI proved)
    Row("certificate_with_a_leak", certificate_leak, "certificate"),
    Row("certificate_holding_both_endpoints", certificate_both_ends, "certificate"),
    # claim (G2, C1: the final message)
    Row("grasp_claimed_at_a_non_target_or_unreached_point", grasp_elsewhere, "claim"),
    Row("cannot_grasp_with_targets_left", cannot_grasp_with_targets_left, "claim"),
    Row("totals_altered", totals_altered, "claim"),
    Row("claim_before_the_algorithm_ends", cannot_grasp_early, "claim"),
    # format (A1: a complete, well-formed record)
    Row("events_reordered", reorder, "format"),
    Row("event_duplicated", duplicate, "format"),
    Row("event_deleted", delete, "format"),
    Row("end_record_removed", drop_end, "format"),
    Row("truncated_anywhere", truncate, "format"),
    Row("ill_typed_field", ill_typed, "format"),
]


@pytest.mark.parametrize("row", MUTANTS, ids=lambda r: r.id)
@MUTATION
@given(data=st.data())
def test_mutant_is_rejected_with_its_invariant(traces: Traces, row: Row,
                                               data: st.DataObject) -> None:
    mutate_and_check(traces, data, row.mutant, row.expected, world=row.world)


def test_every_invariant_id_is_reachable(traces: Traces) -> None:
    """The ids the table expects are exactly the documented top-level ids."""
    from graspcert import verifier

    assert {row.expected for row in MUTANTS} == set(verifier.INVARIANTS)
    assert set(verifier.INVARIANTS) == {
        "format", "bounds", "sensor", "static-world", "plan", "follow", "distinct", "pruning",
        "certificate", "claim", "ground-truth"}


def test_first_violation_has_context(traces: Traces) -> None:
    recs = clone(traces["two-link-detour"])
    plans = [i for i, r in enumerate(recs) if r.get("type") == "plan"]
    i = plans[1]
    known = sorted(replay(recs)[i]["known"])
    recs[i]["path"][1] = list(known[0])
    report = verify(recs)
    first = report.violations[0]
    assert first.invariant == "plan" and first.seq == recs[i]["seq"]
    assert first.point is not None and first.context is not None
    assert first.context["event"]["type"] == "plan"
    assert first.context["known_forbidden"]["count"] == len(known)
    assert all(v.context is None for v in report.violations[1:])
    assert "\n" not in first.message
    json.dumps(report.as_dict())


def _trace_path(tmp_path: Path, recs: list[Record]) -> Path:
    p = tmp_path / "m.jsonl"
    p.write_text("".join(json.dumps(r) + "\n" for r in recs), "utf-8")
    return p


def test_cli_reports_rejection(traces: Traces, tmp_path: Path,
                               capsys: pytest.CaptureFixture[str]) -> None:
    from graspcert.verifier.cli import main

    recs = clone(traces["sealed-start"])
    recs[-1]["totals"]["moves"] += 1
    p = _trace_path(tmp_path, recs)
    assert main([str(p)]) == 1
    cap = capsys.readouterr()
    assert cap.out.startswith("REJECTED") and cap.out.count("\n") == 1
    assert "claim at seq" in cap.err and "totals.moves" in cap.err
    assert main(["--json", str(p)]) == 1
    obj: dict[str, Any] = json.loads(capsys.readouterr().out)
    assert obj["status"] == "REJECTED"
    assert obj["violations"][0]["invariant"] == "claim"
    assert obj["violations"][0]["context"]["event"]["type"] == "end"


# ------------------------------------------------------------------------ a world it cannot judge


def forge_unseen_reading(recs: list[Record]) -> list[Record] | None:
    """Report forbidden, at the last sense, a free point no other record can contradict.

    The point lies in Y of that sense only (no earlier ball saw it allowed), the robot
    never stands on it, no later path crosses it and it is not a target: the proof alone
    (invariants 1-10) cannot tell this forged reading from a true one.
    """
    senses = where(recs, lambda i, r: r["type"] == "sense")
    last = senses[-1]
    earlier = [tuple(p) for i in senses[:-1] for p in ball(recs, recs[i]["at"])]
    later = {tuple(p) for r in recs[last:] for p in r.get("path", []) + r.get("points", [])}
    stood = {tuple(recs[0]["q0"])} | {tuple(p) for r in recs for p in r.get("points", [])}
    targets = {tuple(t) for t in recs[0]["targets"]}
    r = recs[last]
    cands = [p for p in ball(recs, r["at"]) if p not in r["forbidden"]
             and tuple(p) not in set(earlier) | later | stood | targets]
    if not cands:
        return None
    r["forbidden"] = sorted([*r["forbidden"], cands[0]])
    recs[-1]["totals"]["known_forbidden"] += 1  # as a careful forger would
    return recs


@pytest.mark.parametrize("name", ["two-link-detour", "three-link-clutter", "four-joint-maze"])
def test_renamed_robot_kind_does_not_hide_a_forged_reading(traces: Traces, name: str) -> None:
    """docs/accepted.md G4, C5: a world the verifier cannot judge is no acceptance.

    Renaming ``robot.kind`` used to switch ground truth off, so a forged reading passed.
    Now the trace is REJECTED (ground-truth, no-world); with --no-world the verdict is
    what the proof alone says, the same as for the trace with its own kind.
    """
    forged = forge_unseen_reading(clone(traces[name]))
    assert forged is not None, "no point to forge"
    caught = verify(forged)
    assert ("ground-truth", "sensor-false") in checks(caught)
    renamed = clone(forged)
    renamed[0]["scenario"]["robot"] = {**renamed[0]["scenario"]["robot"], "kind": "hexapod"}
    report = verify(renamed)
    assert not report.accepted
    hits = [v for v in report.violations if (v.invariant, v.check) == ("ground-truth", "no-world")]
    assert len(hits) == 1 and hits[0].seq is None
    assert "'hexapod'" in hits[0].message and "--no-world" in hits[0].message
    assert "relative to its sensor readings" in hits[0].message
    alone = verify(renamed, world=False)
    own_kind = verify(forged, world=False)
    assert alone.accepted and own_kind.accepted, "the forged reading is consistent"
    assert not alone.ground_truth and "ground truth skipped: --no-world" in alone.notes


@MUTATION
@given(data=st.data())
def test_renamed_robot_kind_with_world_off_is_the_proof_alone(traces: Traces,
                                                             data: st.DataObject) -> None:
    """With --no-world, the robot kind's name changes nothing: the proof alone decides."""
    name = data.draw(st.sampled_from(sorted(traces)))
    recs = flip_reading(clone(traces[name]), data)
    assert recs is not None
    renamed = clone(recs)
    renamed[0]["scenario"]["robot"] = {**renamed[0]["scenario"]["robot"], "kind": "real-robot"}
    assert ("ground-truth", "no-world") in checks(verify(renamed))
    alone, own = verify(renamed, world=False), verify(recs, world=False)
    assert alone.accepted == own.accepted
    assert [(v.invariant, v.check, v.seq) for v in alone.violations] == [
        (v.invariant, v.check, v.seq) for v in own.violations]
