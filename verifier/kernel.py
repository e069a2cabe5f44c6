"""The trusted kernel: the checker's state, one check per invariant, and ``advance``.

Read beside the paper and docs/invariants.md, whose order this file follows; what
an ACCEPTED verdict then means is stated in docs/accepted.md.  The state is what the
paper's Algorithm keeps - the robot's point, the list B_T, the current q^T, the known
forbidden set (the union of the sensed Q, per Algorithm 1 call in the ``per-call``
memory mode), the current plan - plus what the proof reasons about: the
path-changing points.  For every typed event the driver (:mod:`graspcert.verifier.checker`)
runs, in this order:

    check_format        1  M0-M2, B0-B4: the run has the Algorithm's shape (SHAPE)
    check_bounds        2  inequality (1): every point lies in X
    check_sensor        3  B1 (Algorithm 1 STEP 1): a sense at the robot, Q(c) within Y(c)
    check_static_world  4  conditions 3-4: no point both forbidden and allowed
    check_plan          5  B3 (STEP 3 result 1): the path PI returned
    check_follow        6  B4 (STEP 4): the moves follow the plan, stops are blocked
    check_distinct      7  T1-T2, the proof: path-changing points distinct, at most |known|
    check_pruning       8  P1, P2 and the choice of q^T in M0/M2; N_BT
    check_certificate   9  B3 (STEP 3 result 2): the closed set behind "unreachable"
    check_claim        10  M0-M2 and B4.1: the Algorithm's final message and the totals

The labels (M0 ... B4.2, P1, P2, T1-T4) are the numbered restatement of the paper's
programs at the top of reference/algorithm.py: the verifier shares no code with it,
only those line labels, as the two read the same paper.

then ground truth (11, :mod:`graspcert.verifier.truth`, which only reads this state), and then
:func:`advance`, the one state transition.  A check is a function of (state, event)
that yields the rules the event breaks, as :class:`Bad` values, against the state as
it was *before* the event; it writes nothing.  Checks are local: no search.  The
header's own checks are in :mod:`graspcert.verifier.header`; the line-level part of invariant 1
(strict JSON, typed records, ``seq``, the end record) is the driver's.
"""

from __future__ import annotations

import enum
import operator
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass, field
from typing import Any, NamedTuple

from graspcert.verifier.lattice import Ball, Centres, Codes, Lattice, Point
from graspcert.verifier.records import Header, event_points
from graspcert.verifier.text import fmt, more

Event = dict[str, Any]  # a typed event (verifier.records.type_event)

INVARIANTS = ("format", "bounds", "sensor", "static-world", "plan", "follow", "distinct",
              "pruning", "certificate", "claim", "ground-truth")


class Bad(NamedTuple):
    """A broken rule: invariant id, the event's seq (None: the header), why, where, check."""

    invariant: str
    seq: int | None
    message: str
    point: Point | None = None
    check: str | None = None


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
        return sorted(self.alive.intersection(pts), key=self.rank.__getitem__)

    def remove(self, p: Point) -> None:
        self.alive.discard(p)


@dataclass
class State:
    """What the Algorithm knows, and what the proof reasons about.  Written by advance only."""

    hdr: Header
    lat: Lattice
    ball: Ball
    stencil: frozenset[Point]
    codes: Codes
    centres: Centres  # every sensor centre, with the seq of its first call
    phase: Phase = Phase.SELECT
    position: Point = ()
    q_t: Point | None = None
    targets: Targets = field(default_factory=lambda: Targets(()))
    known: set[Point] = field(default_factory=set)  # planning knowledge, Algorithm 1 STEP 3
    learned: dict[Point, int] = field(default_factory=dict)  # every Q point -> seq first seen
    visited: set[Point] = field(default_factory=set)  # every point the robot stood on
    turns: dict[Point, int] = field(default_factory=dict)  # path-changing points in scope
    stops: int = 0  # blocked stops in scope
    plan: list[Point] | None = None
    at_step: int = 0  # the robot is at plan[at_step]
    last_q: list[Point] | None = None  # Q of the sensor call Procedure1 is about
    pending_next: Point | None = None  # the blocked point the next sense must report
    counts: dict[str, int] = field(default_factory=lambda: dict.fromkeys(
        ("moves", "path_changes", "sensor_calls", "plans", "algorithm1_calls"), 0))


