"""Scenario files, the robots: ``[space]``, ``[robot]`` and ``[[obstacles]]`` read into
the lattice X and the world of the robot's kind.

Three kinds (docs/scenarios.md): ``cspace`` (boxes and balls in joint units),
``planar-arm`` (links among circles and polygons) and ``urdf`` (an arm read from a
URDF file among boxes and spheres in 3-D; docs/spatial.md, "Scenario keys" and "The
header").  For a URDF arm the joints of X are the chain's, and ``space.lower`` and
``space.upper`` default to the joints' limits.  :func:`read_world` is the entry.
"""

from __future__ import annotations

import hashlib
import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from graspcert.reference.lattice import ADJACENCIES, Lattice
from graspcert.reference.mesh_files import MeshFileError, pack, unpack
from graspcert.reference.meshes import MeshError
from graspcert.reference.scenario_fields import (
    NUMBER_LIMIT,
    STAGE_EVERY,
    ScenarioError,
    Stage,
    check_choice,
    no_unknown,
    number,
    numbers,
    positive,
    quiet,
    require,
    table,
)
from graspcert.reference.scenario_srdf import Srdf, header_srdf, read_srdf
from graspcert.reference.sensor import World
from graspcert.reference.spatial import ObstacleBox, ObstacleSphere, SpatialArmWorld
from graspcert.reference.urdf import (
    BUILTIN_ARMS,
    BUILTIN_COVER_PAIRS,
    MeshSource,
    URDFError,
    builtin_path,
    files_near,
    loads_urdf,
)
from graspcert.reference.urdf_arm import ChainJoint, UrdfArm
from graspcert.reference.uris import UriError, resolve, this_process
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
from graspcert.traces.files import FileProblem, file_text

ROBOT_KINDS = ("cspace", "planar-arm", "urdf")
MAX_FLAT = 2**62
MIN_LINK = 1e-100  # shortest planar-arm link: keeps every square of an arm length normal


def read_world(data: dict[str, Any], folder: str | Path | None = None,
               on_stage: Stage = quiet
               ) -> tuple[Lattice, World, dict[str, Any], list[dict[str, Any]], UrdfRobot | None]:
    """The lattice, the world, the header's ``robot`` and its ``obstacles`` (normalised)
    of a scenario mapping, and the URDF robot read (None for the other kinds);
    ``folder`` and ``on_stage`` as for ``scenario.parse``."""
    world: World
    if _robot_kind(data) == "urdf":
        lattice, world, robot_spec, obstacles, robot = _read_urdf_world(
            data, None if folder is None else Path(folder), on_stage)
        return lattice, world, robot_spec, obstacles, robot
    lattice = _read_lattice(data)
    world, robot_spec, obstacles = _read_robot(data, lattice, on_stage)
    return lattice, world, robot_spec, obstacles, None


def _robot_kind(data: dict[str, Any]) -> str:
    rb = data.get("robot")
    if not isinstance(rb, dict):
        table(data, "robot", set())  # the message for a missing or non-table [robot]
        raise AssertionError  # pragma: no cover - table has raised
    return check_choice("robot.kind", require(rb, "kind", "robot"), ROBOT_KINDS)


