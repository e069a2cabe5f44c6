"""Writing a scenario: templates that run as they are, and a check of what a run would use.

``graspcert new FILE --robot KIND`` writes :data:`TEMPLATES` [KIND]; ``graspcert check
FILE`` (and ``graspcert run --dry-run``) prints :func:`check` 's lines.  docs/scenarios.md
is the reference for every key; the templates say in comments what each one does.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

from graspcert.reference.scenario import Scenario, StartForbidden
from graspcert.reference.scenario_robots import as_spatial

TEMPLATES: dict[str, str] = {
    "cspace": '''\
# A scenario in configuration space: the obstacles are boxes and balls of joint
# values (docs/scenarios.md has every key).  Run it:  graspcert run {file}
name = "{name}"
description = """A 2-joint configuration space with one unseen box between the start
and the target."""

[space]                       # the box X of joint limits, sampled as a lattice
lower = [0.0, 0.0]            # a1: the lowest value of each joint
upper = [10.0, 10.0]          # a2: the highest
points = [21, 21]             # lattice points per joint (here 0.5 apart)
adjacency = "axis"            # "axis": one joint moves one step; "full": any joints

[robot]
kind = "cspace"               # forbidden = inside an obstacle below

[[obstacles]]                 # a closed box of joint values
box = {{ lower = [4.0, 2.0], upper = [6.0, 9.0] }}

[[obstacles]]                 # a closed ball of joint values
ball = {{ center = [8.0, 2.0], radius = 1.0 }}

[sensor]
radius = 1.0                  # the sensor ball, in joint units (at least one step)

[start]
q = [1.0, 5.0]                # joint values, each a lattice value (lower + k * step)

[targets]                     # B_T: the configurations that grasp the object
configurations = [[9.0, 5.0], [9.0, 6.0]]
''',
    "planar-arm": '''\
# A planar arm: links turning about their joints in the plane, obstacles in the
# workspace (docs/scenarios.md has every key).  Run it:  graspcert run {file}
name = "{name}"
description = """A 2-link arm reaches for an object behind an unseen circle."""

[space]                       # joint limits in radians, sampled as a lattice
lower = [-3.0, -3.0]
upper = [3.0, 3.0]
points = [61, 61]             # 0.1 rad apart
adjacency = "axis"

[robot]
kind = "planar-arm"
links = [1.0, 0.8]            # link lengths
base = [0.0, 0.0]             # where the first joint stands
self_collision = true         # links that cross each other are forbidden too

[[obstacles]]                 # a circle of the workspace
circle = {{ center = [0.0, 1.5], radius = 0.3 }}

[[obstacles]]                 # a polygon: its corners in order
polygon = [[1.2, -0.6], [1.6, -0.6], [1.6, -0.2]]

[sensor]
radius = 0.25                 # in radians, at least one lattice step

[start]
q = [0.0, 0.0]

[targets]                     # B_T: every lattice configuration whose tip is within
object = [-1.2, 0.6]          # tolerance of the object
tolerance = 0.06
''',
    "urdf": '''\
# A spatial arm from URDF (the built-in UR5; "panda" is the other, or a file path):
# obstacles are boxes (axis-aligned or at a pose), spheres, solid cylinders and closed
# meshes, in metres in the arm's base frame (docs/scenarios.md and docs/spatial.md).
# Run it:  graspcert run {file}
name = "{name}"
description = """A UR5 turns its base to reach over a low wall for an object."""

[space]                       # one row per joint of the arm, radians
lower = [0.0, -1.5, 0.3, -2.4, -1.8, -0.3]
upper = [3.6, -0.3, 1.5, -1.2, -1.2, 0.3]
points = [13, 5, 5, 3, 2, 2]  # keep lattices of object targets small: B_T is searched

[robot]
kind = "urdf"
urdf = "ur5"

[[obstacles]]                 # a box: its lowest and highest corners
box = {{ lower = [0.30, -0.60, -0.10], upper = [0.34, 0.60, 0.15] }}
# more obstacles, each in a [[obstacles]] table of its own, for example:
# [[obstacles]]               # a box at a pose (a quaternion w, x, y, z turns it)
# box = {{ size = [0.04, 1.2, 0.25], pose = {{ position = [0.32, 0.0, 0.025], \
quaternion = {{ w = 1, x = 0, y = 0, z = 0 }} }} }}
# [[obstacles]]               # a solid cylinder, along its own z axis
# cylinder = {{ radius = 0.03, length = 0.3, pose = {{ position = [0.5, 0.3, 0.15], \
quaternion = {{ w = 1, x = 0, y = 0, z = 0 }} }} }}
# [[obstacles]]               # the solid of a closed mesh file (or hull = true)
# mesh = {{ file = "rock.stl", pose = {{ position = [0.5, -0.3, 0.1], \
quaternion = {{ w = 1, x = 0, y = 0, z = 0 }} }} }}

[sensor]
radius = 0.6

[start]
q = [0.0, -0.9, 0.9, -1.8, -1.8, -0.3]

[targets]                     # grasps: the tool point within tolerance of the object
object = [0.6, 0.0, 0.3]
tolerance = 0.08
''',
}

HUGE_OBJECT_LATTICE = 10**7  # a planar arm's object target scans the lattice for grasps


def template(kind: str, name: str, file: str) -> str:
    """The template for a robot kind, with the scenario's name and file filled in."""
    return TEMPLATES[kind].format(name=name, file=file)


