"""The trusted core: one streaming pass over a proof trace, one function per invariant.

Read beside the paper and docs/invariants.md.  The checker keeps the state that
the paper's Algorithm keeps - the robot's point, the list B_T, the current q^T, the
known forbidden set (the union of the sensed Q, per Algorithm 1 call in the
``per-call`` memory mode), the current plan - plus what the proof reasons about:
the path-changing points.  For every event it runs, in order:

    check_format        header complete, version, seq contiguous, typed, run shape
    check_bounds        inequality (1): every point lies in X
    check_sensor        Algorithm 1 STEP 1: a sense at the robot, Q(c) within Y(c)
    check_static_world  conditions 3-4: no point both forbidden and allowed
    check_plan          Algorithm 1 STEP 3 result 1: the path PI returned
    check_follow        Algorithm 1 STEP 4: the moves follow the plan, stops are blocked
    check_distinct      the proof: path-changing points distinct, at most |known|
    check_pruning       Procedure1, Procedure2, the choice of q^T, N_BT
    check_certificate   Algorithm 1 STEP 3 result 2: the closed set behind "unreachable"
    check_claim         the Algorithm's final message and the totals
    check_ground_truth  the world re-evaluated by the verifier's own geometry

and then :meth:`Checker.advance`, the only place where the state changes.  Each
check reads the state as it was *before* the event.  Checks are local: no search,
except the full-knowledge search of ground truth, which judges the world and not
the proof.  Nothing is patched or guessed: an event the checker cannot read ends
the semantic checks (the rest of the file is still read for its format).
"""

from __future__ import annotations

import enum
import operator
from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import Any, TypeVar

import numpy as np

from verifier import world as gt
from verifier.lattice import Ball, Codes, IntRows, Lattice, Point, exact
from verifier.records import (
    SNAP,
    FormatError,
    Header,
    UnusableTrace,
    event_points,
    open_header,
    parse_line,
    type_event,
    type_header,
)
from verifier.report import MAX_VIOLATIONS, Report, Violation, trim

_T = TypeVar("_T")

MAX_FULL_MOVES = 200_000  # full adjacency: the most moves (3^n - 1) the verifier builds

INVARIANTS = ("format", "bounds", "sensor", "static-world", "plan", "follow", "distinct",
              "pruning", "certificate", "claim", "ground-truth")


class Phase(enum.Enum):
    """What the Algorithm does next; the trace's shape (docs/trace-format.md)."""

    SELECT = "select"  # Algorithm STEP 2 (and the start): q^T := a point of B_T
    CALL = "algorithm1"  # Algorithm STEP 1: call Algorithm 1 from q^c
    SENSE = "sense"  # Algorithm 1 STEP 1 at a path-changing point
    P1 = "procedure1"  # Algorithm 1 STEP 2
    PLAN = "plan"  # Algorithm 1 STEP 3
    P2 = "procedure2"  # Algorithm 1 STEP 3 result 2
    FOLLOW = "follow"  # Algorithm 1 STEP 4
    GRASPED = "grasped"  # STEP 4 case 1: the robot stands on a target of B_T
    EMPTY = "empty"  # B_T is empty: the Algorithm ends, cannot grasp
    ENDED = "ended"  # after the end record


# phase -> (event types allowed, invariant that owns the rule, what the Algorithm does)
SHAPE: dict[Phase, tuple[tuple[str, ...], str, str]] = {
    Phase.SELECT: (("select",), "pruning",
                   "the Algorithm takes its next q^T from B_T here (Algorithm STEP 2)"),
    Phase.CALL: (("algorithm1",), "format", "a select is followed by its Algorithm 1 call"),
    Phase.SENSE: (("sense",), "sensor",
                  "the sensor must be called at the path-changing point (Algorithm 1 STEP 1)"),
    Phase.P1: (("procedure1",), "pruning",
               "Procedure1 must follow every sensor call (Algorithm 1 STEP 2)"),
    Phase.PLAN: (("plan",), "plan", "PI must be called here (Algorithm 1 STEP 3)"),
    Phase.P2: (("procedure2",), "pruning",
               "Procedure2 must follow an unreachable plan (Algorithm 1 STEP 3 result 2)"),
    Phase.FOLLOW: (("moves", "blocked"), "follow",
                   "the robot follows its path until a blocked point or a target "
                   "(Algorithm 1 STEP 4)"),
    Phase.GRASPED: (("end",), "claim",
                    "the robot stands on a target of B_T: the Algorithm ends with 'grasped' "
                    "(Algorithm 1 STEP 4 case 1)"),
    Phase.EMPTY: (("end",), "claim",
                  "B_T is empty: the Algorithm ends with 'cannot grasp' (Algorithm STEP 2)"),
    Phase.ENDED: ((), "format", "nothing may follow the end record"),
}


class Targets:
    """B_T in order with O(1) membership and removal (preliminary conditions 1, 7, 8).

    Removal marks a point dead; the first live point is found by a pointer that only
    moves forward, so taking "the first point of B_T" stays cheap on long lists.
    """

    def __init__(self, pts: Iterable[Point]) -> None:
        self.order: list[Point] = list(pts)
        self.rank: dict[Point, int] = {p: i for i, p in enumerate(self.order)}
        self.alive: set[Point] = set(self.order)
        self._head = 0

    def __len__(self) -> int:
        return len(self.alive)

    def __contains__(self, p: object) -> bool:
        return p in self.alive

    def first(self) -> Point | None:
        while self._head < len(self.order) and self.order[self._head] not in self.alive:
            self._head += 1
        return self.order[self._head] if self._head < len(self.order) else None

    def live(self) -> list[Point]:
        return [p for p in self.order[self._head:] if p in self.alive]

    def in_order(self, pts: Iterable[Point]) -> list[Point]:
        """The points of B_T among ``pts``, in B_T order."""
        return sorted((p for p in set(pts) if p in self.alive), key=self.rank.__getitem__)

    def remove(self, p: Point) -> None:
        self.alive.discard(p)


@dataclass
class State:
    """What the Algorithm knows, and what the proof reasons about."""

    hdr: Header
    lat: Lattice
    ball: Ball
    stencil: frozenset[Point]
    world: gt.World | None
    codes: Codes
    phase: Phase = Phase.SELECT
    position: Point = ()
    q_t: Point | None = None
    targets: Targets = field(default_factory=lambda: Targets(()))
    known: set[Point] = field(default_factory=set)  # planning knowledge, Algorithm 1 STEP 3
    learned: dict[Point, int] = field(default_factory=dict)  # every Q point -> seq first seen
    centres: dict[Point, int] = field(default_factory=dict)  # every sensor centre -> seq
    centre_rows: list[Point] = field(default_factory=list)
    centre_codes: set[int] = field(default_factory=set)
    learned_codes: set[int] = field(default_factory=set)
    y_cache: tuple[int, IntRows] | None = None
    visited: set[Point] = field(default_factory=set)  # every point the robot stood on
    turns: dict[Point, int] = field(default_factory=dict)  # path-changing points in scope
    stops: int = 0  # blocked stops in scope
    plan: list[Point] | None = None
    at_step: int = 0  # the robot is at plan[at_step]
    last_q: list[Point] | None = None  # Q of the sensor call Procedure1 is about
    pending_next: Point | None = None  # the blocked point the next sense must report
    counts: dict[str, int] = field(default_factory=lambda: dict.fromkeys(
        ("moves", "path_changes", "sensor_calls", "plans", "algorithm1_calls"), 0))
    _moves: list[Point] | None = None
    # ground truth the geometry could not settle (planar arm): the first such point, with
    # its seq, and how many; a claim resting on them is not proved (check_claim_truth)
    unsure_q: tuple[Point, int | None, int] | None = None  # reported forbidden, UNSURE
    unsure_at: tuple[Point, int | None, int] | None = None  # stood on (q0, moves), UNSURE
    grasp_extra: list[Point] = field(default_factory=list)  # possible grasps not in B_T
    grasps_open: str | None = None  # why the object's grasps could not be settled
    left_by_max: list[Point] = field(default_factory=list)  # targets max_targets left out

    @property
    def moves(self) -> list[Point]:
        """The adjacency moves (made on first use: 3^n - 1 of them for full adjacency)."""
        if self._moves is None:
            self._moves = self.lat.moves()
        return self._moves


