"""The paper's Algorithm, Algorithm 1, Procedure1 and Procedure2, step by step.

Read this beside the paper: each function is one of its programs and each STEP is a
labelled block.  Every action that the proof relies on is written to the trace
(:class:`graspcert.traces.io.TraceWriter`) as it happens; the verifier re-checks them.

The programs, restated in this project's words as numbered lines.  The code below
and the verifier's checks (verifier/kernel.py) cite these labels (M the Algorithm, B
Algorithm 1, P the Procedures, T the Theorem's proof); the paper's own step names are in
brackets.

  The Algorithm: grasp the object at some point of B_T, or prove that none can be.
    M0  If B_T is empty, stop: the object cannot be grasped.  Else let q^T be the
        first point of B_T.                                   [opening]
    M1  The robot stands at q^c.  Run Algorithm 1 from q^c towards q^T.  If it
        finds q^T not forbidden, stop: grasped at the point reached.     [STEP 1]
    M2  If B_T is now empty, stop: the object cannot be grasped.  Else let q^T
        be the first point of B_T and go to M1.                          [STEP 2]

  Algorithm 1 (from q^c towards q^T): is q^T reachable?
    B0  n := 0, q^n := q^c.
    B1  The robot stands at the path-changing point q^n.  The sensor reports
        which points of the ball Y(q^n) are forbidden: Q(q^n).           [STEP 1]
    B2  Procedure1 drops the points of Q(q^n) from B_T.  If B_T is empty, or q^T
        was dropped, return "q^T forbidden".                             [STEP 2]
    B3  PI plans a path L(q^n, q^T) inside X that avoids every forbidden point
        known so far (Q(q^0) ∪ … ∪ Q(q^n)).  If there is none, Procedure2 drops
        q^T from B_T; return "q^T forbidden".                            [STEP 3]
    B4  The robot follows L(q^n, q^T), looking at each next point:       [STEP 4]
    B4.1    on reaching a point of B_T, that point becomes q^T; return
            "q^T not forbidden";
    B4.2    when the next point is forbidden, the robot stops there, at q*:
            n := n + 1, q^n := q*; go to B1.

  P1  Procedure1(B_T, N_BT, Q): remove from B_T the points that lie in Q, keep the
      others in order, N_BT := how many are left.     [preliminary condition 7]
  P2  Procedure2(B_T, N_BT, q^T): remove q^T from B_T likewise.       [condition 8]

  Why it ends (the Theorem's proof): T1 two path-changing points of one Algorithm 1
  call are distinct, since the later one's blocked neighbour was known when the path
  through it was planned otherwise; T2 so there are finitely many, X being a finite
  lattice here; T3 each Algorithm 1 call removes q^T from B_T or grasps, so M1 runs
  at most N_BT times; T4 a "forbidden" answer is true of q^T as seen from q^0 too
  (Note 2: the robot reached q^c through allowed points).

Choices the paper leaves open (documented in docs/model.md):

* the known forbidden set persists across Algorithm 1 calls (``memory =
  "persistent"``, the world is static); ``"per-call"`` keeps only the union of
  Q(q^i) of the current call, as the paper's STEP 3 literally says;
* the robot probes the next point of its path before each move (STEP 4 case 2).
  The code probes the whole remaining path in one vectorised call and then acts
  on the answers in order, stopping at the first forbidden point; the world is
  static (preliminary conditions 3 and 4), so this is the same as probing one
  point at a time, and only the points up to the stop are acted on or traced;
* STEP 4 case 1 also counts the point the robot stands on when it starts to follow
  a path (this matters only when q0 itself is in B_T);
* ``target_order = "nearest"`` picks the target of B_T closest in moves to the
  robot instead of the first (an option beyond the paper);
* ``planner`` names PI's search (``adaptive``, the default, or ``astar``, reference/planner.py);
  the paper asks only for a planner on known information.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from graspcert.reference import __version__
from graspcert.reference.lattice import IntArray, Lattice, Point, exact, nearest_float
from graspcert.reference.planner import (
    AdaptivePlanner,
    AStarPlanner,
    Path,
    Unreachable,
    make_planner,
)
from graspcert.reference.scenario import Scenario
from graspcert.reference.sensor import Sensor
from graspcert.traces.io import TraceWriter

PRODUCER = "graspcert.reference"


def _pt(p: Point) -> list[int]:
    return list(p)


def _pts(rows: IntArray | list[Point]) -> list[list[int]]:
    if isinstance(rows, np.ndarray):
        out: list[list[int]] = rows.tolist()
        return out
    return [list(p) for p in rows]


@dataclass
class Counts:
    """What the run did, for the ``end`` record and the command line."""

    moves: int = 0
    path_changes: int = 0
    sensor_calls: int = 0
    plans: int = 0
    algorithm1_calls: int = 0

    def as_dict(self) -> dict[str, int]:
        return dict(self.__dict__)


@dataclass(frozen=True)
class RunResult:
    """What a run did: its claim, its counts, and the robot's trajectory."""

    claim: str  # "grasped" or "cannot-grasp"
    grasp: Point | None
    counts: Counts
    known_forbidden: int
    targets_left: int
    events: int
    trajectory: tuple[Point, ...] = ()  # q0, then every lattice point moved into, in order
    lattice: Lattice | None = field(default=None, repr=False, compare=False)

    def joint_values(self) -> list[tuple[float, ...]]:
        """The trajectory as joint values: each ``lower + k * step`` exactly, then the
        nearest float64 (the lattice's decimals, docs/model.md)."""
        if self.lattice is None:
            return []
        lows = [exact(x) for x in self.lattice.lower]
        steps = self.lattice.steps
        return [tuple(nearest_float(lo + k * st) for lo, k, st in zip(lows, p, steps,
                                                                        strict=True))
                for p in self.trajectory]