@dataclass
class Check:
    """What a run of a scenario would use, and what looks wrong."""

    facts: list[tuple[str, str]] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)

    def as_dict(self) -> dict[str, Any]:
        return {"facts": dict(self.facts), "warnings": list(self.warnings)}


def check(sc: Scenario) -> Check:
    """The lattice, the stencil, B_T, the start; warnings for a target on the boundary
    of X (the arm may not get round an obstacle there) and for a planar arm's object
    target on a huge lattice (finding B_T scans every point of it; a urdf arm's B_T
    comes from a pruned walk of the joint prefixes instead, docs/scenarios.md)."""
    lat = sc.lattice
    out = Check()
    steps = ", ".join(f"{(hi - lo) / (n - 1):g}" for lo, hi, n in
                      zip(lat.lower, lat.upper, lat.points, strict=True))
    out.facts += [
        ("scenario", sc.name),
        ("robot", str(sc.spec["robot"]["kind"])),
        ("joints", str(lat.dim)),
        ("lattice", f"{' × '.join(map(str, lat.points))} = {math.prod(lat.points):,} points "
                    f"(steps {steps}; {lat.adjacency} moves, {len(lat.moves)} neighbours)"),
        ("sensor", f"radius {sc.radius:g}: {len(sc.stencil):,} lattice points in the ball"),
        ("start", f"lattice point {list(sc.q0)}, allowed"
                  + (f" (state {sc.start_state!r} of the SRDF)" if sc.start_state else "")),
        ("B_T", f"{len(sc.targets):,} target{'' if len(sc.targets) == 1 else 's'}"),
        ("options", ", ".join(f"{k} = {v}" for k, v in sc.options.as_dict().items())),
    ]
    if sc.robot is not None and sc.robot.arm.mesh_files:
        arm = sc.robot.arm
        meshes = [p for p in arm.primitives if p.mesh is not None]
        tris = sum(len(p.mesh.triangles) for p in meshes if p.mesh is not None)
        size = sum(len(b) for b in arm.mesh_files.values())
        out.facts.insert(3, ("meshes", (
            f"{len(meshes)} collision meshes on {len({p.link for p in meshes})} links, "
            f"{tris:,} triangles, all closed; {len(arm.mesh_files)} files "
            f"({size:,} bytes) carried by the trace's header")))
    srdf = sc.robot.srdf if sc.robot is not None else None
    if srdf is not None and sc.robot is not None:
        out.facts.insert(3, ("srdf", (
            f"{srdf.path}: {len(srdf.pairs) + srdf.dropped} disabled pairs; "
            f"{len(srdf.pairs)} kept ({sc.robot.srdf_new} added to the allowed pairs), "
            f"{srdf.dropped} dropped (a link outside the arm's body); "
            f"{len(srdf.states)} states ({', '.join(sorted(srdf.states)) or 'none'})")))
        if srdf.robot != sc.robot.arm.robot:
            out.warnings.append(f"the SRDF {srdf.path} is for robot {srdf.robot!r}, the URDF "
                                f"is {sc.robot.arm.robot!r}: is it the right file?")
    if not sc.targets:
        out.warnings.append("B_T is empty: the run will claim cannot-grasp at once")
    edge = [t for t in sc.targets
            if any(v in (0, n - 1) for v, n in zip(t, lat.points, strict=True))]
    if edge:
        out.warnings.append(f"{len(edge)} target{'s lie' if len(edge) > 1 else ' lies'} on "
                            f"the boundary of X (first: {list(edge[0])}): widen the joint "
                            "limits if the arm must get round an obstacle there")
    if sc.q0 in sc.targets:
        out.warnings.append("the start is itself a target: the run grasps at once")
    out.warnings += unit_warnings(sc)
    if ("object" in sc.spec["targets"] and sc.spec["robot"]["kind"] == "planar-arm"
            and math.prod(lat.points) > HUGE_OBJECT_LATTICE):
        out.warnings.append(f"an object target on a lattice of {math.prod(lat.points):,} "
                            "points: finding B_T scans every point of it, which can take a "
                            "while; list configurations or use fewer points")
    return out