class Checker:
    """Feed it the lines of a trace in order; :meth:`finish` gives the :class:`Report`."""

    def __init__(self, *, world: bool = True) -> None:
        self.use_world = world
        self.violations: list[Violation] = []
        self.extra_violations = 0
        self.notes: list[str] = []
        self.header: dict[str, Any] | None = None
        self.st: State | None = None
        self.line_no = 0
        self.events = 0
        self.expect_seq = 1
        self.semantic = True
        self.blank_at: int | None = None
        self.ended = False
        self.claim: str | None = None
        self.end_seq: int | None = None

    # ------------------------------------------------------------------ plumbing

    def add(self, inv: str, seq: int | None, message: str, point: Point | None = None,
            check: str | None = None, ev: dict[str, Any] | None = None) -> None:
        """Record a violation; the first one carries its context."""
        if len(self.violations) >= MAX_VIOLATIONS:
            self.extra_violations += 1
            return
        context = self.context(ev, point) if not self.violations else None
        self.violations.append(Violation(inv, seq, message, None if point is None else
                                         list(point), context, check))

    def context(self, ev: dict[str, Any] | None, point: Point | None) -> dict[str, Any]:
        ctx: dict[str, Any] = {}
        if ev is not None:
            ctx["event"] = trim(ev)
        st = self.st
        if st is None:
            return ctx
        ctx["robot"] = list(st.position)
        ctx["q_T"] = None if st.q_t is None else list(st.q_t)
        ctx["B_T"] = trim([list(p) for p in st.targets.live()])
        known = list(st.known)
        if point is not None and len(point) == st.lat.n:
            known.sort(key=lambda q: (max(abs(a - b) for a, b in zip(q, point, strict=True)), q))
        else:
            known.sort()
        ctx["known_forbidden"] = {"count": len(st.known),
                                  "nearest" if point is not None else "first":
                                  [list(p) for p in known[:12]]}
        if st.plan is not None:
            ctx["plan"] = {"robot_at_step": st.at_step,
                           "path": trim([list(p) for p in st.plan])}
        return ctx

    def feed(self, line: str) -> None:
        """One line of the trace (with or without its newline)."""
        self.line_no += 1
        if self.line_no == 1:
            self._start(line)
            return
        if not line.strip():
            if self.blank_at is None:
                self.blank_at = self.line_no
            return
        if self.blank_at is not None:
            self.add("format", None, f"line {self.blank_at}: blank line (one JSON object per "
                     "line)", check="blank-line")
            self.blank_at = None
        self.events += 1
        try:
            rec = parse_line(line)
        except FormatError as e:
            self._unreadable(f"line {self.line_no}: {e}")
            return
        self.event(rec)

    def undecodable(self, why: str) -> None:
        """The next line cannot be decoded (not UTF-8)."""
        self.line_no += 1
        if self.line_no == 1:
            raise UnusableTrace(f"line 1: {why}")
        self.events += 1
        self._unreadable(f"line {self.line_no}: {why}")

    def broken(self, why: str) -> None:
        """The input stream broke (corrupt gzip, read error) before the next line."""
        if self.line_no == 0:
            raise UnusableTrace(f"line 1: {why}")
        self._unreadable(f"line {self.line_no + 1}: {why}")

    def _unreadable(self, message: str, rec: Any = None) -> None:
        seq = rec.get("seq") if isinstance(rec, dict) else None
        at = seq if type(seq) is int and seq >= 1 else self.expect_seq
        self.add("format", at, message, check="unreadable-line",
                 ev=rec if isinstance(rec, dict) else None)
        self.expect_seq = at + 1
        self._stop_semantics(message)

    def _stop_semantics(self, why: str) -> None:
        if self.semantic:
            self.semantic = False
            self.notes.append(f"semantic checks stopped at {why.split(':')[0]}: the rest of the "
                              "trace was read for its format only")

    def _start(self, line: str) -> None:
        if not line.strip():
            raise UnusableTrace("empty input, not a trace")
        try:
            rec = parse_line(line)
        except FormatError as e:
            raise UnusableTrace(f"line 1: {e}") from None
        self.header = open_header(rec)
        hdr, problems = type_header(rec)
        for p in problems:
            self.add("format", None, f"header: {p}", check="header")
        if hdr is None:
            self._stop_semantics("the header: X cannot be read")
            return
        lat = hdr.lattice
        st = State(hdr, lat, Ball.of(lat, hdr.radius), frozenset(hdr.stencil), None,
                   Codes(lat, hdr.stencil))
        st.position = hdr.q0
        st.visited.add(hdr.q0)
        st.targets = Targets(hdr.targets)
        self.st = st
        if hdr.world is not None and self.use_world:
            st.world = gt.build(hdr.world, lat)
        elif not self.use_world:
            self.notes.append("ground truth skipped: --no-world")
        elif hdr.kind in ("cspace", "planar-arm"):
            self.notes.append("ground truth skipped: the header's world is malformed")
        else:
            self.notes.append(f"ground truth skipped: no world (robot kind {hdr.kind!r})")
        if isinstance(st.world, gt.PlanarArmWorld):
            self.notes.append(f"planar-arm geometry in float64: mismatches are flagged only "
                              f"beyond {st.world.margin:.3g} distance units (plus 1e-9 of "
                              f"an obstacle's coordinates near it)")
        if not self.header_checks(st):
            self._stop_semantics("the header: its stencil or lattice cannot be used")

    # ------------------------------------------------------------------ events

    def event(self, rec: Any) -> None:
        """Check one parsed event record, then apply it."""
        st = self.st
        if self.ended:
            seq = rec.get("seq") if isinstance(rec, dict) else None
            self.add("format", seq if type(seq) is int else None,
                     "an event after the end record", check="after-end",
                     ev=rec if isinstance(rec, dict) else None)
        if st is None:
            self.check_format_only(rec)
            return
        try:
            ev = type_event(rec, st.lat.n)
        except FormatError as e:
            self._unreadable(f"line {self.line_no}: {e}", rec)
            return
        self.check_seq(ev, rec)
        if ev["type"] == "end":
            self.ended = True
            self.claim = ev["claim"]
            self.end_seq = ev["seq"]
        if not self.semantic:
            return
        self.check_format(st, ev, rec)
        self.check_bounds(st, ev, rec)
        self.check_sensor(st, ev, rec)
        self.check_static_world(st, ev, rec)
        self.check_plan(st, ev, rec)
        self.check_follow(st, ev, rec)
        self.check_distinct(st, ev, rec)
        self.check_pruning(st, ev, rec)
        self.check_certificate(st, ev, rec)
        self.check_claim(st, ev, rec)
        self.check_ground_truth(st, ev, rec)
        self.advance(st, ev)

    def check_format_only(self, rec: Any) -> None:
        """Without a usable header only the sequence and the end record can be checked."""
        if isinstance(rec, dict) and type(rec.get("seq")) is int:
            self.check_seq({"seq": rec["seq"]}, rec)
            if rec.get("type") == "end":
                self.ended = True

    def check_seq(self, ev: dict[str, Any], rec: dict[str, Any]) -> None:
        seq = ev["seq"]
        if seq != self.expect_seq:
            self.add("format", seq, f"seq {seq} where {self.expect_seq} was due (events are "
                     "numbered 1, 2, 3, ... without gaps)", check="seq", ev=rec)
        self.expect_seq = seq + 1

    def finish(self) -> Report:
        """End of input: a trace without its end record is truncated."""
        if self.line_no == 0:
            raise UnusableTrace("empty input, not a trace")
        if not self.ended:
            self.add("format", None, f"no end record after {self.events} events: the trace is "
                     "truncated and proves nothing", check="truncated")
        elif self.semantic and self.st is not None:
            self.check_claim_truth(self.st)
        if self.extra_violations:
            self.notes.append(f"{self.extra_violations} more violations not listed")
        return Report(not self.violations, self.violations, self.events, self.header,
                      self.notes, self.st is not None and self.st.world is not None)

    # ================================================================== the header

    def header_checks(self, st: State) -> bool:
        """Header: bounds of q0 and B_T, the sensor stencil, q0 against start.q, ground truth.

        False when the header is unusable for the events: a stencil that is not the sensor
        ball (every sensor check would be measured against the wrong Y), or full adjacency
        with more moves than this verifier builds.  The caller then stops the semantic
        checks; the header is still checked in full.
        """
        hdr, lat = st.hdr, st.lat
        usable = True
        moves = 3**lat.n - 1
        if lat.adjacency == "full" and moves > MAX_FULL_MOVES:
            self.add("format", None, f"header: scenario.space.adjacency: full adjacency in "
                     f"{lat.n} joints has 3^{lat.n} - 1 = {moves:,} moves, more than this "
                     f"verifier's limit of {MAX_FULL_MOVES:,} (at most 11 joints)", None,
                     "header-adjacency")
            usable = False
        for label, pts in (("q0", [hdr.q0]), ("targets", list(hdr.targets))):
            for p in pts:
                if not lat.inside(p):
                    self.add("bounds", None, f"header.{label}: {fmt(p)} is outside X "
                             f"(0 <= k_i < {list(lat.points)})", p, "header")
                    break
        if not self.check_stencil(st):
            usable = False
        for i, q in enumerate(hdr.start_q):
            if abs(lat.value(i, hdr.q0[i]) - exact(q)) > SNAP * lat.steps[i]:
                self.add("format", None, f"header.q0: {fmt(hdr.q0)} is not the lattice point of "
                         f"scenario.start.q (joint {i})", hdr.q0, "header-q0")
                break
        self.check_header_targets(st)
        w = st.world
        if w is not None and lat.inside(hdr.q0):
            v0 = gt.classify_points(w, [hdr.q0], lat.n)[0]
            if v0 == gt.FORBIDDEN:
                self.add("ground-truth", None, f"q0 {fmt(hdr.q0)} is forbidden in the world",
                         hdr.q0, "start")
            elif v0 == gt.UNSURE:
                st.unsure_at = (hdr.q0, None, 1)
        spec = hdr.world
        if (isinstance(w, gt.PlanarArmWorld) and spec is not None
                and spec.grasp_object is not None):
            inside = [t for t in hdr.targets if lat.inside(t)]
            gaps = w.tip_gaps(np.array(inside, dtype=np.int64).reshape(-1, lat.n),
                              spec.grasp_object)
            bad = np.flatnonzero(~(gaps <= spec.grasp_tolerance + w.tip_margin)).tolist()
            if bad:
                t = inside[bad[0]]
                self.add("ground-truth", None, f"target {fmt(t)} does not grasp the object: its "
                         f"tip is {float(gaps[bad[0]]):.6g} from it (tolerance "
                         f"{spec.grasp_tolerance:g})", t, "grasp-target")
            self.check_grasp_set(st, w, inside, spec.grasp_object, spec.grasp_tolerance)
        return usable

    def check_grasp_set(self, st: State, w: gt.PlanarArmWorld, inside: list[Point],
                        obj: tuple[float, float], tol: float) -> None:
        """Invariant "ground-truth", header part: B_T holds every grasp of the object.

        Preliminary condition 1: B_T is *the* set of grasp configurations.  A B_T that
        left some out could make "cannot be grasped" true of the list and false of the
        object, so the lattice is scanned once (a linear pass over X, no search), and
        with ``max_targets = m`` B_T must be the subsample of that scan.
        """
        lat, hdr = st.lat, st.hdr
        scan = gt.grasp_scan(w, lat, obj, tol)
        if scan is None:
            size = f"the lattice has {lat.size:,} points (limit {gt.MAX_GRASP_SCAN:,})"
            st.grasps_open = f"the object's grasps were not scanned: {size}"
            self.notes.append(f"grasp set of the object not checked: {size}")
            return
        sure, maybe = scan
        have = st.codes.codes(st.codes.rows(inside))

        def not_in_bt(codes: IntRows) -> list[Point]:
            return [st.codes.point(int(c)) for c in codes[~np.isin(codes, have)]]

        m = hdr.max_targets
        if m is None or len(maybe) <= m:
            left_out = not_in_bt(sure)
            if left_out:
                self.add("ground-truth", None, f"B_T leaves out {fmt(left_out[0])}, whose tip "
                         f"is within the tolerance of the object{_more(len(left_out))}",
                         left_out[0], "grasp-missing")
            # grasps the float geometry cannot rule out: "cannot grasp" must cover them too
            st.grasp_extra = not_in_bt(maybe)
        elif len(sure) == len(maybe):
            want = subsample(sure.tolist(), m)
            st.left_by_max = not_in_bt(sure)
            if want != have.tolist():
                self.add("ground-truth", None, f"header.targets: not the subsample at ranks "
                         f"floor(i*N/m) of the object's {len(sure):,} grasps, m = "
                         f"max_targets = {m}", None, "grasp-subsample")
            self.notes.append(f"max_targets = {m}: B_T is {m} of the object's {len(sure):,} "
                              "grasps, and a claim is about those")
        else:
            why = (f"the max_targets subsample of the object's grasps is not determined: "
                   f"{len(maybe) - len(sure)} configurations lie within {w.tip_margin:.3g} "
                   f"of the tolerance")
            st.grasps_open = why
            self.notes.append(f"B_T not checked: {why}")
            st.grasp_extra = not_in_bt(maybe)

    def check_header_targets(self, st: State) -> None:
        """Invariant "format", header part: B_T is the one the scenario's targets spec forms.

        Preliminary condition 1 gives B_T; the header states how (docs/model.md): an
        explicit list of configurations, snapped to the lattice, in order, and with
        ``max_targets = m`` its deterministic subsample (ranks floor(i*N/m)); or, for a
        planar arm, the grasps of an object (each checked by ground truth), at most m of
        them.  No lattice is enumerated here.
        """
        hdr, lat = st.hdr, st.lat
        if hdr.targets_problem is not None:
            self.add("format", None, f"header: {hdr.targets_problem}", None, "header-targets")
            return
        m = hdr.max_targets
        if hdr.configurations is not None:
            listed = [tuple(_snap(lat, q)) for q in hdr.configurations]
            bad = [i for i, p in enumerate(listed) if min(p, default=0) < 0]
            if bad:
                self.add("format", None, f"header: scenario.targets.configurations[{bad[0]}] is "
                         "not a lattice point (to 10^-6 of a step)", None, "header-targets")
                return
            if len(set(listed)) != len(listed):
                self.add("format", None, "header: scenario.targets.configurations lists a "
                         "lattice point twice", None, "header-targets")
                return
            want = listed if m is None else subsample(listed, m)
            kept = set(want)
            st.left_by_max = [q for q in listed if q not in kept]
            if want != list(hdr.targets):
                how = ("the lattice points of scenario.targets.configurations, in order"
                       if m is None else f"the subsample of scenario.targets.configurations "
                       f"at ranks floor(i*N/m), m = max_targets = {m}")
                self.add("format", None, f"header.targets: not {how}", None, "header-targets")
            return
        if hdr.kind == "cspace":  # grasps of an object are defined for a planar arm only
            self.add("format", None, "header: scenario.targets.object: only for a planar-arm "
                     "robot", None, "header-targets")
        if m is not None and len(hdr.targets) > m:
            self.add("format", None, f"header.targets: {len(hdr.targets)} targets but "
                     f"scenario.targets.max_targets is {m}", None, "header-targets")
        if list(hdr.targets) != sorted(set(hdr.targets)):
            self.add("format", None, "header.targets: the grasps of an object must be listed "
                     "once each, in lattice (lexicographic index) order", None,
                     "header-targets")

    def check_stencil(self, st: State) -> bool:
        """Invariant "sensor", header part: the stencil is exactly the lattice's r-ball.

        Preliminary condition 6 (Y(q) is the r-ball) made exact, and the proof's use of
        the blocked point, which must lie in Y of the stop: every adjacency move is in Y.
        False if the stencil is wrong.
        """
        hdr, ball = st.hdr, st.ball
        outside = [d for d in hdr.stencil if not ball.contains(d)]
        if outside:
            self.add("sensor", None, f"header.stencil: offset {list(outside[0])} lies outside the "
                     f"ball of radius {hdr.radius:g} within the lattice ({len(outside)} such)",
                     None, "stencil")
            return False
        ok = True
        total = ball.count(len(hdr.stencil))
        if total is None or total != len(hdr.stencil):
            miss = ball.first_missing(set(hdr.stencil), len(hdr.stencil) + 1)
            where = f": offset {list(miss)} is missing" if miss is not None else ""
            self.add("sensor", None, f"header.stencil: not the whole ball of radius "
                     f"{hdr.radius:g} ({len(hdr.stencil)} offsets{where})", None, "stencil")
            ok = False
        n = st.lat.n
        if st.lat.adjacency == "axis":  # the longest moves: each axis's own
            longest = [tuple(d if j == i else 0 for j in range(n))
                       for i in range(n) for d in (-1, 1)]
        else:  # every move lies inside the ball iff the diagonals do (the ball is convex)
            longest = [tuple(1 if j == i else -1 for j in range(n)) for i in range(n)]
            longest += [(1,) * n, (-1,) * n]
        far = [m for m in longest if not ball.contains(m) or m not in st.stencil]
        if far:
            self.add("sensor", None, f"header.stencil: the adjacency move {list(far[0])} is not in "
                     "the sensor ball (the blocked next point must be sensed)", None,
                     "stencil-moves")
            ok = False
        return ok

    # ================================================================== invariants

    def check_format(self, st: State, ev: dict[str, Any], rec: dict[str, Any]) -> None:
        """Invariant "format": the run has the shape of the Algorithm (docs/trace-format.md).

        The event must be one the Algorithm performs in the current phase.  A misplaced
        event is charged to the invariant whose step is missing (see SHAPE), except a
        misplaced ``end`` (claim) and a ``procedure2`` without a failed plan (pruning).
        """
        t = ev["type"]
        allowed, owner, what = SHAPE[st.phase]
        if t in allowed:
            if t == "algorithm1" and ev["call"] != st.counts["algorithm1_calls"] + 1:
                self.add("format", ev["seq"], f"Algorithm 1 call numbered {ev['call']}, "
                         f"expected {st.counts['algorithm1_calls'] + 1}", None, "call-number",
                         rec)
            return
        if st.phase is Phase.ENDED:
            return  # reported as "an event after the end record"
        if t == "end":
            self.add("claim", ev["seq"], f"the trace ends with {ev['claim']!r} but the Algorithm "
                     f"has not terminated: {what}", None, "premature-end", rec)
        elif t == "procedure2":
            self.add("pruning", ev["seq"], f"Procedure2 drops {fmt(ev['removed'])} without a "
                     "failed plan (Algorithm 1 STEP 3 result 2)", ev["removed"], "procedure2-cause",
                     rec)
        else:
            self.add(owner, ev["seq"], f"{t!r} out of turn: {what}", st.position, "shape", rec)

    def check_bounds(self, st: State, ev: dict[str, Any], rec: dict[str, Any]) -> None:
        """Invariant "bounds": inequality (1) - every point the event names lies in X."""
        lat = st.lat
        for label, pts in event_points(ev):
            bad = [p for p in pts if not lat.inside(p)]
            if bad:
                self.add("bounds", ev["seq"], f"{ev['type']}.{label}: {fmt(bad[0])} is outside X "
                         f"(0 <= k_i < {list(lat.points)}){_more(len(bad))}", bad[0], "in-X", rec)

    def check_sensor(self, st: State, ev: dict[str, Any], rec: dict[str, Any]) -> None:
        """Invariant "sensor": Algorithm 1 STEP 1 - the robot senses where it stands, Q within Y."""
        if ev["type"] != "sense":
            return
        at, seq = ev["at"], ev["seq"]
        if at != st.position:
            self.add("sensor", seq, f"sensor call at {fmt(at)} but the robot is at "
                     f"{fmt(st.position)}", at, "at-robot", rec)
        out = [q for q in ev["forbidden"] if tuple(map(operator.sub, q, at)) not in st.stencil]
        if out:
            self.add("sensor", seq, f"Q({fmt(at)}) holds {fmt(out[0])}, outside Y({fmt(at)}) "
                     f"(the sensor ball){_more(len(out))}", out[0], "q-in-y", rec)

    def check_static_world(self, st: State, ev: dict[str, Any], rec: dict[str, Any]) -> None:
        """Invariant "static-world": preliminary conditions 3-4, the obstacles never change.

        (a) a point once reported forbidden is in Q of every later call whose Y holds
        it; (b) a point once reported allowed (in some Y(c) but not in Q(c)) is never
        reported forbidden; (c) no point the robot has stood on (q0, every point it moved
        into, the one it stands on now) is reported forbidden.  The converse of (c), that
        the robot never enters a point reported forbidden, is "follow" (enters-known).
        """
        if ev["type"] != "sense":
            return
        at, seq, q = ev["at"], ev["seq"], ev["forbidden"]
        # (c) whatever the memory mode: the world is static, so a point the robot occupied
        # was allowed then and is allowed for ever
        own = at == st.position and at in set(q)
        if own:
            self.add("static-world", seq, f"Q({fmt(at)}) reports the robot's own point forbidden",
                     at, "occupied", rec)
        stood = [p for p in q if p in st.visited and not (own and p == at)]
        if stood:
            self.add("static-world", seq, f"Q({fmt(at)}) reports {fmt(stood[0])} forbidden, "
                     f"but the robot stood on it earlier{_more(len(stood))}", stood[0],
                     "visited", rec)
        if not st.lat.inside(at):
            return
        codes = st.codes
        inside = [p for p in q if st.lat.inside(p)]
        qcodes = set(codes.codes(codes.rows(inside)).tolist())
        # (a) forbidden before, in Y(at) now, but not in Q(at)
        lost = st.learned_codes.intersection(codes.codes(self.y_rows(st, ev)).tolist()) - qcodes
        if lost:
            p = codes.point(min(lost))
            self.add("static-world", seq, f"{fmt(p)} was reported forbidden at seq "
                     f"{st.learned[p]} but Q({fmt(at)}) reports it allowed{_more(len(lost))}",
                     p, "stays-forbidden", rec)
        # (b) new in Q(at) but inside Y of an earlier sensor call
        new = [p for p in inside if p not in st.learned]
        if new and st.centre_rows:
            hit = self.earlier_centre(st, new)
            if hit is not None:
                p, c = hit
                self.add("static-world", seq, f"Q({fmt(at)}) reports {fmt(p)} forbidden but the "
                         f"sensor call at {fmt(c)} (seq {st.centres[c]}) reported it allowed", p,
                         "stays-allowed", rec)

    def y_rows(self, st: State, ev: dict[str, Any]) -> IntRows:
        """Y(at) of a sense event as index rows (computed once per event)."""
        if st.y_cache is None or st.y_cache[0] != ev["seq"]:
            st.y_cache = (ev["seq"], st.codes.ball(ev["at"]))
        return st.y_cache[1]

    def earlier_centre(self, st: State, new: list[Point]) -> tuple[Point, Point] | None:
        """A point of ``new`` inside Y(c) of an earlier sensor centre c, if any.

        Two equivalent numpy batches, whichever is cheaper: compare every new point
        with every centre (few centres), or look up the centres of the ball round each
        new point (many centres).  Ball membership is exact either way.
        """
        codes, ball = st.codes, st.ball
        pts = codes.rows(new)
        if len(st.centre_rows) <= 4 * len(st.stencil):
            centres = codes.rows(st.centre_rows)
            reach = np.array(ball.reach(), dtype=np.int64)
            steps = np.array([float(x) for x in st.lat.steps], dtype=np.float64)
            r2 = float(exact(st.hdr.radius)) ** 2
            # the float test only where it cannot underflow or overflow; else exact only
            fast = bool(np.all((steps >= 1e-100) & (steps <= 1e100))) and 1e-200 <= r2 <= 1e200
            for lo in range(0, len(pts), 256):
                block = pts[lo:lo + 256]
                diff = block[:, None, :] - centres[None, :, :]
                i, j = np.nonzero((np.abs(diff) <= reach).all(axis=2))
                d = diff[i, j]
                with np.errstate(all="ignore"):  # only read when ``fast``
                    d2 = np.sum((d * steps) ** 2, axis=1)
                if fast:
                    sure = d2 <= r2 * (1 - 1e-9)
                    band = np.flatnonzero(~sure & (d2 <= r2 * (1 + 1e-9))).tolist()
                else:
                    sure = np.zeros(len(d), dtype=bool)
                    band = list(range(len(d)))
                sure[band] = [ball.contains(d[b].tolist()) for b in band]
                hits = np.flatnonzero(sure)
                if len(hits):
                    h = int(hits[0])
                    return tuple(block[i[h]].tolist()), st.centre_rows[int(j[h])]
            return None
        for lo in range(0, len(pts), 256):
            block = pts[lo:lo + 256]
            cand = block[:, None, :] - codes.stencil[None, :, :]
            ok = codes.inside(cand)
            found = st.centre_codes.intersection(codes.codes(cand[ok]).tolist())
            if found:
                c = codes.point(min(found))
                for p in block.tolist():
                    if tuple(a - b for a, b in zip(p, c, strict=True)) in st.stencil:
                        return tuple(p), c
        return None

    def check_plan(self, st: State, ev: dict[str, Any], rec: dict[str, Any]) -> None:
        """Invariant "plan": Algorithm 1 STEP 3 result 1 - L(q^n, q^T) as PI must return it.

        It starts at the robot, ends at q^T, moves between adjacent lattice points and
        meets no point of the known forbidden set (the union of Q so far, or of this
        Algorithm 1 call's Q in the per-call mode).  Staying in X is checked by bounds.
        """
        if ev["type"] != "plan":
            return
        seq, fr, to = ev["seq"], ev["from"], ev["to"]
        if fr != st.position:
            self.add("plan", seq, f"PI plans from {fmt(fr)} but the robot is at "
                     f"{fmt(st.position)}", fr, "from-robot", rec)
        if st.q_t is not None and to != st.q_t:
            self.add("plan", seq, f"PI plans to {fmt(to)} but q^T is {fmt(st.q_t)}", to,
                     "to-target", rec)
        if ev["result"] != "path":
            return
        path = ev["path"]
        if path[0] != fr or path[-1] != to:
            end = path[0] if path[0] != fr else path[-1]
            self.add("plan", seq, f"the path runs from {fmt(path[0])} to {fmt(path[-1])}, not "
                     f"from {fmt(fr)} to {fmt(to)}", end, "ends", rec)
        lat = st.lat
        for i in range(1, len(path)):
            if not lat.adjacent(path[i - 1], path[i]):
                self.add("plan", seq, f"path step {i}: {fmt(path[i - 1])} -> {fmt(path[i])} is not "
                         f"one {lat.adjacency} move", path[i], "adjacent", rec)
                break
        if not st.known.isdisjoint(path):
            hits = [(i, p) for i, p in enumerate(path) if p in st.known]
            i, p = hits[0]
            self.add("plan", seq, f"path point {i} {fmt(p)} is known forbidden (reported at seq "
                     f"{st.learned.get(p)}){_more(len(hits))}", p, "avoids-known", rec)

    def check_follow(self, st: State, ev: dict[str, Any], rec: dict[str, Any]) -> None:
        """Invariant "follow": Algorithm 1 STEP 4 - the robot follows L(q^n, q^T).

        The trajectory starts at q0 and is connected (each Algorithm 1 call starts where
        the robot stands); every move is the plan's next point and never a known
        forbidden point; the robot stops at the first target of B_T it reaches (case 1)
        or where the next point is blocked (case 2), and that point is then in Q of the
        sensor call made at the stop.
        """
        t, seq = ev["type"], ev["seq"]
        if t == "algorithm1" and ev["from"] != st.position:
            self.add("follow", seq, f"Algorithm 1 starts at {fmt(ev['from'])} but the robot is at "
                     f"{fmt(st.position)}", ev["from"], "connected", rec)
        elif t == "moves":
            here, plan, step = st.position, st.plan, st.at_step
            pts = ev["points"]
            for i, p in enumerate(pts):
                if plan is not None and step + 1 < len(plan) and plan[step + 1] == p:
                    step += 1
                elif plan is not None:
                    due = fmt(plan[step + 1]) if step + 1 < len(plan) else "nothing (path ended)"
                    self.add("follow", seq, f"move {i} goes to {fmt(p)} but the plan's next point "
                             f"is {due}", p, "on-plan", rec)
                    break
                elif not st.lat.adjacent(here, p):
                    self.add("follow", seq, f"move {i}: {fmt(here)} -> {fmt(p)} is not one move",
                             p, "connected", rec)
                    break
                here = p
            entered = [p for p in pts if p in st.learned]
            if entered:
                self.add("follow", seq, f"the robot enters {fmt(entered[0])}, known forbidden "
                         f"since seq {st.learned[entered[0]]}", entered[0], "enters-known", rec)
            passed = [p for p in pts[:-1] if p in st.targets]
            if passed:
                self.add("follow", seq, f"the robot passes the target {fmt(passed[0])} of B_T "
                         "without stopping (Algorithm 1 STEP 4 case 1)", passed[0],
                         "stops-at-target", rec)
        elif t == "blocked":
            at, nxt = ev["at"], ev["next"]
            if at != st.position:
                self.add("follow", seq, f"blocked at {fmt(at)} but the robot is at "
                         f"{fmt(st.position)}", at, "blocked-at", rec)
            plan, step = st.plan, st.at_step
            if plan is not None and (step + 1 >= len(plan) or plan[step + 1] != nxt):
                due = fmt(plan[step + 1]) if step + 1 < len(plan) else "nothing (path ended)"
                self.add("follow", seq, f"blocked next point {fmt(nxt)} is not the plan's next "
                         f"point {due}", nxt, "blocked-next", rec)
        elif t == "sense" and st.pending_next is not None and st.pending_next not in set(
                ev["forbidden"]):
            self.add("follow", seq, f"the robot stopped at {fmt(ev['at'])} before "
                     f"{fmt(st.pending_next)}, but Q({fmt(ev['at'])}) does not report that point "
                     "forbidden: the path change learns nothing", st.pending_next, "stop-learns",
                     rec)

    def check_distinct(self, st: State, ev: dict[str, Any], rec: dict[str, Any]) -> None:
        """Invariant "distinct": the proof's two arguments, made concrete.

        Every path-changing point differs from the earlier ones (those of this Algorithm 1
        call; of the whole run when memory persists), and after each stop the number of
        stops does not exceed the number of known forbidden points (each stop learns one).
        """
        t, seq = ev["type"], ev["seq"]
        if t == "blocked" and ev["at"] in st.turns:
            self.add("distinct", seq, f"path-changing point {fmt(ev['at'])} repeats the one of seq "
                     f"{st.turns[ev['at']]} (the proof shows they are all different)", ev["at"],
                     "different", rec)
        elif t == "sense" and st.pending_next is not None:
            known = len(st.known) + sum(1 for p in set(ev["forbidden"]) if p not in st.known)
            if st.stops > known:
                self.add("distinct", seq, f"{st.stops} stops but only {known} known forbidden "
                         "points (each path change must learn a new one)", ev["at"], "finite",
                         rec)

    def check_pruning(self, st: State, ev: dict[str, Any], rec: dict[str, Any]) -> None:
        """Invariant "pruning": Procedure1, Procedure2 and the choice of q^T.

        Procedure1 (preliminary condition 7, Algorithm 1 STEP 2) removes exactly the
        targets in the last Q, keeping B_T's order; Procedure2 (condition 8, STEP 3
        result 2) removes exactly the target whose plan failed; the Algorithm takes the
        first point of B_T (or the header's rule); N_BT is the length of B_T.
        """
        t, seq = ev["type"], ev["seq"]
        tg = st.targets
        if t == "select":
            live_first = tg.first()
            if st.hdr.target_order == "first":
                want_index, want = 0, live_first
            else:
                live = tg.live()
                dist = [st.lat.distance(st.position, p) for p in live]
                want_index = dist.index(min(dist)) if dist else 0
                want = live[want_index] if live else None
            if want is not None and (ev["target"] != want or ev["index"] != want_index):
                self.add("pruning", seq, f"q^T := {fmt(ev['target'])} (index {ev['index']}) but "
                         f"the rule {st.hdr.target_order!r} takes {fmt(want)} (index "
                         f"{want_index})", ev["target"], "select", rec)
            if ev["n_bt"] != len(tg):
                self.add("pruning", seq, f"n_bt {ev['n_bt']} but B_T holds {len(tg)}", None,
                         "n_bt", rec)
        elif t == "algorithm1" and st.q_t is not None and ev["target"] != st.q_t:
            self.add("pruning", seq, f"Algorithm 1 is called for {fmt(ev['target'])} but q^T is "
                     f"{fmt(st.q_t)}", ev["target"], "select", rec)
        elif t == "procedure1":
            due = tg.in_order(st.last_q or [])
            got = ev["removed"]
            if got != due:
                extra = [p for p in got if p not in due]
                kept = [p for p in due if p not in got]
                culprit: Point | None = None
                if extra:
                    culprit = extra[0]
                    why = (f"removes {fmt(culprit)}, which is not in the last Q" if culprit in tg
                           else f"removes {fmt(culprit)}, which is not in B_T")
                elif kept:
                    culprit = kept[0]
                    why = f"keeps {fmt(culprit)}, which the last Q reports forbidden"
                else:
                    why = "lists the removed targets out of B_T order"
                self.add("pruning", seq, f"Procedure1 {why}", culprit, "procedure1", rec)
            left = len(tg) - len({p for p in got if p in tg})
            if ev["n_bt"] != left:
                self.add("pruning", seq, f"n_bt {ev['n_bt']} but {left} targets are left", None,
                         "n_bt", rec)
        elif t == "procedure2" and st.phase is Phase.P2:
            if ev["removed"] != st.q_t:
                self.add("pruning", seq, f"Procedure2 removes {fmt(ev['removed'])} but the plan "
                         f"that failed was for {fmt(st.q_t)}", ev["removed"], "procedure2", rec)
            left = len(tg) - (1 if ev["removed"] in tg else 0)
            if ev["n_bt"] != left:
                self.add("pruning", seq, f"n_bt {ev['n_bt']} but {left} targets are left", None,
                         "n_bt", rec)

    def check_certificate(self, st: State, ev: dict[str, Any], rec: dict[str, Any]) -> None:
        """Invariant "certificate": Algorithm 1 STEP 3 result 2 - "unreachable" is proved.

        The set S holds exactly one endpoint and is closed: every neighbour of a point of
        S is in S, known forbidden, or outside X.  Then every path from the point inside
        to the point outside must cross a known forbidden point; checked by looking at
        neighbours only, no search.
        """
        if ev["type"] != "plan" or ev["result"] != "unreachable":
            return
        seq, cert = ev["seq"], ev["certificate"]
        s = cert["points"]
        sset = set(s)
        inner, outer = (ev["from"], ev["to"]) if cert["contains"] == "start" else (ev["to"],
                                                                                    ev["from"])
        if inner not in sset:
            self.add("certificate", seq, f"the certificate says it contains the {cert['contains']} "
                     f"{fmt(inner)} but does not", inner, "holds-endpoint", rec)
        if outer in sset:
            self.add("certificate", seq, f"the certificate holds both endpoints ({fmt(inner)} and "
                     f"{fmt(outer)})", outer, "one-endpoint", rec)
        lat, known = st.lat, st.known
        for p in s:
            for nb in lat.neighbours(p, st.moves):
                if nb not in sset and nb not in known:
                    self.add("certificate", seq, f"the certificate leaks: {fmt(p)} has the "
                             f"neighbour {fmt(nb)}, which is neither in it nor known forbidden",
                             nb, "closed", rec)
                    return

    def check_claim(self, st: State, ev: dict[str, Any], rec: dict[str, Any]) -> None:
        """Invariant "claim": the Algorithm's final message, and the totals.

        "grasped" only at a target of the current B_T on which the robot stands (Algorithm
        1 STEP 4 case 1); "cannot be grasped" only with B_T empty (Algorithm STEP 2), every
        removal having passed pruning and certificate; the totals match the events.
        """
        if ev["type"] != "end":
            return
        seq = ev["seq"]
        if ev["claim"] == "grasped":
            g = ev["grasp"]
            if g not in st.targets:
                self.add("claim", seq, f"grasped at {fmt(g)}, which is not a target of B_T", g,
                         "grasp-target", rec)
            elif g != st.position:
                self.add("claim", seq, f"grasped at {fmt(g)} but the robot is at "
                         f"{fmt(st.position)}", g, "grasp-reached", rec)
        elif len(st.targets):
            self.add("claim", seq, f"'cannot grasp' with {len(st.targets)} targets left in B_T",
                     st.targets.first(), "targets-left", rec)
        want = {**st.counts, "known_forbidden": len(st.learned), "targets_left": len(st.targets)}
        wrong = [k for k, v in want.items() if ev["totals"][k] != v]
        if wrong:
            k = wrong[0]
            self.add("claim", seq, f"totals.{k} is {ev['totals'][k]} but the events give {want[k]}"
                     f"{_more(len(wrong), 'fields')}", None, "totals", rec)

    def check_ground_truth(self, st: State, ev: dict[str, Any], rec: dict[str, Any]) -> None:
        """Invariant "ground-truth": the sensor and the trajectory against the real world.

        Every sensor reading Q(c) is exactly the forbidden part of Y(c) (preliminary
        condition 6), and no point the robot moves into is forbidden.  "cannot be
        grasped" is checked at the end by :meth:`full_knowledge`.
        """
        w = st.world
        if w is None or ev["type"] not in ("sense", "moves"):
            return
        lat, seq = st.lat, ev["seq"]
        if ev["type"] == "moves":
            pts = [p for p in ev["points"] if lat.inside(p)]
            verdict = gt.classify_points(w, pts, lat.n)
            bad = np.flatnonzero(verdict == gt.FORBIDDEN).tolist()
            near = np.flatnonzero(verdict == gt.UNSURE).tolist()
            if near:
                st.unsure_at = _tally(st.unsure_at, pts[near[0]], seq, len(near))
            if bad:
                self.add("ground-truth", seq, f"the robot moves into {fmt(pts[bad[0]])}, which is "
                         f"forbidden in the world{_more(len(bad))}", pts[bad[0]], "trajectory",
                         rec)
            return
        at = ev["at"]
        if not lat.inside(at):
            return
        rows = self.y_rows(st, ev)
        verdict = w.classify(rows)
        reported = set(ev["forbidden"])
        ys = [tuple(r) for r in rows.tolist()]
        missed = [p for p, v in zip(ys, verdict.tolist(), strict=True)
                  if v == gt.FORBIDDEN and p not in reported]
        wrong = [p for p, v in zip(ys, verdict.tolist(), strict=True)
                 if v == gt.FREE and p in reported]
        unsure = [p for p, v in zip(ys, verdict.tolist(), strict=True)
                  if v == gt.UNSURE and p in reported]
        if unsure:
            st.unsure_q = _tally(st.unsure_q, unsure[0], seq, len(unsure))
        if missed:
            self.add("ground-truth", seq, f"Q({fmt(at)}) misses {fmt(missed[0])}, which is "
                     f"forbidden in the world{_more(len(missed))}", missed[0], "sensor-misses",
                     rec)
        if wrong:
            self.add("ground-truth", seq, f"Q({fmt(at)}) reports {fmt(wrong[0])} forbidden, but it "
                     f"is free in the world{_more(len(wrong))}", wrong[0], "sensor-false", rec)

    def check_claim_truth(self, st: State) -> None:
        """Invariant "ground-truth" at the end: the final claim holds in the world.

        "grasped": the robot stood only on configurations surely free, and (for an
        object) the grasp surely grasps it.  "cannot be grasped": a full-knowledge
        search from q0, with the points the float geometry cannot judge counted as
        free, reaches no target of the initial B_T and no configuration that may grasp
        the object; where that search is skipped (lattice too large), the local proof
        stands only if every point it rests on was judged: each reported forbidden point
        surely forbidden, each point stood on surely free, and the object's grasps all
        in B_T.
        """
        w = st.world
        if w is None or self.claim is None:
            return
        seq, margin = self.end_seq, getattr(w, "margin", 0.0)
        if self.claim == "grasped":
            if st.unsure_at is not None:
                self.add("ground-truth", seq, f"'grasped' is not proved: "
                         f"{_stood_on(st.unsure_at, margin)}", st.unsure_at[0],
                         "unsure-trajectory")
            spec, grasp = st.hdr.world, st.position
            if (isinstance(w, gt.PlanarArmWorld) and spec is not None
                    and spec.grasp_object is not None and st.lat.inside(grasp)):
                gap = float(w.tip_gaps(st.codes.rows([grasp]), spec.grasp_object)[0])
                if not gap <= spec.grasp_tolerance - w.tip_margin:
                    self.add("ground-truth", seq, f"'grasped' is not proved: the tip at "
                             f"{fmt(grasp)} is {gap:.6g} from the object, too close to the "
                             f"tolerance {spec.grasp_tolerance:g} to tell", grasp,
                             "unsure-grasp")
            return
        lat = st.lat
        targets = [t for t in st.hdr.targets if lat.inside(t)] + st.grasp_extra
        if not lat.inside(st.hdr.q0):
            return
        moves = 2 * lat.n if lat.adjacency == "axis" else 3**lat.n - 1
        maybe: list[Point] | None = None
        if moves > gt.MAX_MOVES:
            skipped = f"{moves:,} moves per point (limit {gt.MAX_MOVES:,})"
        else:
            # unsure points (too close to an obstacle for float geometry to judge) count
            # as free: the claim stands only if no target is reachable whatever they are
            maybe = gt.reachable_targets(w, lat, st.hdr.q0, targets, unsure_free=True)
            skipped = f"the lattice has {lat.size:,} points (limit {gt.MAX_SEARCH:,})"
        if maybe is None:
            self.notes.append(f"full-knowledge search skipped: {skipped}")
            why = self._unjudged(st, margin)
            if why is not None:
                text, point = why
                self.add("ground-truth", seq, f"'cannot grasp' is not proved: {text}, and the "
                         f"full-knowledge search that would settle it was skipped ({skipped})",
                         point, "cannot-grasp-unsure")
            return
        if not maybe:
            if st.left_by_max:  # the claim is about B_T; say if the rest could be reached
                out = gt.reachable_targets(w, lat, st.hdr.q0, st.left_by_max, unsure_free=False)
                if out:
                    self.notes.append(
                        f"'cannot grasp' holds for B_T only: {fmt(out[0])}, left out by "
                        f"max_targets = {st.hdr.max_targets}, is reachable from q0"
                        f"{_more(len(out))}")
            return
        found = gt.reachable_targets(w, lat, st.hdr.q0, targets, unsure_free=False)
        if found:
            self.add("ground-truth", seq, f"'cannot grasp' is false: the target "
                     f"{fmt(found[0])} is reachable from q0 in the world{_more(len(found))}",
                     found[0], "cannot-grasp")
        else:
            self.add("ground-truth", seq, f"'cannot grasp' is not proved: the target "
                     f"{fmt(maybe[0])} is reachable from q0 unless configurations within "
                     f"{margin:.3g} distance units of touching an obstacle (or the arm "
                     f"itself) are forbidden{_more(len(maybe))}", maybe[0],
                     "cannot-grasp-unsure")

    @staticmethod
    def _unjudged(st: State, margin: float) -> tuple[str, Point | None] | None:
        """The first thing a "cannot grasp" proof rests on that ground truth left open."""
        if st.unsure_q is not None:
            p, at, count = st.unsure_q
            return (f"it rests on {fmt(p)} reported forbidden{_at(at)}, which lies within "
                    f"{margin:.3g} of touching an obstacle or itself (float geometry "
                    f"cannot confirm it){_more(count)}"), p
        if st.unsure_at is not None:
            return _stood_on(st.unsure_at, margin), st.unsure_at[0]
        if st.grasp_extra:
            p = st.grasp_extra[0]
            return (f"{fmt(p)} may grasp the object (its tip is within {margin:.3g} of the "
                    f"tolerance) and is not in B_T{_more(len(st.grasp_extra))}"), p
        if st.grasps_open is not None:
            return st.grasps_open, None
        return None

    # ================================================================== the state

    def advance(self, st: State, ev: dict[str, Any]) -> None:
        """Apply the event to the state, as the Algorithm does (and only here)."""
        t = ev["type"]
        if t == "select":
            st.q_t = ev["target"]
            st.phase = Phase.CALL
        elif t == "algorithm1":
            st.counts["algorithm1_calls"] += 1
            st.q_t = ev["target"]
            st.plan = None
            if st.hdr.memory == "per-call":  # STEP 3's union runs over this call's q^i
                st.known = set()
                st.turns = {}
                st.stops = 0
            st.turns.setdefault(st.position, ev["seq"])
            st.phase = Phase.SENSE
        elif t == "sense":
            st.counts["sensor_calls"] += 1
            q = ev["forbidden"]
            st.known.update(q)
            fresh = [p for p in q if p not in st.learned and st.lat.inside(p)]
            for p in fresh:
                st.learned[p] = ev["seq"]
            st.learned_codes.update(st.codes.codes(st.codes.rows(fresh)).tolist())
            at = ev["at"]
            if at not in st.centres and st.lat.inside(at):
                st.centres[at] = ev["seq"]
                st.centre_rows.append(at)
                st.centre_codes.add(st.codes.code(at))
            st.last_q = q
            st.pending_next = None
            st.plan = None
            st.phase = Phase.P1
        elif t == "procedure1":
            for p in ev["removed"]:
                st.targets.remove(p)
            st.last_q = None
            if not len(st.targets):
                st.phase = Phase.EMPTY
            elif st.q_t not in st.targets:
                st.phase = Phase.SELECT
            else:
                st.phase = Phase.PLAN
        elif t == "plan":
            st.counts["plans"] += 1
            if ev["result"] == "path":
                st.plan, st.at_step = ev["path"], 0
                st.phase = Phase.GRASPED if st.position in st.targets else Phase.FOLLOW
            else:
                st.plan = None
                st.phase = Phase.P2
        elif t == "procedure2":
            st.targets.remove(ev["removed"])
            st.phase = Phase.EMPTY if not len(st.targets) else Phase.SELECT
        elif t == "moves":
            pts = ev["points"]
            st.counts["moves"] += len(pts)
            st.visited.update(pts)
            if st.plan is not None:
                st.at_step = min(st.at_step + len(pts), len(st.plan) - 1)
            st.position = pts[-1]
            st.phase = Phase.GRASPED if st.position in st.targets else Phase.FOLLOW
        elif t == "blocked":
            st.counts["path_changes"] += 1
            st.stops += 1
            st.turns.setdefault(ev["at"], ev["seq"])
            st.pending_next = ev["next"]
            st.plan = None
            st.phase = Phase.SENSE
        elif t == "end":
            st.phase = Phase.ENDED


