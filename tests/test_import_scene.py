"""``graspcert import-scene`` (issue 23): MoveIt ``.scene`` files of this project's own
making become scenarios whose every lattice point is judged as the test's oracle judges.

The scenes are written here, in both variants of the text format (with and without
object poses), and as a PlanningScene in YAML: a box turned at an object's pose, a
sphere, a cylinder lying on its side, a mesh (written out as an OBJ file beside the
scenario), and a shape not imported yet (a cone) that the command lists in its warning.
"""

from __future__ import annotations

import os
import tomllib
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import graspcert
from graspcert import verifier
from graspcert.cli import main
from graspcert.scenes import SceneError, read_scene
from tests.support.exact_oracle import Scene3, forbidden3
from tests.test_posed_boxes import _arm

NEW_FORMAT = """a shelf and a ball
* shelf
0.2 -0.3 0
0 0 0.6 0.8
3
box
0.1 0.2 0.3
0.25 0 0.05
0 0 0 1
0.5 0.5 0.5 1
cylinder
0.02 0.4
0 0 0
0.7071067811865476 0 0 0.7071067811865476
0 0 1 1
cone
0.02 0.1
0 0 0.3
0 0 0 1
0 0 1 1
1
hook
0 0 0.1
0 0 0 1
* ball
0 0 0
0 0 0 1
1
sphere
0.06
-0.3 0.35 0
0 0 0 1
1 0 0 1
0
* stone
0.1 0.1 0
0 0 0 1
1
mesh
4 4
0 0 0
0.4 0 0
0 0.4 0
0 0 0.4
0 2 1
0 1 3
0 3 2
1 2 3
0.1 0.1 -0.2
0 0 0 1
0 0 0 1
0
.
"""

OLD_FORMAT = """old style
* block
1
box
0.2 0.2 0.2
0.4 0.1 0
0 0 0.6 0.8
0 0 0 0
* pebble
1
sphere
0.05
0 -0.45 0
0 0 0 1
0 0 0 0
.
"""


def test_the_newer_format_composes_the_object_pose() -> None:
    scene = read_scene(NEW_FORMAT)
    assert scene.name == "a shelf and a ball"
    assert scene.skipped == ["cone of 'shelf'"]
    box, pole, ball, stone = scene.obstacles
    # the cylinder (radius 0.02, length 0.4) lies on its side: turned 90° about x
    assert pole["cylinder"]["radius"] == 0.02 and pole["cylinder"]["length"] == 0.4
    # the stone's mesh at (0.1, 0.1, -0.2) in an object at (0.1, 0.1, 0): (0.2, 0.2, -0.2)
    assert stone == {"mesh": {"file": "stone.obj", "pose": {
        "position": [0.2, 0.2, -0.2], "quaternion": {"w": 1.0, "x": 0.0, "y": 0.0, "z": 0.0}}}}
    assert scene.meshes == {"stone.obj": "v 0 0 0\nv 0.4 0 0\nv 0 0.4 0\nv 0 0 0.4\n"
                                         "f 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n"}
    # the shelf's pose turns by q = (w 0.8, z 0.6): R = [[0.28, -0.96, 0], [0.96, 0.28, 0],
    # [0, 0, 1]]; its box at (0.25, 0, 0.05) in the object lands at
    # (0.2 + 0.28·0.25, -0.3 + 0.96·0.25, 0.05)
    b = box["box"]
    assert b["size"] == [0.1, 0.2, 0.3]
    assert b["pose"]["position"] == pytest.approx([0.27, -0.06, 0.05], abs=1e-15)
    assert b["pose"]["quaternion"] == pytest.approx({"w": 0.8, "x": 0.0, "y": 0.0, "z": 0.6})
    assert ball == {"sphere": {"center": [-0.3, 0.35, 0.0], "radius": 0.06}}


def test_the_older_format_keeps_the_numbers_as_written() -> None:
    scene = read_scene(OLD_FORMAT)
    assert scene.obstacles == [
        {"box": {"size": [0.2, 0.2, 0.2], "pose": {"position": [0.4, 0.1, 0.0], "quaternion": {
            "w": 0.8, "x": 0.0, "y": 0.0, "z": 0.6}}}},
        {"sphere": {"center": [0.0, -0.45, 0.0], "radius": 0.05}}]
    assert scene.skipped == []


