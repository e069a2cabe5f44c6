"""Scenario files: TOML in, a validated :class:`Scenario` out.

Every problem with a file is a :class:`ScenarioError` whose message names the key
and says what is wrong, so that the command line can print one line and exit 2.
The keys and their meaning are documented in ``docs/scenarios.md``.
"""

from __future__ import annotations

import hashlib
import math
import tomllib
import xml.etree.ElementTree as ET
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from graspcert.reference.lattice import ADJACENCIES, Lattice, Point, exact
from graspcert.reference.planner import PLANNERS
from graspcert.reference.sensor import StencilError, World, ball_stencil, check_radius_covers_moves
from graspcert.reference.spatial import ObstacleBox, ObstacleSphere, SpatialArmWorld
from graspcert.reference.urdf import (
    BUILTIN_ARMS,
    BUILTIN_COVER_PAIRS,
    ChainJoint,
    UrdfArm,
    URDFError,
    builtin_path,
    loads_urdf,
)
from graspcert.reference.world import (
    Ball,
    Box,
    Circle,
    CSpaceWorld,
    PlanarArmWorld,
    Polygon,
    polygon_area2,
    polygon_is_simple,
)
from graspcert.traces.io import FileProblem, file_text

ROBOT_KINDS = ("cspace", "planar-arm", "urdf")
MEMORY_MODES = ("persistent", "per-call")
TARGET_ORDERS = ("first", "nearest")
DEFAULT_PLANNER = "adaptive"  # PI's search (reference/planner.py, docs/model.md "PI")
SNAP_TOLERANCE = 1e-6  # of a lattice step
MAX_ENUMERATED = 20_000_000  # lattice points scanned for object targets
MAX_FLAT = 2**62
NUMBER_LIMIT = 1e100  # |x| <= this for every number: the verifier's GEOMETRY_LIMIT
MIN_LINK = 1e-100  # shortest planar-arm link: keeps every square of an arm length normal


Stage = Callable[[str], None]  # told what a long load is doing (a progress line)
STAGE_EVERY = 1000  # obstacles read between two reports


def _quiet(stage: str) -> None:
    """The default :data:`Stage`: says nothing."""


class ScenarioError(ValueError):
    """A scenario that cannot be run; the message names the key."""


@dataclass(frozen=True)
class Options:
    """Run options: the paper's choices by default."""

    memory: str = "persistent"  # known forbidden set kept across Algorithm 1 calls
    target_order: str = "first"  # "nearest" is an option beyond the paper
    planner: str = DEFAULT_PLANNER  # PI's search; the paper leaves it open

    def as_dict(self) -> dict[str, str]:
        return {"memory": self.memory, "target_order": self.target_order,
                "planner": self.planner}


@dataclass(frozen=True)
class Scenario:
    """A validated scenario: lattice, world, sensor, start, target list B_T."""

    name: str
    spec: dict[str, Any]  # the normalised TOML content, written into the trace header
    lattice: Lattice
    world: World
    radius: float
    stencil: np.ndarray
    q0: Point
    targets: tuple[Point, ...]
    options: Options

    def with_options(self, **changes: str) -> Scenario:
        """The same scenario with run options overridden (e.g. from the command line)."""
        opts = Options(**{**self.options.as_dict(), **changes})
        _check_choice("options.memory", opts.memory, MEMORY_MODES)
        _check_choice("options.target_order", opts.target_order, TARGET_ORDERS)
        _check_choice("options.planner", opts.planner, PLANNERS)
        spec = {**self.spec, "options": opts.as_dict()}
        return Scenario(self.name, spec, self.lattice, self.world, self.radius,
                        self.stencil, self.q0, self.targets, opts)


# --------------------------------------------------------------------------------------
# small typed readers: each error names the key


def _check_choice(key: str, value: object, choices: tuple[str, ...]) -> str:
    if not isinstance(value, str) or value not in choices:
        raise ScenarioError(f"{key}: expected one of {', '.join(choices)}, got {value!r}")
    return value


def _table(data: dict[str, Any], key: str, allowed: set[str], where: str = "") -> dict[str, Any]:
    full = f"{where}{key}"
    if key not in data:
        raise ScenarioError(f"[{full}]: missing table")
    t = data[key]
    if not isinstance(t, dict):
        raise ScenarioError(f"[{full}]: expected a table")
    _no_unknown(t, allowed, full)
    return t


