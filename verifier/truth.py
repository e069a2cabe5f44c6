"""Invariant 11, ground truth: the run and its claim against the world the header states.

Everything the verifier knows about the world is here, apart from the geometry itself
(:mod:`graspcert.verifier.world`).  Ground truth keeps its own state (:class:`Truth`: the world
and what its geometry left undecided) and reads the kernel's state without
ever writing it.  It has four parts, each yielding :class:`~graspcert.verifier.kernel.Bad`
values (and, from the header and the end, notes as plain strings):

    open_world     the no-world rule: a trace whose world cannot be judged is not
                   accepted unless ground truth was switched off (--no-world)
    check_header   q0 is free; the object's grasps are B_T (preliminary condition 1)
    check_event    at every sense, Q(c) is the forbidden part of Y(c) (condition 6);
                   at every move, the robot enters no forbidden point
    check_claim    at the end, the claim holds in the world (docs/accepted.md)

The geometry decides every configuration exactly, so the kernel's local proof, with
each of its readings confirmed here, proves the claim about the world: ground truth
makes no search.  Only a configuration left undecided at the precision cap (none is
expected) calls for the full-knowledge search of :func:`check_claim`, which then
judges the world, not the proof.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np
import numpy.typing as npt

from graspcert.verifier import world as gt
from graspcert.verifier.header import left_out, subsample
from graspcert.verifier.kernel import Bad, Event, State
from graspcert.verifier.lattice import IntRows, Lattice, Point, among, distinct
from graspcert.verifier.records import Header
from graspcert.verifier.text import fmt, more
from graspcert.verifier.world import planar, search
from graspcert.verifier.world.common import CAP_BITS, Floats, Verdicts
from graspcert.verifier.world.spec import KINDS, WorldSpec
from graspcert.verifier.world.urdf import SpatialWorld
from graspcert.verifier.world.urdf_grasps import grasp_walk

MAX_VERDICTS = 1 << 26  # lattice points: up to this, a byte per point holds its verdict
Tally = tuple[Point, int | None, int]  # the first unsettled point, its seq (None: q0), count


class GraspWorld(Protocol):
    """An arm's world: it judges grasps of an object as well as configurations."""

    def classify(self, rows: IntRows) -> Verdicts: ...
    def grasp_verdicts(self, rows: IntRows, obj: tuple[float, ...],
                       tol: float) -> Verdicts: ...
    def tip_gaps(self, rows: IntRows, obj: tuple[float, ...]) -> Floats: ...
    def describe(self) -> str: ...


def _arm(w: gt.World) -> GraspWorld | None:
    """The world as an arm's world (planar or URDF), or None for configuration space."""
    return None if isinstance(w, gt.CSpaceWorld) else w  # type: ignore[return-value]


@dataclass
class Truth:
    """Ground truth's own state: the world, and what its geometry left open (planar arm)."""

    world: gt.World
    spec: WorldSpec
    unsure_q: Tally | None = None  # reported forbidden, UNSURE
    unsure_at: Tally | None = None  # stood on (q0, moves), UNSURE
    grasp_extra: list[Point] = field(default_factory=list)  # possible grasps not in B_T
    grasps_open: str | None = None  # why the object's grasps could not be settled
    unscanned: bool = False  # the object's grasps were not scanned at all (lattice too large)
    left_by_max: list[Point] = field(default_factory=list)  # targets max_targets left out
    unsure_targets: set[Point] = field(default_factory=set)  # targets whose grasp is undecided
    judged: dict[int, int] = field(default_factory=dict)  # point code -> verdict, once each
    verdict_map: Verdicts | None = None  # verdict + 1 per point of a small X (0: not judged)


