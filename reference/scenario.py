"""Scenario files: TOML in, a validated :class:`Scenario` out.

Every problem with a file is a :class:`ScenarioError` whose message names the key
and says what is wrong, so that the command line can print one line and exit 2.
The keys and their meaning are documented in ``docs/scenarios.md``.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from graspcert.reference.lattice import ADJACENCIES, Lattice, Point, exact
from graspcert.reference.sensor import StencilError, World, ball_stencil, check_radius_covers_moves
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

ROBOT_KINDS = ("cspace", "planar-arm")
MEMORY_MODES = ("persistent", "per-call")
TARGET_ORDERS = ("first", "nearest")
SNAP_TOLERANCE = 1e-6  # of a lattice step
MAX_ENUMERATED = 20_000_000  # lattice points scanned for object targets
MAX_FLAT = 2**62
NUMBER_LIMIT = 1e100  # |x| <= this for every number: the verifier's GEOMETRY_LIMIT
MIN_LINK = 1e-100  # shortest planar-arm link: keeps every square of an arm length normal


class ScenarioError(ValueError):
    """A scenario that cannot be run; the message names the key."""


@dataclass(frozen=True)
class Options:
    """Run options: the paper's choices by default."""

    memory: str = "persistent"  # known forbidden set kept across Algorithm 1 calls
    target_order: str = "first"  # "nearest" is an option beyond the paper

    def as_dict(self) -> dict[str, str]:
        return {"memory": self.memory, "target_order": self.target_order}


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


def _read_lattice(data: dict[str, Any]) -> Lattice:
    sp = _table(data, "space", {"lower", "upper", "points", "adjacency"})
    lower = _numbers("space.lower", _require(sp, "lower", "space"))
    n = len(lower)
    if n == 0:
        raise ScenarioError("space.lower: needs at least one joint")
    upper = _numbers("space.upper", _require(sp, "upper", "space"), n)
    pts = _require(sp, "points", "space")
    if not isinstance(pts, list) or len(pts) != n:
        raise ScenarioError(f"space.points: expected {n} whole numbers, got {pts!r}")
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
        if [exact(c) for c in verts[i]] == [exact(c) for c in verts[prev]]:
            why = (" (a polygon closes itself: do not repeat the first vertex at the end)"
                   if i == 0 else "")
            raise ScenarioError(f"{key}[{max(i, prev)}]: repeats vertex {min(i, prev)}{why}")


def _read_obstacles(
    data: dict[str, Any], kind: str, n: int
) -> tuple[list[Any], list[dict[str, Any]]]:
    raw = data.get("obstacles", [])
    if not isinstance(raw, list):
        raise ScenarioError("obstacles: expected an array of tables ([[obstacles]])")
    shapes: list[Any] = []
    norm: list[dict[str, Any]] = []
    allowed = {"box", "ball"} if kind == "cspace" else {"circle", "polygon"}
    for j, ob in enumerate(raw):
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
            shapes.append(Box(lo, hi))
            norm.append({"box": {"lower": list(lo), "upper": list(hi)}})
        else:
            _no_unknown(body, {"center", "radius"}, k)
            dim = n if shape == "ball" else 2
            c = _numbers(f"{k}.center", _require(body, "center", k), dim)
            r = _positive(f"{k}.radius", _require(body, "radius", k))
            shapes.append(Ball(c, r) if shape == "ball" else Circle((c[0], c[1]), r))
            norm.append({shape: {"center": list(c), "radius": r}})
    return shapes, norm


def _read_robot(
    data: dict[str, Any], lattice: Lattice
) -> tuple[World, dict[str, Any], list[dict[str, Any]]]:
    rb = _table(data, "robot", {"kind", "links", "base", "self_collision"})
    kind = _check_choice("robot.kind", _require(rb, "kind", "robot"), ROBOT_KINDS)
    shapes, norm = _read_obstacles(data, kind, lattice.dim)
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
    else:
        if not isinstance(world, PlanarArmWorld):
            raise ScenarioError("targets.object: only for a planar-arm robot")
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


def parse(data: dict[str, Any]) -> Scenario:
    """Validate a scenario mapping (the content of a TOML file)."""
    _no_unknown(data, {"name", "description", "space", "robot", "obstacles", "sensor",
                       "start", "targets", "options"}, "")
    name = data.get("name")
    if not isinstance(name, str) or not name:
        raise ScenarioError("name: missing or not a string")
    desc = data.get("description", "")
    if not isinstance(desc, str):
        raise ScenarioError("description: expected a string")
    lattice = _read_lattice(data)
    world, robot_spec, obstacles = _read_robot(data, lattice)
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
    if bool(world.forbidden(np.array([q0], dtype=np.int64))[0]):
        raise ScenarioError(f"start.q: the start configuration {list(q_vals)} is forbidden")
    targets, tspec = _read_targets(data, lattice, world)
    op = data.get("options", {})
    if not isinstance(op, dict):
        raise ScenarioError("[options]: expected a table")
    _no_unknown(op, {"memory", "target_order"}, "options")
    options = Options(
        memory=_check_choice("options.memory", op.get("memory", "persistent"), MEMORY_MODES),
        target_order=_check_choice(
            "options.target_order", op.get("target_order", "first"), TARGET_ORDERS
        ),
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


def load(path: str | Path) -> Scenario:
    """Read and validate a scenario file."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as e:
        raise ScenarioError(f"{p}: cannot read the file ({e.__class__.__name__})") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise ScenarioError(f"{p}: not valid TOML ({e})") from None
    except ValueError as e:  # e.g. an integer of more than 4300 digits
        raise ScenarioError(f"{p}: not valid TOML ({str(e).splitlines()[0][:100]})") from None
    try:
        return parse(data)
    except ScenarioError as e:
        raise ScenarioError(f"{p}: {e}") from None