def _no_unknown(t: dict[str, Any], allowed: set[str], where: str) -> None:
    extra = sorted(set(t) - allowed)
    if extra:
        raise ScenarioError(
            f"{where}.{extra[0]}: unknown key (allowed: {', '.join(sorted(allowed))})"
            if where else f"{extra[0]}: unknown key (allowed: {', '.join(sorted(allowed))})"
        )


def _show_int(v: int) -> str:
    s = str(v)
    return s if len(s) <= 24 else f"{s[:8]}... (an integer of {len(s.lstrip('-'))} digits)"


def _number(key: str, v: object) -> float:
    """A finite number within NUMBER_LIMIT in magnitude, as a float.

    The limit is the verifier's (verifier/records.py, GEOMETRY_LIMIT): within it no
    square, sum or product the geometry forms overflows float64.
    """
    if isinstance(v, bool) or not isinstance(v, int | float):
        raise ScenarioError(f"{key}: expected a number, got {v!r}")
    if isinstance(v, int):
        if abs(v) > 10**101:  # far beyond the limit, and perhaps beyond float64
            raise ScenarioError(f"{key}: {_show_int(v)} is beyond the limit |x| <= 1e100")
        f = float(v)
        shown = _show_int(v)
        if int(f) != v and abs(f) <= NUMBER_LIMIT:  # e.g. 2^53 + 1: no float64 stands for it
            raise ScenarioError(f"{key}: the integer {shown} has no exact float64 value")
    else:
        f = v
        shown = repr(v)
    if not math.isfinite(f):
        raise ScenarioError(f"{key}: expected a finite number, got {v!r}")
    if not abs(f) <= NUMBER_LIMIT:
        raise ScenarioError(f"{key}: {shown} is beyond the limit |x| <= 1e100")
    return f


def _numbers(key: str, v: object, length: int | None = None) -> tuple[float, ...]:
    if not isinstance(v, list):
        raise ScenarioError(f"{key}: expected a list of numbers, got {v!r}")
    if length is not None and len(v) != length:
        raise ScenarioError(f"{key}: expected {length} numbers, got {len(v)}")
    return tuple(_number(f"{key}[{i}]", x) for i, x in enumerate(v))


def _positive(key: str, v: object) -> float:
    f = _number(key, v)
    if f <= 0:
        raise ScenarioError(f"{key}: must be > 0, got {v!r}")
    return f


def _require(t: dict[str, Any], key: str, where: str) -> Any:
    if key not in t:
        raise ScenarioError(f"{where}.{key}: missing")
    return t[key]


# --------------------------------------------------------------------------------------


def _read_lattice(data: dict[str, Any], joints: tuple[ChainJoint, ...] | None = None) -> Lattice:
    """The box X and its lattice; for a URDF arm (``joints`` given) one entry per chain
    joint, the bounds defaulting to the joints' limits (docs/spatial.md)."""
    sp = _table(data, "space", {"lower", "upper", "points", "adjacency"})
    if joints is None:
        lower = _numbers("space.lower", _require(sp, "lower", "space"))
        n = len(lower)
        if n == 0:
            raise ScenarioError("space.lower: needs at least one joint")
        upper = _numbers("space.upper", _require(sp, "upper", "space"), n)
    else:
        n = len(joints)
        lower = _joint_bounds(sp, "lower", joints)
        upper = _joint_bounds(sp, "upper", joints)
    pts = _require(sp, "points", "space")
    if not isinstance(pts, list) or len(pts) != n:
        per = "" if joints is None else (
            f" (one per joint of the chain: {', '.join(j.name for j in joints)})")
        raise ScenarioError(f"space.points: expected {n} whole numbers{per}, got {pts!r}")
    for i, p in enumerate(pts):
        if isinstance(p, bool) or not isinstance(p, int):
            raise ScenarioError(f"space.points[{i}]: expected a whole number, got {p!r}")
        if p < 2:
            raise ScenarioError(f"space.points[{i}]: needs at least 2 points, got {p}")
    for i in range(n):
        if not lower[i] < upper[i]:
            raise ScenarioError(
                f"space.lower[{i}]: must be below space.upper[{i}] ({lower[i]} >= {upper[i]})"
            )
        if not math.isfinite(upper[i] - lower[i]):
            raise ScenarioError(f"space.upper[{i}]: the joint range is too large for float64")
    if math.prod(pts) >= MAX_FLAT:
        raise ScenarioError(f"space.points: the lattice has {math.prod(pts)} points, over 2^62")
    adj = _check_choice("space.adjacency", sp.get("adjacency", "axis"), ADJACENCIES)
    return Lattice(tuple(lower), tuple(upper), tuple(int(p) for p in pts), adj)