def start(hdr: Header) -> State:
    """The state before the first event: the robot at q0 (which it has stood on), B_T whole."""
    lat = hdr.lattice
    ball, stencil = Ball.of(lat, hdr.radius), frozenset(hdr.stencil)
    codes = Codes(lat, hdr.stencil, hdr.stencil_rows)
    return State(hdr, lat, ball, stencil, codes, Centres(lat, ball, codes, stencil),
                 position=hdr.q0, visited={hdr.q0}, targets=Targets(hdr.targets))


# ================================================================== the invariants


def check_format(st: State, ev: Event) -> Iterator[Bad]:
    """Invariant 1 "format" (``shape``, ``call-number``): the run has the Algorithm's shape
    (M0-M2, B0-B4.2).

    The event must be one the Algorithm performs next (the Algorithm's STEP 1-2,
    Algorithm 1's STEP 1-4).  A misplaced event is charged to the invariant whose step
    is missing (SHAPE), except a misplaced ``end`` (claim) and a ``procedure2`` without
    a failed plan (pruning).
    """
    t = ev["type"]
    allowed, owner, what = SHAPE[st.phase]
    if t in allowed:
        if t == "algorithm1" and ev["call"] != st.counts["algorithm1_calls"] + 1:
            yield Bad("format", ev["seq"], f"Algorithm 1 call numbered {ev['call']}, expected "
                      f"{st.counts['algorithm1_calls'] + 1}", None, "call-number")
        return
    if st.phase is Phase.ENDED:
        return  # reported by the driver as "an event after the end record"
    if t == "end":
        yield Bad("claim", ev["seq"], f"the trace ends with {ev['claim']!r} but the Algorithm "
                  f"has not terminated: {what}", None, "premature-end")
    elif t == "procedure2":
        yield Bad("pruning", ev["seq"], f"Procedure2 drops {fmt(ev['removed'])} without a "
                  "failed plan (Algorithm 1 STEP 3 result 2)", ev["removed"], "procedure2-cause")
    else:
        yield Bad(owner, ev["seq"], f"{t!r} out of turn: {what}", st.position, "shape")


def check_bounds(st: State, ev: Event) -> Iterator[Bad]:
    """Invariant 2 "bounds" (``in-X``): inequality (1) - every point the event names is in X."""
    lat = st.lat
    for label, pts in event_points(ev):
        if lat.inside(pts[0]) if len(pts) == 1 else st.codes.all_in_x(pts):
            continue  # all in X (a long list as one batch)
        bad = [p for p in pts if not lat.inside(p)]
        if bad:
            yield Bad("bounds", ev["seq"], f"{ev['type']}.{label}: {fmt(bad[0])} is outside X "
                      f"(0 <= k_i < {list(lat.points)}){more(len(bad))}", bad[0], "in-X")


def check_sensor(st: State, ev: Event) -> Iterator[Bad]:
    """Invariant 3 "sensor": B1 (Algorithm 1 STEP 1), condition 6 - sensed where the robot
    is, Q in Y."""
    if ev["type"] != "sense":
        return
    at, seq = ev["at"], ev["seq"]
    if at != st.position:
        yield Bad("sensor", seq, f"sensor call at {fmt(at)} but the robot is at "
                  f"{fmt(st.position)}", at, "at-robot")
    q = ev["forbidden"]
    if st.lat.inside(at) and st.codes.all_in_x(q) and int(st.codes.said(at, q).sum()) == len(q):
        return  # every point of Q (a set) is found in Y(at)
    out = [p for p in q if tuple(map(operator.sub, p, at)) not in st.stencil]
    if out:
        yield Bad("sensor", seq, f"Q({fmt(at)}) holds {fmt(out[0])}, outside Y({fmt(at)}) "
                  f"(the sensor ball){more(len(out))}", out[0], "q-in-y")