def judge(tr: Truth, st: State, rows: IntRows, codes: IntRows | None = None) -> Verdicts:
    """The world's verdicts on index rows inside X, each distinct point judged once.

    Obstacles are static (preliminary conditions 3-4), so a point's verdict never
    changes; the balls of nearby sensor calls overlap (two to four times over on the
    built-ins), and the robot moves through points already sensed.  On a lattice of at
    most MAX_VERDICTS points the verdicts are a byte per point (verdict + 1, 0 for not
    yet judged; allocated zeroed, so only the pages of sensed points are touched); on a
    larger one an arm's are kept by code.  Configuration space is judged afresh each
    time unless painted whole at the start (:meth:`CSpaceWorld.painted`): its boxes and
    balls are cheaper to test again than to look up, the lookups scattered over pages
    of a large X.  The geometry is asked only about points not judged before.
    """
    if tr.verdict_map is None and isinstance(tr.world, gt.CSpaceWorld):
        return tr.world.classify(rows)
    if codes is None:
        codes = st.codes.codes(rows)
    if st.lat.size <= MAX_VERDICTS:
        if tr.verdict_map is None:
            tr.verdict_map = np.zeros(st.lat.size, dtype=np.int8)
        got = tr.verdict_map[codes]
        if not got.all():
            new = (got == 0).nonzero()[0]
            got[new] = tr.world.classify(rows[new]) + 1
            tr.verdict_map[codes[new]] = got[new]
        out: Verdicts = got - 1
        return out
    memo, keys = tr.judged, codes.tolist()
    seen = [memo.get(c, -1) for c in keys]
    todo = [i for i, v in enumerate(seen) if v < 0]
    if todo:
        for i, v in zip(todo, tr.world.classify(rows[todo]).tolist(), strict=True):
            seen[i] = memo[keys[i]] = v
    return np.array(seen, dtype=np.int8)


def final_notes(tr: Truth) -> list[str]:
    """How the world was judged, for the report (an arm: the exact path's counts)."""
    w = _arm(tr.world)
    return [w.describe()] if w is not None else []


def open_world(hdr: Header, spec: WorldSpec | None, lat: Lattice,
               use_world: bool) -> tuple[Truth | None, list[Bad | str]]:
    """The world to judge the trace against, or None; and the rule ``no-world``.

    A trace whose world the verifier cannot judge (a robot kind other than ``cspace``,
    ``planar-arm`` and ``urdf``, or a malformed world of those kinds) is not accepted unless
    ground truth is switched off: without a world a forged reading cannot be told from
    a true one (docs/accepted.md, G4 and C5).
    """
    if not use_world:
        return None, ["ground truth skipped: --no-world"]
    if spec is not None:
        w = gt.build(spec, lat)
        return Truth(w, spec, verdict_map=w.painted() if isinstance(w, gt.CSpaceWorld)
                     else None), []
    if hdr.kind in KINDS:
        note = "ground truth skipped: the header's world is malformed"
        why = f"the header's {hdr.kind} world is malformed (see the format violations)"
    else:
        note = f"ground truth skipped: no world (robot kind {hdr.kind!r})"
        why = (f"robot kind {hdr.kind!r} carries no world the verifier can evaluate (only "
               f"{', '.join(map(repr, KINDS))})")
    return None, [note, Bad("ground-truth", None, f"{why}, so no sensor reading can be "
                            "checked against the world; --no-world checks the proof relative "
                            "to its sensor readings", None, "no-world")]


def check_header(tr: Truth, st: State) -> Iterator[Bad | str]:
    """Invariant 11, header part: q0 is free (``start``); B_T is the object's grasps.

    ``grasp-target``: for an arm (planar or URDF) whose B_T came from an object, every
    target's tip (tool point) is within the tolerance; ``grasp-missing``,
    ``grasp-subsample``: B_T holds every grasp, or with ``max_targets`` is their
    subsample (preliminary condition 1).
    """
    hdr, lat = st.hdr, st.lat
    tr.left_by_max = left_out(hdr, lat)
    if lat.inside(hdr.q0):  # judged with Y(q0), which the first sensor call reads
        ball, codes = st.codes.ball_and_codes(hdr.q0)
        at = int(np.searchsorted(codes, st.codes.code(hdr.q0)))
        if at == len(codes) or codes[at] != st.codes.code(hdr.q0):  # a stencil without 0
            ball, at = st.codes.rows([hdr.q0]), 0
            codes = st.codes.codes(ball)
        v0 = judge(tr, st, ball, codes)[at]
        if v0 == gt.FORBIDDEN:
            yield Bad("ground-truth", None, f"q0 {fmt(hdr.q0)} is forbidden in the world",
                      hdr.q0, "start")
        elif v0 == gt.UNSURE:
            tr.unsure_at = (hdr.q0, None, 1)
    spec, w = tr.spec, _arm(tr.world)
    if w is None or spec.grasp_object is None:
        return
    inside = [t for t in hdr.targets if lat.inside(t)]
    rows = np.array(inside, dtype=np.int64).reshape(-1, lat.n)
    scan = _grasps(w, lat, spec.grasp_object, spec.grasp_tolerance)
    if scan is None:
        verdict = w.grasp_verdicts(rows, spec.grasp_object, spec.grasp_tolerance)
    else:  # the scan decided every point of X: 1 a grasp, 2 undecided, 0 not a grasp
        have = st.codes.codes(rows)
        verdict = np.where(among(have, scan[0]), 1, 2 * among(have, scan[1])).astype(np.int8)
    bad = np.flatnonzero(verdict == 0).tolist()
    if bad:
        t = inside[bad[0]]
        gap = float(w.tip_gaps(rows[bad[0]:bad[0] + 1], spec.grasp_object)[0])
        yield Bad("ground-truth", None, f"target {fmt(t)} does not grasp the object: its tip "
                  f"is {gap:.6g} from it (tolerance {spec.grasp_tolerance:g}){more(len(bad))}",
                  t, "grasp-target")
    tr.unsure_targets = {inside[i] for i in np.flatnonzero(verdict == 2).tolist()}
    yield from _check_grasp_set(tr, st, inside, scan)


