"""Scenario files: TOML in, a validated :class:`Scenario` out.

Every problem with a file is a :class:`ScenarioError` whose message names the key
and says what is wrong, so that the command line can print one line and exit 2.
The keys and their meaning are documented in ``docs/scenarios.md``.

This module is the face: :func:`load`, :func:`parse`, the :class:`Scenario` and its
:class:`Options`, and the sensor, start and options sections.  The rest is read in
three modules beside it: ``scenario_fields`` (the typed readers and the number
rule), ``scenario_robots`` (``[space]``, ``[robot]``, ``[[obstacles]]``: the lattice
and the world of each robot kind) and ``scenario_targets`` (the snap to the lattice
and B_T).  Their public names are re-exported here.
"""

from __future__ import annotations

import dataclasses
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from graspcert.reference.lattice import Lattice, Point
from graspcert.reference.options import MEMORY_MODES, TARGET_ORDERS
from graspcert.reference.planner import PLANNERS
from graspcert.reference.scenario_fields import (
    NUMBER_LIMIT,
    SCENARIO_KEYS,
    STAGE_EVERY,
    TABLE_KEYS,
    ScenarioError,
    Stage,
    check_choice,
    no_unknown,
    numbers,
    positive,
    quiet,
    require,
    table,
)
from graspcert.reference.scenario_robots import (
    MAX_FLAT,
    MIN_LINK,
    ROBOT_KINDS,
    as_spatial,
    read_world,
)
from graspcert.reference.scenario_targets import (
    MAX_ENUMERATED,
    SNAP_TOLERANCE,
    read_targets,
    snap,
    subsample,
)
from graspcert.reference.sensor import StencilError, World, ball_stencil, check_radius_covers_moves
from graspcert.reference.world import Ball, Box, Circle, CSpaceWorld, PlanarArmWorld, Polygon
from graspcert.traces.files import FileProblem, file_text

if TYPE_CHECKING:  # a URDF arm's modules are imported only for a urdf scenario
    from graspcert.reference.scenario_urdf import UrdfRobot
    from graspcert.reference.spatial import Meeting

__all__ = [
    "DEFAULT_PLANNER",
    "MAX_ENUMERATED",
    "MAX_FLAT",
    "MEMORY_MODES",
    "MIN_LINK",
    "NUMBER_LIMIT",
    "ROBOT_KINDS",
    "SNAP_TOLERANCE",
    "STAGE_EVERY",
    "TARGET_ORDERS",
    "Options",
    "Scenario",
    "ScenarioError",
    "Stage",
    "StartForbidden",
    "load",
    "parse",
    "snap",
    "subsample",
]

DEFAULT_PLANNER = "adaptive"  # PI's search (reference/planner.py, docs/model.md "PI")


NAMED_MEETINGS = 3  # pairs a refused start names in its one line


class StartForbidden(ScenarioError):
    """A urdf scenario's start is forbidden: the one line names the first pairs that
    meet and how many there are; ``meetings`` holds every one (``graspcert check`` lists
    them), ``allowed`` the scenario's own ``allowed_pairs``."""

    def __init__(self, head: str, meetings: list[Meeting],
                 allowed: list[list[str]] | None = None) -> None:
        self.head, self.meetings, self.allowed = head, list(meetings), list(allowed or [])
        phrases = [m.phrase for m in self.meetings]
        line = head + (f": {phrases[0]}" if phrases else "")
        if len(phrases) > 1:
            more = len(phrases) - NAMED_MEETINGS
            line += ("; also " + "; ".join(phrases[1:NAMED_MEETINGS])
                     + (f" and {more} more" if more > 0 else "")
                     + f" ({len(phrases)} pairs in all; graspcert check lists every one)")
        super().__init__(line)

    def where(self, prefix: str) -> StartForbidden:
        """The same refusal with its line prefixed (the file's name)."""
        return StartForbidden(f"{prefix}: {self.head}", self.meetings, self.allowed)

    def suggested_pairs(self) -> list[list[str]]:
        """The scenario's ``allowed_pairs`` with every link pair that meets added."""
        out = [list(p) for p in self.allowed]
        have = {frozenset(p) for p in out}
        for m in self.meetings:
            if m.links is not None and frozenset(m.links) not in have:
                have.add(frozenset(m.links))
                out.append(list(m.links))
        return out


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
    robot: UrdfRobot | None = None  # a urdf robot as read (its SRDF, for check)
    start_state: str | None = None  # the SRDF <group_state> the start came from

    def with_options(self, **changes: str) -> Scenario:
        """The same scenario with run options overridden (e.g. from the command line)."""
        opts = Options(**{**self.options.as_dict(), **changes})
        check_choice("options.memory", opts.memory, MEMORY_MODES)
        check_choice("options.target_order", opts.target_order, TARGET_ORDERS)
        check_choice("options.planner", opts.planner, PLANNERS)
        spec = {**self.spec, "options": opts.as_dict()}
        return dataclasses.replace(self, spec=spec, options=opts)