@dataclass
class Run:
    """One execution of the Algorithm: the robot's state and the pieces it calls."""

    scenario: Scenario
    trace: TraceWriter
    planner: AStarPlanner | AdaptivePlanner | None = None
    on_progress: Callable[[Run], None] | None = None
    position: Point = ()
    targets: list[Point] = field(default_factory=list)  # B_T, in order
    known: set[int] = field(default_factory=set)  # flat indices of known forbidden points
    learned: set[int] = field(default_factory=set)  # everything ever sensed forbidden
    counts: Counts = field(default_factory=Counts)
    trajectory: list[Point] = field(default_factory=list)  # q0, then every move

    def __post_init__(self) -> None:
        sc = self.scenario
        self.lattice = sc.lattice
        self.sensor = Sensor(sc.lattice, sc.world, sc.stencil)
        if self.planner is None:
            self.planner = make_planner(sc.options.planner, sc.lattice)
        self.position = sc.q0
        self.trajectory = [sc.q0]
        self.targets = list(sc.targets)

    # ------------------------------------------------------------------ the Algorithm

    def algorithm(self) -> RunResult:
        """The Algorithm: explore the targets of B_T one Algorithm 1 call at a time."""
        self.trace.header(self._header())
        if not self.targets:  # M0: N_BT = 0, the object cannot be grasped
            return self._end("cannot-grasp", None)
        q_t = self._select_target()
        while True:
            # M1 (STEP 1): from the current configuration q^c, ask Algorithm 1 about q^T.
            forbidden, reached = self.algorithm1(self.position, q_t)
            if not forbidden:
                return self._end("grasped", reached)
            # M2 (STEP 2): B_T empty -> the object cannot be grasped; else next target.
            if not self.targets:
                return self._end("cannot-grasp", None)
            q_t = self._select_target()

    def _select_target(self) -> Point:
        """M0, M2: q^T := the first point of B_T (or, as an option, the nearest)."""
        index = 0
        if self.scenario.options.target_order == "nearest":
            dist = [self.lattice.distance(self.position, t) for t in self.targets]
            index = dist.index(min(dist))
        q_t = self.targets[index]
        self.trace.emit("select", target=_pt(q_t), index=index, n_bt=len(self.targets))
        return q_t

    # ---------------------------------------------------------------- Algorithm 1

    def algorithm1(self, q_c: Point, q_t: Point) -> tuple[bool, Point | None]:
        """Algorithm 1(q^n, q^T, B_T, N_BT): is q^T reachable from q^c?

        Returns (target_point_is_forbidden, the target reached or None).
        """
        self.counts.algorithm1_calls += 1
        self.trace.emit("algorithm1", call=self.counts.algorithm1_calls,
                        **{"from": _pt(q_c)}, target=_pt(q_t))
        if self.scenario.options.memory == "per-call":
            self.known = set()  # the union in STEP 3 runs over this call's q^i only
        q_n = q_c  # B0: n := 0, q^n := q^c
        while True:
            # B1 (STEP 1): the robot is at the path-changing point q^n; SS reports Q(q^n).
            q_forbidden = self._sense(q_n)
            # B2 (STEP 2): Procedure1 drops the targets in Q(q^n).
            self.procedure1(q_forbidden)
            if not self.targets or q_t not in self.targets:
                return True, None
            # B3 (STEP 3): PI plans L(q^n, q^T) avoiding the known forbidden points.
            plan = self._plan(q_n, q_t)
            if not isinstance(plan, Path):
                self.procedure2(q_t)
                return True, None
            # B4 (STEP 4): follow L(q^n, q^T) point by point.
            reached, stop = self._follow(plan.points)
            if reached is not None:  # B4.1 (case 1): a target of B_T is reached
                return False, reached
            assert stop is not None
            q_n = stop  # B4.2 (case 2): n := n + 1, q^n := q*; back to B1
            if self.on_progress is not None:
                self.on_progress(self)

    def _sense(self, c: Point) -> IntArray:
        """B1 (STEP 1 of Algorithm 1): one sensor call; Q(c) joins the known set."""
        q = self.sensor.sense(c)
        self.counts.sensor_calls += 1
        flats = self.lattice.flat_many(q).tolist()
        self.known.update(flats)
        self.learned.update(flats)
        self.trace.emit("sense", at=_pt(c), forbidden=_pts(q))
        return q

    def _plan(self, q_n: Point, q_t: Point) -> Path | Unreachable:
        """B3 (STEP 3 of Algorithm 1): PI on known information, logged with its evidence."""
        assert self.planner is not None
        self.counts.plans += 1
        result = self.planner.plan(q_n, q_t, self.known)
        ends = {"from": _pt(q_n), "to": _pt(q_t)}
        if isinstance(result, Path):
            self.trace.emit("plan", **ends, result="path", path=_pts(result.points),
                            expanded=result.expanded)
        else:
            self.trace.emit("plan", **ends, result="unreachable",
                            certificate={"contains": result.contains,
                                         "points": _pts(result.points)},
                            expanded=result.expanded)
        return result

    def _follow(self, path: list[Point]) -> tuple[Point | None, Point | None]:
        """B4 (STEP 4 of Algorithm 1): move along the path, probing each next point.

        The probes of the whole remaining path are made in one batch and read in
        order; in a static world that equals probing before each move.

        Returns (target reached, None) for case 1 or (None, q*) for case 2.
        """
        in_bt = set(self.targets)
        here = path[0]
        if here in in_bt:  # B4.1 at the very first point of the path
            return here, None
        ahead = self.sensor.probe(np.array(path[1:], dtype=np.int64))
        moved: list[Point] = []
        for nxt, blocked in zip(path[1:], ahead.tolist(), strict=True):
            if blocked:  # B4.2: the next point is forbidden; q* := here
                self._moved(moved)
                self.counts.path_changes += 1
                self.trace.emit("blocked", at=_pt(here), next=_pt(nxt))
                return None, here
            here = nxt
            moved.append(here)
            if here in in_bt:  # B4.1: q^T := q_i^T
                self._moved(moved)
                return here, None
        raise AssertionError("a path ends at its target, which is in B_T")

    def _moved(self, moved: list[Point]) -> None:
        if moved:
            self.position = moved[-1]
            self.trajectory.extend(moved)
            self.counts.moves += len(moved)
            self.trace.emit("moves", points=_pts(moved))

    # ---------------------------------------------------------------- Procedures

    def procedure1(self, q_forbidden: IntArray) -> None:
        """P1, Procedure1(B_T, N_BT, Q(q^n)): drop the targets that lie in Q(q^n)."""
        q_set = set(self.lattice.flat_many(q_forbidden).tolist())
        flat = self.lattice.flat
        removed = [t for t in self.targets if flat(t) in q_set]
        if removed:
            gone = set(removed)
            self.targets = [t for t in self.targets if t not in gone]
        self.trace.emit("procedure1", removed=_pts(removed), n_bt=len(self.targets))

    def procedure2(self, q_t: Point) -> None:
        """P2, Procedure2(B_T, N_BT, q^T): drop q^T, which PI proved unreachable."""
        self.targets.remove(q_t)
        self.trace.emit("procedure2", removed=_pt(q_t), n_bt=len(self.targets))

    # ---------------------------------------------------------------- the record

    def _header(self) -> dict[str, Any]:
        return header_fields(self.scenario)

    def _end(self, claim: str, grasp: Point | None) -> RunResult:
        totals = {**self.counts.as_dict(), "known_forbidden": len(self.learned),
                  "targets_left": len(self.targets)}
        self.trace.emit("end", claim=claim, grasp=None if grasp is None else _pt(grasp),
                        totals=totals)
        return RunResult(claim, grasp, self.counts, len(self.learned), len(self.targets),
                         self.trace.seq, tuple(self.trajectory), self.lattice)


def header_fields(sc: Scenario) -> dict[str, Any]:
    """What a run of ``sc`` writes into its trace header (:meth:`TraceWriter.header`):
    the run options are those the run uses (``sc.options``, which a caller may have
    replaced without touching ``sc.spec``)."""
    return {
        "producer": {"name": PRODUCER, "version": __version__},
        "scenario": {**sc.spec, "options": sc.options.as_dict()},
        "stencil": sc.stencil.tolist(),
        "q0": _pt(sc.q0),
        "targets": _pts(list(sc.targets)),
    }


def run(scenario: Scenario, trace: TraceWriter | None = None,
        on_progress: Callable[[Run], None] | None = None) -> RunResult:
    """Run the Algorithm on a scenario, writing its proof trace to ``trace``."""
    writer = trace if trace is not None else TraceWriter(None)
    return Run(scenario, writer, on_progress=on_progress).algorithm()