# ---------------------------------------------------------------------- small helpers


def fmt(p: Point | None) -> str:
    """A point for a one-line message (long numbers shortened)."""
    if p is None:
        return "null"
    parts = [str(k) if -10**12 < k < 10**12 else f"{str(k)[:6]}...({len(str(k))} digits)"
             for k in p]
    return "[" + ",".join(parts) + "]"


def _tally(old: tuple[Point, int | None, int] | None, p: Point, seq: int | None,
           count: int) -> tuple[Point, int | None, int]:
    """Keep the first unsettled point (and its seq) and count them all."""
    return (p, seq, count) if old is None else (old[0], old[1], old[2] + count)


def _at(seq: int | None) -> str:
    return " (q0)" if seq is None else f" at seq {seq}"


def _stood_on(tally: tuple[Point, int | None, int], margin: float) -> str:
    p, seq, count = tally
    return (f"the robot stood on {fmt(p)}{_at(seq)}, within {margin:.3g} of touching an "
            f"obstacle or itself (float geometry cannot tell){_more(count)}")


def _more(count: int, what: str = "such points") -> str:
    return f" (and {count - 1} more {what})" if count > 1 else ""


def subsample(targets: list[_T], max_targets: int) -> list[_T]:
    """The deterministic subsample of docs/model.md: the ranks floor(i*N/m), i = 0..m-1."""
    total = len(targets)
    if total <= max_targets:
        return targets
    return [targets[(i * total) // max_targets] for i in range(max_targets)]


def _snap(lat: Lattice, q: tuple[float, ...]) -> list[int]:
    """The lattice index of each joint value, or -1 where q is not a lattice value.

    Within 10^-6 of a step, exactly; a float estimate settles the clear cases first.
    """
    out = []
    for i, v in enumerate(q):
        step_f = float(lat.steps[i])
        # the float estimate only where its rounding is far below 10^-6 of a step (and
        # never with a step that underflows): else decide exactly
        if step_f > 0 and max(abs(v), abs(lat.lower[i])) < 1e6 * step_f:
            kf = (v - lat.lower[i]) / step_f
            kk = round(kf) if abs(kf) < 1e12 else 0
            if abs(kf) < 1e6 and abs(kf - kk) < SNAP_F / 2:
                out.append(int(kk))
                continue
            if abs(kf) < 1e6 and abs(kf - kk) > 2 * SNAP_F:
                out.append(-1)
                continue
        k = (exact(v) - exact(lat.lower[i])) / lat.steps[i]
        kk = round(k)
        out.append(int(kk) if abs(k - kk) <= SNAP else -1)
    return out


SNAP_F = float(SNAP)
