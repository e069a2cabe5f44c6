"""The world a header states, typed (invariant 1 for its fields; invariant 11 uses it).

The record layer (:mod:`graspcert.verifier.records`) keeps ``scenario.robot``,
``scenario.obstacles`` and ``scenario.targets`` as written; :func:`type_world` reads them
as the :class:`WorldSpec` of a ``cspace``, ``planar-arm`` or ``urdf`` world
(docs/trace-format.md, docs/model.md, docs/spatial.md), refusing a malformed one with a
FormatError that names the field: a ``urdf`` world's chain comes from the header's own
URDF text (:mod:`graspcert.verifier.world.urdf_reader`), whose SHA-256 it checks, and its
collision meshes from ``scenario.robot.meshes`` (hashes checked too).  Every number
is held to GEOMETRY_LIMIT, the range of a scenario's numbers.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from typing import Any

from graspcert.verifier import fields as F
from graspcert.verifier.fields import FormatError
from graspcert.verifier.lattice import Lattice, exact
from graspcert.verifier.records import Header, type_header
from graspcert.verifier.world.urdf_mesh_read import MeshRefused, MeshShape, entry_bytes, read_mesh
from graspcert.verifier.world.urdf_reader import SpatialArm, UrdfRefused, parse_urdf

GEOMETRY_LIMIT = 1e100  # the largest magnitude of a geometry number (a scenario's range)
MIN_LINK = 1e-100  # planar arm: the shortest link (keeps the float64 pass clear of underflow)
KINDS = ("cspace", "planar-arm", "urdf")  # the robot kinds whose world the verifier judges


@dataclass(frozen=True)
class WorldSpec:
    """The world as the header states it (for ground truth only)."""

    kind: str  # "cspace", "planar-arm" or "urdf"
    boxes: tuple[tuple[tuple[float, ...], tuple[float, ...]], ...] = ()  # cspace, urdf (3-D)
    balls: tuple[tuple[tuple[float, ...], float], ...] = ()  # cspace; urdf: its spheres
    # urdf: boxes at any pose, (size, position, quaternion w x y z)
    posed: tuple[tuple[tuple[float, ...], tuple[float, ...], tuple[float, ...]], ...] = ()
    # urdf: closed meshes at any pose, (shape, position, quaternion w x y z)
    meshes: tuple[tuple[MeshShape, tuple[float, ...], tuple[float, ...]], ...] = ()
    # urdf: solid cylinders at any pose, ((radius, length), position, quaternion w x y z)
    cylinders: tuple[tuple[tuple[float, float], tuple[float, ...], tuple[float, ...]], ...] = ()
    circles: tuple[tuple[tuple[float, float], float], ...] = ()
    polygons: tuple[tuple[tuple[float, float], ...], ...] = ()
    links: tuple[float, ...] = ()
    base: tuple[float, float] = (0.0, 0.0)
    self_collision: bool = False
    grasp_object: tuple[float, ...] | None = None  # (x, y) planar arm, (x, y, z) urdf
    grasp_tolerance: float = 0.0
    arm: SpatialArm | None = None  # urdf: the chain, parsed from urdf_text (world.urdf_reader)
    tool: tuple[float, float, float] = (0.0, 0.0, 0.0)  # urdf: the tool point in the tip frame
    allowed_pairs: frozenset[frozenset[str]] = frozenset()  # urdf: link pairs never tested


def type_world(hdr: Header) -> WorldSpec | None:
    """The header's world, or None when its robot kind is not one the verifier judges;
    FormatError (one line, naming the field) for a malformed world."""
    if hdr.kind not in KINDS:
        return None
    if hdr.kind == "urdf":
        return _urdf(hdr.robot, hdr.obstacles, hdr.targets_spec, hdr.lattice)
    return _planar_or_cspace(hdr.kind, hdr.robot, hdr.obstacles, hdr.targets_spec, hdr.lattice)


def type_header_and_world(rec: Any, *, bools: bool = True
                          ) -> tuple[Header | None, WorldSpec | None, list[str]]:
    """A header record typed, then its world: the typed header (None when X cannot be
    read), the world (None when its kind is not judged or it is malformed) and every
    problem found, one line each, in the order the checks met them (invariant 1).
    ``bools=False``: the header's line holds neither ``true`` nor ``false``."""
    hdr, problems = type_header(rec, bools=bools)
    spec: WorldSpec | None = None
    if hdr is not None:
        try:
            spec = type_world(hdr)
        except FormatError as e:
            problems.append(str(e))
    return hdr, spec, problems


