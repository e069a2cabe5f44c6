"""Reading trace lines and typing records: the verifier's own parser (invariant "format").

Nothing here trusts the producer: every line is decoded strictly (UTF-8, one JSON
object, no NaN/Infinity, no repeated keys, no numbers beyond Python's parsing
limits), then typed field by field against the contract of docs/trace-format.md
and traces/trace.schema.json.  A typed event is a plain ``dict`` whose point fields
are tuples of ints; a typed header is a :class:`Header`.

Problems are raised as :class:`FormatError` with a one-line message naming the
field; the checker turns them into "format" violations.  Coordinates are only
required to be integers here: whether they lie in X is the "bounds" invariant.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Any

from graspcert.verifier import fields as F
from graspcert.verifier.fields import FormatError
from graspcert.verifier.lattice import ADJACENCIES, IntRows, Lattice, Point

FORMAT = "graspcert-trace"
VERSION = 1
MAX_LATTICE = 2**62  # the verifier's own limit on the number of lattice points
SNAP = Fraction(1, 10**6)  # of a lattice step: how close q0 must be to start.q
MEMORY_MODES = ("persistent", "per-call")
TARGET_ORDERS = ("first", "nearest")
PLANNERS = ("adaptive", "astar")  # scenario.options.planner: informational only
EVENT_TYPES = ("select", "algorithm1", "sense", "procedure1", "plan", "procedure2",
               "moves", "blocked", "end")
TOTALS = ("moves", "path_changes", "sensor_calls", "plans", "algorithm1_calls",
          "known_forbidden", "targets_left")


class UnusableTrace(ValueError):
    """Input that is not a checkable trace at all (the command exits 2)."""


# ------------------------------------------------------------------------ JSON lines


def _object(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    out = dict(pairs)
    if len(out) != len(pairs):
        seen: set[str] = set()
        for k, _ in pairs:
            if k in seen:
                raise FormatError(f"key {k!r} appears twice in one object")
            seen.add(k)
    return out


def _constant(name: str) -> Any:
    raise FormatError(f"{name} is not a JSON number")


# strict JSON: no repeated keys, no NaN or Infinity (a constant: the decoder keeps no state)
_DECODER = json.JSONDecoder(object_pairs_hook=_object, parse_constant=_constant)
_SCAN = _DECODER.scan_once  # type: ignore[attr-defined]  # its scanner (set by __init__)


def parse_line(text: str) -> Any:
    """One line as JSON, strictly; FormatError (one line) for anything else.  A value from
    the first character to the end or newline is scanned without the decoder's wrapper;
    any other line, or one that fails, is decoded in full (the same value or error)."""
    try:
        rec, end = _SCAN(text, 0)
        if end == len(text) or text[end:] == "\n":
            return rec
    except Exception:  # decoded again below, for its error
        pass
    try:
        return _DECODER.decode(text)
    except FormatError:
        raise
    except RecursionError:
        raise FormatError("not valid JSON (nested too deeply)") from None
    except json.JSONDecodeError as e:
        what = e.msg.removesuffix(" at")  # "Unterminated string starting at"
        raise FormatError(f"not valid JSON ({what} at column {e.colno})") from None
    except ValueError as e:
        if "integer string conversion" in str(e):
            raise FormatError("a number with more than 4300 digits") from None
        raise FormatError(f"not valid JSON ({str(e).splitlines()[0][:80]})") from None
    except MemoryError:
        raise FormatError("a line too large to read") from None


def open_header(rec: Any) -> dict[str, Any]:
    """Line 1 must be a graspcert-trace header of a known version (else: unusable)."""
    if not isinstance(rec, dict):
        raise UnusableTrace(f"line 1: not a {FORMAT} header (a JSON {F.kind_of(rec)})")
    if rec.get("type") != "header" or rec.get("format") != FORMAT:
        raise UnusableTrace(f"line 1: not a {FORMAT} header")
    v = rec.get("version")
    if type(v) is not int or v != VERSION:
        shown = repr(v) if len(repr(v)) < 40 else repr(v)[:37] + "..."
        raise UnusableTrace(f"line 1: unknown {FORMAT} version {shown} "
                            f"(this verifier reads {VERSION})")
    return rec


# ------------------------------------------------------------------------ the header


@dataclass(frozen=True)
class Header:
    """The typed header: X, its lattice, the sensor ball, q0, B_T and the run options."""

    lattice: Lattice
    radius: float
    stencil: tuple[Point, ...]
    q0: Point
    targets: tuple[Point, ...]
    memory: str
    target_order: str
    kind: str
    robot: dict[str, Any]  # scenario.robot, scenario.obstacles and scenario.targets as
    obstacles: Any  # written: the world is typed by verifier.world.spec, not here
    targets_spec: dict[str, Any]
    start_q: tuple[float, ...]
    configurations: tuple[tuple[float, ...], ...] | None  # targets.configurations, if listed
    max_targets: int | None = None  # targets.max_targets, if given (and well-typed)
    from_object: bool = False  # B_T was formed from targets.object
    targets_problem: str | None = None  # what is wrong with scenario.targets, if anything
    # the stencil as rows, if typing packed them (fields.Points)
    stencil_rows: IntRows | None = field(default=None, compare=False, repr=False)


HEADER_KEYS = {"type", "format", "version", "producer", "scenario", "stencil", "q0", "targets"}
PRODUCER_KEYS = {"name", "version"}
SCENARIO_KEYS = {"name", "description", "space", "robot", "obstacles", "sensor", "start",
                 "targets", "options"}
TARGET_KEYS = {"configurations", "object", "tolerance", "max_targets"}


def type_header(rec: dict[str, Any], *, bools: bool = True) -> tuple[Header | None, list[str]]:
    """Type the header.  Returns (header or None, problems); None if X itself is unusable.
    ``bools=False``: the header's line holds neither ``true`` nor ``false``.

    The world (robot, obstacles, an object target) is kept as written: typing it is
    :func:`graspcert.verifier.world.spec.type_world`'s job, which the driver asks next.
    """
    problems: list[str] = []
    extra = sorted(set(rec) - HEADER_KEYS)
    if extra:
        problems.append(f"header.{extra[0]}: unknown field")
    try:
        prod = F.obj(F.need(rec, "producer", "header"), "header.producer")
        extra = sorted(set(prod) - PRODUCER_KEYS)
        if extra:
            problems.append(f"header.producer.{extra[0]}: unknown field")
        F.string(F.need(prod, "name", "header.producer"), "header.producer.name")
        F.string(F.need(prod, "version", "header.producer"), "header.producer.version")
    except FormatError as e:
        problems.append(str(e))
    try:
        sc = F.obj(F.need(rec, "scenario", "header"), "header.scenario")
        for key in sorted(SCENARIO_KEYS - {"description"}):
            F.need(sc, key, "scenario")
        extra = sorted(set(sc) - SCENARIO_KEYS)
        if extra:
            problems.append(f"scenario.{extra[0]}: unknown field")
        F.string(sc["name"], "scenario.name")
        if "description" in sc:
            F.string(sc["description"], "scenario.description")
        lattice = _type_space(sc["space"])
        n = lattice.n
        sensor = F.obj(sc["sensor"], "scenario.sensor")
        radius = F.num(F.need(sensor, "radius", "scenario.sensor"), "scenario.sensor.radius")
        if radius <= 0:
            raise FormatError("scenario.sensor.radius: must be > 0")
        opts = F.obj(sc["options"], "scenario.options")
        extra = sorted(set(opts) - {"memory", "target_order", "planner"})
        if extra:
            raise FormatError(f"scenario.options.{extra[0]}: unknown option")
        if "planner" in opts:  # informational: PI's search; the checks do not depend on it
            F.choice(opts["planner"], "scenario.options.planner", PLANNERS)
        memory = F.choice(F.need(opts, "memory", "scenario.options"), "scenario.options.memory",
                         MEMORY_MODES)
        order = F.choice(F.need(opts, "target_order", "scenario.options"),
                        "scenario.options.target_order", TARGET_ORDERS)
        start = F.obj(sc["start"], "scenario.start")
        start_q = F.nums(F.need(start, "q", "scenario.start"), "scenario.start.q", n)
        tspec = F.obj(sc["targets"], "scenario.targets")
        robot = F.obj(sc["robot"], "scenario.robot")
        kind = F.string(F.need(robot, "kind", "scenario.robot"), "scenario.robot.kind")
        stencil_raw = F.need(rec, "stencil", "header")
        if type(stencil_raw) is not list or not stencil_raw:
            raise FormatError("header.stencil: expected a non-empty list of offsets")
        stencil_pts = F.points(stencil_raw, n, "header.stencil", is_set=True, bools=bools)
        stencil = tuple(stencil_pts)
        q0 = F.point(F.need(rec, "q0", "header"), n, "header.q0")
        targets = F.points(F.need(rec, "targets", "header"), n, "header.targets", nonempty=True)
        if len(set(targets)) != len(targets):
            seen: set[Point] = set()
            for t in targets:
                if t in seen:
                    raise FormatError(f"header.targets: target {list(t)} is listed twice")
                seen.add(t)
        configurations, max_targets, targets_problem = _type_targets(tspec, n)
    except FormatError as e:
        problems.append(str(e))
        return None, problems
    hdr = Header(lattice, radius, stencil, q0, tuple(targets), memory, order, kind, robot,
                 sc["obstacles"], tspec, start_q, configurations, max_targets, "object" in tspec,
                 targets_problem, stencil_pts.rows)
    return hdr, problems


def _type_space(v: Any) -> Lattice:
    sp = F.obj(v, "scenario.space")
    extra = sorted(set(sp) - {"lower", "upper", "points", "adjacency"})
    if extra:
        raise FormatError(f"scenario.space.{extra[0]}: unknown field")
    lower = F.nums(F.need(sp, "lower", "scenario.space"), "scenario.space.lower")
    n = len(lower)
    upper = F.nums(F.need(sp, "upper", "scenario.space"), "scenario.space.upper", n)
    pts = F.need(sp, "points", "scenario.space")
    if type(pts) is not list or len(pts) != n:
        raise FormatError(f"scenario.space.points: expected {n} whole numbers")
    for i, p in enumerate(pts):
        F.count(p, f"scenario.space.points[{i}]", 2)
    for i in range(n):
        if not lower[i] < upper[i]:
            raise FormatError(f"scenario.space.lower[{i}]: must be below upper[{i}]")
        if not math.isfinite(upper[i] - lower[i]):
            raise FormatError(f"scenario.space.upper[{i}]: the joint range is too large")
    if math.prod(pts) > MAX_LATTICE:
        raise UnusableTrace(
            f"the lattice has more than 2^62 points (this verifier's limit): {F.short(pts)}")
    adj = F.choice(F.need(sp, "adjacency", "scenario.space"), "scenario.space.adjacency",
                  ADJACENCIES)
    return Lattice(lower, upper, tuple(pts), adj)


def _type_targets(tspec: dict[str, Any], n: int) -> tuple[
        tuple[tuple[float, ...], ...] | None, int | None, str | None]:
    """scenario.targets: (configurations or None, max_targets or None, problem or None).

    How B_T was formed (docs/scenarios.md): exactly one of ``configurations`` (an explicit
    list of joint values) and ``object`` (a planar arm's grasps, with ``tolerance``), and
    optionally ``max_targets``, a whole number >= 1.  A malformed list of configurations
    is a FormatError (the header is unusable); the other faults are a problem to report.
    """
    problem: str | None = None
    extra = sorted(set(tspec) - TARGET_KEYS)
    if extra:
        problem = f"scenario.targets.{extra[0]}: unknown field"
    elif ("configurations" in tspec) == ("object" in tspec):
        problem = "scenario.targets: expected exactly one of configurations and object"
    elif "configurations" in tspec and "tolerance" in tspec:
        problem = "scenario.targets.tolerance: only with targets.object"
    max_targets: int | None = None
    if "max_targets" in tspec:
        m = tspec["max_targets"]
        if type(m) is int and m >= 1:
            max_targets = m
        elif problem is None:
            problem = ("scenario.targets.max_targets: expected a whole number >= 1, got "
                       f"{F.short(m)}")
    configurations = None
    if "configurations" in tspec:
        raw = tspec["configurations"]
        if type(raw) is not list:
            raise FormatError("scenario.targets.configurations: expected a list")
        configurations = tuple(F.nums(c, f"scenario.targets.configurations[{i}]", n)
                               for i, c in enumerate(raw))
    return configurations, max_targets, problem


# ------------------------------------------------------------------------ events


def type_event(rec: Any, n: int, *, bools: bool = True) -> dict[str, Any]:
    """Type one event record (dict with tuples for points) or raise FormatError.
    ``bools=False``: its line holds neither ``true`` nor ``false`` (:func:`fields.points`)."""
    if type(rec) is not dict:
        raise FormatError(f"not a JSON object (a JSON {F.kind_of(rec)})")
    seq = rec.get("seq")
    if type(seq) is not int or seq < 1:
        raise FormatError(f"seq: expected a whole number >= 1, got {F.short(seq)}")
    t = rec.get("type")
    if t not in EVENT_TYPES:
        raise FormatError(f"type: not an event type: {F.short(t)}")
    ev: dict[str, Any] = {"seq": seq, "type": t}
    if not rec.keys() <= _ALLOWED[t]:
        raise FormatError(f"{t}.{next(k for k in rec if k not in _ALLOWED[t])}: unknown field")
    for key, reader, required, label in _TYPED[t]:
        if key not in rec:
            if required:
                raise FormatError(f"{label}: missing")
            continue
        ev[key] = reader(rec[key], n, label, bools)
    if t == "plan":
        want, other = ("path", "certificate") if ev["result"] == "path" else ("certificate", "path")
        if want not in ev:
            raise FormatError(f"plan.{want}: missing (result {ev['result']!r})")
        if other in ev:
            raise FormatError(f"plan.{other}: not allowed with result {ev['result']!r}")
    if t == "end" and (ev["claim"] == "grasped") != (ev["grasp"] is not None):
        raise FormatError("end.grasp: a point with claim 'grasped', null with 'cannot-grasp'")
    return ev


def _r_point(v: Any, n: int, key: str, bools: bool) -> Point:
    return F.point(v, n, key)


def _r_points(v: Any, n: int, key: str, bools: bool) -> list[Point]:
    return F.points(v, n, key, bools=bools)


def _r_set(v: Any, n: int, key: str, bools: bool) -> list[Point]:
    return F.points(v, n, key, is_set=True, bools=bools)


def _r_run(v: Any, n: int, key: str, bools: bool) -> list[Point]:
    return F.points(v, n, key, nonempty=True, bools=bools)


def _r_count(v: Any, n: int, key: str, bools: bool) -> int:
    return F.count(v, key)


def _r_call(v: Any, n: int, key: str, bools: bool) -> int:
    return F.count(v, key, 1)


def _r_result(v: Any, n: int, key: str, bools: bool) -> str:
    return F.choice(v, key, ("path", "unreachable"))


def _r_claim(v: Any, n: int, key: str, bools: bool) -> str:
    return F.choice(v, key, ("grasped", "cannot-grasp"))


def _r_grasp(v: Any, n: int, key: str, bools: bool) -> Point | None:
    return None if v is None else F.point(v, n, key)


def _r_certificate(v: Any, n: int, key: str, bools: bool) -> dict[str, Any]:
    c = F.obj(v, key)
    extra = sorted(set(c) - {"contains", "points"})
    if extra:
        raise FormatError(f"{key}.{extra[0]}: unknown field")
    contains = F.choice(F.need(c, "contains", key), f"{key}.contains", ("start", "target"))
    pts = F.points(F.need(c, "points", key), n, f"{key}.points", nonempty=True, is_set=True,
                   bools=bools)
    return {"contains": contains, "points": pts}


def _r_totals(v: Any, n: int, key: str, bools: bool) -> dict[str, int]:
    t = F.obj(v, key)
    extra = sorted(set(t) - set(TOTALS))
    if extra:
        raise FormatError(f"{key}.{extra[0]}: unknown field")
    return {k: F.count(F.need(t, k, key), f"{key}.{k}") for k in TOTALS}


_Reader = Any  # Callable[[Any, int, str, bool], Any], kept loose for the table below

_FIELDS: dict[str, dict[str, tuple[_Reader, bool]]] = {
    "select": {"target": (_r_point, True), "index": (_r_count, True), "n_bt": (_r_count, True)},
    "algorithm1": {"call": (_r_call, True), "from": (_r_point, True),
                   "target": (_r_point, True)},
    "sense": {"at": (_r_point, True), "forbidden": (_r_set, True)},
    "procedure1": {"removed": (_r_points, True), "n_bt": (_r_count, True)},
    "plan": {"from": (_r_point, True), "to": (_r_point, True), "result": (_r_result, True),
             "path": (_r_run, False), "certificate": (_r_certificate, False),
             "expanded": (_r_count, False)},
    "procedure2": {"removed": (_r_point, True), "n_bt": (_r_count, True)},
    "moves": {"points": (_r_run, True)},
    "blocked": {"at": (_r_point, True), "next": (_r_point, True)},
    "end": {"claim": (_r_claim, True), "grasp": (_r_grasp, True), "totals": (_r_totals, True)},
}
_ALLOWED = {t: frozenset({*f, "seq", "type"}) for t, f in _FIELDS.items()}
_TYPED = {t: [(k, r, req, f"{t}.{k}") for k, (r, req) in f.items()] for t, f in _FIELDS.items()}


def event_points(ev: dict[str, Any]) -> list[tuple[str, list[Point]]]:
    """Every lattice point an event mentions, labelled by field (for the bounds check)."""
    t = ev["type"]
    if t == "select":
        return [("target", [ev["target"]])]
    if t == "algorithm1":
        return [("from", [ev["from"]]), ("target", [ev["target"]])]
    if t == "sense":
        return [("at", [ev["at"]]), ("forbidden", ev["forbidden"])]
    if t == "procedure1":
        return [("removed", ev["removed"])]
    if t == "plan":
        out = [("from", [ev["from"]]), ("to", [ev["to"]])]
        if "path" in ev:
            out.append(("path", ev["path"]))
        else:
            out.append(("certificate.points", ev["certificate"]["points"]))
        return out
    if t == "procedure2":
        return [("removed", [ev["removed"]])]
    if t == "moves":
        return [("points", ev["points"])]
    if t == "blocked":
        return [("at", [ev["at"]]), ("next", [ev["next"]])]
    return [("grasp", [ev["grasp"]])] if ev["grasp"] is not None else []
