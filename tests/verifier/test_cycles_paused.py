"""The cycle collector is paused only while a trace is read (docs/verifier.md, "Python's
cycle collector is paused"): restored after an accepted, a rejected and a refused trace,
left off when the caller had it off, and the pass leaves no cyclic garbage behind."""

from __future__ import annotations

import gc
from pathlib import Path

import pytest

from graspcert import verifier
from tests.support import ROOT

EXAMPLE = ROOT / "traces" / "examples"


def _a_trace() -> Path:
    return sorted(EXAMPLE.glob("*.jsonl"))[0]


def test_collector_on_after_each_kind_of_check(tmp_path: Path) -> None:
    assert gc.isenabled()
    assert verifier.check(_a_trace()).accepted
    assert gc.isenabled()
    lines = _a_trace().read_text("utf-8").splitlines()
    assert not verifier.check_lines([lines[0], lines[2]]).accepted  # seq 1 missing
    assert gc.isenabled()
    bad = tmp_path / "bad.jsonl"
    bad.write_text("[1, 2]\n", "utf-8")
    with pytest.raises(verifier.UnusableTrace):
        verifier.check(bad)
    assert gc.isenabled()


def test_collector_left_off_when_it_was_off() -> None:
    gc.disable()
    try:
        verifier.check(_a_trace())
        assert not gc.isenabled()
    finally:
        gc.enable()


def test_the_pass_makes_no_cycles() -> None:
    """With the collector paused, garbage in cycles would accumulate: there is none."""
    for trace in sorted(EXAMPLE.glob("*.jsonl"))[:4]:
        gc.collect()
        verifier.check(trace)
        assert gc.collect() == 0, trace.name
