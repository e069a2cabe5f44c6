"""Trace helpers: produce traces with the reference, edit them, check them.

The tests may use the producer (that is what they test the verifier against); the
verifier itself may not (tests/test_architecture.py).
"""

from __future__ import annotations

import copy
import functools
import json
import subprocess
import sys
from collections.abc import Iterable
from pathlib import Path
from typing import Any

from hypothesis import assume
from hypothesis import strategies as st

import graspcert
from graspcert import verifier
from graspcert.reference.scenario import Scenario, ScenarioError, parse
from tests.support import EXAMPLES, ROOT, subprocess_env
from tests.support.strategies import arm_scenarios, cspace_scenarios

Record = dict[str, Any]


@functools.cache
def builtin(name: str) -> Scenario:
    """A built-in scenario, loaded once per test process (``graspcert.load_scenario``):
    panda-shelf's load, the walk that finds its B_T, takes seconds, and several tests
    run it.  A Scenario is frozen and a run changes nothing of its world but the exact
    path's counters, so the tests that only run and read it share one; a test that
    counts on fresh counters, or edits a scenario, loads its own."""
    return graspcert.load_scenario(name)


def produce(sc: Scenario, path: Path) -> list[Record]:
    """Run the reference on a scenario; return the trace's records."""
    graspcert.run(sc, path)
    return read(path)


def read(path: Path) -> list[Record]:
    return [json.loads(line) for line in path.read_text("utf-8").splitlines()]


def example(name: str) -> list[Record]:
    """A fresh copy of the records of ``traces/examples/<name>.jsonl``."""
    return read(EXAMPLES / f"{name}.jsonl")


def lines(records: Iterable[Record]) -> list[str]:
    return [json.dumps(r, separators=(",", ":")) for r in records]


def verify(records: Iterable[Record], world: bool = True) -> verifier.Report:
    return verifier.check_lines(lines(records), world=world)


def invariants(report: verifier.Report) -> set[str]:
    return {v.invariant for v in report.violations}


def checks(report: verifier.Report) -> set[tuple[str, str | None]]:
    """The (invariant, check) pairs of a report's violations."""
    return {(v.invariant, v.check) for v in report.violations}


def explain(report: verifier.Report, most: int = 5) -> str:
    """The first violations of a report, on one line (for an assertion's message)."""
    return "; ".join(f"{v.invariant}@{v.seq}: {v.message}" for v in report.violations[:most])


def verify_cli(*args: str, timeout: float = 120) -> subprocess.CompletedProcess[str]:
    """``python -m graspcert.verifier ARGS``, run from the repository as a user runs it."""
    return subprocess.run([sys.executable, "-m", "graspcert.verifier", *args],
                          capture_output=True, text=True, cwd=ROOT, env=subprocess_env(),
                          timeout=timeout)


def renumber(records: list[Record]) -> list[Record]:
    """Give the events seq 1, 2, 3, ... again (after an insertion or deletion)."""
    out = [records[0]]
    for i, r in enumerate(records[1:], start=1):
        out.append({**r, "seq": i})
    return out


def clone(records: list[Record]) -> list[Record]:
    return copy.deepcopy(records)


# ------------------------------------------------------------------------ replaying a trace


def replay(records: list[Record]) -> list[dict[str, Any]]:
    """For each record: the state *before* it (robot, B_T, q^T, known set, plan).

    A plain re-reading of a trace that is known to be valid, so the mutation tests can
    pick meaningful corruptions; it checks nothing.
    """
    hdr = records[0]
    memory = hdr["scenario"]["options"]["memory"]
    pos = tuple(hdr["q0"])
    bt = [tuple(t) for t in hdr["targets"]]
    known: set[tuple[int, ...]] = set()
    learned: set[tuple[int, ...]] = set()
    q_t = None
    plan: list[tuple[int, ...]] | None = None
    out = []
    for r in records:
        out.append({"robot": pos, "B_T": list(bt), "q_T": q_t, "known": set(known),
                    "learned": set(learned), "plan": plan})
        t = r.get("type")
        if t == "select":
            q_t = tuple(r["target"])
        elif t == "algorithm1" and memory == "per-call":
            known = set()
        elif t == "sense":
            pts = {tuple(p) for p in r["forbidden"]}
            known |= pts
            learned |= pts
        elif t in ("procedure1", "procedure2"):
            gone = {tuple(p) for p in (r["removed"] if t == "procedure1" else [r["removed"]])}
            bt = [p for p in bt if p not in gone]
        elif t == "plan":
            plan = [tuple(p) for p in r["path"]] if r["result"] == "path" else None
        elif t == "moves":
            pos = tuple(r["points"][-1])
    return out


def ball(records: list[Record], at: list[int]) -> list[list[int]]:
    """Y(at) from the header's stencil, clipped to X."""
    hdr = records[0]
    dims = hdr["scenario"]["space"]["points"]
    out = []
    for d in hdr["stencil"]:
        p = [a + b for a, b in zip(at, d, strict=True)]
        if all(0 <= k < m for k, m in zip(p, dims, strict=True)):
            out.append(p)
    return sorted(out)


# ------------------------------------------------------------------------ random worlds


def cspace_worlds() -> st.SearchStrategy[dict[str, Any]]:
    """Small random configuration-space worlds of 2 or 3 joints (the oracle tests')."""
    return cspace_scenarios(dims=(2, 3))


def arm_worlds() -> st.SearchStrategy[dict[str, Any]]:
    """Small random planar arms of 2 or 3 links (the oracle tests')."""
    return arm_scenarios()


def scenario(spec: dict[str, Any]) -> Scenario:
    return parse(spec)


def drawn_scenario(spec: dict[str, Any]) -> Scenario:
    """The scenario of a spec hypothesis drew; a spec the scenario parser refuses is
    drawn again (``assume``).  The generator's strategies (cspace_worlds, arm_worlds) only
    give scenes that load; a test's own strategy may not."""
    try:
        return parse(spec)
    except ScenarioError:
        assume(False)
        raise
