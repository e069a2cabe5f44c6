"""Random 3- and 4-joint spatial chains: the claim equals an omniscient search, and the
independent verifier ACCEPTS the trace (the bar the `urdf` robot kind was built to).

Each example writes a random URDF chain and a scenario using it (tests/support/
strategies.py), runs the reference, and checks that

* the claim is "grasped" exactly when some target of B_T lies in the truly free
  component of q0 (full-knowledge breadth-first search over the whole lattice),
* a "grasped" run ends on a truly free target it reached through free points, and
* the verifier, with its own URDF reader, kinematics and geometry, accepts the trace
  with ground truth on.
"""

from __future__ import annotations

import itertools
from typing import Any

import numpy as np
from hypothesis import HealthCheck, given, settings

from graspcert import verifier
from graspcert.reference.algorithm import Run
from graspcert.traces.io import TraceWriter
from tests.support.agree import load_chain
from tests.support.oracle import free_component
from tests.support.strategies import spatial_chains
from tests.support.traces import explain, lines

SETTINGS = settings(max_examples=30, deadline=None, derandomize=True,
                    suppress_health_check=[HealthCheck.filter_too_much, HealthCheck.too_slow])


@SETTINGS
@given(spatial_chains())
def test_spatial_claim_matches_omniscient_search_and_is_accepted(chain: dict[str, Any]) -> None:
    sc = load_chain(chain)
    records: list[dict[str, Any]] = []
    res = Run(sc, TraceWriter(None, observers=[records.append])).algorithm()
    reachable = free_component(sc)
    expect = any(t in reachable for t in sc.targets)
    assert res.claim == ("grasped" if expect else "cannot-grasp")
    trajectory = [sc.q0] + [tuple(p) for r in records if r["type"] == "moves"
                            for p in r["points"]]
    for a, b in itertools.pairwise(trajectory):
        assert sc.lattice.adjacent(a, b)
    assert not sc.world.forbidden(np.array(trajectory, dtype=np.int64)).any()
    if res.claim == "grasped":
        assert res.grasp in reachable and trajectory[-1] == res.grasp
    report = verifier.check_lines(lines(records))
    assert report.accepted, explain(report)