def parse(data: dict[str, Any], *, folder: str | Path | None = None,
          on_stage: Stage = quiet) -> Scenario:
    """Validate a scenario mapping (the content of a TOML file).

    ``folder`` is where a URDF file named by a relative path is looked for (the
    scenario file's folder; the current folder when None).  ``on_stage`` is told, in
    words, what the load is doing (for a progress line: many obstacles take seconds).
    """
    no_unknown(data, SCENARIO_KEYS, "")
    name = data.get("name")
    if not isinstance(name, str):
        raise ScenarioError("name: missing or not a string")
    if not name.strip():
        raise ScenarioError("name: is empty (give the scenario a name)")
    desc = data.get("description", "")
    if not isinstance(desc, str):
        raise ScenarioError("description: expected a string")
    lattice, world, robot_spec, obstacles, robot = read_world(data, folder, on_stage)
    se = table(data, "sensor", TABLE_KEYS["sensor"])
    radius = positive("sensor.radius", require(se, "radius", "sensor"))
    try:
        check_radius_covers_moves(lattice, radius)
        stencil = ball_stencil(lattice, radius)
    except StencilError as e:
        raise ScenarioError(f"sensor.radius: {e}") from None
    q_vals, q0, state = _read_start(data, lattice, robot)
    on_stage("checking the start")
    if bool(world.forbidden(np.array([q0], dtype=np.int64))[0]):
        what = "start.q: the start configuration" if state is None else (
            f"start.state: the start configuration {state!r}")
        head = f"{what} {list(q_vals)} is forbidden"
        arm = as_spatial(world)
        if arm is None:
            raise ScenarioError(head + _held_by(world, q0))
        own = [list(p) for p in data["robot"].get("allowed_pairs", [])]  # as written
        raise StartForbidden(head, arm.meetings(q0), own)
    on_stage("forming B_T")
    targets, tspec = read_targets(data, lattice, world)
    op = data.get("options", {})
    if not isinstance(op, dict):
        raise ScenarioError("[options]: expected a table")
    no_unknown(op, TABLE_KEYS["options"], "options")
    options = Options(
        memory=check_choice("options.memory", op.get("memory", "persistent"), MEMORY_MODES),
        target_order=check_choice(
            "options.target_order", op.get("target_order", "first"), TARGET_ORDERS
        ),
        planner=check_choice("options.planner", op.get("planner", DEFAULT_PLANNER), PLANNERS),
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
    return Scenario(name, spec, lattice, world, radius, stencil, q0, tuple(targets), options,
                    robot, state)


def _held_by(world: World, q0: Point, most: int = 200) -> str:
    """What makes a forbidden start of a cspace or planar-arm world forbidden, for its
    message: the first obstacle that holds it (each tested alone, up to ``most`` of
    them), or the arm meeting itself."""
    alone: list[World]
    if isinstance(world, CSpaceWorld):
        shapes: list[Any] = [*world.boxes, *world.balls]
        alone = [dataclasses.replace(world, boxes=(s,) if isinstance(s, Box) else (),
                                     balls=(s,) if isinstance(s, Ball) else ())
                 for s in shapes[:most]]
    elif isinstance(world, PlanarArmWorld):
        shapes = [*world.circles, *world.polygons]
        alone = [dataclasses.replace(
            world, circles=(s,) if isinstance(s, Circle) else (),
            polygons=(s,) if isinstance(s, Polygon) else (), self_collision=False)
            for s in shapes[:most]]
    else:
        return ""
    pt = np.array([q0], dtype=np.int64)
    for shape, one in zip(shapes, alone, strict=False):
        if bool(one.forbidden(pt)[0]):
            return f": inside the obstacle {_shape_words(shape)}"
    if isinstance(world, PlanarArmWorld) and world.self_collision:
        return ": the arm meets itself there (robot.self_collision)"
    return f" (by one of its {len(shapes):,} obstacles)" if len(shapes) > most else ""


def _shape_words(s: Any) -> str:
    if isinstance(s, Box):
        return f"box = {{ lower = {list(s.lower)}, upper = {list(s.upper)} }}"
    if isinstance(s, Ball):
        return f"ball = {{ center = {list(s.center)}, radius = {s.radius!r} }}"
    if isinstance(s, Circle):
        return f"circle = {{ center = {list(s.center)}, radius = {s.radius!r} }}"
    return f"polygon = {[list(v) for v in s.vertices]}"


def _read_start(data: dict[str, Any], lattice: Lattice, robot: UrdfRobot | None
                ) -> tuple[tuple[float, ...], Point, str | None]:
    """The start's joint values, its lattice point and the SRDF state it names (None
    for ``start.q``): ``q`` or, with ``robot.srdf``, ``state``, never both."""
    st = table(data, "start", TABLE_KEYS["start"])
    if "state" not in st:
        q_vals = numbers("start.q", require(st, "q", "start"), lattice.dim)
        return q_vals, snap(lattice, "start.q", q_vals), None
    if "q" in st:
        raise ScenarioError("start: give q or state, not both")
    if robot is None or robot.srdf is None:
        raise ScenarioError("start.state: needs robot.srdf (the SRDF whose <group_state> "
                            "it names)")
    from graspcert.reference.scenario_srdf import state_values  # a urdf robot's SRDF

    state = st["state"]
    q_vals = state_values(robot.srdf, state, robot.arm)
    try:
        q0 = snap(lattice, "start.state", q_vals)
    except ScenarioError as e:  # "start.state[i]: ...": name the joint and the state
        msg = str(e)
        i = int(msg[len("start.state["):msg.index("]")])
        raise ScenarioError(f"{msg} (joint {robot.arm.joints[i].name!r} of state "
                            f"{state!r} in {robot.srdf.path})") from None
    return q_vals, q0, str(state)


def load(path: str | Path, on_stage: Stage = quiet) -> Scenario:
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
    except StartForbidden as e:
        raise e.where(str(p)) from None
    except ScenarioError as e:
        raise ScenarioError(f"{p}: {e}") from None