def unit_warnings(sc: Scenario) -> list[str]:
    """Warnings where a unit is probably wrong (none is a refusal): planar-arm joint
    limits beyond ±2π (degrees for radians?); a sensor ball of more offsets than X has
    points; an obstacle the planar arm can never reach, or a box that misses X."""
    lat, spec, out = sc.lattice, sc.spec, []
    kind = spec["robot"]["kind"]
    if kind == "planar-arm":
        wide = [(i, lo, hi) for i, (lo, hi) in enumerate(zip(lat.lower, lat.upper, strict=True))
                if lo < -2 * math.pi - 1e-9 or hi > 2 * math.pi + 1e-9]
        if wide:
            i, lo, hi = wide[0]
            out.append(f"joint {i} spans [{lo:g}, {hi:g}], beyond ±2π: planar-arm joint "
                       "limits are radians (were these degrees?)")
    if len(sc.stencil) > math.prod(lat.points):
        out.append(f"the sensor ball holds {len(sc.stencil):,} offsets, more than the "
                   f"{math.prod(lat.points):,} points of X: every reading covers all of X "
                   "(is sensor.radius in joint units?)")
    far = _out_of_reach(sc)
    if far is not None:
        out.append(far)
    return out


def _out_of_reach(sc: Scenario) -> str | None:
    """The first obstacle no configuration can meet, in words, or None."""
    spec, lat = sc.spec, sc.lattice
    obstacles = spec.get("obstacles", [])
    if spec["robot"]["kind"] == "cspace":
        for i, ob in enumerate(obstacles):
            box = ob.get("box")
            if box is not None and any(top < lo or bottom > hi for bottom, top, lo, hi in zip(
                    box["lower"], box["upper"], lat.lower, lat.upper, strict=True)):
                return (f"obstacle {i} (a box) lies outside X: no configuration meets it "
                        "(are its numbers in joint units?)")
        return None
    if spec["robot"]["kind"] == "urdf":
        return _urdf_out_of_reach(sc)
    if spec["robot"]["kind"] != "planar-arm":
        return None
    reach = sum(spec["robot"]["links"])
    bx, by = spec["robot"].get("base", [0.0, 0.0])
    for i, ob in enumerate(obstacles):
        if "circle" in ob:
            (cx, cy), r = ob["circle"]["center"], ob["circle"]["radius"]
            gap = math.hypot(cx - bx, cy - by) - r
        else:
            pts = [(x - bx, y - by) for x, y in ob["polygon"]]
            gap = min(_to_segment(a, b) for a, b in zip(pts, pts[1:] + pts[:1], strict=True))
        if gap > reach * (1 + 1e-9):
            return (f"obstacle {i} lies {gap:g} from the base, beyond the arm's reach of "
                    f"{reach:g}: no configuration meets it (a unit mix-up, such as "
                    "millimetres in a metres world?)")
    return None