def _joint_bounds(sp: dict[str, Any], key: str,
                  joints: tuple[ChainJoint, ...]) -> tuple[float, ...]:
    """``space.lower`` or ``space.upper`` of a URDF arm: given (and within every joint's
    limits) or the limits themselves; a continuous joint has none to default to."""
    side = 0 if key == "lower" else 1
    if key not in sp:
        for j in joints:
            if j.limits is None:
                raise ScenarioError(
                    f"space.{key}: missing, and joint {j.name!r} is continuous (no limits "
                    "to default to): give space.lower and space.upper")
        out = tuple(j.limits[side] for j in joints if j.limits is not None)
        for i, (v, j) in enumerate(zip(out, joints, strict=True)):
            if not abs(v) <= NUMBER_LIMIT:  # the header's numbers are held to it
                raise ScenarioError(
                    f"space.{key}: missing, and the limit {v!r} of joint {j.name!r} it "
                    f"defaults to is beyond the limit |x| <= {NUMBER_LIMIT:g}: give "
                    f"space.{key}[{i}]")
        return out
    vals = _numbers(f"space.{key}", sp[key], len(joints))
    for i, (v, j) in enumerate(zip(vals, joints, strict=True)):
        if j.limits is None:
            continue
        lim = j.limits[side]
        if (v < lim) if side == 0 else (v > lim):
            where = "below" if side == 0 else "above"
            raise ScenarioError(
                f"space.{key}[{i}]: {v!r} is {where} the limit {lim!r} of joint {j.name!r}")
    return vals


def snap(lattice: Lattice, key: str, values: tuple[float, ...]) -> Point:
    """Joint values -> lattice index, or an error naming the nearest lattice values.

    Exact: the value, the joint's lower limit and the step are the decimals of the
    scenario, so a value far outside a tiny lattice cannot overflow a float index.
    """
    if len(values) != lattice.dim:
        raise ScenarioError(f"{key}: expected {lattice.dim} numbers, got {len(values)}")
    tol = exact(SNAP_TOLERANCE)
    out = []
    for i, v in enumerate(values):
        base, step = exact(lattice.lower[i]), lattice.steps[i]
        k = (exact(v) - base) / step
        if k < -tol or k > lattice.points[i] - 1 + tol:
            raise ScenarioError(
                f"{key}[{i}]: {v} is outside X "
                f"([{lattice.lower[i]}, {lattice.upper[i]}])"
            )
        kk = round(k)
        if abs(k - kk) > tol:
            below = float(base + math.floor(k) * step)
            above = float(base + math.ceil(k) * step)
            raise ScenarioError(
                f"{key}[{i}]: {v} is not a lattice value; nearest are "
                f"{below:.9g} and {above:.9g}"
            )
        out.append(int(kk))
    return tuple(out)


def _check_polygon_vertices(key: str, verts: tuple[tuple[float, ...], ...]) -> None:
    """No vertex repeats the one before it (the last counts as before the first)."""
    m = len(verts)
    for i in range(m):
        prev = (i - 1) % m
        # float equality is the equality of the decimals they stand for (exact() is
        # one-to-one on finite floats, and -0.0 == 0.0 both ways)
        if tuple(verts[i]) == tuple(verts[prev]):
            why = (" (a polygon closes itself: do not repeat the first vertex at the end)"
                   if i == 0 else "")
            raise ScenarioError(f"{key}[{max(i, prev)}]: repeats vertex {min(i, prev)}{why}")


