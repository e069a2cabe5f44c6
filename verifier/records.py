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

import hashlib
import json
import math
from dataclasses import dataclass
from fractions import Fraction
from typing import Any

from graspcert.verifier.lattice import ADJACENCIES, Lattice, Point, exact
from graspcert.verifier.urdf import SpatialArm, UrdfRefused, parse_urdf

FORMAT = "graspcert-trace"
VERSION = 1
MAX_LATTICE = 2**62  # the verifier's own limit on the number of lattice points
GEOMETRY_LIMIT = 1e100  # planar arm: the largest magnitude of a geometry number
MIN_LINK = 1e-100  # planar arm: the shortest link (keeps the float64 pass clear of underflow)
SNAP = Fraction(1, 10**6)  # of a lattice step: how close q0 must be to start.q
MEMORY_MODES = ("persistent", "per-call")
TARGET_ORDERS = ("first", "nearest")
PLANNERS = ("adaptive", "astar")  # scenario.options.planner: informational only
EVENT_TYPES = ("select", "algorithm1", "sense", "procedure1", "plan", "procedure2",
               "moves", "blocked", "end")
TOTALS = ("moves", "path_changes", "sensor_calls", "plans", "algorithm1_calls",
          "known_forbidden", "targets_left")


class FormatError(ValueError):
    """A record that is not what the trace format says; the message names the field."""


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


def parse_line(text: str) -> Any:
    """One line as JSON, strictly; FormatError (one line) for anything else."""
    try:
        return json.loads(text, object_pairs_hook=_object, parse_constant=_constant)
    except FormatError:
        raise
    except RecursionError:
        raise FormatError("not valid JSON (nested too deeply)") from None
    except json.JSONDecodeError as e:
        raise FormatError(f"not valid JSON ({e.msg} at column {e.colno})") from None
    except ValueError as e:
        if "integer string conversion" in str(e):
            raise FormatError("a number with more than 4300 digits") from None
        raise FormatError(f"not valid JSON ({str(e).splitlines()[0][:80]})") from None
    except MemoryError:
        raise FormatError("a line too large to read") from None


def open_header(rec: Any) -> dict[str, Any]:
    """Line 1 must be a graspcert-trace header of a known version (else: unusable)."""
    if not isinstance(rec, dict):
        raise UnusableTrace(f"line 1: not a {FORMAT} header (a JSON {_kind(rec)})")
    if rec.get("type") != "header" or rec.get("format") != FORMAT:
        raise UnusableTrace(f"line 1: not a {FORMAT} header")
    v = rec.get("version")
    if type(v) is not int or v != VERSION:
        shown = repr(v) if len(repr(v)) < 40 else repr(v)[:37] + "..."
        raise UnusableTrace(f"line 1: unknown {FORMAT} version {shown} "
                            f"(this verifier reads {VERSION})")
    return rec


def _kind(v: Any) -> str:
    return {dict: "object", list: "array", str: "string", bool: "boolean",
            int: "number", float: "number"}.get(type(v), "null")


# ------------------------------------------------------------------------ typed values


def _num(v: Any, key: str) -> float:
    if type(v) not in (int, float):
        raise FormatError(f"{key}: expected a number, got {_short(v)}")
    try:
        f = float(v)
    except OverflowError:
        raise FormatError(f"{key}: number out of range") from None
    if not math.isfinite(f):
        raise FormatError(f"{key}: expected a finite number")
    if type(v) is int and int(f) != v:  # e.g. 2^53 + 1: no float64 stands for it
        raise FormatError(f"{key}: the integer {_short(v)} has no exact float64 value")
    return f


def _nums(v: Any, key: str, length: int | None = None) -> tuple[float, ...]:
    if type(v) is not list or not v:
        raise FormatError(f"{key}: expected a non-empty list of numbers")
    if length is not None and len(v) != length:
        raise FormatError(f"{key}: expected {length} numbers, got {len(v)}")
    return tuple(_num(x, f"{key}[{i}]") for i, x in enumerate(v))


