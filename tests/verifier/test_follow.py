"""Invariant 6, ``follow`` (docs/invariants.md; docs/accepted.md A3, G3): the robot
follows its plan and never enters a point reported forbidden.

A forged trace built from traces/examples/two-link-detour.jsonl.
"""

from __future__ import annotations

import copy

from tests.support.traces import checks, example, verify


def test_point_reported_forbidden_is_never_entered() -> None:
    """The converse: a point reported forbidden may never be entered later (follow)."""
    recs = example("two-link-detour")
    i = next(k for k, r in enumerate(recs) if r.get("type") == "sense" and r["forbidden"])
    bad = recs[i]["forbidden"][0]
    j = next(k for k in range(i, len(recs)) if recs[k].get("type") == "moves")
    forged = copy.deepcopy(recs)
    forged[j]["points"] = [bad, *forged[j]["points"]]
    report = verify(forged, world=False)
    assert ("follow", "enters-known") in checks(report)