def _read_obstacles(
    data: dict[str, Any], kind: str, n: int, on_stage: Stage = _quiet
) -> tuple[list[Any], list[dict[str, Any]]]:
    raw = data.get("obstacles", [])
    if not isinstance(raw, list):
        raise ScenarioError("obstacles: expected an array of tables ([[obstacles]])")
    shapes: list[Any] = []
    norm: list[dict[str, Any]] = []
    allowed = {"cspace": {"box", "ball"}, "planar-arm": {"circle", "polygon"},
               "urdf": {"box", "sphere"}}[kind]
    for j, ob in enumerate(raw):
        if j % STAGE_EVERY == 0:
            on_stage(f"reading obstacles: {j:,} of {len(raw):,}")
        key = f"obstacles[{j}]"
        if not isinstance(ob, dict) or len(ob) != 1:
            raise ScenarioError(
                f"{key}: expected exactly one of {', '.join(sorted(allowed))}"
            )
        (shape, body), = ob.items()
        if shape not in allowed:
            raise ScenarioError(
                f"{key}.{shape}: not an obstacle of a {kind} robot "
                f"(allowed: {', '.join(sorted(allowed))})"
            )
        k = f"{key}.{shape}"
        if shape == "polygon":
            if not isinstance(body, list) or len(body) < 3:
                raise ScenarioError(f"{k}: expected at least 3 vertices [x, y]")
            verts = tuple(
                tuple(_numbers(f"{k}[{i}]", p, 2)) for i, p in enumerate(body)
            )
            _check_polygon_vertices(k, verts)
            poly = Polygon(verts)  # type: ignore[arg-type]
            if not polygon_is_simple(poly):
                raise ScenarioError(f"{k}: the polygon is not simple (its edges cross)")
            if polygon_area2(poly) == 0:
                raise ScenarioError(
                    f"{k}: the polygon has zero area (its vertices lie on one line)"
                )
            shapes.append(poly)
            norm.append({"polygon": [list(v) for v in verts]})
            continue
        if not isinstance(body, dict):
            raise ScenarioError(f"{k}: expected a table")
        if shape == "box":
            _no_unknown(body, {"lower", "upper"}, k)
            lo = _numbers(f"{k}.lower", _require(body, "lower", k), n)
            hi = _numbers(f"{k}.upper", _require(body, "upper", k), n)
            for i in range(n):
                if lo[i] > hi[i]:
                    raise ScenarioError(f"{k}.lower[{i}]: must not exceed upper[{i}]")
            shapes.append(ObstacleBox((lo[0], lo[1], lo[2]), (hi[0], hi[1], hi[2]))
                          if kind == "urdf" else Box(lo, hi))
            norm.append({"box": {"lower": list(lo), "upper": list(hi)}})
        else:
            _no_unknown(body, {"center", "radius"}, k)
            dim = {"ball": n, "circle": 2, "sphere": 3}[shape]
            c = _numbers(f"{k}.center", _require(body, "center", k), dim)
            r = _positive(f"{k}.radius", _require(body, "radius", k))
            if shape == "sphere":
                shapes.append(ObstacleSphere((c[0], c[1], c[2]), r))
            else:
                shapes.append(Ball(c, r) if shape == "ball" else Circle((c[0], c[1]), r))
            norm.append({shape: {"center": list(c), "radius": r}})
    return shapes, norm


def _read_robot(
    data: dict[str, Any], lattice: Lattice, on_stage: Stage = _quiet
) -> tuple[World, dict[str, Any], list[dict[str, Any]]]:
    rb = _table(data, "robot", {"kind", "links", "base", "self_collision"})
    kind = _check_choice("robot.kind", _require(rb, "kind", "robot"), ROBOT_KINDS)
    shapes, norm = _read_obstacles(data, kind, lattice.dim, on_stage)
    on_stage(f"building the world: {len(shapes):,} obstacles")
    if kind == "cspace":
        for key in ("links", "base", "self_collision"):
            if key in rb:
                raise ScenarioError(f"robot.{key}: only for a planar-arm robot")
        world: World = CSpaceWorld(
            lattice,
            boxes=tuple(s for s in shapes if isinstance(s, Box)),
            balls=tuple(s for s in shapes if isinstance(s, Ball)),
        )
        return world, {"kind": kind}, norm
    links = _numbers("robot.links", _require(rb, "links", "robot"))
    if len(links) != lattice.dim:
        raise ScenarioError(
            f"robot.links: {len(links)} links but the space has {lattice.dim} joints"
        )
    for i, ln in enumerate(links):
        _positive(f"robot.links[{i}]", ln)
        if ln < MIN_LINK:
            raise ScenarioError(
                f"robot.links[{i}]: {ln!r} is shorter than 1e-100 (the planar-arm geometry "
                "is float64: the squares of such lengths underflow)"
            )
    base = _numbers("robot.base", rb.get("base", [0.0, 0.0]), 2)
    sc = rb.get("self_collision", True)
    if not isinstance(sc, bool):
        raise ScenarioError(f"robot.self_collision: expected true or false, got {sc!r}")
    world = PlanarArmWorld(
        lattice,
        links=links,
        base=(base[0], base[1]),
        circles=tuple(s for s in shapes if isinstance(s, Circle)),
        polygons=tuple(s for s in shapes if isinstance(s, Polygon)),
        self_collision=sc,
    )
    spec = {"kind": kind, "links": list(links), "base": list(base), "self_collision": sc}
    return world, spec, norm