def _read_lattice(data: dict[str, Any], joints: tuple[ChainJoint, ...] | None = None) -> Lattice:
    """The box X and its lattice; for a URDF arm (``joints`` given) one entry per chain
    joint, the bounds defaulting to the joints' limits (docs/spatial.md)."""
    sp = table(data, "space", {"lower", "upper", "points", "adjacency"})
    if joints is None:
        lower = numbers("space.lower", require(sp, "lower", "space"))
        n = len(lower)
        if n == 0:
            raise ScenarioError("space.lower: needs at least one joint")
        upper = numbers("space.upper", require(sp, "upper", "space"), n)
    else:
        n = len(joints)
        lower = _joint_bounds(sp, "lower", joints)
        upper = _joint_bounds(sp, "upper", joints)
    pts = require(sp, "points", "space")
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
    adj = check_choice("space.adjacency", sp.get("adjacency", "axis"), ADJACENCIES)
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
    vals = numbers(f"space.{key}", sp[key], len(joints))
    for i, (v, j) in enumerate(zip(vals, joints, strict=True)):
        if j.limits is None:
            continue
        lim = j.limits[side]
        if (v < lim) if side == 0 else (v > lim):
            where = "below" if side == 0 else "above"
            raise ScenarioError(
                f"space.{key}[{i}]: {v!r} is {where} the limit {lim!r} of joint {j.name!r}")
    return vals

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
    data: dict[str, Any], kind: str, n: int, on_stage: Stage = quiet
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
                tuple(numbers(f"{k}[{i}]", p, 2)) for i, p in enumerate(body)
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
            no_unknown(body, {"lower", "upper"}, k)
            lo = numbers(f"{k}.lower", require(body, "lower", k), n)
            hi = numbers(f"{k}.upper", require(body, "upper", k), n)
            for i in range(n):
                if lo[i] > hi[i]:
                    raise ScenarioError(f"{k}.lower[{i}]: must not exceed upper[{i}]")
            shapes.append(ObstacleBox((lo[0], lo[1], lo[2]), (hi[0], hi[1], hi[2]))
                          if kind == "urdf" else Box(lo, hi))
            norm.append({"box": {"lower": list(lo), "upper": list(hi)}})
        else:
            no_unknown(body, {"center", "radius"}, k)
            dim = {"ball": n, "circle": 2, "sphere": 3}[shape]
            c = numbers(f"{k}.center", require(body, "center", k), dim)
            r = positive(f"{k}.radius", require(body, "radius", k))
            if shape == "sphere":
                shapes.append(ObstacleSphere((c[0], c[1], c[2]), r))
            else:
                shapes.append(Ball(c, r) if shape == "ball" else Circle((c[0], c[1]), r))
            norm.append({shape: {"center": list(c), "radius": r}})
    return shapes, norm


def _read_robot(
    data: dict[str, Any], lattice: Lattice, on_stage: Stage = quiet
) -> tuple[World, dict[str, Any], list[dict[str, Any]]]:
    rb = table(data, "robot", {"kind", "links", "base", "self_collision"})
    kind = check_choice("robot.kind", require(rb, "kind", "robot"), ROBOT_KINDS)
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
    links = numbers("robot.links", require(rb, "links", "robot"))
    if len(links) != lattice.dim:
        raise ScenarioError(
            f"robot.links: {len(links)} links but the space has {lattice.dim} joints"
        )
    for i, ln in enumerate(links):
        positive(f"robot.links[{i}]", ln)
        if ln < MIN_LINK:
            raise ScenarioError(
                f"robot.links[{i}]: {ln!r} is shorter than 1e-100 (the planar-arm geometry "
                "is float64: the squares of such lengths underflow)"
            )
    base = numbers("robot.base", rb.get("base", [0.0, 0.0]), 2)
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
             "fixed_joints", "srdf"}
# what a trace header adds: its scenario can be parsed again (the text replaces the
# URDF file; with srdf_sha256 the SRDF is not read: its pairs are in allowed_pairs)
URDF_HEADER_KEYS = {"urdf_text", "urdf_sha256", "joints", "srdf_sha256", "meshes"}


@dataclass(frozen=True)
class UrdfRobot:
    """A ``kind = "urdf"`` robot table, read: the arm and the world's other settings."""

    arm: UrdfArm
    spec: dict[str, Any]  # scenario.robot of the trace header, normalised
    tool: tuple[float, float, float]
    self_collision: bool
    allowed_pairs: frozenset[frozenset[str]]
    srdf: Srdf | None = None  # the SRDF read (None without one, or from a header)
    srdf_new: int = 0  # its kept pairs not already allowed by allowed_pairs or covers


