"""Finding the files a robot description names (reference/uris.py): package:// through
ROS_PACKAGE_PATH, AMENT_PREFIX_PATH, the Python share folders and the folders above,
file:// and plain paths; a file found nowhere is one line naming the places looked in."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from graspcert.reference.uris import Places, UriError, resolve
from graspcert.traces.io import read_all
from tests.support import ROOT, subprocess_env

XACRO = ROOT / "tests" / "data" / "xacro_arm.urdf"
SCENE = ROOT / "tests" / "data" / "xacro_scene.toml"


def _file(path: Path, text: str = "x") -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)
    return path


def _package_xml(folder: Path, name: str) -> None:
    _file(folder / "package.xml", f"<?xml version='1.0'?>\n<package>\n  <name>{name}</name>\n"
                                  "</package>\n")


def test_ros_package_path_finds_a_package_by_folder_name_and_by_package_xml(
        tmp_path: Path) -> None:
    mesh = _file(tmp_path / "ws" / "src" / "arm_description" / "meshes" / "l1.stl")
    places = Places(ros_package_path=(tmp_path / "ws" / "src",))
    assert resolve("package://arm_description/meshes/l1.stl", tmp_path, places) == mesh
    # a folder named otherwise, found by its package.xml, two levels down
    other = tmp_path / "ws2" / "group" / "checkout"
    _package_xml(other, "gripper")
    stl = _file(other / "meshes" / "palm.stl")
    places = Places(ros_package_path=(tmp_path / "ws2",))
    assert resolve("package://gripper/meshes/palm.stl", tmp_path, places) == stl
    # the path entry itself may be the package
    places = Places(ros_package_path=(other,))
    assert resolve("package://gripper/meshes/palm.stl", tmp_path, places) == stl


def test_ament_prefix_path_and_python_share_folders(tmp_path: Path) -> None:
    ament = _file(tmp_path / "install" / "share" / "ur_description" / "meshes" / "base.stl")
    places = Places(ament_prefix_path=(tmp_path / "nothing", tmp_path / "install"))
    assert resolve("package://ur_description/meshes/base.stl", tmp_path, places) == ament
    site_dir = tmp_path / "site-packages"
    cmeel = _file(site_dir / "cmeel.prefix" / "share" / "example-robot-data" / "robots" / "a.urdf")
    places = Places.of({}, [str(site_dir)], None)
    assert places.python_share == (site_dir / "cmeel.prefix" / "share",)
    assert resolve("package://example-robot-data/robots/a.urdf", tmp_path, places) == cmeel


def test_the_environment_gives_the_places_in_order(tmp_path: Path) -> None:
    env = {"ROS_PACKAGE_PATH": os.pathsep.join([str(tmp_path / "a"), "", str(tmp_path / "b")]),
           "AMENT_PREFIX_PATH": str(tmp_path / "c")}
    places = Places.of(env, [str(tmp_path / "site")], str(tmp_path / "prefix"))
    assert places.ros_package_path == (tmp_path / "a", tmp_path / "b")
    assert places.ament_prefix_path == (tmp_path / "c",)
    assert places.python_share == (tmp_path / "site" / "cmeel.prefix" / "share",
                                   tmp_path / "prefix" / "share")
    # ROS_PACKAGE_PATH before AMENT_PREFIX_PATH before the Python share folders
    first = _file(tmp_path / "a" / "pkg" / "f.stl", "ros")
    _file(tmp_path / "c" / "share" / "pkg" / "f.stl", "ament")
    _file(tmp_path / "site" / "cmeel.prefix" / "share" / "pkg" / "f.stl", "python")
    assert resolve("package://pkg/f.stl", tmp_path, places) == first
    first.unlink()
    assert resolve("package://pkg/f.stl", tmp_path, places).read_text() == "ament"


def test_the_folders_above_the_urdf_hold_its_own_package(tmp_path: Path) -> None:
    pkg = tmp_path / "robots" / "my_arm"
    _package_xml(pkg, "my_arm_description")
    urdf_dir = pkg / "urdf"
    urdf_dir.mkdir(parents=True)
    mesh = _file(pkg / "meshes" / "link.obj")
    assert resolve("package://my_arm_description/meshes/link.obj", urdf_dir, Places()) == mesh
    sibling = _file(tmp_path / "robots" / "tools" / "cup.stl")  # an ancestor's child
    assert resolve("package://tools/cup.stl", urdf_dir, Places()) == sibling


def test_file_uris_and_plain_paths(tmp_path: Path) -> None:
    f = _file(tmp_path / "m" / "a b.stl")
    assert resolve(f"file://{f}", Path("/nowhere"), Places()) == f
    assert resolve("file://m/a%20b.stl", tmp_path, Places()) == tmp_path / "m" / "a b.stl"
    assert resolve("m/a b.stl", tmp_path, Places()) == tmp_path / "m" / "a b.stl"


@pytest.mark.parametrize(("uri", "needle"), [
    ("package://ghost/meshes/x.stl", "package://ghost/meshes/x.stl: not found; looked in "),
    ("package://ghost", "expected package://PACKAGE/PATH"),
    ("package:///meshes/x.stl", "expected package://PACKAGE/PATH"),
    ("https://example.com/arm.stl", "only package://, file:// and plain paths are read"),
    ("meshes/none.stl", "meshes/none.stl: no file at "),
])
def test_a_file_found_nowhere_is_one_line_naming_where_it_was_looked_for(
        tmp_path: Path, uri: str, needle: str) -> None:
    places = Places(ros_package_path=(tmp_path / "ws",), ament_prefix_path=(tmp_path / "i",))
    with pytest.raises(UriError) as e:
        resolve(uri, tmp_path, places)
    msg = str(e.value)
    assert needle in msg and "\n" not in msg
    if "looked in" in msg:
        assert str(tmp_path / "ws" / "ghost") in msg and "ROS_PACKAGE_PATH" in msg
        assert str(tmp_path / "i" / "share" / "ghost") in msg


def _run(scene: Path, out: Path, env: dict[str, str]) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "graspcert", "run", str(scene), "-o", str(out)],
                          capture_output=True, text=True, env=env, timeout=300)


def test_a_scenario_names_its_urdf_by_package_uri(tmp_path: Path) -> None:
    """``robot.urdf = "package://…"`` runs with ROS_PACKAGE_PATH set, and is one line and
    exit 2 without it; the header keeps the URI as written and the text it named."""
    ws = tmp_path / "ws"
    shutil.copy(XACRO, _file(ws / "cell_description" / "urdf" / "arm.urdf"))
    scene = tmp_path / "scene" / "s.toml"
    _file(scene, SCENE.read_text().replace('urdf = "xacro_arm.urdf"',
                                           'urdf = "package://cell_description/urdf/arm.urdf"'))
    env = {**subprocess_env(), "ROS_PACKAGE_PATH": str(ws)}
    env.pop("AMENT_PREFIX_PATH", None)
    r = _run(scene, tmp_path / "t.jsonl", env)
    assert r.returncode == 0, r.stderr
    robot = read_all(tmp_path / "t.jsonl")[0]["scenario"]["robot"]
    assert robot["urdf"] == "package://cell_description/urdf/arm.urdf"
    assert robot["urdf_text"] == XACRO.read_text()
    env["ROS_PACKAGE_PATH"] = str(tmp_path / "elsewhere")
    r = _run(scene, tmp_path / "u.jsonl", env)
    lines = r.stderr.strip().splitlines()
    assert r.returncode == 2 and len(lines) == 1, r.stderr
    assert "robot.urdf: package://cell_description/urdf/arm.urdf: not found" in lines[0]
    assert not (tmp_path / "u.jsonl").exists()