def _str(v: Any, key: str) -> str:
    if type(v) is not str:
        raise FormatError(f"{key}: expected a string, got {_short(v)}")
    return v


def _choice(v: Any, key: str, choices: tuple[str, ...]) -> str:
    if type(v) is not str or v not in choices:
        raise FormatError(f"{key}: expected one of {', '.join(choices)}, got {_short(v)}")
    return v


def _obj(v: Any, key: str) -> dict[str, Any]:
    if type(v) is not dict:
        raise FormatError(f"{key}: expected an object, got {_short(v)}")
    return v


def _need(d: dict[str, Any], key: str, where: str) -> Any:
    if key not in d:
        raise FormatError(f"{where}.{key}: missing" if where else f"{key}: missing")
    return d[key]


def _short(v: Any) -> str:
    try:
        s = json.dumps(v)
    except (ValueError, TypeError, RecursionError):
        s = _kind(v)
    return s if len(s) <= 40 else s[:37] + "..."


def _count(v: Any, key: str, minimum: int = 0) -> int:
    if type(v) is not int or v < minimum:
        raise FormatError(f"{key}: expected a whole number >= {minimum}, got {_short(v)}")
    return v


def _point(v: Any, n: int, key: str) -> Point:
    if type(v) is not list or len(v) != n:
        raise FormatError(f"{key}: expected a point of {n} integers, got {_short(v)}")
    for x in v:
        if type(x) is not int:
            raise FormatError(f"{key}: expected a point of {n} integers, got {_short(v)}")
    return tuple(v)


def _points(v: Any, n: int, key: str, *, nonempty: bool = False,
            is_set: bool = False) -> list[Point]:
    if type(v) is not list:
        raise FormatError(f"{key}: expected a list of points, got {_short(v)}")
    if nonempty and not v:
        raise FormatError(f"{key}: expected at least one point")
    out: list[Point] = []
    for i, p in enumerate(v):
        if type(p) is not list or len(p) != n:
            raise FormatError(f"{key}[{i}]: expected a point of {n} integers, got {_short(p)}")
        for x in p:
            if type(x) is not int:
                raise FormatError(f"{key}[{i}]: expected a point of {n} integers, got {_short(p)}")
        out.append(tuple(p))
    if is_set:
        for i in range(1, len(out)):
            if not out[i - 1] < out[i]:
                what = "repeated" if out[i - 1] == out[i] else "out of lexicographic order"
                raise FormatError(f"{key}[{i}]: point {list(out[i])} is {what} (a set is "
                                  "listed in lexicographic order, each point once)")
    return out


# ------------------------------------------------------------------------ the header


@dataclass(frozen=True)
class WorldSpec:
    """The world as the header states it (for ground truth only)."""

    kind: str  # "cspace", "planar-arm" or "urdf"
    boxes: tuple[tuple[tuple[float, ...], tuple[float, ...]], ...] = ()  # cspace, urdf (3-D)
    balls: tuple[tuple[tuple[float, ...], float], ...] = ()  # cspace; urdf: its spheres
    circles: tuple[tuple[tuple[float, float], float], ...] = ()
    polygons: tuple[tuple[tuple[float, float], ...], ...] = ()
    links: tuple[float, ...] = ()
    base: tuple[float, float] = (0.0, 0.0)
    self_collision: bool = False
    grasp_object: tuple[float, ...] | None = None  # (x, y) planar arm, (x, y, z) urdf
    grasp_tolerance: float = 0.0
    arm: SpatialArm | None = None  # urdf: the chain, parsed by verifier.urdf from urdf_text
    tool: tuple[float, float, float] = (0.0, 0.0, 0.0)  # urdf: the tool point in the tip frame
    allowed_pairs: frozenset[frozenset[str]] = frozenset()  # urdf: link pairs never tested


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
    world: WorldSpec | None  # None: no world in the trace (or not a kind we evaluate)
    start_q: tuple[float, ...]
    configurations: tuple[tuple[float, ...], ...] | None  # targets.configurations, if listed
    max_targets: int | None = None  # targets.max_targets, if given (and well-typed)
    from_object: bool = False  # B_T was formed from targets.object
    targets_problem: str | None = None  # what is wrong with scenario.targets, if anything