# --------------------------------------------------------------------------------------
# the urdf robot kind (docs/spatial.md, "Scenario keys" and "The header")

URDF_KEYS = {"kind", "urdf", "base", "tip", "tool", "self_collision", "allowed_pairs",
             "fixed_joints"}
# what a trace header adds: its scenario can be parsed again (the text replaces the file)
URDF_HEADER_KEYS = {"urdf_text", "urdf_sha256", "joints"}


@dataclass(frozen=True)
class UrdfRobot:
    """A ``kind = "urdf"`` robot table, read: the arm and the world's other settings."""

    arm: UrdfArm
    spec: dict[str, Any]  # scenario.robot of the trace header, normalised
    tool: tuple[float, float, float]
    self_collision: bool
    allowed_pairs: frozenset[frozenset[str]]


def _urdf_source(rb: dict[str, Any], folder: Path | None) -> tuple[str, str]:
    """(the URDF text, how messages name it): the header's ``urdf_text`` if given, else
    the built-in arm's file, else the file relative to the scenario's folder."""
    name = _require(rb, "urdf", "robot")
    if not isinstance(name, str) or not name.strip():
        raise ScenarioError(
            f"robot.urdf: expected a built-in arm ({', '.join(BUILTIN_ARMS)}) or a URDF "
            f"file path, got {name!r}")
    if "urdf_text" in rb:
        text = rb["urdf_text"]
        if not isinstance(text, str):
            raise ScenarioError("robot.urdf_text: expected the URDF document as a string")
        return text, name
    path = builtin_path(name) if name in BUILTIN_ARMS else (folder or Path()) / name
    try:
        return file_text(path), name
    except FileProblem as e:
        raise ScenarioError(f"robot.urdf: {path}: {e}") from None


def _urdf_root(text: str, where: str) -> str:
    """The URDF's root link (the one link no joint has as child), the default base."""
    try:
        root = ET.fromstring(text)
    except ET.ParseError as e:
        raise ScenarioError(f"robot.urdf: {where}: not readable XML ({e})") from None
    links = [lk.get("name", "") for lk in root.iter("link") if lk.get("name")]
    children = {c.get("link") for j in root.iter("joint") for c in j.iter("child")}
    roots = [lk for lk in dict.fromkeys(links) if lk not in children]
    if len(roots) != 1:
        raise ScenarioError(
            f"robot.base: missing, and {where} has {len(roots)} root links "
            f"({', '.join(map(repr, roots[:5]))}); name the base link")
    return roots[0]


def _link_name(key: str, v: object) -> str:
    if not isinstance(v, str) or not v:
        raise ScenarioError(f"{key}: expected a link name, got {v!r}")
    return v


def _urdf_error(e: URDFError) -> ScenarioError:
    """A URDF problem as one line naming the robot key it comes from."""
    msg = " ".join(str(e).split())
    for key in ("base", "tip", "fixed_joints"):
        if msg.startswith(f"{key}:"):
            return ScenarioError(f"robot.{msg}")
    return ScenarioError(f"robot.urdf: {msg}")


