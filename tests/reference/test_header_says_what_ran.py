"""A trace header says what actually ran (issue 22): run options replaced on the
``Scenario`` dataclass, without touching its ``spec`` mapping, are the options the header
names, and the verifier checks the run against them."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import pytest

import graspcert
from graspcert import verifier
from graspcert.reference.scenario import Options


@pytest.mark.parametrize("options", [Options(planner="astar"),
                                     Options(memory="per-call", target_order="nearest"),
                                     Options(memory="per-call", planner="astar")])
def test_replaced_options_are_the_headers(tmp_path: Path, options: Options) -> None:
    sc = graspcert.load_scenario("sealed-start")
    assert sc.options == Options()  # the defaults, in the spec mapping too
    swapped = dataclasses.replace(sc, options=options)
    trace = tmp_path / "t.jsonl"
    graspcert.run(swapped, trace)
    header = json.loads(trace.read_text("utf-8").splitlines()[0])
    assert header["scenario"]["options"] == options.as_dict()
    assert verifier.check(trace).accepted
    # the same options by the documented route give the same trace
    again = tmp_path / "again.jsonl"
    graspcert.run(sc.with_options(**options.as_dict()), again)
    assert again.read_text("utf-8") == trace.read_text("utf-8")
