"""Invariant 4, ``static-world`` (docs/invariants.md; docs/accepted.md A3): the readings
never contradict each other or the motion.

Forged traces built from traces/examples/*.jsonl: a point the robot stood on (q0
included) reported forbidden later, and a point inside an earlier sensor ball
reported forbidden after that ball called it allowed, on a lattice whose steps
underflow float64.
"""

from __future__ import annotations

import copy

import pytest

from tests.support.traces import Record, checks, example, renumber, verify


def sealed_in(memory: str = "persistent") -> list[Record]:
    """two-link-reach: the robot walks 6 moves, then a sense reports a point it walked
    through forbidden, sealing it in; every target is then 'proved' unreachable."""
    recs = example("two-link-reach")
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
    return renumber([hdr, *ev])


@pytest.mark.parametrize("memory", ["persistent", "per-call"])
def test_visited_point_reported_forbidden(memory: str) -> None:
    """A point the robot walked through, reported forbidden by a later reading, seals
    it in; the trace is rejected (static-world, visited) with ground truth or without
    it, and for a robot kind the verifier cannot judge."""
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


def test_q0_reported_forbidden_later() -> None:
    """q0 counts as stood on: a later reading that reports it forbidden is
    (static-world, visited), named at q0."""
    recs = example("two-link-reach")
    hdr = recs[0]
    path = recs[5]["path"]
    q0 = hdr["q0"]
    ev = copy.deepcopy(recs[1:6])
    ev.append({"type": "moves", "points": [path[1]]})
    ev.append({"type": "blocked", "at": path[1], "next": path[2]})
    ev.append({"type": "sense", "at": path[1], "forbidden": sorted([q0, path[2]])})
    report = verify(renumber([hdr, *ev]), world=False)
    hits = [v for v in report.violations if (v.invariant, v.check) == ("static-world", "visited")]
    assert hits and hits[0].point == q0


@pytest.mark.parametrize("tall", [6, 1 << 24])
def test_sensor_ball_membership_is_exact_for_tiny_steps(tall: int) -> None:
    """Steps of 1e-170: squares underflow in float64, so ball membership must be exact.

    (2,1) is outside Y((0,0)) (5 > 4 steps squared); a float test that underflows to 0
    would call it inside and report a false 'stays-allowed'.  On a lattice of 6 x 2^24
    points (over Centres.MAX_MARKS) the centres answer, not a byte per point.
    """
    recs = example("sealed-start")
    hdr = recs[0]
    sc = hdr["scenario"]
    sc["space"] = {"lower": [0.0, 0.0], "upper": [5e-170, float(f"{tall - 1}e-170")],
                   "points": [6, tall], "adjacency": "axis"}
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
    report = verify(renumber([hdr, *ev]), world=False)
    assert report.accepted, [v.message for v in report.violations]
    # and a point truly inside the earlier ball is still caught
    ev[7]["forbidden"] = [[1, 0], [2, 1]]
    report = verify(renumber([hdr, *ev]), world=False)
    assert ("static-world", "stays-allowed") in checks(report)