def read_urdf_robot(rb: dict[str, Any], folder: Path | None = None) -> UrdfRobot:
    """Read a ``kind = "urdf"`` robot table (its keys checked by the caller).

    Every URDF problem (:class:`URDFError`) becomes one :class:`ScenarioError` line.
    """
    text, where = _urdf_source(rb, folder)
    sha = hashlib.sha256(text.encode("utf-8")).hexdigest()
    if "urdf_sha256" in rb and rb["urdf_sha256"] != sha:
        raise ScenarioError(
            f"robot.urdf_sha256: {rb['urdf_sha256']!r} is not the SHA-256 of urdf_text ({sha})")
    builtin = BUILTIN_ARMS.get(where)
    base = (_link_name("robot.base", rb["base"]) if "base" in rb
            else builtin[1] if builtin else _urdf_root(text, where))
    if "tip" in rb:
        tip = _link_name("robot.tip", rb["tip"])
    elif builtin:
        tip = builtin[2]
    else:
        raise ScenarioError("robot.tip: missing (required for a URDF file: the link whose "
                            "frame carries the tool point)")
    fj = rb.get("fixed_joints", {})
    if not isinstance(fj, dict):
        raise ScenarioError("robot.fixed_joints: expected a table { joint = value }")
    fixed = {str(k): _number(f"robot.fixed_joints.{k}", v) for k, v in sorted(fj.items())}
    try:
        arm = loads_urdf(text, base, tip, fixed, where=where)
    except URDFError as e:
        raise _urdf_error(e) from None
    joints = [j.name for j in arm.joints]
    if "joints" in rb and rb["joints"] != joints:
        raise ScenarioError(f"robot.joints: {rb['joints']!r} are not the chain's joints "
                            f"{joints!r}")
    tool = _numbers("robot.tool", rb.get("tool", [0.0, 0.0, 0.0]), 3)
    sc = rb.get("self_collision", True)
    if not isinstance(sc, bool):
        raise ScenarioError(f"robot.self_collision: expected true or false, got {sc!r}")
    pairs = _allowed_pairs(rb.get("allowed_pairs", []), arm)
    if builtin:  # the built-in's cover pairs that meet by construction (docs/spatial.md)
        body = set(arm.links)
        cover = {(min(a, b), max(a, b)) for a, b in BUILTIN_COVER_PAIRS[where]
                 if a in body and b in body}
        pairs = sorted(set(pairs) | cover)
    spec = {
        "kind": "urdf", "urdf": where, "urdf_text": text, "urdf_sha256": sha,
        "base": base, "tip": tip, "joints": joints, "tool": list(tool),
        "self_collision": sc, "allowed_pairs": [list(p) for p in pairs],
        "fixed_joints": fixed,
    }
    return UrdfRobot(arm, spec, (tool[0], tool[1], tool[2]), sc,
                     frozenset(frozenset(p) for p in pairs))


def _allowed_pairs(raw: object, arm: UrdfArm) -> list[tuple[str, str]]:
    """``allowed_pairs`` as sorted ``(a, b)`` with ``a < b``, no repeats; each name a link
    of the arm's body."""
    if not isinstance(raw, list):
        raise ScenarioError("robot.allowed_pairs: expected a list of [link, link] pairs")
    body = set(arm.links)
    out: set[tuple[str, str]] = set()
    for i, pair in enumerate(raw):
        key = f"robot.allowed_pairs[{i}]"
        if not isinstance(pair, list) or len(pair) != 2:
            raise ScenarioError(f"{key}: expected two link names, got {pair!r}")
        a, b = (_link_name(f"{key}[{k}]", v) for k, v in enumerate(pair))
        for k, v in enumerate((a, b)):
            if v not in body:
                raise ScenarioError(f"{key}[{k}]: {v!r} is not a link of the arm's body "
                                    f"(links: {', '.join(arm.links)})")
        if a == b:
            raise ScenarioError(f"{key}: pairs the link {a!r} with itself")
        out.add((min(a, b), max(a, b)))
    return sorted(out)


def _read_urdf_world(
    data: dict[str, Any], folder: Path | None, on_stage: Stage = _quiet
) -> tuple[Lattice, SpatialArmWorld, dict[str, Any], list[dict[str, Any]]]:
    """The lattice, world, header robot and obstacles of a ``kind = "urdf"`` scenario."""
    rb = _table(data, "robot", URDF_KEYS | URDF_HEADER_KEYS)
    robot = read_urdf_robot(rb, folder)
    lattice = _read_lattice(data, robot.arm.joints)
    shapes, norm = _read_obstacles(data, "urdf", 3, on_stage)
    on_stage(f"building the world: {len(shapes):,} obstacles")
    world = SpatialArmWorld(
        lattice, robot.arm, tool=robot.tool,
        boxes=tuple(s for s in shapes if isinstance(s, ObstacleBox)),
        spheres=tuple(s for s in shapes if isinstance(s, ObstacleSphere)),
        self_collision=robot.self_collision, allowed_pairs=robot.allowed_pairs)
    return lattice, world, robot.spec, norm