def check_static_world(st: State, ev: Event) -> Iterator[Bad]:
    """Invariant 4 "static-world": preliminary conditions 3-4, the obstacles never change.

    (a) ``stays-forbidden``: a point once reported forbidden is in Q of every later
    call whose Y holds it; (b) ``stays-allowed``: a point once reported allowed (in
    some Y(c) but not in Q(c)) is never reported forbidden; (c) ``occupied``,
    ``visited``: no point the robot has stood on (q0, every point it moved into, the
    one it stands on now) is reported forbidden, whatever the memory mode.  The
    converse of (c) is invariant 6 (``enters-known``).
    """
    if ev["type"] != "sense":
        return
    at, seq, q = ev["at"], ev["seq"], ev["forbidden"]
    own = at == st.position and at in q
    if own:
        yield Bad("static-world", seq, f"Q({fmt(at)}) reports the robot's own point forbidden",
                  at, "occupied")
    stood = [] if st.visited.isdisjoint(q) else [
        p for p in q if p in st.visited and not (own and p == at)]
    if stood:
        yield Bad("static-world", seq, f"Q({fmt(at)}) reports {fmt(stood[0])} forbidden, but "
                  f"the robot stood on it earlier{more(len(stood))}", stood[0], "visited")
    if not st.lat.inside(at):
        return
    codes = st.codes
    inside = codes.in_x(q)
    lost = st.centres.lost(codes.ball_codes(at), codes.said(at, q))
    if len(lost):  # (a) forbidden before, in Y(at) now, but not in Q(at)
        p = codes.point(int(lost[0]))
        yield Bad("static-world", seq, f"{fmt(p)} was reported forbidden at seq "
                  f"{st.learned[p]} but Q({fmt(at)}) reports it allowed{more(len(lost))}", p,
                  "stays-forbidden")
    hit = st.centres.covering(inside)
    if hit is not None:  # (b) new in Q(at) but inside Y of an earlier sensor call
        p, c = hit
        yield Bad("static-world", seq, f"Q({fmt(at)}) reports {fmt(p)} forbidden but the "
                  f"sensor call at {fmt(c)} (seq {st.centres.seq[c]}) reported it allowed", p,
                  "stays-allowed")


def check_plan(st: State, ev: Event) -> Iterator[Bad]:
    """Invariant 5 "plan": B3 (Algorithm 1 STEP 3 result 1) - L(q^n, q^T) as PI must
    return it.

    It starts at the robot (``from-robot``, ``ends``), ends at q^T (``to-target``),
    moves between adjacent lattice points (``adjacent``) and meets no point of the
    known forbidden set (``avoids-known``: the union of Q so far, or of this Algorithm
    1 call's Q in the per-call mode).  Staying in X is invariant 2.
    """
    if ev["type"] != "plan":
        return
    seq, fr, to = ev["seq"], ev["from"], ev["to"]
    if fr != st.position:
        yield Bad("plan", seq, f"PI plans from {fmt(fr)} but the robot is at "
                  f"{fmt(st.position)}", fr, "from-robot")
    if st.q_t is not None and to != st.q_t:
        yield Bad("plan", seq, f"PI plans to {fmt(to)} but q^T is {fmt(st.q_t)}", to,
                  "to-target")
    if ev["result"] != "path":
        return
    path = ev["path"]
    if path[0] != fr or path[-1] != to:
        end = path[0] if path[0] != fr else path[-1]
        yield Bad("plan", seq, f"the path runs from {fmt(path[0])} to {fmt(path[-1])}, not "
                  f"from {fmt(fr)} to {fmt(to)}", end, "ends")
    i = st.codes.first_jump(path)
    if i is not None:
        yield Bad("plan", seq, f"path step {i}: {fmt(path[i - 1])} -> {fmt(path[i])} is "
                  f"not one {st.lat.adjacency} move", path[i], "adjacent")
    if not st.known.isdisjoint(path):
        hits = [(i, p) for i, p in enumerate(path) if p in st.known]
        i, p = hits[0]
        yield Bad("plan", seq, f"path point {i} {fmt(p)} is known forbidden (reported at seq "
                  f"{st.learned.get(p)}){more(len(hits))}", p, "avoids-known")