def _xy(v: Any, key: str) -> tuple[float, float]:
    a, b = F.nums(v, key, 2)
    return (a, b)


def _planar_or_cspace(kind: str, robot: dict[str, Any], obstacles: Any, tspec: dict[str, Any],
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
        b = F.obj(body, key)
        if shape == "box":
            lo = F.nums(F.need(b, "lower", key), f"{key}.lower", n)
            hi = F.nums(F.need(b, "upper", key), f"{key}.upper", n)
            boxes.append((lo, hi))
            continue
        dim = n if shape == "ball" else 2
        c = F.nums(F.need(b, "center", key), f"{key}.center", dim)
        r = F.num(F.need(b, "radius", key), f"{key}.radius")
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
    links = F.nums(F.need(robot, "links", "scenario.robot"), "scenario.robot.links", n)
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
    base = _xy(F.need(robot, "base", "scenario.robot"), "scenario.robot.base")
    selfc = F.need(robot, "self_collision", "scenario.robot")
    if type(selfc) is not bool:
        raise FormatError("scenario.robot.self_collision: expected true or false")
    obj: tuple[float, float] | None = None
    tol = 0.0
    if "object" in tspec:
        obj = _xy(tspec["object"], "scenario.targets.object")
        tol = F.num(F.need(tspec, "tolerance", "scenario.targets"), "scenario.targets.tolerance")
        if not tol > 0:
            raise FormatError(f"scenario.targets.tolerance: must be positive, got {tol:g}")
    spec = WorldSpec(kind, circles=tuple(circles), polygons=tuple(polygons), links=links,
                     base=base, self_collision=selfc, grasp_object=obj, grasp_tolerance=tol)
    _geometry_in_range(spec, lattice)
    return spec


URDF_ROBOT_KEYS = {"kind", "urdf", "urdf_text", "urdf_sha256", "base", "tip", "joints", "tool",
                   "self_collision", "allowed_pairs", "fixed_joints", "srdf", "srdf_sha256",
                   "meshes"}


def _meshes(robot: dict[str, Any], where: str) -> dict[str, bytes]:
    """The header's collision meshes, decoded and checked against their hashes
    (:func:`graspcert.verifier.world.urdf_mesh_read.entry_bytes`): URI -> file bytes."""
    if "meshes" not in robot:
        return {}
    raw = F.obj(robot["meshes"], f"{where}.meshes")
    if not raw:
        raise FormatError(f"{where}.meshes: expected absent when no body link has a mesh")
    out: dict[str, bytes] = {}
    for uri, entry in raw.items():
        try:
            out[uri] = entry_bytes(entry)
        except MeshRefused as e:
            raise FormatError(f"{where}.meshes.{uri}: {e}") from None
    return out


def _urdf(robot: dict[str, Any], obstacles: Any, tspec: dict[str, Any],
                     lattice: Lattice) -> WorldSpec:
    """A ``urdf`` world (docs/spatial.md): the chain from the header's own URDF text.

    The text must hash to ``urdf_sha256``; the verifier parses it itself
    (:mod:`graspcert.verifier.world.urdf_reader`), and the chain it finds must have the header's
    joints, in order, one per axis of X, with X inside every joint's limits.
    """
    where = "scenario.robot"
    extra = sorted(set(robot) - URDF_ROBOT_KEYS)
    if extra:
        raise FormatError(f"{where}.{extra[0]}: unknown field")
    F.string(F.need(robot, "urdf", where), f"{where}.urdf")
    # srdf, srdf_sha256: informational (the SRDF's pairs are in allowed_pairs)
    if ("srdf" in robot) != ("srdf_sha256" in robot):
        raise FormatError(f"{where}.srdf: srdf and srdf_sha256 come together")
    for key in ("srdf", "srdf_sha256"):
        if key in robot:
            F.string(robot[key], f"{where}.{key}")
    text = F.string(F.need(robot, "urdf_text", where), f"{where}.urdf_text")
    digest = F.string(F.need(robot, "urdf_sha256", where), f"{where}.urdf_sha256")
    if hashlib.sha256(text.encode("utf-8")).hexdigest() != digest:
        raise FormatError(f"{where}.urdf_sha256: not the SHA-256 of urdf_text (the URDF was "
                          "changed, or the hash was)")
    base = F.string(F.need(robot, "base", where), f"{where}.base")
    tip = F.string(F.need(robot, "tip", where), f"{where}.tip")
    held_raw = F.obj(F.need(robot, "fixed_joints", where), f"{where}.fixed_joints")
    held = {name: F.num(v, f"{where}.fixed_joints.{name}") for name, v in held_raw.items()}
    meshes = _meshes(robot, where)
    try:
        arm = parse_urdf(text, base, tip, held, meshes)
    except UrdfRefused as e:
        raise FormatError(f"{where}.urdf_text: {e}") from None
    used = {b.mesh.uri for b in arm.bodies if b.mesh is not None}
    extra = sorted(set(meshes) - used)
    if extra:
        raise FormatError(f"{where}.meshes.{extra[0]}: no collision mesh of the arm's body "
                          "has this URI")
    names = F.need(robot, "joints", where)
    if type(names) is not list or any(type(x) is not str for x in names):
        raise FormatError(f"{where}.joints: expected a list of joint names")
    chain = [j.name for j in arm.joints]
    if names != chain:
        raise FormatError(f"{where}.joints: {F.short(names)} is not the chain the URDF gives "
                          f"from {base!r} to {tip!r}: {F.short(chain)}")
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
    tx, ty, tz = F.nums(F.need(robot, "tool", where), f"{where}.tool", 3)
    selfc = F.need(robot, "self_collision", where)
    if type(selfc) is not bool:
        raise FormatError(f"{where}.self_collision: expected true or false")
    pairs_raw = F.need(robot, "allowed_pairs", where)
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
    posed: list[tuple[tuple[float, ...], tuple[float, ...], tuple[float, ...]]] = []
    placed: list[tuple[MeshShape, tuple[float, ...], tuple[float, ...]]] = []
    cylinders: list[tuple[tuple[float, float], tuple[float, ...], tuple[float, ...]]] = []
    for j, ob in enumerate(obstacles):
        key = f"scenario.obstacles[{j}]"
        if type(ob) is not dict or len(ob) != 1:
            raise FormatError(f"{key}: expected one of box, sphere, mesh, cylinder")
        ((shape, body),) = ob.items()
        if shape not in ("box", "sphere", "mesh", "cylinder"):
            raise FormatError(f"{key}.{shape}: not an obstacle of a urdf robot")
        key = f"{key}.{shape}"
        b = F.obj(body, key)
        if shape == "mesh":
            placed.append(_mesh(b, key))
            continue
        if shape == "cylinder":
            cylinders.append(_cylinder(b, key))
            continue
        if shape == "box" and ("size" in b or "pose" in b):
            posed.append(_posed_box(b, key))
            continue
        extra = sorted(set(b) - ({"lower", "upper"} if shape == "box" else {"center", "radius"}))
        if extra:
            raise FormatError(f"{key}.{extra[0]}: unknown field")
        if shape == "box":
            lo3 = F.nums(F.need(b, "lower", key), f"{key}.lower", 3)
            hi3 = F.nums(F.need(b, "upper", key), f"{key}.upper", 3)
            if any(x > y for x, y in zip(lo3, hi3, strict=True)):
                raise FormatError(f"{key}: lower exceeds upper")
            boxes.append((lo3, hi3))
        else:
            c3 = F.nums(F.need(b, "center", key), f"{key}.center", 3)
            r = F.num(F.need(b, "radius", key), f"{key}.radius")
            if r <= 0:
                raise FormatError(f"{key}.radius: must be > 0")
            spheres.append((c3, r))
    obj: tuple[float, ...] | None = None
    tol = 0.0
    if "object" in tspec:
        obj = F.nums(tspec["object"], "scenario.targets.object", 3)
        tol = F.num(F.need(tspec, "tolerance", "scenario.targets"), "scenario.targets.tolerance")
        if not tol > 0:
            raise FormatError(f"scenario.targets.tolerance: must be positive, got {tol:g}")
    spec = WorldSpec("urdf", boxes=tuple(boxes), balls=tuple(spheres), posed=tuple(posed),
                     meshes=tuple(placed), cylinders=tuple(cylinders),
                     self_collision=selfc,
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
    for j, (size, pos, quat) in enumerate(spec.posed):
        named += [(f"posed box {j}", c) for c in (*size, *pos, *quat)]
    for j, (_, pos, quat) in enumerate(spec.meshes):
        named += [(f"mesh {j}", c) for c in (*pos, *quat)]
    for j, ((radius, length), pos, quat) in enumerate(spec.cylinders):
        named += [(f"cylinder {j}", c) for c in (radius, length, *pos, *quat)]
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




def _posed_box(b: dict[str, Any], key: str
               ) -> tuple[tuple[float, ...], tuple[float, ...], tuple[float, ...]]:
    """A box at any pose: ``{size, pose: {position, quaternion: {w, x, y, z}}}``, its
    sizes not negative and its quaternion not 0 (docs/spatial.md)."""
    extra = sorted(set(b) - {"size", "pose"})
    if extra:
        raise FormatError(f"{key}.{extra[0]}: unknown field")
    size = F.nums(F.need(b, "size", key), f"{key}.size", 3)
    if any(not s >= 0 for s in size):
        raise FormatError(f"{key}.size: a side length is negative")
    pos, q = _pose(F.need(b, "pose", key), f"{key}.pose")
    return size, pos, q


def _pose(raw: Any, key: str) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """``{position, quaternion: {w, x, y, z}}``, the quaternion not 0."""
    pose = F.obj(raw, key)
    extra = sorted(set(pose) - {"position", "quaternion"})
    if extra:
        raise FormatError(f"{key}.{extra[0]}: unknown field")
    pos = F.nums(F.need(pose, "position", key), f"{key}.position", 3)
    quat = F.obj(F.need(pose, "quaternion", key), f"{key}.quaternion")
    extra = sorted(set(quat) - set("wxyz"))
    if extra:
        raise FormatError(f"{key}.quaternion.{extra[0]}: unknown field")
    q = tuple(F.num(F.need(quat, c, f"{key}.quaternion"), f"{key}.quaternion.{c}")
              for c in "wxyz")
    if all(v == 0 for v in q):
        raise FormatError(f"{key}.quaternion: norm 0, no rotation")
    return pos, q


def _cylinder(b: dict[str, Any], key: str
              ) -> tuple[tuple[float, float], tuple[float, ...], tuple[float, ...]]:
    """A solid cylinder at a pose: ``{radius, length, pose}``, the radius > 0, the
    length (full, along its z axis) >= 0."""
    extra = sorted(set(b) - {"radius", "length", "pose"})
    if extra:
        raise FormatError(f"{key}.{extra[0]}: unknown field")
    radius = F.num(F.need(b, "radius", key), f"{key}.radius")
    length = F.num(F.need(b, "length", key), f"{key}.length")
    if not radius > 0:
        raise FormatError(f"{key}.radius: must be > 0")
    if not length >= 0:
        raise FormatError(f"{key}.length: must be >= 0")
    pos, q = _pose(F.need(b, "pose", key), f"{key}.pose")
    return (radius, length), pos, q


def _mesh(b: dict[str, Any], key: str
          ) -> tuple[MeshShape, tuple[float, ...], tuple[float, ...]]:
    """A closed mesh at a pose: ``{file, scale, pose, sha256, zlib}`` (and ``hull``: the
    convex hull of its vertices), the bytes checked against their hash and read by the
    verifier's own reader (a scale of 0 refused)."""
    extra = sorted(set(b) - {"file", "scale", "pose", "hull", "sha256", "zlib"})
    if extra:
        raise FormatError(f"{key}.{extra[0]}: unknown field")
    uri = F.string(F.need(b, "file", key), f"{key}.file")
    sx, sy, sz = (exact(v) for v in F.nums(F.need(b, "scale", key), f"{key}.scale", 3))
    if 0 in (sx, sy, sz):
        raise FormatError(f"{key}.scale: a scale of 0 leaves no solid")
    pos, q = _pose(F.need(b, "pose", key), f"{key}.pose")
    hull = b.get("hull", False)
    if type(hull) is not bool:
        raise FormatError(f"{key}.hull: expected true or false")
    try:
        data = entry_bytes({k: F.need(b, k, key) for k in ("sha256", "zlib")})
        shape = read_mesh(data, uri, (sx, sy, sz), hull)
    except MeshRefused as e:
        raise FormatError(f"{key}: {e}") from None
    return shape, pos, q