def _urdf_out_of_reach(sc: Scenario) -> str | None:
    """A urdf arm's first obstacle beyond the reach of its bodies (floats, advice)."""
    from graspcert.reference.spatial_bodies import ObstacleBox  # the urdf kind's, loaded
    from graspcert.reference.spatial_bounds import arm_reach

    world = as_spatial(sc.world)
    if world is None:
        return None
    reach = arm_reach(world.lattice, world.arm, world.tool)
    obstacles: list[tuple[str, float]] = []
    for box in world.boxes:
        if isinstance(box, ObstacleBox):
            gap = math.hypot(*(max(lo, -hi, 0.0)  # the box's nearest point to the base
                               for lo, hi in zip(box.lower, box.upper, strict=True)))
        else:  # a posed box: its centre's distance, less half its diagonal
            gap = math.hypot(*box.position) - math.hypot(*box.size) / 2
        obstacles.append(("a box", gap))
    for ball in world.spheres:
        obstacles.append(("a sphere", math.hypot(*ball.center) - ball.radius))
    for mesh in world.meshes:  # its position's distance, less its farthest vertex's
        far = max(math.hypot(*(float(c) for c in v)) for v in mesh.mesh.vertices)
        obstacles.append(("a mesh", math.hypot(*mesh.position) - far))
    for cyl in world.cylinders:
        obstacles.append(("a cylinder", math.hypot(*cyl.position)
                          - math.hypot(cyl.radius, cyl.length / 2)))
    for i, (what, gap) in zip(world.obstacle_numbers, obstacles, strict=True):
        if gap > reach:
            return (f"obstacle {i} ({what}) lies {gap:g} m from the base, beyond the "
                    f"{reach:.3g} m the arm's bodies can reach: no configuration meets it "
                    "(a unit mix-up, such as millimetres in a metres world?)")
    return None


def _to_segment(a: tuple[float, float], b: tuple[float, float]) -> float:
    """The distance from the origin to the segment ab, in floats: for a warning only.
    (A polygon holding the base, its edges all out of reach, would hold every
    configuration, and the start would have been refused.)"""
    (ax, ay), (bx, by) = a, b
    dx, dy = bx - ax, by - ay
    t = 0.0 if dx == dy == 0 else max(0.0, min(1.0, -(ax * dx + ay * dy) / (dx * dx + dy * dy)))
    return math.hypot(ax + t * dx, ay + t * dy)


def toml_pairs(pairs: list[list[str]]) -> str:
    """``allowed_pairs = [...]`` as a line of TOML for ``[robot]``."""
    inner = ", ".join("[" + ", ".join(f'"{n}"' for n in p) + "]" for p in pairs)
    return f"allowed_pairs = [{inner}]"


def start_meetings(e: StartForbidden) -> list[str]:
    """What ``check`` prints for a forbidden start of a urdf arm: every pair that meets,
    then an ``allowed_pairs`` line that allows the link pairs among them (those with an
    obstacle need the start or the obstacle moved)."""
    out = [f"{e.head}: {len(e.meetings)} pair{'' if len(e.meetings) == 1 else 's'} meet"]
    out += [f"  - {m.phrase}" for m in e.meetings]
    links = [m for m in e.meetings if m.links is not None]
    if links:
        out.append(f"  link pairs among them: {len(links)}; to allow them (links that may "
                   "touch), put this in [robot]:")
        out.append(f"    {toml_pairs(e.suggested_pairs())}")
    if len(links) < len(e.meetings):
        out.append(f"  pairs with an obstacle: {len(e.meetings) - len(links)}; move the start "
                   "or the obstacle")
    return out
