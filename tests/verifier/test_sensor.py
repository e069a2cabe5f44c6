"""Invariant 3, ``sensor``, at the header (docs/invariants.md; docs/accepted.md A1): the
stencil is exactly the sensor ball, and a huge ball or offset is answered quickly and
cleanly, never a hang or a crash.

Forged traces built from traces/examples/*.jsonl.
"""

from __future__ import annotations

import json
from pathlib import Path

from graspcert.verifier.header import ball_gap
from graspcert.verifier.lattice import Ball, Lattice
from tests.support.traces import checks, example, verify, verify_cli


def test_huge_sensor_ball_answers_quickly(tmp_path: Path) -> None:
    """A sensor radius of 1e12 on a 2^31 x 2^31 lattice: the stencil check answers
    within the command's 20 s (not the whole ball), and the ball itself answers within
    its limit."""
    recs = example("sealed-start")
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
    res = verify_cli(str(path), timeout=20)
    assert res.returncode in (1, 2) and "Traceback" not in res.stderr
    assert "header.stencil: not the whole ball" in res.stderr
    # and the ball itself answers within its limit
    lat = Lattice((0.0, 0.0), (float(big - 1),) * 2, (big, big), "axis")
    ball = Ball.of(lat, 1e12)
    assert ball_gap(ball, [(0, 0)]) is not None
    assert ball_gap(ball, hdr["stencil"] and [tuple(d) for d in hdr["stencil"]]) is not None


def test_huge_stencil_offset_is_rejected_not_a_crash() -> None:
    """A stencil offset beyond int64 (10^30, -10^30, 2^63) is (sensor, stencil), not an
    exception."""
    for k in (10**30, -(10**30), 2**63):
        recs = example("two-link-detour")
        recs[0]["stencil"] = sorted([*recs[0]["stencil"], [k, 0]])  # a set, in order
        report = verify(recs)
        assert not report.accepted and ("sensor", "stencil") in checks(report)