HEADER_KEYS = {"type", "format", "version", "producer", "scenario", "stencil", "q0", "targets"}
PRODUCER_KEYS = {"name", "version"}
SCENARIO_KEYS = {"name", "description", "space", "robot", "obstacles", "sensor", "start",
                 "targets", "options"}
TARGET_KEYS = {"configurations", "object", "tolerance", "max_targets"}


def type_header(rec: dict[str, Any]) -> tuple[Header | None, list[str]]:
    """Type the header.  Returns (header or None, problems); None if X itself is unusable.

    Problems that only affect ground truth (the obstacles) leave the header usable
    with ``world = None``.
    """
    problems: list[str] = []
    extra = sorted(set(rec) - HEADER_KEYS)
    if extra:
        problems.append(f"header.{extra[0]}: unknown field")
    try:
        prod = _obj(_need(rec, "producer", "header"), "header.producer")
        extra = sorted(set(prod) - PRODUCER_KEYS)
        if extra:
            problems.append(f"header.producer.{extra[0]}: unknown field")
        _str(_need(prod, "name", "header.producer"), "header.producer.name")
        _str(_need(prod, "version", "header.producer"), "header.producer.version")
    except FormatError as e:
        problems.append(str(e))
    try:
        sc = _obj(_need(rec, "scenario", "header"), "header.scenario")
        for key in sorted(SCENARIO_KEYS - {"description"}):
            _need(sc, key, "scenario")
        extra = sorted(set(sc) - SCENARIO_KEYS)
        if extra:
            problems.append(f"scenario.{extra[0]}: unknown field")
        _str(sc["name"], "scenario.name")
        if "description" in sc:
            _str(sc["description"], "scenario.description")
        lattice = _type_space(sc["space"])
        n = lattice.n
        sensor = _obj(sc["sensor"], "scenario.sensor")
        radius = _num(_need(sensor, "radius", "scenario.sensor"), "scenario.sensor.radius")
        if radius <= 0:
            raise FormatError("scenario.sensor.radius: must be > 0")
        opts = _obj(sc["options"], "scenario.options")
        extra = sorted(set(opts) - {"memory", "target_order", "planner"})
        if extra:
            raise FormatError(f"scenario.options.{extra[0]}: unknown option")
        if "planner" in opts:  # informational: PI's search; the checks do not depend on it
            _choice(opts["planner"], "scenario.options.planner", PLANNERS)
        memory = _choice(_need(opts, "memory", "scenario.options"), "scenario.options.memory",
                         MEMORY_MODES)
        order = _choice(_need(opts, "target_order", "scenario.options"),
                        "scenario.options.target_order", TARGET_ORDERS)
        start = _obj(sc["start"], "scenario.start")
        start_q = _nums(_need(start, "q", "scenario.start"), "scenario.start.q", n)
        tspec = _obj(sc["targets"], "scenario.targets")
        robot = _obj(sc["robot"], "scenario.robot")
        kind = _str(_need(robot, "kind", "scenario.robot"), "scenario.robot.kind")
        stencil_raw = _need(rec, "stencil", "header")
        if type(stencil_raw) is not list or not stencil_raw:
            raise FormatError("header.stencil: expected a non-empty list of offsets")
        stencil = tuple(_points(stencil_raw, n, "header.stencil", is_set=True))
        q0 = _point(_need(rec, "q0", "header"), n, "header.q0")
        targets = _points(_need(rec, "targets", "header"), n, "header.targets", nonempty=True)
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
    world: WorldSpec | None = None
    if kind in ("cspace", "planar-arm", "urdf"):
        try:
            world = (_type_urdf_world(robot, sc["obstacles"], tspec, lattice) if kind == "urdf"
                     else _type_world(kind, robot, sc["obstacles"], tspec, lattice))
        except FormatError as e:
            problems.append(str(e))
    hdr = Header(lattice, radius, stencil, q0, tuple(targets), memory, order, kind, world,
                 start_q, configurations, max_targets, "object" in tspec, targets_problem)
    return hdr, problems