def _robot_kind(data: dict[str, Any]) -> str:
    rb = data.get("robot")
    if not isinstance(rb, dict):
        _table(data, "robot", set())  # the message for a missing or non-table [robot]
        raise AssertionError  # pragma: no cover - _table has raised
    return _check_choice("robot.kind", _require(rb, "kind", "robot"), ROBOT_KINDS)


def subsample(targets: list[Point], max_targets: int) -> list[Point]:
    """Deterministic subsample: the points at ranks floor(i*N/m), i = 0..m-1."""
    n = len(targets)
    if n <= max_targets:
        return targets
    return [targets[(i * n) // max_targets] for i in range(max_targets)]


def _object_targets(lattice: Lattice, world: PlanarArmWorld, obj: tuple[float, float],
                    tol: float) -> list[Point]:
    """Every lattice configuration whose gripper tip lies within tol of the object.

    Exact (``PlanarArmWorld.grasps``): a tip at exactly the tolerance is a target.
    """
    if lattice.size > MAX_ENUMERATED:
        raise ScenarioError(
            f"targets.object: the lattice has {lattice.size} points, more than the "
            f"{MAX_ENUMERATED} scanned for grasp configurations; list targets.configurations"
        )
    found: list[np.ndarray] = []
    chunk = 1 << 20
    for start in range(0, lattice.size, chunk):
        flats = np.arange(start, min(start + chunk, lattice.size), dtype=np.int64)
        pts = lattice.unflat_many(flats)
        found.append(pts[world.grasps(pts, obj, tol)])
    allp = np.concatenate(found) if found else np.zeros((0, lattice.dim), dtype=np.int64)
    return [tuple(int(x) for x in row) for row in allp]


def _read_targets(
    data: dict[str, Any], lattice: Lattice, world: World
) -> tuple[list[Point], dict[str, Any]]:
    tg = _table(data, "targets", {"configurations", "object", "tolerance", "max_targets"})
    spec: dict[str, Any] = {}
    if ("configurations" in tg) == ("object" in tg):
        raise ScenarioError("targets: give exactly one of configurations or object")
    if "configurations" in tg:
        if "tolerance" in tg:
            raise ScenarioError("targets.tolerance: only with targets.object")
        raw = tg["configurations"]
        if not isinstance(raw, list):
            raise ScenarioError("targets.configurations: expected a list of configurations")
        targets: list[Point] = []
        seen: set[Point] = set()
        for i, c in enumerate(raw):
            key = f"targets.configurations[{i}]"
            p = snap(lattice, key, _numbers(key, c, lattice.dim))
            if p in seen:
                raise ScenarioError(f"{key}: repeats an earlier target {list(p)}")
            seen.add(p)
            targets.append(p)
        spec["configurations"] = [list(_numbers("", c)) for c in raw]
    elif isinstance(world, SpatialArmWorld):
        obj = _numbers("targets.object", tg["object"], 3)
        tol = _positive("targets.tolerance", _require(tg, "tolerance", "targets"))
        # docs/spatial.md "B_T without a full scan": a pruned walk of the joint prefixes
        targets = list(world.grasp_targets((obj[0], obj[1], obj[2]), tol))
        spec["object"] = list(obj)
        spec["tolerance"] = tol
    else:
        if not isinstance(world, PlanarArmWorld):
            raise ScenarioError("targets.object: only for a planar-arm or urdf robot")
        obj = _numbers("targets.object", tg["object"], 2)
        tol = _positive("targets.tolerance", _require(tg, "tolerance", "targets"))
        targets = _object_targets(lattice, world, (obj[0], obj[1]), tol)
        spec["object"] = list(obj)
        spec["tolerance"] = tol
    if "max_targets" in tg:
        m = tg["max_targets"]
        if isinstance(m, bool) or not isinstance(m, int) or m < 1:
            raise ScenarioError(f"targets.max_targets: expected a whole number >= 1, got {m!r}")
        targets = subsample(targets, m)
        spec["max_targets"] = m
    if not targets:
        raise ScenarioError("targets: the target list B_T is empty")
    return targets, spec


def parse(data: dict[str, Any], *, folder: str | Path | None = None,
          on_stage: Stage = _quiet) -> Scenario:
    """Validate a scenario mapping (the content of a TOML file).

    ``folder`` is where a URDF file named by a relative path is looked for (the
    scenario file's folder; the current folder when None).  ``on_stage`` is told, in
    words, what the load is doing (for a progress line: many obstacles take seconds).
    """
    _no_unknown(data, {"name", "description", "space", "robot", "obstacles", "sensor",
                       "start", "targets", "options"}, "")
    name = data.get("name")
    if not isinstance(name, str):
        raise ScenarioError("name: missing or not a string")
    if not name.strip():
        raise ScenarioError("name: is empty (give the scenario a name)")
    desc = data.get("description", "")
    if not isinstance(desc, str):
        raise ScenarioError("description: expected a string")
    world: World
    if _robot_kind(data) == "urdf":
        lattice, world, robot_spec, obstacles = _read_urdf_world(
            data, None if folder is None else Path(folder), on_stage)
    else:
        lattice = _read_lattice(data)
        world, robot_spec, obstacles = _read_robot(data, lattice, on_stage)
    se = _table(data, "sensor", {"radius"})
    radius = _positive("sensor.radius", _require(se, "radius", "sensor"))
    try:
        check_radius_covers_moves(lattice, radius)
        stencil = ball_stencil(lattice, radius)
    except StencilError as e:
        raise ScenarioError(f"sensor.radius: {e}") from None
    st = _table(data, "start", {"q"})
    q_vals = _numbers("start.q", _require(st, "q", "start"), lattice.dim)
    q0 = snap(lattice, "start.q", q_vals)
    on_stage("checking the start")
    if bool(world.forbidden(np.array([q0], dtype=np.int64))[0]):
        why = world.explain(q0) if isinstance(world, SpatialArmWorld) else None
        raise ScenarioError(f"start.q: the start configuration {list(q_vals)} is forbidden"
                            + (f": {why}" if why else ""))
    on_stage("forming B_T")
    targets, tspec = _read_targets(data, lattice, world)
    op = data.get("options", {})
    if not isinstance(op, dict):
        raise ScenarioError("[options]: expected a table")
    _no_unknown(op, {"memory", "target_order", "planner"}, "options")
    options = Options(
        memory=_check_choice("options.memory", op.get("memory", "persistent"), MEMORY_MODES),
        target_order=_check_choice(
            "options.target_order", op.get("target_order", "first"), TARGET_ORDERS
        ),
        planner=_check_choice("options.planner", op.get("planner", DEFAULT_PLANNER), PLANNERS),
    )
    spec: dict[str, Any] = {
        "name": name,
        "description": desc,
        "space": {"lower": list(lattice.lower), "upper": list(lattice.upper),
                  "points": list(lattice.points), "adjacency": lattice.adjacency},
        "robot": robot_spec,
        "obstacles": obstacles,
        "sensor": {"radius": radius},
        "start": {"q": list(q_vals)},
        "targets": tspec,
        "options": options.as_dict(),
    }
    return Scenario(name, spec, lattice, world, radius, stencil, q0, tuple(targets), options)


def load(path: str | Path, on_stage: Stage = _quiet) -> Scenario:
    """Read and validate a scenario file (``on_stage``: as for :func:`parse`)."""
    p = Path(path)
    on_stage("reading the file")
    try:
        text = file_text(p)
    except FileProblem as e:
        raise ScenarioError(f"{p}: {e}") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise ScenarioError(f"{p}: not valid TOML ({e})") from None
    except RecursionError:  # tomllib recurses once per level of nesting
        raise ScenarioError(f"{p}: not valid TOML (nested too deeply)") from None
    except ValueError as e:  # e.g. an integer of more than 4300 digits
        raise ScenarioError(f"{p}: not valid TOML ({str(e).splitlines()[0][:100]})") from None
    try:
        return parse(data, folder=p.parent, on_stage=on_stage)
    except ScenarioError as e:
        raise ScenarioError(f"{p}: {e}") from None
