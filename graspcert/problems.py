"""A problem set, as MotionBenchMaker ships one: scenes and requests, as a campaign.

A problem set is a folder of ``sceneNNNN.yaml`` (a ``moveit_msgs/PlanningScene``,
:mod:`graspcert.scenes_yaml`) and ``requestNNNN.yaml`` (a
``moveit_msgs/MotionPlanRequest``) files, paired by their number.  Each pair becomes a
scenario of the ``--robot`` scenario's robot and lattice:

* the scene's boxes and spheres as its obstacles;
* the request's ``start_state`` (else the scene's robot state, else the ``--robot``
  scenario's start) as the start;
* the request's first goal: its ``joint_constraints`` as ``targets.configurations``
  (one configuration), or its ``position_constraints`` as ``targets.object`` (the
  constraint region's centre, in the base frame through the scene's frames) with the
  region's size as the tolerance (a sphere's radius, a box's half shortest side); the
  grasp is the ``--robot`` scenario's tool point within it, so a ``target_point_offset``
  is refused (set ``robot.tool`` there instead), and orientation constraints are not
  taken (a note says so).

Joint values that are not lattice points (a benchmark's are not) are moved to the
nearest lattice point, and the largest such move is reported per problem: what is
judged is the scenario as written.  :func:`import_problems` returns the scenarios;
the command writes them and a campaign spec over them (docs/scenes.md).
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from graspcert.scenes import SceneError, compose, import_scene, read_scene_file, yaml_document
from graspcert.scenes_yaml import as_list, as_map, as_number, as_pose

NUMBERED = re.compile(r"^(scene|request)(\d+)\.ya?ml$")


@dataclass
class Problem:
    """One imported problem: its name, its scenario tables, what was adjusted."""

    name: str
    data: dict[str, Any]
    notes: list[str] = field(default_factory=list)
    meshes: dict[str, str] = field(default_factory=dict)  # its mesh obstacles' OBJ files


@dataclass(frozen=True)
class Grid:
    """The ``--robot`` scenario's lattice, to move joint values onto."""

    lower: tuple[float, ...]
    upper: tuple[float, ...]
    points: tuple[int, ...]

    def snap(self, values: Sequence[float], what: str) -> tuple[list[float], float]:
        """The nearest lattice point's values and the largest move made (each value
        first clipped to X)."""
        out, moved = [], 0.0
        if len(values) != len(self.points):
            raise SceneError(f"{what}: {len(values)} joint values for a lattice of "
                             f"{len(self.points)} axes")
        for v, lo, hi, n in zip(values, self.lower, self.upper, self.points, strict=True):
            step = (hi - lo) / (n - 1) if n > 1 else 0.0
            k = 0 if step == 0 else min(max(round((v - lo) / step), 0), n - 1)
            snapped = lo + k * step if k < n - 1 else hi
            out.append(snapped)
            moved = max(moved, abs(snapped - v))
        return out, moved


def pairs(folder: Path) -> list[tuple[str, Path, Path]]:
    """(number, scene file, request file) for every numbered pair in the folder."""
    found: dict[str, dict[str, Path]] = {}
    for p in sorted(folder.iterdir()):
        m = NUMBERED.match(p.name)
        if m:
            found.setdefault(m.group(2), {})[m.group(1)] = p
    missing = [f"{k}: no {'request' if 'scene' in v else 'scene'}" for k, v in found.items()
               if len(v) != 2]
    if missing:
        raise SceneError(f"{folder}: problem {missing[0]} file beside it")
    if not found:
        raise SceneError(f"{folder}: no sceneNNNN.yaml and requestNNNN.yaml files")
    return [(k, v["scene"], v["request"]) for k, v in sorted(found.items())]


def import_problems(folder: Path, base: Mapping[str, Any], frame: str,
                    joints: Sequence[str], grid: Grid) -> list[Problem]:
    """Each numbered scene and request of ``folder`` as a scenario (module doc)."""
    out = []
    family = re.sub(r"[^A-Za-z0-9._-]+", "-", folder.resolve().name).strip("-") or "problems"
    for number, scene_file, request_file in pairs(folder):
        scene = read_scene_file(scene_file, frame)
        data = import_scene(scene, base, joints)
        name = f"{family}-{number}"
        data["name"] = name
        problem = Problem(name, data, meshes=scene.meshes)
        try:
            text = request_file.read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError) as e:
            raise SceneError(f"{request_file}: cannot read it as text ({e})") from None
        try:
            request = as_map(yaml_document(text), "the request")
            _request(request, data, joints, grid, problem, scene.frames)
        except SceneError as e:
            raise SceneError(f"{request_file}: {e}") from None
        if "start" in data:
            q, moved = grid.snap(data["start"]["q"], f"{name}: the start")
            data["start"] = {"q": q}
            if moved > 0:
                problem.notes.append(f"the start moved by up to {moved:.3g} onto the lattice")
        problem.notes += [f"not imported: {s}" for s in scene.skipped]
        data["description"] = (f"Problem {number} of the set {family!r}: "
                               f"{scene_file.name} and {request_file.name}.")
        out.append(problem)
    return out


