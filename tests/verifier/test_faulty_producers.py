"""Faulty producers: variants of the reference with one part broken; their traces are rejected.

The spatial (urdf) built-ins take part too: the UR5 in its crate and the UR5 whose
wrist folds into its forearm.

The faults live here, in the test code (subclasses and wrappers of the reference's
parts); the reference itself is untouched.  A faulty run may never end (a planner
that forgets what it knows can walk into the same wall forever), so each run is cut
after a fixed number of events (CAP); the cut trace is then also truncated.
"""

from __future__ import annotations

import contextlib
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import graspcert
from graspcert.reference.algorithm import Run
from graspcert.reference.lattice import IntArray, Point
from graspcert.reference.planner import AStarPlanner, Unreachable
from graspcert.reference.planner import Path as PlannedPath
from graspcert.reference.scenario import Scenario
from graspcert.reference.sensor import Sensor
from graspcert.traces.io import TraceWriter
from tests.support.traces import explain, invariants, read, verify

# Every fault here shows in the first 20 events of its trace (the first violation of the
# invariant each test names is at seq 3 to 18 in every case, with the world and without),
# and the runs that end by themselves end within 250 events: a cut at 300 leaves all of
# them whole and the looping ones 15 times what their faults need (it was 3000: most of
# the 45 s this file took went to looping and checking, the UR5s most)
CAP = 300


class _Enough(Exception):
    pass


class CappedWriter(TraceWriter):
    """A trace writer that stops the run after CAP events (a faulty run may loop)."""

    def emit(self, kind: str, **fields: Any) -> None:
        if self.seq >= CAP:
            raise _Enough
        super().emit(kind, **fields)


def run_faulty(sc: Scenario, path: Path, *, planner: AStarPlanner | None = None,
               sensor: type[Sensor] | None = None, run_class: type[Run] = Run) -> list[
                   dict[str, Any]]:
    with CappedWriter(path) as w:
        r = run_class(sc, w, planner=planner)
        if sensor is not None:
            r.sensor = sensor(sc.lattice, sc.world, sc.stencil)
        with contextlib.suppress(_Enough):
            r.algorithm()
    return read(path)


class IgnoresKnown(AStarPlanner):
    """PI that plans as if nothing were known to be forbidden."""

    def plan(self, start: Point, target: Point, known: set[int]) -> PlannedPath | Unreachable:
        return super().plan(start, target, set())


class GivesUpEarly(AStarPlanner):
    """PI that declares every target farther than a few moves unreachable, with a
    certificate of just its start (which is not closed)."""

    def plan(self, start: Point, target: Point, known: set[int]) -> PlannedPath | Unreachable:
        result = super().plan(start, target, known)
        if isinstance(result, PlannedPath) and len(result.points) > 4:
            return Unreachable("start", [start], 1)
        return result


class MissesPoints(Sensor):
    """A sensor that loses every other forbidden point it should report."""

    def sense(self, c: tuple[int, ...]) -> IntArray:
        q = super().sense(c)
        return q[1::2] if len(q) > 1 else q[:0]


class Lossy(Sensor):
    """A sensor whose reading drops the points nearest to the robot."""

    def sense(self, c: tuple[int, ...]) -> IntArray:
        q = super().sense(c)
        d = np.abs(q - np.asarray(c)[None, :]).sum(axis=1) if len(q) else np.zeros(0)
        return q[d > 1]


class PrunesTooMuch(Run):
    """Procedure1 that also drops the first target it was not told about."""

    def procedure1(self, q_forbidden: IntArray) -> None:
        q_set = {tuple(int(v) for v in row) for row in q_forbidden.tolist()}
        removed = [t for t in self.targets if t in q_set]
        rest = [t for t in self.targets if t not in q_set]
        if rest:
            removed = [t for t in self.targets if t in q_set or t == rest[0]]
        gone = set(removed)
        self.targets = [t for t in self.targets if t not in gone]
        self.trace.emit("procedure1", removed=[list(t) for t in removed],
                        n_bt=len(self.targets))


def rejected_for(recs: list[dict[str, Any]], invariant: str, world: bool = True) -> None:
    """The trace is REJECTED, and ``invariant`` is among the ones it breaks."""
    report = verify(recs, world=world)
    assert not report.accepted
    assert invariant in invariants(report), explain(report, 4)


@pytest.mark.parametrize("name", ["two-link-detour", "four-joint-maze", "walled-target",
                                  "ur5-enclosed"])
def test_planner_that_ignores_known_q(name: str, tmp_path: Path) -> None:
    sc = graspcert.load_scenario(name)
    recs = run_faulty(sc, tmp_path / "t.jsonl", planner=IgnoresKnown(sc.lattice))
    rejected_for(recs, "plan")


@pytest.mark.parametrize("sensor", [MissesPoints, Lossy])
@pytest.mark.parametrize("name", ["two-link-detour", "sealed-start", "four-joint-maze",
                                  "ur5-self-collision"])
def test_sensor_that_misses_points(name: str, sensor: type[Sensor], tmp_path: Path) -> None:
    sc = graspcert.load_scenario(name)
    recs = run_faulty(sc, tmp_path / "t.jsonl", sensor=sensor)
    rejected_for(recs, "ground-truth")
    blind = verify(recs, world=False)  # without the world the proof itself still fails
    assert invariants(blind) - {"format"}, explain(blind, 4)


@pytest.mark.parametrize("name", ["two-link-detour", "walled-target", "three-link-clutter",
                                  "ur5-enclosed"])
def test_planner_that_gives_up_early(name: str, tmp_path: Path) -> None:
    sc = graspcert.load_scenario(name)
    recs = run_faulty(sc, tmp_path / "t.jsonl", planner=GivesUpEarly(sc.lattice))
    rejected_for(recs, "certificate")


@pytest.mark.parametrize("name", ["colliding-object", "two-link-detour", "sealed-start",
                                  "ur5-enclosed"])
def test_procedure1_that_prunes_too_much(name: str, tmp_path: Path) -> None:
    sc = graspcert.load_scenario(name)
    recs = run_faulty(sc, tmp_path / "t.jsonl", run_class=PrunesTooMuch)
    rejected_for(recs, "pruning")


def test_faithful_wrappers_are_accepted(tmp_path: Path) -> None:
    """The harness itself is sound: unbroken subclasses give accepted traces."""
    sc = graspcert.load_scenario("two-link-detour")

    class Same(AStarPlanner):
        pass

    recs = run_faulty(sc, tmp_path / "t.jsonl", planner=Same(sc.lattice), sensor=Sensor)
    assert recs[-1]["type"] == "end"
    report = verify(recs)
    assert report.accepted, explain(report, 4)