def _check_grasp_set(tr: Truth, st: State, inside: list[Point],
                     scan: tuple[IntRows, IntRows] | None) -> Iterator[Bad | str]:
    """B_T holds every grasp of the object: one linear scan of X (planar arm) or the
    verifier's own pruned walk of the joint prefixes (URDF arm), no search.

    A B_T that left some out could make "cannot be grasped" true of the list and false
    of the object; with ``max_targets = m`` B_T must be the subsample of that scan.
    """
    lat, hdr = st.lat, st.hdr
    if scan is None:
        size = f"the lattice has {lat.size:,} points (limit {planar.MAX_GRASP_SCAN:,})"
        tr.grasps_open = f"the object's grasps were not scanned: {size}"
        tr.unscanned = True
        yield f"grasp set of the object not checked: {size}"
        return
    sure, maybe = scan
    have = st.codes.codes(st.codes.rows(inside))

    def not_in_bt(codes: IntRows) -> list[Point]:
        out = codes[~among(codes, distinct(have))]
        rows = (out[:, None] // st.codes.strides[None, :]) % st.codes.dims[None, :]
        return [tuple(r) for r in rows.tolist()]

    m = hdr.max_targets
    if m is None or len(maybe) <= m:
        missing = not_in_bt(sure)
        if missing:
            yield Bad("ground-truth", None, f"B_T leaves out {fmt(missing[0])}, whose tip is "
                      f"within the tolerance of the object{more(len(missing))}", missing[0],
                      "grasp-missing")
        # grasps the geometry left undecided: "cannot grasp" must cover them too
        tr.grasp_extra = not_in_bt(maybe)
    elif len(sure) == len(maybe):
        want = subsample(sure.tolist(), m)
        # the grasps left out matter only to the full-knowledge search (check_claim)
        tr.left_by_max = not_in_bt(sure) if lat.size <= search.MAX_SEARCH else []
        if want != have.tolist():
            yield Bad("ground-truth", None, f"header.targets: not the subsample at ranks "
                      f"floor(i*N/m) of the object's {len(sure):,} grasps, m = max_targets = "
                      f"{m}", None, "grasp-subsample")
        yield (f"max_targets = {m}: B_T is {m} of the object's {len(sure):,} grasps, and a "
               "claim is about those")
    else:
        why = (f"the max_targets subsample of the object's grasps is not determined: "
               f"{len(maybe) - len(sure)} configurations are undecided at {CAP_BITS} "
               f"bits")
        tr.grasps_open = why
        yield f"B_T not checked: {why}"
        tr.grasp_extra = not_in_bt(maybe)


def _grasps(w: GraspWorld, lat: Lattice, obj: tuple[float, ...],
            tol: float) -> tuple[IntRows, IntRows] | None:
    """(sure, possible) grasp codes of the object, or None when X is too large to scan."""
    if isinstance(w, gt.PlanarArmWorld):
        return planar.grasp_scan(w, lat, obj, tol)
    assert isinstance(w, SpatialWorld)
    x, y, z = obj
    return grasp_walk(w, lat, (x, y, z), tol)


def check_event(tr: Truth, st: State, ev: Event) -> Iterator[Bad]:
    """Invariant 11 per event: the sensor and the trajectory against the world.

    ``sensor-misses``, ``sensor-false``: every reading Q(c) is exactly the forbidden
    part of Y(c) (preliminary condition 6); ``trajectory``: no point the robot moves
    into is forbidden.  Points the geometry cannot judge are tallied, never flagged.
    """
    lat, seq = st.lat, ev["seq"]
    if ev["type"] == "moves":
        pts = st.codes.in_x(ev["points"])
        vm, code = tr.verdict_map, st.codes.code
        if vm is not None and len(pts) <= st.codes.SHORT and all(
                vm[code(p)] == gt.FREE + 1 for p in pts):
            return  # a short list, every point judged FREE before: looked up one by one
        verdict = judge(tr, st, st.codes.rows(pts), st.codes.codes_of(pts))
        if not verdict.any():  # every point FREE
            return
        bad = np.flatnonzero(verdict == gt.FORBIDDEN).tolist()
        near = np.flatnonzero(verdict == gt.UNSURE).tolist()
        if near:
            tr.unsure_at = _tally(tr.unsure_at, pts[near[0]], seq, len(near))
        if bad:
            yield Bad("ground-truth", seq, f"the robot moves into {fmt(pts[bad[0]])}, which is "
                      f"forbidden in the world{more(len(bad))}", pts[bad[0]], "trajectory")
        return
    if ev["type"] != "sense" or not lat.inside(ev["at"]):
        return
    at = ev["at"]
    rows, codes = st.codes.ball_and_codes(at)
    verdict = judge(tr, st, rows, codes)
    said = st.codes.said(at, ev["forbidden"])

    def listed(mask: npt.NDArray[np.bool_]) -> list[Point]:
        return [tuple(r) for r in rows[mask].tolist()]

    if bool(((verdict == gt.FORBIDDEN) == said).all()):
        return  # Q(c) is the forbidden part of Y(c), every point decided
    missed = listed((verdict == gt.FORBIDDEN) & ~said)
    wrong = listed((verdict == gt.FREE) & said)
    unsure = listed((verdict == gt.UNSURE) & said)
    if unsure:
        tr.unsure_q = _tally(tr.unsure_q, unsure[0], seq, len(unsure))
    if missed:
        yield Bad("ground-truth", seq, f"Q({fmt(at)}) misses {fmt(missed[0])}, which is "
                  f"forbidden in the world{more(len(missed))}", missed[0], "sensor-misses")
    if wrong:
        yield Bad("ground-truth", seq, f"Q({fmt(at)}) reports {fmt(wrong[0])} forbidden, but it "
                  f"is free in the world{more(len(wrong))}", wrong[0], "sensor-false")


def check_claim(tr: Truth, st: State, claim: str, seq: int | None) -> Iterator[Bad | str]:
    """Invariant 11 at the end: the final claim holds in the world (docs/accepted.md).

    Every reading, every point stood on and every grasp was decided exactly by the
    world model, so the kernel's local proof is a proof about the world: "grasped" at
    a target of B_T that is a grasp, reached through free points; "cannot be grasped"
    with every target of B_T sensed forbidden or cut off by a closed certificate whose
    known points are all forbidden, and B_T holding every grasp.  No search is needed.

    Only where the geometry left something undecided at its precision cap (none is
    expected) does the claim need more: "grasped" is then not proved
    (``unsure-trajectory``, ``unsure-grasp``), and "cannot be grasped" is settled by
    the full-knowledge search from q0 with the undecided points counted as free
    (``cannot-grasp``, ``cannot-grasp-unsure``), or, where that search is too large,
    not proved.
    """
    w, lat, hdr = tr.world, st.lat, st.hdr
    if claim == "grasped":
        if tr.unsure_at is not None:
            yield Bad("ground-truth", seq, f"'grasped' is not proved: "
                      f"{_stood_on(tr.unsure_at)}", tr.unsure_at[0], "unsure-trajectory")
        grasp = st.position
        if grasp in tr.unsure_targets:
            yield Bad("ground-truth", seq, f"'grasped' is not proved: whether the tip at "
                      f"{fmt(grasp)} is within the tolerance of the object is undecided at "
                      f"{CAP_BITS} bits", grasp, "unsure-grasp")
        return
    if not lat.inside(hdr.q0):
        return
    why = _unjudged(tr)
    moves = 2 * lat.n if lat.adjacency == "axis" else 3**lat.n - 1
    if why is None:  # the local proof rests on exact judgements only: it stands
        if tr.left_by_max and lat.size <= search.MAX_SEARCH and moves <= search.MAX_MOVES:
            # the claim is about B_T; say if a target max_targets left out could be reached
            out = search.reachable_targets(w, lat, hdr.q0, tr.left_by_max, unsure_free=False)
            if out:
                yield (f"'cannot grasp' holds for B_T only: {fmt(out[0])}, left out by "
                       f"max_targets = {hdr.max_targets}, is reachable from q0{more(len(out))}")
        return
    targets = [t for t in hdr.targets if lat.inside(t)] + tr.grasp_extra
    maybe: list[Point] | None = None
    if tr.unscanned:  # no search can settle it: which configurations grasp is unknown
        yield Bad("ground-truth", seq, f"'cannot grasp' is not proved: {why[0]}, so B_T may "
                  "leave a grasp out", None, "cannot-grasp-unsure")
        return
    if moves > search.MAX_MOVES:
        skipped = f"{moves:,} moves per point (limit {search.MAX_MOVES:,})"
    else:
        # undecided points count as free: the claim stands only if no target is
        # reachable whatever they are
        maybe = search.reachable_targets(w, lat, hdr.q0, targets, unsure_free=True)
        skipped = f"the lattice has {lat.size:,} points (limit {search.MAX_SEARCH:,})"
    if maybe is None:
        yield f"full-knowledge search skipped: {skipped}"
        text, point = why
        yield Bad("ground-truth", seq, f"'cannot grasp' is not proved: {text}, and the "
                  f"full-knowledge search that would settle it was skipped ({skipped})",
                  point, "cannot-grasp-unsure")
        return
    if not maybe:
        return
    found = search.reachable_targets(w, lat, hdr.q0, targets, unsure_free=False)
    if found:
        yield Bad("ground-truth", seq, f"'cannot grasp' is false: the target {fmt(found[0])} "
                  f"is reachable from q0 in the world{more(len(found))}", found[0],
                  "cannot-grasp")
    else:
        yield Bad("ground-truth", seq, f"'cannot grasp' is not proved: the target "
                  f"{fmt(maybe[0])} is reachable from q0 unless configurations the geometry "
                  f"left undecided are forbidden{more(len(maybe))}", maybe[0],
                  "cannot-grasp-unsure")


def _unjudged(tr: Truth) -> tuple[str, Point | None] | None:
    """The first thing a "cannot grasp" proof rests on that ground truth left undecided."""
    cap = f"undecided at {CAP_BITS} bits"
    if tr.unsure_q is not None:
        p, at, count = tr.unsure_q
        return (f"it rests on {fmt(p)} reported forbidden{_at(at)}, which the geometry left "
                f"{cap}{more(count)}"), p
    if tr.unsure_at is not None:
        return _stood_on(tr.unsure_at), tr.unsure_at[0]
    if tr.grasp_extra:
        p = tr.grasp_extra[0]
        return (f"{fmt(p)} may grasp the object (whether its tip is within the tolerance is "
                f"{cap}) and is not in B_T{more(len(tr.grasp_extra))}"), p
    if tr.grasps_open is not None:
        return tr.grasps_open, None
    return None


def _tally(old: Tally | None, p: Point, seq: int | None, count: int) -> Tally:
    """Keep the first unsettled point (and its seq) and count them all."""
    return (p, seq, count) if old is None else (old[0], old[1], old[2] + count)


def _at(seq: int | None) -> str:
    return " (q0)" if seq is None else f" at seq {seq}"


def _stood_on(tally: Tally) -> str:
    p, seq, count = tally
    return (f"the robot stood on {fmt(p)}{_at(seq)}, which the geometry left undecided at "
            f"{CAP_BITS} bits{more(count)}")
