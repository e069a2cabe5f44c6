"""``graspcert import-scene``: a MoveIt scene's world as a scenario: a ``.scene`` file
(:mod:`graspcert.scenes`) or a PlanningScene in YAML (:mod:`graspcert.scenes_yaml`)."""

from __future__ import annotations

import argparse
import json
import sys
import tomllib
from pathlib import Path
from typing import Any

from graspcert import scenarios
from graspcert.cli.policy import UsageError


def cmd_import_scene(a: argparse.Namespace) -> int:
    """``graspcert import-scene SCENE.scene --robot SCENARIO -o OUT.toml``: the scene's
    boxes, spheres and meshes as the obstacles of SCENARIO (a built-in name or a ``urdf``
    scenario file), its robot, lattice, sensor, start and targets kept; what is not
    imported is listed in one warning."""
    from graspcert.reference.scenario import ScenarioError, parse
    from graspcert.scenes import SceneError, import_scene, lines_of, read_scene_file

    out = Path(a.output)
    if out.suffix != ".toml":
        raise UsageError(f"-o {out}: a scenario file name ends in .toml")
    if out.exists() and not a.force:
        raise UsageError(f"-o {out}: exists; give --force to write over it")
    if not out.parent.is_dir():
        raise UsageError(f"-o {out}: folder {out.parent} does not exist")
    base, folder = _scenario_tables(a.robot)
    try:
        frame, joints, _ = _arm_of(base, folder)
        scene = read_scene_file(Path(a.scene), frame)
        data = import_scene(scene, base, joints)
    except (SceneError, ScenarioError) as e:
        raise UsageError(str(e)) from None
    _absolute_files(data, folder)
    write_meshes(data, scene.meshes, out.parent, f"{out.stem}.meshes")
    out.write_text(scenario_text(data, f"# imported by graspcert import-scene from "
                                       f"{a.scene}, the robot of {a.robot}"),
                   encoding="utf-8")
    print(f"wrote {out}: the scene {scene.name!r}, "
          f"{', '.join(lines_of(scene.obstacles)) or 'no obstacles'}, with the robot of "
          f"{a.robot}")
    if scene.skipped:
        shown = ", ".join(scene.skipped[:6]) + (" …" if len(scene.skipped) > 6 else "")
        print(f"graspcert: warning: not imported ({len(scene.skipped)}): {shown} (only "
              "boxes, spheres and meshes are imported so far)", file=sys.stderr)
    try:
        parse(data, folder=out.parent)
    except ScenarioError as e:
        print(f"graspcert: warning: {out} does not load yet: {e} (edit it, then graspcert "
              f"check {out})", file=sys.stderr)
    return 0


def cmd_import_problems(a: argparse.Namespace) -> int:
    """``graspcert import-problems FOLDER --robot SCENARIO -o DIR``: every numbered scene
    and request of a problem set as a scenario in DIR/problems/, and DIR/campaign.toml
    over them (:mod:`graspcert.problems`)."""
    from graspcert.campaigns.toml_out import dumps
    from graspcert.problems import Grid, import_problems
    from graspcert.reference.scenario import ScenarioError, parse
    from graspcert.reference.scenario_robots import read_lattice
    from graspcert.scenes import SceneError

    folder, out = Path(a.folder), Path(a.output)
    if not folder.is_dir():
        raise UsageError(f"{folder}: not a folder of sceneNNNN.yaml and requestNNNN.yaml")
    if out.exists() and not out.is_dir():
        raise UsageError(f"-o {out}: exists and is not a folder")
    if out.exists() and any(out.iterdir()) and not a.force:
        raise UsageError(f"-o {out}: exists and is not empty; give --force to write into it")
    base, base_folder = _scenario_tables(a.robot)
    try:
        frame, joints, chain = _arm_of(base, base_folder)
        lat = read_lattice(base, chain)  # the bounds default to the joints' limits
        grid = Grid(lat.lower, lat.upper, lat.points)
        problems = import_problems(folder, base, frame, joints, grid)
    except (SceneError, ScenarioError) as e:
        raise UsageError(str(e)) from None
    (out / "problems").mkdir(parents=True, exist_ok=True)
    for old in (out / "problems").glob("*.toml"):  # an earlier import's, with --force
        old.unlink()
    unloadable = 0
    for p in problems:
        _absolute_files(p.data, base_folder)
        write_meshes(p.data, p.meshes, out / "problems", f"{p.name}.meshes")
        try:
            parse(p.data, folder=out / "problems")
        except ScenarioError as e:
            unloadable += 1
            p.notes.append(f"does not load as written: {e}")
        (out / "problems" / f"{p.name}.toml").write_text(scenario_text(
            p.data, f"# imported by graspcert import-problems from {folder}, the robot of "
            f"{a.robot}" + "".join(f"\n# {n}" for n in p.notes)), encoding="utf-8")
    family = problems[0].name.rsplit("-", 1)[0]
    spec = {"name": family,
            "description": f"The {len(problems)} problems of {folder.name}, with the robot "
                           f"of {a.robot}.",
            "scenarios": ["problems/*.toml"], "compare": {"omniscient": True}}
    (out / "campaign.toml").write_text("# a problem set, imported by graspcert "
                                       "import-problems\n" + dumps(spec), encoding="utf-8")
    moved = sum(any("moved" in n for n in p.notes) for p in problems)
    print(f"wrote {len(problems)} scenarios in {out / 'problems'} and {out / 'campaign.toml'}"
          f" (run it: graspcert campaign {out / 'campaign.toml'} -o RESULTS)")
    if moved:
        print(f"graspcert: warning: {moved} of {len(problems)} problems had a start or goal "
              "moved onto the lattice (each file's comments say by how much)", file=sys.stderr)
    if unloadable:
        print(f"graspcert: warning: {unloadable} of {len(problems)} problems do not load as "
              "written (a start inside an obstacle, a goal out of reach; each file's "
              "comments say why); the campaign will report them", file=sys.stderr)
    return 0