def check_follow(st: State, ev: Event) -> Iterator[Bad]:
    """Invariant 6 "follow": B4, B4.1, B4.2 (Algorithm 1 STEP 4) and Note 2 - the robot
    follows L(q^n, q^T).

    The trajectory starts at q0 and is connected (``connected``: each Algorithm 1 call
    starts where the robot stands); every move is the plan's next point (``on-plan``)
    and never a point reported forbidden (``enters-known``); the robot stops at the
    first target of B_T it reaches (case 1, ``stops-at-target``) or where the next
    point is blocked (case 2, ``blocked-at``, ``blocked-next``), and that point is then
    in Q of the sensor call made at the stop (``stop-learns``).
    """
    t, seq = ev["type"], ev["seq"]
    if t == "algorithm1" and ev["from"] != st.position:
        yield Bad("follow", seq, f"Algorithm 1 starts at {fmt(ev['from'])} but the robot is "
                  f"at {fmt(st.position)}", ev["from"], "connected")
    elif t == "moves":
        here, plan, step = st.position, st.plan, st.at_step
        pts = ev["points"]
        for i, p in enumerate(pts):
            if plan is not None and step + 1 < len(plan) and plan[step + 1] == p:
                step += 1
            elif plan is not None:
                due = fmt(plan[step + 1]) if step + 1 < len(plan) else "nothing (path ended)"
                yield Bad("follow", seq, f"move {i} goes to {fmt(p)} but the plan's next point "
                          f"is {due}", p, "on-plan")
                break
            elif not st.lat.adjacent(here, p):
                yield Bad("follow", seq, f"move {i}: {fmt(here)} -> {fmt(p)} is not one move",
                          p, "connected")
                break
            here = p
        entered = [p for p in pts if p in st.learned]
        if entered:
            yield Bad("follow", seq, f"the robot enters {fmt(entered[0])}, known forbidden "
                      f"since seq {st.learned[entered[0]]}", entered[0], "enters-known")
        passed = [p for p in pts[:-1] if p in st.targets]
        if passed:
            yield Bad("follow", seq, f"the robot passes the target {fmt(passed[0])} of B_T "
                      "without stopping (Algorithm 1 STEP 4 case 1)", passed[0],
                      "stops-at-target")
    elif t == "blocked":
        at, nxt = ev["at"], ev["next"]
        if at != st.position:
            yield Bad("follow", seq, f"blocked at {fmt(at)} but the robot is at "
                      f"{fmt(st.position)}", at, "blocked-at")
        plan, step = st.plan, st.at_step
        if plan is not None and (step + 1 >= len(plan) or plan[step + 1] != nxt):
            due = fmt(plan[step + 1]) if step + 1 < len(plan) else "nothing (path ended)"
            yield Bad("follow", seq, f"blocked next point {fmt(nxt)} is not the plan's next "
                      f"point {due}", nxt, "blocked-next")
    elif t == "sense" and st.pending_next is not None and st.pending_next not in ev[
            "forbidden"]:
        yield Bad("follow", seq, f"the robot stopped at {fmt(ev['at'])} before "
                  f"{fmt(st.pending_next)}, but Q({fmt(ev['at'])}) does not report that point "
                  "forbidden: the path change learns nothing", st.pending_next, "stop-learns")


def check_distinct(st: State, ev: Event) -> Iterator[Bad]:
    """Invariant 7 "distinct": the theorem's proof (T1, T2), its two arguments made
    concrete.

    ``different``: every path-changing point differs from the earlier ones (those of
    this Algorithm 1 call; of the whole run when memory persists); ``finite``: after
    each stop the number of stops does not exceed the number of known forbidden points
    (each stop learns one).
    """
    t, seq = ev["type"], ev["seq"]
    if t == "blocked" and ev["at"] in st.turns:
        yield Bad("distinct", seq, f"path-changing point {fmt(ev['at'])} repeats the one of seq "
                  f"{st.turns[ev['at']]} (the proof shows they are all different)", ev["at"],
                  "different")
    elif t == "sense" and st.pending_next is not None and st.stops > len(st.known):
        known = len(st.known) + len(set(ev["forbidden"]).difference(st.known))
        if st.stops > known:
            yield Bad("distinct", seq, f"{st.stops} stops but only {known} known forbidden "
                      "points (each path change must learn a new one)", ev["at"], "finite")


