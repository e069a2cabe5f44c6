"""Property tests: the Algorithm's final claim equals an omniscient search.

For random configuration-space worlds (2 to 4 joints, both adjacencies, both memory
modes, both target rules) and random 2- and 3-link arms, the run must
* claim "grasped" exactly when some target lies in the truly free component of q0,
* grasp only at a truly free target of the initial B_T, reached by a connected
  trajectory of truly free points from q0, and
* write a trace whose every record validates against the JSON Schema.
"""

from __future__ import annotations

import itertools
from typing import Any

import jsonschema
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings

from graspcert.reference.algorithm import Run
from graspcert.reference.scenario import Scenario, parse
from graspcert.traces.io import TraceWriter, schema
from tests.support.oracle import free_component
from tests.support.strategies import arm_scenarios, cspace_scenarios

VALIDATOR = jsonschema.Draft202012Validator(schema())
SETTINGS = settings(max_examples=120, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow])


def _run(sc: Scenario) -> tuple[Any, list[dict[str, Any]]]:
    records: list[dict[str, Any]] = []
    res = Run(sc, TraceWriter(None, observers=[records.append])).algorithm()
    return res, records


def _check_against_oracle(sc: Scenario) -> None:
    res, records = _run(sc)
    reachable = free_component(sc)
    expect = any(t in reachable for t in sc.targets)
    assert res.claim == ("grasped" if expect else "cannot-grasp")

    trajectory = [sc.q0]
    for r in records:
        VALIDATOR.validate(r)
        if r["type"] == "moves":
            trajectory.extend(tuple(p) for p in r["points"])
    lat = sc.lattice
    for a, b in itertools.pairwise(trajectory):
        assert lat.adjacent(a, b), f"trajectory jumps from {a} to {b}"
    forb = sc.world.forbidden(np.array(trajectory, dtype=np.int64))
    assert not forb.any(), "the robot entered a truly forbidden point"
    if res.claim == "grasped":
        assert res.grasp in sc.targets
        assert res.grasp in reachable
        assert trajectory[-1] == res.grasp
    end = records[-1]
    assert end["type"] == "end" and end["claim"] == res.claim
    assert [r.get("seq") for r in records[1:]] == list(range(1, len(records)))


@SETTINGS
@given(cspace_scenarios())
def test_cspace_claim_matches_omniscient_search(data: dict[str, Any]) -> None:
    _check_against_oracle(parse(data))


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(arm_scenarios())
def test_planar_arm_claim_matches_omniscient_search(data: dict[str, Any]) -> None:
    _check_against_oracle(parse(data))


@SETTINGS
@given(cspace_scenarios(dims=(2, 3)))
def test_path_changing_points_distinct_and_paths_avoid_known(data: dict[str, Any]) -> None:
    """The proof's two facts, observed on the trace: stops are distinct within an
    Algorithm 1 call (across calls too with persistent memory), and every plan
    avoids every point reported forbidden before it."""
    sc = parse(data)
    _, records = _run(sc)
    persistent = sc.options.memory == "persistent"
    known: set[tuple[int, ...]] = set()
    stops: set[tuple[int, ...]] = set()
    for r in records:
        if r["type"] == "algorithm1" and not persistent:
            known, stops = set(), set()
        elif r["type"] == "sense":
            known |= {tuple(p) for p in r["forbidden"]}
        elif r["type"] == "plan" and r["result"] == "path":
            assert not known & {tuple(p) for p in r["path"]}
        elif r["type"] == "blocked":
            at = tuple(r["at"])
            assert at not in stops
            stops.add(at)
            assert len(stops) <= len(known) + 1


@pytest.mark.parametrize("memory", ["persistent", "per-call"])
def test_memory_modes_agree_on_the_claim(memory: str) -> None:
    from graspcert import load_scenario

    for name in ("two-link-detour", "walled-target", "sealed-start"):
        sc = load_scenario(name).with_options(memory=memory)
        res, _ = _run(sc)
        assert res.claim == _run(load_scenario(name))[0].claim