def _urdf_source(rb: dict[str, Any], folder: Path | None) -> tuple[str, str, MeshSource]:
    """(the URDF text, how messages name it, where its meshes come from): the header's
    ``urdf_text`` and ``meshes`` if given, else the built-in arm's file, else the file
    relative to the scenario's folder, its meshes found from the file's folder."""
    name = require(rb, "urdf", "robot")
    if not isinstance(name, str) or not name.strip():
        raise ScenarioError(
            f"robot.urdf: expected a built-in arm ({', '.join(BUILTIN_ARMS)}) or a URDF "
            f"file path, got {name!r}")
    if "urdf_text" in rb:
        text = rb["urdf_text"]
        if not isinstance(text, str):
            raise ScenarioError("robot.urdf_text: expected the URDF document as a string")
        try:
            files = unpack(rb.get("meshes", {}))
        except MeshFileError as e:
            raise ScenarioError(str(e)) from None

        def from_header(uri: str) -> bytes:
            if uri not in files:
                raise MeshError(f"{uri!r}: not in the header's robot.meshes")
            return files[uri]

        return text, name, from_header
    if name in BUILTIN_ARMS:
        path = builtin_path(name)
    elif "://" in name:  # package:// or file://, found as ROS tools find them
        try:
            path = resolve(name, folder or Path(), this_process())
        except UriError as e:
            raise ScenarioError(f"robot.urdf: {e}") from None
    else:
        path = (folder or Path()) / name
    try:
        return file_text(path), name, files_near(path.parent)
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
    text, where, meshes = _urdf_source(rb, folder)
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
    fixed = {str(k): number(f"robot.fixed_joints.{k}", v) for k, v in sorted(fj.items())}
    try:
        arm = loads_urdf(text, base, tip, fixed, where=where, meshes=meshes)
    except URDFError as e:
        raise _urdf_error(e) from None
    joints = [j.name for j in arm.joints]
    if "joints" in rb and rb["joints"] != joints:
        raise ScenarioError(f"robot.joints: {rb['joints']!r} are not the chain's joints "
                            f"{joints!r}")
    tool = numbers("robot.tool", rb.get("tool", [0.0, 0.0, 0.0]), 3)
    sc = rb.get("self_collision", True)
    if not isinstance(sc, bool):
        raise ScenarioError(f"robot.self_collision: expected true or false, got {sc!r}")
    pairs = _allowed_pairs(rb.get("allowed_pairs", []), arm)
    if builtin:  # the built-in's cover pairs that meet by construction (docs/spatial.md)
        body = set(arm.links)
        cover = {(min(a, b), max(a, b)) for a, b in BUILTIN_COVER_PAIRS[where]
                 if a in body and b in body}
        pairs = sorted(set(pairs) | cover)
    srdf: Srdf | None = None
    srdf_keys: dict[str, str] = {}
    new = 0
    if "srdf_sha256" in rb:  # a header: the pairs are in allowed_pairs already
        name, digest = header_srdf(rb)
        srdf_keys = {"srdf": name, "srdf_sha256": digest}
    elif "srdf" in rb:
        srdf = read_srdf(rb["srdf"], folder, arm, text)
        new = len(set(srdf.pairs) - set(pairs))
        pairs = sorted(set(pairs) | set(srdf.pairs))
        srdf_keys = {"srdf": srdf.path, "srdf_sha256": srdf.sha256}
    spec = {
        "kind": "urdf", "urdf": where, "urdf_text": text, "urdf_sha256": sha,
        "base": base, "tip": tip, "joints": joints, "tool": list(tool),
        "self_collision": sc, "allowed_pairs": [list(p) for p in pairs],
        "fixed_joints": fixed, **srdf_keys,
    }
    if arm.mesh_files:
        spec["meshes"] = pack(arm.mesh_files)
    return UrdfRobot(arm, spec, (tool[0], tool[1], tool[2]), sc,
                     frozenset(frozenset(p) for p in pairs), srdf, new)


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
    data: dict[str, Any], folder: Path | None, on_stage: Stage = quiet
) -> tuple[Lattice, SpatialArmWorld, dict[str, Any], list[dict[str, Any]], UrdfRobot]:
    """The lattice, world, header robot, obstacles and robot of a ``kind = "urdf"``
    scenario."""
    rb = table(data, "robot", URDF_KEYS | URDF_HEADER_KEYS)
    robot = read_urdf_robot(rb, folder)
    lattice = _read_lattice(data, robot.arm.joints)
    shapes, norm = _read_obstacles(data, "urdf", 3, on_stage)
    on_stage(f"building the world: {len(shapes):,} obstacles")
    world = SpatialArmWorld(
        lattice, robot.arm, tool=robot.tool,
        boxes=tuple(s for s in shapes if isinstance(s, ObstacleBox)),
        spheres=tuple(s for s in shapes if isinstance(s, ObstacleSphere)),
        self_collision=robot.self_collision, allowed_pairs=robot.allowed_pairs)
    return lattice, world, robot.spec, norm, robot