def check_pruning(st: State, ev: Event) -> Iterator[Bad]:
    """Invariant 8 "pruning": P1 (Procedure1), P2 (Procedure2) and the choice of q^T in
    M0 and M2.

    ``procedure1`` (preliminary condition 7, Algorithm 1 STEP 2) removes exactly the
    targets in the last Q, keeping B_T's order; ``procedure2`` (condition 8, STEP 3
    result 2) removes exactly the target whose plan failed; ``select``: the Algorithm
    takes the first point of B_T (its opening and STEP 2; or the header's rule);
    ``n_bt``: N_BT is the length of B_T.
    """
    t, seq = ev["type"], ev["seq"]
    tg = st.targets
    if t == "select":
        if st.hdr.target_order == "first":
            want_index, want = 0, tg.first()
        else:
            live = tg.live()
            dist = [st.lat.distance(st.position, p) for p in live]
            want_index = dist.index(min(dist)) if dist else 0
            want = live[want_index] if live else None
        if want is not None and (ev["target"] != want or ev["index"] != want_index):
            yield Bad("pruning", seq, f"q^T := {fmt(ev['target'])} (index {ev['index']}) but the "
                      f"rule {st.hdr.target_order!r} takes {fmt(want)} (index {want_index})",
                      ev["target"], "select")
        if ev["n_bt"] != len(tg):
            yield Bad("pruning", seq, f"n_bt {ev['n_bt']} but B_T holds {len(tg)}", None, "n_bt")
    elif t == "algorithm1" and st.q_t is not None and ev["target"] != st.q_t:
        yield Bad("pruning", seq, f"Algorithm 1 is called for {fmt(ev['target'])} but q^T is "
                  f"{fmt(st.q_t)}", ev["target"], "select")
    elif t == "procedure1":
        due, got = tg.in_order(st.last_q or []), ev["removed"]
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
            yield Bad("pruning", seq, f"Procedure1 {why}", culprit, "procedure1")
        left = len(tg) - len({p for p in got if p in tg})
        if ev["n_bt"] != left:
            yield Bad("pruning", seq, f"n_bt {ev['n_bt']} but {left} targets are left", None,
                      "n_bt")
    elif t == "procedure2" and st.phase is Phase.P2:
        if ev["removed"] != st.q_t:
            yield Bad("pruning", seq, f"Procedure2 removes {fmt(ev['removed'])} but the plan "
                      f"that failed was for {fmt(st.q_t)}", ev["removed"], "procedure2")
        left = len(tg) - (1 if ev["removed"] in tg else 0)
        if ev["n_bt"] != left:
            yield Bad("pruning", seq, f"n_bt {ev['n_bt']} but {left} targets are left", None,
                      "n_bt")


def check_certificate(st: State, ev: Event) -> Iterator[Bad]:
    """Invariant 9 "certificate": B3 (Algorithm 1 STEP 3 result 2) - "unreachable" is
    proved.

    The set S holds exactly one endpoint (``holds-endpoint``, ``one-endpoint``) and is
    closed (``closed``): every neighbour of a point of S is in S, known forbidden, or
    outside X.  Then every path from the point inside to the point outside must cross a
    known forbidden point; checked by looking at neighbours only, no search.
    """
    if ev["type"] != "plan" or ev["result"] != "unreachable":
        return
    seq, cert = ev["seq"], ev["certificate"]
    s = cert["points"]
    inner, outer = ((ev["from"], ev["to"]) if cert["contains"] == "start"
                    else (ev["to"], ev["from"]))
    if inner not in s:
        yield Bad("certificate", seq, f"the certificate says it contains the "
                  f"{cert['contains']} {fmt(inner)} but does not", inner, "holds-endpoint")
    if outer in s:
        yield Bad("certificate", seq, f"the certificate holds both endpoints ({fmt(inner)} "
                  f"and {fmt(outer)})", outer, "one-endpoint")
    leak = st.codes.first_leak(st.codes.in_x(s), list(st.known), st.codes.move_rows())
    if leak is not None:  # (points outside X are invariant 2's)
        p, nb = leak
        yield Bad("certificate", seq, f"the certificate leaks: {fmt(p)} has the "
                  f"neighbour {fmt(nb)}, which is neither in it nor known forbidden",
                  nb, "closed")


def check_claim(st: State, ev: Event) -> Iterator[Bad]:
    """Invariant 10 "claim": the Algorithm's final message (M0, M1 with B4.1, M2), and
    the totals.

    ``grasp-target``, ``grasp-reached``: "grasped" only at a target of the current B_T
    on which the robot stands (Algorithm STEP 1, Algorithm 1 STEP 4 case 1);
    ``targets-left``: "cannot be grasped" only with B_T empty (Algorithm STEP 2), every
    removal having passed invariants 8 and 9; ``totals``: they match the events.
    """
    if ev["type"] != "end":
        return
    seq = ev["seq"]
    if ev["claim"] == "grasped":
        g = ev["grasp"]
        if g not in st.targets:
            yield Bad("claim", seq, f"grasped at {fmt(g)}, which is not a target of B_T", g,
                      "grasp-target")
        elif g != st.position:
            yield Bad("claim", seq, f"grasped at {fmt(g)} but the robot is at "
                      f"{fmt(st.position)}", g, "grasp-reached")
    elif len(st.targets):
        yield Bad("claim", seq, f"'cannot grasp' with {len(st.targets)} targets left in B_T",
                  st.targets.first(), "targets-left")
    want = {**st.counts, "known_forbidden": len(st.learned), "targets_left": len(st.targets)}
    wrong = [k for k, v in want.items() if ev["totals"][k] != v]
    if wrong:
        k = wrong[0]
        yield Bad("claim", seq, f"totals.{k} is {ev['totals'][k]} but the events give {want[k]}"
                  f"{more(len(wrong), 'fields')}", None, "totals")