def _type_space(v: Any) -> Lattice:
    sp = _obj(v, "scenario.space")
    extra = sorted(set(sp) - {"lower", "upper", "points", "adjacency"})
    if extra:
        raise FormatError(f"scenario.space.{extra[0]}: unknown field")
    lower = _nums(_need(sp, "lower", "scenario.space"), "scenario.space.lower")
    n = len(lower)
    upper = _nums(_need(sp, "upper", "scenario.space"), "scenario.space.upper", n)
    pts = _need(sp, "points", "scenario.space")
    if type(pts) is not list or len(pts) != n:
        raise FormatError(f"scenario.space.points: expected {n} whole numbers")
    for i, p in enumerate(pts):
        _count(p, f"scenario.space.points[{i}]", 2)
    for i in range(n):
        if not lower[i] < upper[i]:
            raise FormatError(f"scenario.space.lower[{i}]: must be below upper[{i}]")
        if not math.isfinite(upper[i] - lower[i]):
            raise FormatError(f"scenario.space.upper[{i}]: the joint range is too large")
    if math.prod(pts) > MAX_LATTICE:
        raise UnusableTrace(
            f"the lattice has more than 2^62 points (this verifier's limit): {_short(pts)}")
    adj = _choice(_need(sp, "adjacency", "scenario.space"), "scenario.space.adjacency",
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
            problem = f"scenario.targets.max_targets: expected a whole number >= 1, got {_short(m)}"
    configurations = None
    if "configurations" in tspec:
        raw = tspec["configurations"]
        if type(raw) is not list:
            raise FormatError("scenario.targets.configurations: expected a list")
        configurations = tuple(_nums(c, f"scenario.targets.configurations[{i}]", n)
                               for i, c in enumerate(raw))
    return configurations, max_targets, problem


def _xy(v: Any, key: str) -> tuple[float, float]:
    a, b = _nums(v, key, 2)
    return (a, b)


def _type_world(kind: str, robot: dict[str, Any], obstacles: Any, tspec: dict[str, Any],
                lattice: Lattice) -> WorldSpec:
    n = lattice.n
    if type(obstacles) is not list:
        raise FormatError("scenario.obstacles: expected a list")
    boxes, balls, circles, polygons = [], [], [], []
    allowed = ("box", "ball") if kind == "cspace" else ("circle", "polygon")
    for j, ob in enumerate(obstacles):
        key = f"scenario.obstacles[{j}]"
        if type(ob) is not dict or len(ob) != 1:
            raise FormatError(f"{key}: expected one of {', '.join(allowed)}")
        ((shape, body),) = ob.items()
        if shape not in allowed:
            raise FormatError(f"{key}.{shape}: not an obstacle of a {kind} robot")
        key = f"{key}.{shape}"
        if shape == "polygon":
            if type(body) is not list or len(body) < 3:
                raise FormatError(f"{key}: expected at least 3 vertices")
            poly = tuple(_xy(p, f"{key}[{i}]") for i, p in enumerate(body))
            if not polygon_is_simple(poly):
                raise FormatError(f"{key}: the polygon is not simple")
            polygons.append(poly)
            continue
        b = _obj(body, key)
        if shape == "box":
            lo = _nums(_need(b, "lower", key), f"{key}.lower", n)
            hi = _nums(_need(b, "upper", key), f"{key}.upper", n)
            boxes.append((lo, hi))
            continue
        dim = n if shape == "ball" else 2
        c = _nums(_need(b, "center", key), f"{key}.center", dim)
        r = _num(_need(b, "radius", key), f"{key}.radius")
        if r <= 0:
            raise FormatError(f"{key}.radius: must be > 0")
        if shape == "ball":
            balls.append((c, r))
        else:
            circles.append(((c[0], c[1]), r))
    if kind == "cspace":
        spec = WorldSpec(kind, boxes=tuple(boxes), balls=tuple(balls))
        _geometry_in_range(spec, lattice)
        return spec
    links = _nums(_need(robot, "links", "scenario.robot"), "scenario.robot.links", n)
    if any(x <= 0 for x in links):
        raise FormatError("scenario.robot.links: every link must be > 0")
    short = [i for i, x in enumerate(links) if x < MIN_LINK]
    if short:
        # the float64 pass bounds its error relative to the arm's reach; on a shorter
        # arm squared distances underflow (to 0 below ~1e-162) and a link would be
        # judged to meet a disc it does not touch
        raise FormatError(f"scenario.robot.links[{short[0]}]: {links[short[0]]:g} is shorter "
                          f"than {MIN_LINK:g} (the planar-arm geometry, in float64, would "
                          "underflow)")
    base = _xy(_need(robot, "base", "scenario.robot"), "scenario.robot.base")
    selfc = _need(robot, "self_collision", "scenario.robot")
    if type(selfc) is not bool:
        raise FormatError("scenario.robot.self_collision: expected true or false")
    obj: tuple[float, float] | None = None
    tol = 0.0
    if "object" in tspec:
        obj = _xy(tspec["object"], "scenario.targets.object")
        tol = _num(_need(tspec, "tolerance", "scenario.targets"), "scenario.targets.tolerance")
        if not tol > 0:
            raise FormatError(f"scenario.targets.tolerance: must be positive, got {tol:g}")
    spec = WorldSpec(kind, circles=tuple(circles), polygons=tuple(polygons), links=links,
                     base=base, self_collision=selfc, grasp_object=obj, grasp_tolerance=tol)
    _geometry_in_range(spec, lattice)
    return spec


URDF_ROBOT_KEYS = {"kind", "urdf", "urdf_text", "urdf_sha256", "base", "tip", "joints", "tool",
                   "self_collision", "allowed_pairs", "fixed_joints"}


def _type_urdf_world(robot: dict[str, Any], obstacles: Any, tspec: dict[str, Any],
                     lattice: Lattice) -> WorldSpec:
    """A ``urdf`` world (docs/spatial.md): the chain from the header's own URDF text.

    The text must hash to ``urdf_sha256``; the verifier parses it itself
    (:mod:`verifier.urdf`), and the chain it finds must have the header's joints, in
    order, one per axis of X, with X inside every joint's limits.
    """
    where = "scenario.robot"
    extra = sorted(set(robot) - URDF_ROBOT_KEYS)
    if extra:
        raise FormatError(f"{where}.{extra[0]}: unknown field")
    _str(_need(robot, "urdf", where), f"{where}.urdf")
    text = _str(_need(robot, "urdf_text", where), f"{where}.urdf_text")
    digest = _str(_need(robot, "urdf_sha256", where), f"{where}.urdf_sha256")
    if hashlib.sha256(text.encode("utf-8")).hexdigest() != digest:
        raise FormatError(f"{where}.urdf_sha256: not the SHA-256 of urdf_text (the URDF was "
                          "changed, or the hash was)")
    base = _str(_need(robot, "base", where), f"{where}.base")
    tip = _str(_need(robot, "tip", where), f"{where}.tip")
    held_raw = _obj(_need(robot, "fixed_joints", where), f"{where}.fixed_joints")
    held = {name: _num(v, f"{where}.fixed_joints.{name}") for name, v in held_raw.items()}
    try:
        arm = parse_urdf(text, base, tip, held)
    except UrdfRefused as e:
        raise FormatError(f"{where}.urdf_text: {e}") from None
    names = _need(robot, "joints", where)
    if type(names) is not list or any(type(x) is not str for x in names):
        raise FormatError(f"{where}.joints: expected a list of joint names")
    chain = [j.name for j in arm.joints]
    if names != chain:
        raise FormatError(f"{where}.joints: {_short(names)} is not the chain the URDF gives "
                          f"from {base!r} to {tip!r}: {_short(chain)}")
    if len(chain) != lattice.n:
        raise FormatError(f"{where}.joints: {len(chain)} chain joints but X has {lattice.n} axes")
    for i, aj in enumerate(arm.joints):
        if aj.limits is None:
            continue
        lo, hi = aj.limits
        if exact(lattice.lower[i]) < exact(lo):
            raise FormatError(f"scenario.space.lower[{i}]: {lattice.lower[i]:g} is below the "
                              f"limit {lo:g} of joint {aj.name!r}")
        if exact(lattice.upper[i]) > exact(hi):
            raise FormatError(f"scenario.space.upper[{i}]: {lattice.upper[i]:g} is above the "
                              f"limit {hi:g} of joint {aj.name!r}")
    tx, ty, tz = _nums(_need(robot, "tool", where), f"{where}.tool", 3)
    selfc = _need(robot, "self_collision", where)
    if type(selfc) is not bool:
        raise FormatError(f"{where}.self_collision: expected true or false")
    pairs_raw = _need(robot, "allowed_pairs", where)
    if type(pairs_raw) is not list:
        raise FormatError(f"{where}.allowed_pairs: expected a list of [link, link] pairs")
    pairs: list[tuple[str, str]] = []
    for i, pr in enumerate(pairs_raw):
        key = f"{where}.allowed_pairs[{i}]"
        if type(pr) is not list or len(pr) != 2 or any(type(x) is not str for x in pr):
            raise FormatError(f"{key}: expected two link names")
        a, b = pr
        if not a < b:
            raise FormatError(f"{key}: expected two different links in string order")
        for x in (a, b):
            if x not in arm.links:
                raise FormatError(f"{key}: {x!r} is not a link of the arm's body")
        pairs.append((a, b))
    if pairs != sorted(set(pairs)):
        raise FormatError(f"{where}.allowed_pairs: expected sorted pairs, each once")
    if type(obstacles) is not list:
        raise FormatError("scenario.obstacles: expected a list")
    boxes: list[tuple[tuple[float, ...], tuple[float, ...]]] = []
    spheres: list[tuple[tuple[float, ...], float]] = []
    for j, ob in enumerate(obstacles):
        key = f"scenario.obstacles[{j}]"
        if type(ob) is not dict or len(ob) != 1:
            raise FormatError(f"{key}: expected one of box, sphere")
        ((shape, body),) = ob.items()
        if shape not in ("box", "sphere"):
            raise FormatError(f"{key}.{shape}: not an obstacle of a urdf robot")
        key = f"{key}.{shape}"
        b = _obj(body, key)
        extra = sorted(set(b) - ({"lower", "upper"} if shape == "box" else {"center", "radius"}))
        if extra:
            raise FormatError(f"{key}.{extra[0]}: unknown field")
        if shape == "box":
            lo3 = _nums(_need(b, "lower", key), f"{key}.lower", 3)
            hi3 = _nums(_need(b, "upper", key), f"{key}.upper", 3)
            if any(x > y for x, y in zip(lo3, hi3, strict=True)):
                raise FormatError(f"{key}: lower exceeds upper")
            boxes.append((lo3, hi3))
        else:
            c3 = _nums(_need(b, "center", key), f"{key}.center", 3)
            r = _num(_need(b, "radius", key), f"{key}.radius")
            if r <= 0:
                raise FormatError(f"{key}.radius: must be > 0")
            spheres.append((c3, r))
    obj: tuple[float, ...] | None = None
    tol = 0.0
    if "object" in tspec:
        obj = _nums(tspec["object"], "scenario.targets.object", 3)
        tol = _num(_need(tspec, "tolerance", "scenario.targets"), "scenario.targets.tolerance")
        if not tol > 0:
            raise FormatError(f"scenario.targets.tolerance: must be positive, got {tol:g}")
    spec = WorldSpec("urdf", boxes=tuple(boxes), balls=tuple(spheres), self_collision=selfc,
                     grasp_object=obj, grasp_tolerance=tol, arm=arm, tool=(tx, ty, tz),
                     allowed_pairs=frozenset(frozenset(p) for p in pairs))
    _geometry_in_range(spec, lattice)
    return spec


def _geometry_in_range(spec: WorldSpec, lattice: Lattice) -> None:
    """Every geometry number is at most GEOMETRY_LIMIT in magnitude, for every world
    kind (the range the producer's loader holds scenarios to, docs/scenarios.md).

    The float passes are sound beyond it too (docs/spatial.md, "Numbers"); the limit
    is the contract's, so that a header the producer would refuse is refused here.
    """
    named: list[tuple[str, float]] = []
    named += [(f"scenario.space.lower[{i}]", v) for i, v in enumerate(lattice.lower)]
    named += [(f"scenario.space.upper[{i}]", v) for i, v in enumerate(lattice.upper)]
    named += [(f"scenario.robot.links[{i}]", v) for i, v in enumerate(spec.links)]
    named += [(f"scenario.robot.base[{i}]", v) for i, v in enumerate(spec.base)]
    for j, ((cx, cy), r) in enumerate(spec.circles):
        named += [(f"circle {j}", cx), (f"circle {j}", cy), (f"circle {j} radius", r)]
    for j, poly in enumerate(spec.polygons):
        named += [(f"polygon {j}", c) for xy in poly for c in xy]
    ball = "sphere" if spec.kind == "urdf" else "ball"
    for j, (lo, hi) in enumerate(spec.boxes):
        named += [(f"box {j}", c) for c in (*lo, *hi)]
    for j, (c3, r) in enumerate(spec.balls):
        named += [(f"{ball} {j}", c) for c in c3] + [(f"{ball} {j} radius", r)]
    named += [(f"scenario.robot.tool[{i}]", c) for i, c in enumerate(spec.tool)]
    if spec.grasp_object is not None:
        named += [("scenario.targets.object", c) for c in spec.grasp_object]
        named.append(("scenario.targets.tolerance", spec.grasp_tolerance))
    for key, v in named:
        if not abs(v) <= GEOMETRY_LIMIT:
            raise FormatError(f"{key}: {v:g} is beyond {GEOMETRY_LIMIT:g} in magnitude (the "
                              "range of a scenario's numbers, docs/scenarios.md)")


def polygon_is_simple(poly: tuple[tuple[float, float], ...]) -> bool:
    """No two non-adjacent edges of the polygon meet (and no edge is degenerate)."""
    m = len(poly)
    edges = [(poly[i], poly[(i + 1) % m]) for i in range(m)]
    if any(a == b for a, b in edges):
        return False
    for i in range(m):
        for j in range(i + 1, m):
            if j == i + 1 or (i == 0 and j == m - 1):
                continue
            if _segments_meet(edges[i], edges[j]):
                return False
    return True


def _segments_meet(e: tuple[tuple[float, float], tuple[float, float]],
                   f: tuple[tuple[float, float], tuple[float, float]]) -> bool:
    def orient(a: tuple[float, float], b: tuple[float, float], c: tuple[float, float]) -> int:
        v = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
        return (v > 0) - (v < 0)

    def on(a: tuple[float, float], b: tuple[float, float], c: tuple[float, float]) -> bool:
        return (min(a[0], b[0]) <= c[0] <= max(a[0], b[0])
                and min(a[1], b[1]) <= c[1] <= max(a[1], b[1]))

    (p1, p2), (p3, p4) = e, f
    d1, d2 = orient(p3, p4, p1), orient(p3, p4, p2)
    d3, d4 = orient(p1, p2, p3), orient(p1, p2, p4)
    if d1 * d2 < 0 and d3 * d4 < 0:
        return True
    return ((d1 == 0 and on(p3, p4, p1)) or (d2 == 0 and on(p3, p4, p2))
            or (d3 == 0 and on(p1, p2, p3)) or (d4 == 0 and on(p1, p2, p4)))


# ------------------------------------------------------------------------ events


def type_event(rec: Any, n: int) -> dict[str, Any]:
    """Type one event record (dict with tuples for points) or raise FormatError."""
    if type(rec) is not dict:
        raise FormatError(f"not a JSON object (a JSON {_kind(rec)})")
    seq = rec.get("seq")
    if type(seq) is not int or seq < 1:
        raise FormatError(f"seq: expected a whole number >= 1, got {_short(seq)}")
    t = rec.get("type")
    if t not in EVENT_TYPES:
        raise FormatError(f"type: not an event type: {_short(t)}")
    ev: dict[str, Any] = {"seq": seq, "type": t}
    fields = _FIELDS[t]
    for key in rec:
        if key not in fields and key not in ("seq", "type"):
            raise FormatError(f"{t}.{key}: unknown field")
    for key, (reader, required) in fields.items():
        if key not in rec:
            if required:
                raise FormatError(f"{t}.{key}: missing")
            continue
        ev[key] = reader(rec[key], n, f"{t}.{key}")
    if t == "plan":
        want, other = ("path", "certificate") if ev["result"] == "path" else ("certificate", "path")
        if want not in ev:
            raise FormatError(f"plan.{want}: missing (result {ev['result']!r})")
        if other in ev:
            raise FormatError(f"plan.{other}: not allowed with result {ev['result']!r}")
    if t == "end" and (ev["claim"] == "grasped") != (ev["grasp"] is not None):
        raise FormatError("end.grasp: a point with claim 'grasped', null with 'cannot-grasp'")
    return ev


def _r_point(v: Any, n: int, key: str) -> Point:
    return _point(v, n, key)


def _r_points(v: Any, n: int, key: str) -> list[Point]:
    return _points(v, n, key)


def _r_set(v: Any, n: int, key: str) -> list[Point]:
    return _points(v, n, key, is_set=True)


def _r_run(v: Any, n: int, key: str) -> list[Point]:
    return _points(v, n, key, nonempty=True)


def _r_count(v: Any, n: int, key: str) -> int:
    return _count(v, key)


def _r_call(v: Any, n: int, key: str) -> int:
    return _count(v, key, 1)


def _r_result(v: Any, n: int, key: str) -> str:
    return _choice(v, key, ("path", "unreachable"))


def _r_claim(v: Any, n: int, key: str) -> str:
    return _choice(v, key, ("grasped", "cannot-grasp"))


def _r_grasp(v: Any, n: int, key: str) -> Point | None:
    return None if v is None else _point(v, n, key)


def _r_certificate(v: Any, n: int, key: str) -> dict[str, Any]:
    c = _obj(v, key)
    extra = sorted(set(c) - {"contains", "points"})
    if extra:
        raise FormatError(f"{key}.{extra[0]}: unknown field")
    contains = _choice(_need(c, "contains", key), f"{key}.contains", ("start", "target"))
    pts = _points(_need(c, "points", key), n, f"{key}.points", nonempty=True, is_set=True)
    return {"contains": contains, "points": pts}


def _r_totals(v: Any, n: int, key: str) -> dict[str, int]:
    t = _obj(v, key)
    extra = sorted(set(t) - set(TOTALS))
    if extra:
        raise FormatError(f"{key}.{extra[0]}: unknown field")
    return {k: _count(_need(t, k, key), f"{key}.{k}") for k in TOTALS}


_Reader = Any  # Callable[[Any, int, str], Any], kept loose for the table below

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
