"""Scenario files, the robots: ``[space]``, ``[robot]`` and ``[[obstacles]]`` read into
the lattice X and the world of the robot's kind.

Three kinds (docs/scenarios.md): ``cspace`` (boxes and balls in joint units),
``planar-arm`` (links among circles and polygons) and ``urdf`` (an arm read from a
URDF file among boxes and spheres in 3-D; docs/spatial.md, "Scenario keys" and "The
header").  For a URDF arm the joints of X are the chain's, and ``space.lower`` and
``space.upper`` default to the joints' limits.  :func:`read_world` is the entry.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any, cast

from graspcert.reference.lattice import ADJACENCIES, Lattice, exact
from graspcert.reference.scenario_fields import (
    ARM_KEYS,
    NUMBER_LIMIT,
    STAGE_EVERY,
    TABLE_KEYS,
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
from graspcert.reference.sensor import World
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

if TYPE_CHECKING:  # the urdf kind's modules are imported when a scenario needs them
    from graspcert.reference.scenario_urdf import UrdfRobot
    from graspcert.reference.spatial import SpatialArmWorld
    from graspcert.reference.urdf_arm import ChainJoint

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
    if _robot_kind(data) == "urdf":  # its machinery is imported only for this kind
        from graspcert.reference.scenario_urdf import read_urdf_world
        lattice, world, robot_spec, obstacles, robot = read_urdf_world(
            data, None if folder is None else Path(folder), on_stage)
        return lattice, world, robot_spec, obstacles, robot
    lattice = read_lattice(data)
    world, robot_spec, obstacles = _read_robot(data, lattice, on_stage)
    return lattice, world, robot_spec, obstacles, None


def as_spatial(world: World) -> SpatialArmWorld | None:
    """The world as a URDF arm's, else None; a world of another kind never needs
    :mod:`graspcert.reference.spatial` imported to be told apart (no instance of it can
    exist before that module is)."""
    spatial = sys.modules.get("graspcert.reference.spatial")
    if spatial is not None and isinstance(world, spatial.SpatialArmWorld):
        return cast("SpatialArmWorld", world)
    return None


def _robot_kind(data: dict[str, Any]) -> str:
    rb = data.get("robot")
    if not isinstance(rb, dict):
        table(data, "robot", set())  # the message for a missing or non-table [robot]
        raise AssertionError  # pragma: no cover - table has raised
    return check_choice("robot.kind", require(rb, "kind", "robot"), ROBOT_KINDS)


def read_lattice(data: dict[str, Any], joints: tuple[ChainJoint, ...] | None = None) -> Lattice:
    """The box X and its lattice; for a URDF arm (``joints`` given) one entry per chain
    joint, the bounds defaulting to the joints' limits (docs/spatial.md)."""
    sp = table(data, "space", TABLE_KEYS["space"])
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