def write_meshes(data: dict[str, Any], meshes: dict[str, str], folder: Path, sub: str) -> None:
    """Each mesh obstacle's OBJ text as a file in ``folder/sub`` (made afresh), and its
    ``file`` key as that path relative to ``folder``, the scenario's own."""
    if not meshes:
        return
    where = folder / sub
    where.mkdir(exist_ok=True)
    for old in where.glob("*.obj"):  # an earlier import's, with --force
        old.unlink()
    for name, text in meshes.items():
        (where / name).write_text(text, encoding="utf-8")
    for ob in data["obstacles"]:
        if "mesh" in ob:
            ob["mesh"]["file"] = f"{sub}/{ob['mesh']['file']}"


def scenario_text(data: dict[str, Any], header: str) -> str:
    """A scenario's TOML: its tables, then each obstacle on one line (inline tables)."""
    from graspcert.campaigns.toml_out import dumps

    tables = dumps({k: v for k, v in data.items() if k != "obstacles"})
    obstacles = "".join(f"\n[[obstacles]]\n{kind} = {_inline(body)}\n"
                        for ob in data["obstacles"] for kind, body in ob.items())
    return f"{header}\n{tables}{obstacles}"


def _arm_of(base: dict[str, Any], folder: Path) -> tuple[str, list[str], Any]:
    """The arm's base link (the frame the scene is read in), its chain joints' names and
    the joints themselves, read from the ``--robot`` scenario's robot table (the URDF,
    not the whole scenario)."""
    from graspcert.reference.scenario import ScenarioError
    from graspcert.reference.scenario_urdf import read_urdf_robot

    rb = base.get("robot")
    if not isinstance(rb, dict) or rb.get("kind") != "urdf":
        raise ScenarioError("--robot: the scenario's robot must be of kind urdf (a scene is "
                            "3-D, in metres)")
    arm = read_urdf_robot(rb, folder).arm
    return arm.base, [j.name for j in arm.joints], arm.joints


def _scenario_tables(name: str) -> tuple[dict[str, Any], Path]:
    """A scenario's tables and its folder: a built-in by name, or a file."""
    path = Path(name)
    if name in scenarios.names() and not path.is_file():
        path = scenarios.path(name)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as e:
        raise UsageError(f"--robot {name}: no built-in of that name, and the file cannot be "
                         f"read ({e.strerror or 'error'})") from None
    try:
        return tomllib.loads(text), path.resolve().parent
    except tomllib.TOMLDecodeError as e:
        raise UsageError(f"--robot {name}: not valid TOML ({e})") from None


def _absolute_files(data: dict[str, Any], folder: Path) -> None:
    """A URDF or SRDF named by a relative path keeps meaning the same file from the
    written scenario's folder (built-in arm names and package:// URIs are left alone)."""
    from graspcert.reference.urdf import BUILTIN_ARMS

    robot = data.get("robot") or {}
    for key in ("urdf", "srdf"):
        v = robot.get(key)
        if isinstance(v, str) and "://" not in v and v not in BUILTIN_ARMS:
            p = Path(v)
            if not p.is_absolute():
                robot[key] = str((folder / p).resolve())


def _inline(v: Any) -> str:
    """A TOML inline value: tables as ``{ k = v, … }``, lists, numbers as Python writes
    them (the shortest text that reads back as the same float)."""
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{k} = {_inline(x)}" for k, x in v.items()) + " }"
    if isinstance(v, list):
        return "[" + ", ".join(_inline(x) for x in v) + "]"
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return json.dumps(v)  # a basic TOML string: JSON's escapes are TOML's
    return repr(float(v)) if isinstance(v, float) else str(v)