CHECKS: tuple[Callable[[State, Event], Iterator[Bad]], ...] = (
    check_format, check_bounds, check_sensor, check_static_world, check_plan, check_follow,
    check_distinct, check_pruning, check_certificate, check_claim)


# the checks an event type can fail (each check also returns at once on other types)
_ON: dict[str, tuple[Callable[[State, Event], Iterator[Bad]], ...]] = {
    "select": (check_pruning,), "algorithm1": (check_follow, check_pruning),
    "sense": (check_sensor, check_static_world, check_follow, check_distinct),
    "procedure1": (check_pruning,), "plan": (check_plan, check_certificate),
    "procedure2": (check_pruning,), "moves": (check_follow,),
    "blocked": (check_follow, check_distinct), "end": (check_claim,)}
FOR_TYPE = {t: tuple(c for c in CHECKS if c in (check_format, check_bounds, *on))
            for t, on in _ON.items()}


def check(st: State, ev: Event) -> Iterator[Bad]:
    """Invariants 1-10 on one event, in the order of docs/invariants.md (those its type
    can fail: ``FOR_TYPE``)."""
    st.codes.next_event()
    for c in FOR_TYPE[ev["type"]]:
        yield from c(st, ev)


# ================================================================== the state transition


def advance(st: State, ev: Event) -> None:
    """Apply the event to the state, as the Algorithm does: the only place the state changes."""
    t = ev["type"]
    if t == "select":  # Algorithm STEP 2: q^T := a point of B_T
        st.q_t = ev["target"]
        st.phase = Phase.CALL
    elif t == "algorithm1":  # Algorithm STEP 1: Algorithm 1 from q^c, n := 0
        st.counts["algorithm1_calls"] += 1
        st.q_t = ev["target"]
        st.plan = None
        if st.hdr.memory == "per-call":  # STEP 3's union runs over this call's q^i
            st.known = set()
            st.turns = {}
            st.stops = 0
        st.turns.setdefault(st.position, ev["seq"])
        st.phase = Phase.SENSE
    elif t == "sense":  # Algorithm 1 STEP 1: the sensor supplies Y, Z, Q
        st.counts["sensor_calls"] += 1
        q = ev["forbidden"]
        inside = st.codes.in_x(q)
        new = set(inside)  # each point hashed once: the set ops below reuse its hashes
        st.known.update(new if inside is q else q)
        seq: int = ev["seq"]  # the seq a point was first reported at, for those new to it
        st.learned.update(dict.fromkeys(new.difference(st.learned), seq))
        if st.lat.inside(ev["at"]):
            st.centres.add(ev["at"], ev["seq"], inside)
        st.last_q = q
        st.pending_next = None
        st.plan = None
        st.phase = Phase.P1
    elif t == "procedure1":  # Algorithm 1 STEP 2
        for p in ev["removed"]:
            st.targets.remove(p)
        st.last_q = None
        if not len(st.targets):
            st.phase = Phase.EMPTY
        elif st.q_t not in st.targets:
            st.phase = Phase.SELECT
        else:
            st.phase = Phase.PLAN
    elif t == "plan":  # Algorithm 1 STEP 3
        st.counts["plans"] += 1
        if ev["result"] == "path":
            st.plan, st.at_step = ev["path"], 0
            st.phase = Phase.GRASPED if st.position in st.targets else Phase.FOLLOW
        else:
            st.plan = None
            st.phase = Phase.P2
    elif t == "procedure2":  # Algorithm 1 STEP 3 result 2
        st.targets.remove(ev["removed"])
        st.phase = Phase.EMPTY if not len(st.targets) else Phase.SELECT
    elif t == "moves":  # Algorithm 1 STEP 4
        pts = ev["points"]
        st.counts["moves"] += len(pts)
        st.visited.update(pts)
        if st.plan is not None:
            st.at_step = min(st.at_step + len(pts), len(st.plan) - 1)
        st.position = pts[-1]
        st.phase = Phase.GRASPED if st.position in st.targets else Phase.FOLLOW
    elif t == "blocked":  # Algorithm 1 STEP 4 case 2: n := n + 1, q^n := q*
        st.counts["path_changes"] += 1
        st.stops += 1
        st.turns.setdefault(ev["at"], ev["seq"])
        st.pending_next = ev["next"]
        st.plan = None
        st.phase = Phase.SENSE
    elif t == "end":
        st.phase = Phase.ENDED