def _request(request: Mapping[str, Any], data: dict[str, Any], joints: Sequence[str],
             grid: Grid, problem: Problem, frames: Mapping[str, Any]) -> None:
    """The request's start and first goal into the scenario's tables."""
    state = as_map(request.get("start_state") or {}, "start_state")
    js = as_map(state.get("joint_state") or {}, "start_state.joint_state")
    names = [str(n) for n in as_list(js.get("name") or [], "start_state.joint_state.name")]
    values = [as_number(v, "start_state.joint_state.position")
              for v in as_list(js.get("position") or [], "start_state.joint_state.position")]
    if names:
        given = dict(zip(names, values, strict=False))
        missing = [j for j in joints if j not in given]
        if missing:
            raise SceneError(f"start_state: no position for the chain joint {missing[0]!r}")
        data["start"] = {"q": [given[j] for j in joints]}
    goals = as_list(request.get("goal_constraints") or [], "goal_constraints")
    if not goals:
        raise SceneError("goal_constraints: no goal")
    goal = as_map(goals[0], "goal_constraints[0]")
    if len(goals) > 1:
        problem.notes.append(f"only the first of {len(goals)} goals is taken")
    if goal.get("orientation_constraints"):
        problem.notes.append("the goal's orientation constraints are not taken")
    jc = as_list(goal.get("joint_constraints") or [], "goal_constraints[0].joint_constraints")
    pc = as_list(goal.get("position_constraints") or [],
               "goal_constraints[0].position_constraints")
    if jc:
        by_name = {str(as_map(c, "a joint constraint").get("joint_name")): as_number(
            as_map(c, "a joint constraint").get("position"), "a joint constraint's position")
            for c in jc}
        missing = [j for j in joints if j not in by_name]
        if missing:
            raise SceneError(f"goal_constraints[0]: no joint constraint for {missing[0]!r}")
        q, moved = grid.snap([by_name[j] for j in joints], f"{problem.name}: the goal")
        data["targets"] = {"configurations": [q]}
        if moved > 0:
            problem.notes.append(f"the goal moved by up to {moved:.3g} onto the lattice")
    elif pc:
        c = as_map(pc[0], "goal_constraints[0].position_constraints[0]")
        offset = as_map(c.get("target_point_offset") or {}, "target_point_offset")
        if any(as_number(offset.get(k, 0.0), "target_point_offset") != 0 for k in "xyz"):
            raise SceneError("position_constraints[0].target_point_offset: not taken (the "
                             "grasp is the --robot scenario's tool point: set robot.tool)")
        frame = str(as_map(c.get("header") or {}, "position_constraints[0].header")
                    .get("frame_id") or "").lstrip("/")
        outer = frames.get(frame) if frame else ((0.0, 0.0, 0.0), (1.0, 0.0, 0.0, 0.0))
        if outer is None:
            raise SceneError(f"position_constraints[0]: frame {frame!r} is not reached from "
                             f"the arm's base (frames known: {', '.join(sorted(frames))})")
        region = as_map(c.get("constraint_region") or {}, "constraint_region")
        prims = as_list(region.get("primitives") or [], "constraint_region.primitives")
        poses = as_list(region.get("primitive_poses") or [], "constraint_region.primitive_poses")
        if not prims or len(prims) != len(poses):
            raise SceneError("constraint_region: expected primitives with their poses")
        prim = as_map(prims[0], "constraint_region.primitives[0]")
        dims = [as_number(d, "constraint_region dimensions")
                for d in as_list(prim.get("dimensions") or [], "dimensions")]
        kind = prim.get("type")
        if kind == 2 and len(dims) == 1:
            tol = dims[0]
        elif kind == 1 and len(dims) == 3:
            tol = min(dims) / 2
        else:
            raise SceneError("constraint_region: a sphere (type 2) or a box (type 1) expected")
        (at, _) = compose(outer, as_pose(poses[0], "constraint_region.primitive_poses[0]"))
        if not tol > 0 or not all(math.isfinite(v) for v in at):
            raise SceneError("constraint_region: an empty region")
        data["targets"] = {"object": list(at), "tolerance": tol}
        problem.notes.append(f"the goal is the position region's centre, tolerance {tol:g}")
    else:
        raise SceneError("goal_constraints[0]: neither joint nor position constraints")
