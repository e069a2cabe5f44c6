"""The run as the trace tells it: the one copy of the run's state the viewer keeps.

Every event handler (:mod:`graspcert.viewer.events`) reads its record
(:mod:`graspcert.viewer.fields`), applies it here, and draws from here; the slice, the marks and the
layout read it too. It holds what the trace says happened, in order: where the robot went (q0 and
every point moved into), the known forbidden set (the union of the Q(q^i), reset at each Algorithm 1
call in the ``per-call`` memory mode, Algorithm 1 STEP 3), each sensor call's point q^n, each stop
(q^n and its forbidden next point), each target of B_T with what became of it (active, pruned by
Procedure1, dropped by Procedure2, grasped), N_BT as the trace reports it, the counts, and which
move each event ended at (the ``move`` timeline).

Why not the verifier's state (:func:`graspcert.verifier.kernel.start`,
:func:`graspcert.verifier.kernel.advance` over :func:`graspcert.verifier.records.type_event`)?  Not
the layering: the import contracts in pyproject.toml let the viewer use the verifier as a library.
But the viewer must draw traces the verifier cannot follow, and the two states hold different
things:

* the kernel starts from a typed header, and :func:`graspcert.verifier.records.type_header` gives
  none for a header without ``scenario.sensor`` or ``scenario.options`` (or any other
  scenario field it needs); the viewer still draws such a run whole;
* ``advance`` takes only typed events, and the verifier's typing refuses events the
  viewer draws (an unknown field, a ``select`` without its ``index``, a sensed set not
  in lexicographic order, no ``seq``), so a second, tolerant follower would be needed
  for those anyway: two copies that could disagree rather than one;
* what the picture needs is mostly history the kernel does not keep (the trajectory in
  order, every sensor call's point, each stop's next point, why a target left B_T, N_BT
  as claimed, so that a forged count shows); what the kernel keeps and the picture does
  not need (the visited set, the encoded sensed points, the index of sensor centres, the
  path-changing points deduplicated per call) costs work on every event.

The verifier is still the viewer's library for what it judges: the ground truth
(:mod:`graspcert.viewer.truth`) and the arm's kinematics (:mod:`graspcert.viewer.spatial`), and with
``--verify`` its report, whose violations :mod:`graspcert.viewer.marks` draws.
"""

from __future__ import annotations

from collections.abc import Sequence

from graspcert.viewer import style as S
from graspcert.viewer.fields import I64, Point


class Run:
    """The state of the run, written only by the methods below (one per event type)."""

    def __init__(self, q0: Point, targets: Sequence[Point], memory: str) -> None:
        self.memory = memory  # "per-call": the known set is this Algorithm 1 call's
        self.targets: list[Point] = list(targets)  # B_T as the header lists it
        self.status: dict[Point, int] = {t: S.ACTIVE for t in targets}  # a style class id
        self.n_bt = len(self.targets)  # N_BT, as the trace last reported it
        self.trajectory: list[Point] = [q0]  # the robot stands on the last point
        self.known: set[Point] = set()  # the known forbidden set
        self.centres: list[Point] = []  # q^n of every sensor call, in order
        self.stops: list[tuple[Point, Point]] = []  # (q^n, its forbidden next point)
        self.plans = 0
        self.moves = 0
        self.seq = 0  # the event being drawn (the header is 0)
        self.move_at_seq: dict[int, int] = {0: 0}  # the moves made by the end of each event
        self.peak: dict[str, int] = self.counts()  # each count's largest value so far
        self.ended = False

    @property
    def path_changes(self) -> int:
        return len(self.stops)

    def move_at(self, seq: int) -> int:
        """The ``move`` timeline's value at event ``seq`` (the latest for a later event)."""
        return self.move_at_seq.get(seq, self.moves)

    # ------------------------------------------------------------------ the event timeline

    def event(self, seq: object) -> int:
        """The next record's seq: its own when usable, else one past the last."""
        if type(seq) is int and 0 <= seq < I64:
            self.seq = seq
        else:
            self.seq = min(self.seq + 1, I64 - 1)
        return self.seq

    def counts(self) -> dict[str, int]:
        """The plotted counts (``stats/…``, :data:`graspcert.viewer.style.SERIES`) now."""
        return {"known_q": len(self.known), "moves": self.moves, "n_bt": self.n_bt,
                "plans": self.plans, "path_changes": self.path_changes}

    def event_done(self) -> dict[str, int]:
        """The event is drawn: note its moves and the counts' peaks; the counts now."""
        self.move_at_seq[self.seq] = self.moves
        now = self.counts()
        for key, value in now.items():
            self.peak[key] = max(self.peak[key], value)
        return now

    # ------------------------------------------------------------------ the events

    def select(self, n_bt: int) -> None:
        """The Algorithm takes q^T from B_T (STEP 1, or STEP 2)."""
        self.n_bt = n_bt

    def call(self) -> bool:
        """Algorithm 1 is called; True when that empties the known set (per-call memory)."""
        if self.memory != "per-call":
            return False
        self.known = set()
        return True

    def sense(self, at: Point, forbidden: Sequence[Point]) -> None:
        """Algorithm 1 STEP 1: Q(q^n) sensed at q^n joins the known set."""
        self.known.update(forbidden)
        self.centres.append(at)

    def prune(self, removed: Sequence[Point], n_bt: int) -> None:
        """Algorithm 1 STEP 2: Procedure1 drops the targets of B_T sensed forbidden."""
        for t in removed:
            if t in self.status:
                self.status[t] = S.PRUNED
        self.n_bt = n_bt

    def plan(self) -> int:
        """Algorithm 1 STEP 3: one more plan; its number, counting from 1."""
        self.plans += 1
        return self.plans

    def drop(self, target: Point, n_bt: int) -> None:
        """Algorithm 1 STEP 3 result 2: Procedure2 drops q^T, proved unreachable."""
        if target in self.status:
            self.status[target] = S.DROPPED
        self.n_bt = n_bt

    def move(self, pts: Sequence[Point]) -> list[int]:
        """Algorithm 1 STEP 4: the robot moves along ``pts``; the numbers of those moves."""
        if not pts:
            raise ValueError("no points")
        if self.moves + len(pts) >= I64:
            raise ValueError("more moves than a 64-bit count")
        first = self.moves + 1
        self.trajectory.extend(pts)
        self.moves += len(pts)
        return list(range(first, self.moves + 1))

    def block(self, at: Point, nxt: Point) -> None:
        """Algorithm 1 STEP 4 case 2: the robot stops at q^n before a forbidden point."""
        self.stops.append((at, nxt))

    def end(self, grasp: Point | None) -> None:
        """The final claim: grasped at ``grasp``, or (None) cannot grasp."""
        self.ended = True
        if grasp is not None and grasp in self.status:
            self.status[grasp] = S.GRASPED