def _base(tmp_path: Path) -> Path:
    """A urdf scenario for the test's two-sphere arm (tests/test_posed_boxes.py)."""
    (tmp_path / "arm.urdf").write_text(_arm().urdf(), encoding="utf-8")
    (tmp_path / "base.toml").write_text("""name = "two spheres"
[space]
lower = [-3.0, -1.0]
upper = [3.0, 1.0]
points = [25, 9]
[robot]
kind = "urdf"
urdf = "arm.urdf"
base = "base"
tip = "l2"
self_collision = false
[sensor]
radius = 0.3
[start]
q = [-3.0, -1.0]
[targets]
configurations = [[3.0, 1.0]]
""", encoding="utf-8")
    return tmp_path / "base.toml"


@pytest.mark.parametrize("text", [NEW_FORMAT, OLD_FORMAT], ids=["new", "old"])
def test_an_imported_scene_is_judged_as_the_oracle_judges_it(
        text: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    base = _base(tmp_path)
    src = tmp_path / "s.scene"
    src.write_text(text, encoding="utf-8")
    out = tmp_path / "sub" / "s.toml"
    out.parent.mkdir()
    assert main(["import-scene", str(src), "--robot", str(base), "-o", str(out)]) == 0
    err = capsys.readouterr().err
    assert ("not imported (1): cone of 'shelf'" in err) == (text == NEW_FORMAT)
    sc = graspcert.load_scenario(out)  # the URDF, named relative to base.toml, still found
    data = tomllib.loads(out.read_text(encoding="utf-8"))
    posed = tuple((tuple(repr(v) for v in o["box"]["size"]),
                   tuple(repr(v) for v in o["box"]["pose"]["position"]),
                   tuple(repr(o["box"]["pose"]["quaternion"][c]) for c in "wxyz"))
                  for o in data["obstacles"] if "box" in o)
    spheres = tuple((tuple(o["sphere"]["center"]), o["sphere"]["radius"])
                    for o in data["obstacles"] if "sphere" in o)
    meshes = tuple(_mesh_of(out.parent / o["mesh"]["file"], o["mesh"]["pose"])
                   for o in data["obstacles"] if "mesh" in o)
    assert len(meshes) == (text == NEW_FORMAT)
    cylinders = tuple((repr(o["cylinder"]["radius"]), repr(o["cylinder"]["length"]),
                       tuple(repr(v) for v in o["cylinder"]["pose"]["position"]),
                       tuple(repr(o["cylinder"]["pose"]["quaternion"][c]) for c in "wxyz"))
                      for o in data["obstacles"] if "cylinder" in o)
    assert len(cylinders) == (text == NEW_FORMAT)
    oracle = Scene3(_arm(), lower=(-3.0, -1.0), upper=(3.0, 1.0), points=(25, 9),
                    spheres=spheres, posed=posed, meshes=meshes, cylinders=cylinders)
    rows = oracle.rows()
    known = [(r, t) for r in rows if (t := forbidden3(oracle, r)) is not None]
    assert len(known) > 0.9 * len(rows)
    pts = np.array([r for r, _ in known], dtype=np.int64)
    assert sc.world.forbidden(pts).tolist() == [bool(t) for _, t in known]
    assert any(t for _, t in known) and not all(t for _, t in known)
    trace = tmp_path / "t.jsonl"
    graspcert.run(sc, trace)
    assert verifier.check(trace).accepted


def _mesh_of(path: Path, pose: dict[str, Any]) -> Any:
    """An imported mesh obstacle in the oracle's terms (its OBJ file's words as written;
    the test's solids are convex and wound outward)."""
    lines = path.read_text(encoding="utf-8").splitlines()
    verts = tuple(tuple(ln.split()[1:]) for ln in lines if ln.startswith("v "))
    tris = tuple(tuple(int(i) - 1 for i in ln.split()[1:]) for ln in lines if ln.startswith("f "))
    return (verts, tris, tuple(repr(v) for v in pose["position"]),
            tuple(repr(pose["quaternion"][c]) for c in "wxyz"))


@pytest.mark.parametrize(("text", "message"), [
    (NEW_FORMAT[:-3], "the file ends while reading"),
    (NEW_FORMAT.replace("0 2 1\n0 1 3", "0 2 1\n0 1 2"), "not a closed mesh"),
    (NEW_FORMAT.replace("1 2 3\n0.1", "1 2 4\n0.1"), "names a vertex it does not have"),
    ('{"world": {}}', "not a MoveIt .scene file"),
    ("", "the first line, the scene's name, is missing"),
    (OLD_FORMAT.replace("0.2 0.2 0.2", "0.2 -0.2 0.2"), "a size is negative"),
    (OLD_FORMAT.replace("box", "torus"), "'torus': not a shape of a .scene file"),
    (OLD_FORMAT.replace("0 0 0.6 0.8", "0 0 0 0"), "a quaternion of norm 0"),
    (OLD_FORMAT.replace("0.05\n", "x\n"), "'x' is not a number"),
    (OLD_FORMAT.replace("* block\n1", "* block\none"), "'one' is not a whole number"),
    (OLD_FORMAT.replace("* pebble", "? pebble"), "expected '* name' or '.'"),
])
def test_a_bad_scene_is_one_line_and_exit_2(text: str, message: str, tmp_path: Path,
                                           capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SceneError) as e:
        read_scene(text)
    assert message in str(e.value) and "\n" not in str(e.value)
    src = tmp_path / "bad.scene"
    src.write_text(text, encoding="utf-8")
    out = tmp_path / "out.toml"
    assert main(["import-scene", str(src), "--robot", "ur5-enclosed", "-o", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert message in err and len(err.splitlines()) == 1 and not out.exists()


@pytest.mark.parametrize(("args", "message"), [
    (["x.txt", "--robot", "ur5-enclosed", "-o", "o.toml"], "a MoveIt scene file ends in .scene"),
    (["s.scene", "--robot", "two-link-detour", "-o", "o.toml"], "must be of kind urdf"),
    (["s.scene", "--robot", "nowhere.toml", "-o", "o.toml"], "--robot nowhere.toml: no built-in"),
    (["s.scene", "--robot", "ur5-enclosed", "-o", "o.txt"], "a scenario file name ends in .toml"),
])
def test_bad_arguments_are_one_line(args: list[str], message: str, tmp_path: Path,
                                    capsys: pytest.CaptureFixture[str],
                                    monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    (tmp_path / "s.scene").write_text(OLD_FORMAT, encoding="utf-8")
    (tmp_path / "x.txt").write_text("world: {}\n", encoding="utf-8")
    assert main(["import-scene", *args]) == 2
    err = capsys.readouterr().err.strip()
    assert message in err and len(err.splitlines()) == 1
    assert not (tmp_path / "o.toml").exists()


PLANNING_SCENE = """name: on a table
robot_model_name: two spheres
fixed_frame_transforms:
  - header: {frame_id: base}
    child_frame_id: table
    transform:
      translation: {x: 0.1, y: 0.0, z: -0.05}
      rotation: {x: 0.0, y: 0.0, z: 0.6, w: 0.8}
robot_state:
  joint_state:
    name: [j1, j2]
    position: [-2.5, 0.25]
world:
  collision_objects:
    - header: {frame_id: table}
      id: crate
      pose:
        position: {x: 0.3, y: 0.2, z: 0.0}
        orientation: {x: 0.0, y: 0.0, z: 0.0, w: 1.0}
      primitives:
        - {type: 1, dimensions: [0.1, 0.2, 0.3]}
        - {type: 3, dimensions: [0.3, 0.02]}
      primitive_poses:
        - position: {x: 0.0, y: 0.0, z: 0.05}
          orientation: {x: 0.0, y: 0.0, z: 0.0, w: 1.0}
        - position: {x: 0.0, y: 0.0, z: 0.0}
          orientation: {x: 0.7071067811865476, y: 0.0, z: 0.0, w: 0.7071067811865476}
      operation: 0
    - header: {frame_id: base}
      id: ball
      primitives:
        - {type: 2, dimensions: [0.06]}
      primitive_poses:
        - position: {x: 0.0, y: -0.45, z: 0.0}
          orientation: {x: 0.0, y: 0.0, z: 0.0, w: 1.0}
"""


def test_a_planning_scene_resolves_its_frames_and_its_start(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    base = _base(tmp_path)
    src = tmp_path / "s.yaml"
    src.write_text(PLANNING_SCENE, encoding="utf-8")
    out = tmp_path / "s.toml"
    assert main(["import-scene", str(src), "--robot", str(base), "-o", str(out)]) == 0
    assert "not imported" not in capsys.readouterr().err
    data = tomllib.loads(out.read_text(encoding="utf-8"))
    assert data["start"] == {"q": [-2.5, 0.25]}
    box, pole, ball = data["obstacles"]
    # SolidPrimitive cylinder dimensions: [height, radius]
    assert (pole["cylinder"]["length"], pole["cylinder"]["radius"]) == (0.3, 0.02)
    # the table turns by (w 0.8, z 0.6): R = [[0.28, -0.96, 0], [0.96, 0.28, 0], [0, 0, 1]];
    # the crate's box at (0.3, 0.2, 0.05) on the table is at
    # (0.1 + 0.28·0.3 − 0.96·0.2, 0.96·0.3 + 0.28·0.2, −0.05 + 0.05) in the base frame
    assert box["box"]["pose"]["position"] == pytest.approx([-0.008, 0.344, 0.0], abs=1e-15)
    assert box["box"]["pose"]["quaternion"] == pytest.approx(
        {"w": 0.8, "x": 0.0, "y": 0.0, "z": 0.6})
    assert ball == {"sphere": {"center": [0.0, -0.45, 0.0], "radius": 0.06}}
    sc = graspcert.load_scenario(out)
    oracle = Scene3(_arm(), lower=(-3.0, -1.0), upper=(3.0, 1.0), points=(25, 9),
                    spheres=(((0.0, -0.45, 0.0), 0.06),),
                    posed=((tuple(repr(v) for v in box["box"]["size"]),
                            tuple(repr(v) for v in box["box"]["pose"]["position"]),
                            tuple(repr(box["box"]["pose"]["quaternion"][c]) for c in "wxyz")),),
                    cylinders=((repr(pole["cylinder"]["radius"]), repr(pole["cylinder"]["length"]),
                                tuple(repr(v) for v in pole["cylinder"]["pose"]["position"]),
                                tuple(repr(pole["cylinder"]["pose"]["quaternion"][c])
                                      for c in "wxyz")),))
    known = [(r, t) for r in oracle.rows() if (t := forbidden3(oracle, r)) is not None]
    pts = np.array([r for r, _ in known], dtype=np.int64)
    assert sc.world.forbidden(pts).tolist() == [bool(t) for _, t in known]
    assert sum(bool(t) for _, t in known) > 0


@pytest.mark.parametrize(("change", "message"), [
    (("frame_id: table}\n      id: crate", "frame_id: camera}\n      id: crate"),
     "frame 'camera' is not the arm's base 'base' and no fixed_frame_transforms lead to it"),
    (("world:\n", "wrld:\n"), "not a PlanningScene: 'wrld' key"),
    (("{type: 2, dimensions: [0.06]}", "{type: 7, dimensions: [0.06]}"),
     "7 is not a SolidPrimitive type"),
    (("{type: 2, dimensions: [0.06]}", "{type: 2, dimensions: [0.06, 1]}"),
     "a sphere has 1, got 2"),
    (("operation: 0", "operation: 1"), "only ADD (0) objects"),
    (("w: 0.8}", "w: 0.0}"), "norm 0"),
    (("name: on a table\n", "name: [on a table\n"), "not valid YAML at line"),
])
def test_a_bad_planning_scene_is_one_line(change: tuple[str, str], message: str,
                                         tmp_path: Path,
                                         capsys: pytest.CaptureFixture[str]) -> None:
    base = _base(tmp_path)
    text = PLANNING_SCENE.replace(*change)
    assert text != PLANNING_SCENE
    if change[0] == "w: 0.8}":
        text = text.replace("z: 0.6, w: 0.0}", "z: 0.0, w: 0.0}")
    src = tmp_path / "bad.yaml"
    src.write_text(text, encoding="utf-8")
    out = tmp_path / "out.toml"
    assert main(["import-scene", str(src), "--robot", str(base), "-o", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert message in err and len(err.splitlines()) == 1 and not out.exists(), err


def _request(start: list[float], goal: str) -> str:
    return f"""group_name: arm
start_state:
  joint_state:
    name: [j1, j2]
    position: [{start[0]}, {start[1]}]
goal_constraints:
  - {goal}
"""


JOINT_GOAL = ("joint_constraints: [{joint_name: j1, position: 2.9, tolerance_above: 0.01}, "
              "{joint_name: j2, position: 0.6}]")
POSITION_GOAL = ("position_constraints: [{link_name: l2, constraint_region: {primitives: "
                 "[{type: 2, dimensions: [0.1]}], primitive_poses: [{position: "
                 "{x: 0.5, y: 0.0, z: 0.0}}]}}]")
EMPTY_WORLD = "name: empty\nworld: {collision_objects: []}\n"


def test_a_problem_set_runs_as_a_campaign_with_every_trace_accepted(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """Issue 23's bar: a small problem set of the project's own making (scenes and
    requests as MotionBenchMaker lays them out) imported and run as a campaign."""
    from graspcert.campaigns import driver
    from graspcert.campaigns.spec import load

    base = _base(tmp_path)
    folder = tmp_path / "two_spheres_set"
    folder.mkdir()
    (folder / "scene0001.yaml").write_text(PLANNING_SCENE, encoding="utf-8")
    (folder / "request0001.yaml").write_text(_request([-2.9, -0.1], JOINT_GOAL))
    (folder / "scene0002.yaml").write_text(MESH_SCENE, encoding="utf-8")
    (folder / "request0002.yaml").write_text(_request([-2.0, 0.0], POSITION_GOAL))
    moved_ball = PLANNING_SCENE.replace("x: 0.0, y: -0.45", "x: 0.6, y: 0.0")
    (folder / "scene0003.yaml").write_text(moved_ball, encoding="utf-8")
    (folder / "request0003.yaml").write_text(_request([2.0, 0.0], JOINT_GOAL))
    out = tmp_path / "imported"
    assert main(["import-problems", str(folder), "--robot", str(base), "-o", str(out)]) == 0
    printed = capsys.readouterr()
    assert "wrote 3 scenarios" in printed.out
    assert "2 of 3 problems had a start or goal moved onto the lattice" in printed.err
    one = tomllib.loads((out / "problems" / "two_spheres_set-0001.toml").read_text())
    assert one["start"] == {"q": [-3.0, 0.0]}  # -2.9 and -0.1 moved to the lattice
    assert one["targets"] == {"configurations": [[3.0, 0.5]]}
    two = tomllib.loads((out / "problems" / "two_spheres_set-0002.toml").read_text())
    assert two["targets"] == {"object": [0.5, 0.0, 0.0], "tolerance": 0.1}
    (rock,) = two["obstacles"]  # a mesh, its OBJ file beside the problem's scenario
    assert rock["mesh"]["file"] == "two_spheres_set-0002.meshes/rock.obj"
    assert (out / "problems" / rock["mesh"]["file"]).is_file()
    summary = driver.run(load(out / "campaign.toml"), tmp_path / "results", jobs=1,
                         progress=driver.Progress(3, stream=open(os.devnull, "w")))  # noqa: SIM115
    assert summary.outcomes == {"ok": 3}, summary.outcomes


@pytest.mark.parametrize(("files", "message"), [
    ({"scene0001.yaml": EMPTY_WORLD}, "problem 0001: no request file beside it"),
    ({}, "no sceneNNNN.yaml and requestNNNN.yaml files"),
    ({"scene0001.yaml": EMPTY_WORLD, "request0001.yaml": _request([0.0, 0.0], "{}")},
     "neither joint nor position constraints"),
    ({"scene0001.yaml": EMPTY_WORLD,
      "request0001.yaml": _request([0.0, 0.0], JOINT_GOAL).replace("j2]", "j9]")},
     "start_state: no position for the chain joint 'j2'"),
])
def test_a_bad_problem_set_is_one_line(files: dict[str, str], message: str, tmp_path: Path,
                                      capsys: pytest.CaptureFixture[str]) -> None:
    base = _base(tmp_path)
    folder = tmp_path / "set"
    folder.mkdir()
    for name, text in files.items():
        (folder / name).write_text(text, encoding="utf-8")
    out = tmp_path / "out"
    assert main(["import-problems", str(folder), "--robot", str(base), "-o", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert message in err and len(err.splitlines()) == 1 and not out.exists(), err


def test_frames_are_followed_either_way_along_a_transform(tmp_path: Path) -> None:
    """MoveIt's usual set-up: the planning frame 'world' is the parent of the arm's base;
    an object in 'world' is placed through the transform's inverse."""
    from graspcert.scenes_yaml import read_planning_scene

    data = {"fixed_frame_transforms": [{"header": {"frame_id": "world"},
                                        "child_frame_id": "base",
                                        "transform": {"translation": {"x": 1.0, "y": 2.0},
                                                      "rotation": {"z": 1.0, "w": 0.0}}}],
            "world": {"collision_objects": [{"header": {"frame_id": "world"}, "id": "b",
                                             "primitives": [{"type": 2, "dimensions": [0.1]}],
                                             "primitive_poses": [{"position": {"x": 1.5}}]}]}}
    scene = read_planning_scene(data, "base")
    # base = world turned 180° about z at (1, 2): world (1.5, 0, 0) is base (-0.5, 2, 0)
    assert scene.obstacles[0]["sphere"]["center"] == pytest.approx([-0.5, 2.0, 0.0], abs=1e-15)


@pytest.mark.parametrize(("change", "message"), [
    (("{type: 2, dimensions: [0.06]}", "{type: [1], dimensions: [0.06]}"),
     "is not a SolidPrimitive type"),
    (("dimensions: [0.06]", "dimensions: [1" + "0" * 400 + "]"), "is not a finite number"),
])
def test_odd_yaml_values_are_one_line(change: tuple[str, str], message: str) -> None:
    from graspcert.scenes import yaml_document
    from graspcert.scenes_yaml import read_planning_scene

    with pytest.raises(SceneError) as e:
        read_planning_scene(yaml_document(PLANNING_SCENE.replace(*change)), "base")
    assert message in str(e.value) and "\n" not in str(e.value)


def test_odd_but_harmless_yaml_is_read() -> None:
    from graspcert.scenes import yaml_document
    from graspcert.scenes_yaml import read_planning_scene

    text = PLANNING_SCENE.replace("world:\n", "world:\n  octomap: [1, 2]\n").replace(
        "robot_state:\n", "robot_state:\n  attached_collision_objects: [{object: null}]\n")
    scene = read_planning_scene(yaml_document(text), "base")
    assert "attached object 0" in scene.skipped and len(scene.obstacles) == 3


def test_an_error_names_the_line_of_the_bad_word() -> None:
    bad = OLD_FORMAT.replace("0 0 0.6 0.8", "0 0 0.6 zero")
    with pytest.raises(SceneError) as e:
        read_scene(bad)
    line = next(i for i, t in enumerate(bad.splitlines(), start=1) if "zero" in t)
    assert f"line {line}:" in str(e.value)


def test_a_position_goal_in_a_frame_and_an_offset(tmp_path: Path,
                                                 capsys: pytest.CaptureFixture[str]) -> None:
    base = _base(tmp_path)
    folder = tmp_path / "set"
    folder.mkdir()
    (folder / "scene0001.yaml").write_text(PLANNING_SCENE, encoding="utf-8")
    in_table = POSITION_GOAL.replace("{link_name: l2,",
                                     "{link_name: l2, header: {frame_id: table},")
    (folder / "request0001.yaml").write_text(_request([-2.0, 0.0], in_table), encoding="utf-8")
    out = tmp_path / "out"
    assert main(["import-problems", str(folder), "--robot", str(base), "-o", str(out)]) == 0
    data = tomllib.loads((out / "problems" / "set-0001.toml").read_text())
    # the table frame: (0.1, 0, -0.05) turned by (w 0.8, z 0.6); (0.5, 0, 0) on it is
    # (0.1 + 0.28·0.5, 0.96·0.5, -0.05)
    assert data["targets"]["object"] == pytest.approx([0.24, 0.48, -0.05], abs=1e-15)
    offset = POSITION_GOAL.replace("{link_name: l2,",
                                   "{link_name: l2, target_point_offset: {x: 0.1},")
    (folder / "request0001.yaml").write_text(_request([-2.0, 0.0], offset), encoding="utf-8")
    assert main(["import-problems", str(folder), "--robot", str(base), "-o", str(out),
                 "--force"]) == 2
    assert "target_point_offset: not taken" in capsys.readouterr().err


def test_force_replaces_an_earlier_import_and_a_file_is_not_a_folder(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    base = _base(tmp_path)
    folder = tmp_path / "set"
    folder.mkdir()
    (folder / "scene0001.yaml").write_text(EMPTY_WORLD, encoding="utf-8")
    (folder / "request0001.yaml").write_text(_request([-2.0, 0.0], JOINT_GOAL))
    out = tmp_path / "out"
    (out / "problems").mkdir(parents=True)
    (out / "problems" / "stale-0009.toml").write_text("name = 'old'\n")
    assert main(["import-problems", str(folder), "--robot", str(base), "-o", str(out),
                 "--force"]) == 0
    assert sorted(p.name for p in (out / "problems").iterdir()) == ["set-0001.toml"]
    capsys.readouterr()
    afile = tmp_path / "afile"
    afile.write_text("x")
    assert main(["import-problems", str(folder), "--robot", str(base), "-o", str(afile)]) == 2
    assert "exists and is not a folder" in capsys.readouterr().err


MESH_SCENE = """name: a rock
fixed_frame_transforms:
  - header: {frame_id: base}
    child_frame_id: table
    transform:
      translation: {x: 0.1, y: 0.0, z: 0.0}
      rotation: {x: 0.0, y: 0.0, z: 0.6, w: 0.8}
world:
  collision_objects:
    - header: {frame_id: table}
      id: rock
      meshes:
        - vertices: [{x: 0, y: 0, z: 0}, {x: 0.4, y: 0, z: 0}, {x: 0, y: 0.4, z: 0},
                     {x: 0, y: 0, z: 0.4}]
          triangles: [{vertex_indices: [0, 2, 1]}, {vertex_indices: [0, 1, 3]},
                      {vertex_indices: [0, 3, 2]}, {vertex_indices: [1, 2, 3]}]
      mesh_poses:
        - position: {x: 0.25, y: 0.0, z: -0.2}
          orientation: {x: 0.0, y: 0.0, z: 0.0, w: 1.0}
"""


def test_a_planning_scene_mesh_becomes_an_obj_file_judged_as_the_oracle_judges(
        tmp_path: Path) -> None:
    base = _base(tmp_path)
    src = tmp_path / "rock.yaml"
    src.write_text(MESH_SCENE, encoding="utf-8")
    out = tmp_path / "rock.toml"
    assert main(["import-scene", str(src), "--robot", str(base), "-o", str(out)]) == 0
    data = tomllib.loads(out.read_text(encoding="utf-8"))
    (ob,) = data["obstacles"]
    assert ob["mesh"]["file"] == "rock.meshes/rock.obj"
    assert (tmp_path / "rock.meshes" / "rock.obj").read_text().startswith(
        "v 0.0 0.0 0.0\nv 0.4 0.0 0.0\n")
    # (0.25, 0, −0.2) on the table turned by (w 0.8, z 0.6) and moved by (0.1, 0, 0)
    assert ob["mesh"]["pose"]["position"] == pytest.approx([0.17, 0.24, -0.2], abs=1e-15)
    sc = graspcert.load_scenario(out)
    oracle = Scene3(_arm(), lower=(-3.0, -1.0), upper=(3.0, 1.0), points=(25, 9),
                    meshes=(_mesh_of(tmp_path / ob["mesh"]["file"], ob["mesh"]["pose"]),))
    known = [(r, t) for r in oracle.rows() if (t := forbidden3(oracle, r)) is not None]
    pts = np.array([r for r, _ in known], dtype=np.int64)
    assert sc.world.forbidden(pts).tolist() == [bool(t) for _, t in known]
    assert any(t for _, t in known) and not all(t for _, t in known)
    # an open mesh is refused with one line
    bad = tmp_path / "open.yaml"
    bad.write_text(MESH_SCENE.replace("{vertex_indices: [1, 2, 3]}", "{vertex_indices: [1, 2, 0]}"),
                   encoding="utf-8")
    assert main(["import-scene", str(bad), "--robot", str(base), "-o",
                 str(tmp_path / "open.toml")]) == 2
    assert not (tmp_path / "open.toml").exists()