def read_obstacles(
    data: dict[str, Any], kind: str, n: int, on_stage: Stage = quiet, folder: Path | None = None
) -> tuple[list[Any], list[dict[str, Any]]]:
    raw = data.get("obstacles", [])
    if not isinstance(raw, list):
        raise ScenarioError("obstacles: expected an array of tables ([[obstacles]])")
    shapes: list[Any] = []
    norm: list[dict[str, Any]] = []
    allowed = {"cspace": {"box", "ball"}, "planar-arm": {"circle", "polygon"},
               "urdf": {"box", "sphere", "mesh", "cylinder"}}[kind]
    if kind == "urdf":  # the 3-D bodies: imported only for this kind
        from graspcert.reference import spatial_bodies as spatial
        from graspcert.reference.scenario_meshes import read_mesh_obstacle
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
        if shape == "cylinder":
            no_unknown(body, {"radius", "length", "pose"}, k)
            r = positive(f"{k}.radius", require(body, "radius", k))
            length = number(f"{k}.length", require(body, "length", k))
            if length < 0:
                raise ScenarioError(f"{k}.length: must be ≥ 0, got {length!r}")
            pos, q = read_pose(require(body, "pose", k), f"{k}.pose")
            shapes.append(spatial.ObstacleCylinder(r, length, pos, q))
            norm.append({"cylinder": {"radius": r, "length": length, "pose": {
                "position": list(pos), "quaternion": dict(zip("wxyz", q, strict=True))}}})
        elif shape == "mesh":
            mesh, entry = read_mesh_obstacle(body, k, folder, read_pose)
            shapes.append(mesh)
            norm.append(entry)
        elif shape == "box" and kind == "urdf" and ("size" in body or "pose" in body):
            shapes.append(_posed_box(body, k, spatial.ObstaclePosedBox))
            box = shapes[-1]
            norm.append({"box": {"size": list(box.size), "pose": {
                "position": list(box.position),
                "quaternion": dict(zip("wxyz", box.quaternion, strict=True))}}})
        elif shape == "box":
            no_unknown(body, {"lower", "upper"}, k)
            lo = numbers(f"{k}.lower", require(body, "lower", k), n)
            hi = numbers(f"{k}.upper", require(body, "upper", k), n)
            for i in range(n):
                if lo[i] > hi[i]:
                    raise ScenarioError(f"{k}.lower[{i}]: must not exceed upper[{i}]")
            shapes.append(spatial.ObstacleBox((lo[0], lo[1], lo[2]), (hi[0], hi[1], hi[2]))
                          if kind == "urdf" else Box(lo, hi))
            norm.append({"box": {"lower": list(lo), "upper": list(hi)}})
        else:
            no_unknown(body, {"center", "radius"}, k)
            dim = {"ball": n, "circle": 2, "sphere": 3}[shape]
            c = numbers(f"{k}.center", require(body, "center", k), dim)
            r = positive(f"{k}.radius", require(body, "radius", k))
            if shape == "sphere":
                shapes.append(spatial.ObstacleSphere((c[0], c[1], c[2]), r))
            else:
                shapes.append(Ball(c, r) if shape == "ball" else Circle((c[0], c[1]), r))
            norm.append({shape: {"center": list(c), "radius": r}})
    return shapes, norm


def _posed_box(body: dict[str, Any], k: str, make: Any) -> Any:
    """``box = { size = [sx, sy, sz], pose = { position = [x, y, z], quaternion = { w, x,
    y, z } } }``: a box of those full side lengths, centred at the position and turned
    by the quaternion (any norm but 0; docs/spatial.md, "Obstacles at any pose")."""
    no_unknown(body, {"size", "pose"}, k)
    size = numbers(f"{k}.size", require(body, "size", k), 3)
    for i, s in enumerate(size):
        if s < 0:
            raise ScenarioError(f"{k}.size[{i}]: a side length must be ≥ 0, got {s:g}")
    pos, q = read_pose(require(body, "pose", k), f"{k}.pose")
    return make((size[0], size[1], size[2]), pos, q)


def read_pose(pose: object, k: str) -> tuple[tuple[float, float, float],
                                               tuple[float, float, float, float]]:
    """``{ position = [x, y, z], quaternion = { w, x, y, z } }``: the position, and the
    quaternion (any norm but 0), named so that the order of its parts is never in doubt."""
    if not isinstance(pose, dict):
        raise ScenarioError(f"{k}: expected a table {{ position = […], quaternion = {{…}} }}")
    no_unknown(pose, {"position", "quaternion"}, k)
    pos = numbers(f"{k}.position", require(pose, "position", k), 3)
    raw = require(pose, "quaternion", k)
    qk = f"{k}.quaternion"
    if not isinstance(raw, dict):
        raise ScenarioError(f"{qk}: expected a table {{ w = …, x = …, y = …, z = … }} "
                            "(named, so the order of its parts is never in doubt)")
    no_unknown(raw, {"w", "x", "y", "z"}, qk)
    q = tuple(number(f"{qk}.{c}", require(raw, c, qk)) for c in "wxyz")
    if all(exact(v) == 0 for v in q):
        raise ScenarioError(f"{qk}: a quaternion of norm 0 is no rotation")
    return (pos[0], pos[1], pos[2]), (q[0], q[1], q[2], q[3])


def _read_robot(
    data: dict[str, Any], lattice: Lattice, on_stage: Stage = quiet
) -> tuple[World, dict[str, Any], list[dict[str, Any]]]:
    rb = table(data, "robot", ARM_KEYS)
    kind = check_choice("robot.kind", require(rb, "kind", "robot"), ROBOT_KINDS)
    shapes, norm = read_obstacles(data, kind, lattice.dim, on_stage)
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


