"""``graspcert fk`` (where the tool point and the links are, to place a scene) and
``graspcert new --robot urdf --urdf PATH`` (a template for the user's own arm).

fk is checked against the verifier's own kinematics
(``graspcert.verifier.world.urdf_reader``, written apart from the producer) at
lattice values; the template is run and its trace must be ACCEPTED.
"""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from graspcert import verifier
from graspcert.authoring import template
from graspcert.placing import forward, joint_values, scene
from graspcert.reference.urdf import BUILTIN_ARMS, builtin_path
from graspcert.verifier.world.urdf_reader import parse_urdf
from tests.support import ROOT, subprocess_env


def _cli(*args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "graspcert", *args], cwd=cwd,
                          capture_output=True, text=True, env=subprocess_env(), timeout=300)


@pytest.fixture(scope="module")
def ur5_scene(tmp_path_factory: pytest.TempPathFactory) -> Path:
    folder = tmp_path_factory.mktemp("fk")
    (folder / "u.toml").write_text(template("urdf", "u", "u.toml"))
    return folder / "u.toml"


def _verifier_frames(arm: str, q: list[float]) -> tuple[dict[str, np.ndarray], np.ndarray]:
    _, base, tip = BUILTIN_ARMS[arm]
    va = parse_urdf(builtin_path(arm).read_bytes(), base, tip)
    _, pos = va.link_frames(np.array([q]))
    _, tip_pos = va.tip_frame(np.array([q]))
    return {name: pos[0, i] for i, name in enumerate(va.links)}, tip_pos[0]


@settings(max_examples=25, deadline=None)
@given(data=st.data())
def test_fk_agrees_with_the_verifier_at_lattice_values(ur5_scene: Path,
                                                       data: st.DataObject) -> None:
    sc = scene(str(ur5_scene))
    lat = sc.lattice
    k = [data.draw(st.integers(0, n - 1)) for n in lat.points]
    q = [float(v) for v in lat.values(np.array([k]))[0]]
    fk = forward(sc, q)
    links, tip = _verifier_frames("ur5", q)
    assert [d["link"] for d in fk["links"]] and {d["link"] for d in fk["links"]} <= set(links)
    for d in fk["links"]:
        assert np.allclose(d["origin"], links[d["link"]], rtol=0, atol=1e-12), d
    assert np.allclose(fk["tool_point"], tip, rtol=0, atol=1e-12)


def test_fk_on_the_command_line(ur5_scene: Path) -> None:
    data = tomllib.loads(ur5_scene.read_text())
    start = data["start"]["q"]
    r = _cli("fk", ur5_scene.name, "--json", cwd=ur5_scene.parent)
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert out["q"] == start and out["source"] == "the start"
    _, tip = _verifier_frames("ur5", start)
    assert np.allclose(out["tool_point"], tip, rtol=0, atol=1e-12)
    assert out["joints"] == ["shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint",
                             "wrist_1_joint", "wrist_2_joint", "wrist_3_joint"]
    q = [1.2, -0.6, 0.6, -1.8, -1.2, 0.3]  # lattice values
    r = _cli("fk", ur5_scene.name, "--q", ",".join(map(str, q)), cwd=ur5_scene.parent)
    assert r.returncode == 0, r.stderr
    _, tip = _verifier_frames("ur5", q)
    tool_line = next(ln for ln in r.stdout.splitlines() if "tool point" in ln)
    shown = [float(v) for v in tool_line.split("[")[1].split("]")[0].split(",")]
    assert np.allclose(shown, tip, rtol=0, atol=1e-6)
    assert sum(1 for ln in r.stdout.splitlines() if ln.startswith("  link ")) == len(
        json.loads(_cli("fk", ur5_scene.name, "--json", cwd=ur5_scene.parent).stdout)["links"])


@pytest.mark.parametrize(("q", "needle"), [
    ("0,1", "--q: expected 6 values, one per joint (shoulder_pan_joint, "),
    ("9,-0.9,0.9,-1.8,-1.8,-0.3", "--q[0]: 9 is outside the limits [0, 3.6] of "
                                  "'shoulder_pan_joint'"),
    ("0,-0.9,0.9,-1.8,-1.8,0.31", "--q[5]: 0.31 is outside the limits [-0.3, 0.3] of "
                                  "'wrist_3_joint'"),
    ("x,-0.9,0.9,-1.8,-1.8,-0.3", "--q[0]: 'x' is not a number"),
    ("nan,-0.9,0.9,-1.8,-1.8,-0.3", "--q[0]: 'nan' is not a finite number"),
])
def test_fk_refuses_bad_joint_values(ur5_scene: Path, q: str, needle: str) -> None:
    r = _cli("fk", ur5_scene.name, "--q", q, cwd=ur5_scene.parent)
    assert r.returncode == 2 and r.stdout == "" and "Traceback" not in r.stderr
    assert r.stderr.count("\n") == 1 and needle in r.stderr, r.stderr


def test_fk_places_a_forbidden_start(tmp_path: Path) -> None:
    """fk reads only the world: a start the run refuses can still be placed."""
    data = tomllib.loads(template("urdf", "u", "u.toml"))
    data["obstacles"] = [{"box": {"lower": [-1.0, -1.0, -1.0], "upper": [1.0, 1.0, 0.2]}}]
    from graspcert.campaigns.toml_out import dumps
    (tmp_path / "u.toml").write_text(dumps(data))
    assert _cli("check", "u.toml", cwd=tmp_path).returncode == 2
    r = _cli("fk", "u.toml", "--json", cwd=tmp_path)
    assert r.returncode == 0 and json.loads(r.stdout)["q"] == data["start"]["q"]


def test_fk_of_a_planar_arm(tmp_path: Path) -> None:
    (tmp_path / "p.toml").write_text(template("planar-arm", "p", "p.toml"))
    sc = scene(str(tmp_path / "p.toml"))
    q, source = joint_values(sc, "0.5,-0.3")
    assert source == "--q"
    fk = forward(sc, q)
    links = [1.0, 0.8]  # the template's
    want = [[0.0, 0.0], [np.cos(0.5), np.sin(0.5)],
            [np.cos(0.5) + 0.8 * np.cos(0.2), np.sin(0.5) + 0.8 * np.sin(0.2)]]
    assert links == tomllib.loads((tmp_path / "p.toml").read_text())["robot"]["links"]
    assert np.allclose(fk["joint_positions"] + [fk["tip"]], want, rtol=0, atol=1e-12)
    r = _cli("fk", "p.toml", "--q", "0,0", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert r.stdout.splitlines()[1:] == ["  joint 0  [0.000000, 0.000000]",
                                         "  joint 1  [1.000000, 0.000000]",
                                         "  tip      [1.800000, 0.000000]"]
    r = _cli("fk", "p.toml", "--q", "1.5707964,0", cwd=tmp_path)  # x = cos(q) = -3.3e-8
    assert r.returncode == 0 and "-0.000000" not in r.stdout, r.stdout


def test_fk_of_a_cspace_robot_is_refused(tmp_path: Path) -> None:
    (tmp_path / "c.toml").write_text(template("cspace", "c", "c.toml"))
    r = _cli("fk", "c.toml", cwd=tmp_path)
    assert r.returncode == 2 and r.stdout == "" and r.stderr.count("\n") == 1
    assert "a cspace robot has no workspace" in r.stderr


# --- graspcert new --robot urdf --urdf PATH -------------------------------------------


@pytest.mark.parametrize("arm", ["ur5", "panda"])
def test_new_from_a_urdf_runs_and_is_accepted(arm: str, tmp_path: Path) -> None:
    shutil.copy(builtin_path(arm), tmp_path / "robot.urdf")
    (tmp_path / "scenes").mkdir()
    r = _cli("new", "scenes/mine.toml", "--robot", "urdf", "--urdf", "robot.urdf",
             cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    text = (tmp_path / "scenes" / "mine.toml").read_text()
    data: dict[str, Any] = tomllib.loads(text)
    assert data["robot"]["urdf"] == "../robot.urdf"
    _, base, _ = BUILTIN_ARMS[arm]
    va = parse_urdf((tmp_path / "robot.urdf").read_bytes(), base, data["robot"]["tip"])
    assert data["robot"]["base"] == base
    names = [j.name for j in va.joints]
    for name in names:
        assert name in text
    assert len(data["space"]["points"]) == len(names)
    limits = [j.limits for j in va.joints]
    assert [lo for lo, _ in limits] == data["space"]["lower"]
    assert [hi for _, hi in limits] == data["space"]["upper"]
    _, tip = va.tip_frame(np.array([data["start"]["q"]]))
    assert np.allclose(data["targets"]["object"], tip[0], rtol=0, atol=1e-12)
    ck = _cli("check", "scenes/mine.toml", cwd=tmp_path)
    assert ck.returncode == 0 and "B_T" in ck.stdout, ck.stderr
    run = _cli("run", "scenes/mine.toml", "-o", "t.jsonl", cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    assert verifier.check(tmp_path / "t.jsonl").accepted


def test_new_from_a_urdf_tip_is_the_longest_chain_or_named(tmp_path: Path) -> None:
    shutil.copy(builtin_path("ur5"), tmp_path / "robot.urdf")
    assert _cli("new", "a.toml", "--robot", "urdf", "--urdf", "robot.urdf",
                cwd=tmp_path).returncode == 0
    assert tomllib.loads((tmp_path / "a.toml").read_text())["robot"]["tip"] == "tool0"
    r = _cli("new", "b.toml", "--robot", "urdf", "--urdf", "robot.urdf", "--tip",
             "wrist_3_link", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    data = tomllib.loads((tmp_path / "b.toml").read_text())
    assert data["robot"]["tip"] == "wrist_3_link"
    assert _cli("check", "b.toml", cwd=tmp_path).returncode == 0


@pytest.mark.parametrize(("args", "needle"), [
    (["--robot", "urdf", "--urdf", "nameless.urdf"],
     "the <robot> element has no name attribute"),
    (["--robot", "urdf", "--urdf", "missing.urdf"], "missing.urdf"),
    (["--robot", "urdf", "--urdf", "nameless.urdf", "--tip", "x"], "no name attribute"),
    (["--robot", "cspace", "--urdf", "nameless.urdf"], "--urdf: only with --robot urdf"),
    (["--robot", "urdf", "--tip", "l"], "--tip: only with --urdf"),
    (["--robot", "urdf", "--srdf", "a.srdf"], "--srdf: only with --urdf"),
    (["--robot", "urdf", "--urdf", "nameless.urdf", "--srdf", "none.srdf"],
     "--srdf: none.srdf: no such file"),
])
def test_new_from_a_bad_urdf_is_one_line_and_writes_nothing(args: list[str], needle: str,
                                                            tmp_path: Path) -> None:
    (tmp_path / "nameless.urdf").write_text(
        '<robot><link name="b"/><link name="l"/><joint name="j" type="revolute">'
        '<parent link="b"/><child link="l"/><limit lower="-1" upper="1"/></joint></robot>')
    r = _cli("new", "x.toml", *args, cwd=tmp_path)
    assert r.returncode == 2 and r.stderr.count("\n") == 1 and needle in r.stderr, r.stderr
    assert "Traceback" not in r.stderr and not (tmp_path / "x.toml").exists()


def test_the_default_tip_ends_the_longest_chain() -> None:
    """Two branches from the root: the longer one's last link, wherever it comes in
    the document; of two equally long, the first."""
    from graspcert.template_urdf import longest_chain_tip
    from tests.support.urdf_text import joint, link, robot
    body = "".join(link(n) for n in ("b", "a1", "a2", "c1", "c2", "c3"))
    body += joint("ja1", "revolute", "b", "a1") + joint("ja2", "revolute", "a1", "a2")
    body += joint("jc1", "revolute", "b", "c1") + joint("jc2", "fixed", "c1", "c2")
    body += joint("jc3", "revolute", "c2", "c3")
    assert longest_chain_tip(robot(body), "r.urdf") == ("b", "c3")
    body += "".join(link(n) for n in ("d1", "d2", "d3"))
    body += joint("jd1", "revolute", "b", "d1") + joint("jd2", "revolute", "d1", "d2")
    body += joint("jd3", "revolute", "d2", "d3")
    assert longest_chain_tip(robot(body), "r.urdf") == ("b", "c3")


def test_new_from_a_urdf_with_its_srdf(tmp_path: Path) -> None:
    """``--srdf``: the template names the SRDF (relative to it), whose disabled pairs the
    arm's allowed pairs take; what it writes checks."""
    shutil.copy(builtin_path("panda"), tmp_path / "robot.urdf")
    shutil.copy(ROOT / "tests" / "data" / "panda.srdf", tmp_path / "robot.srdf")
    (tmp_path / "scenes").mkdir()
    r = _cli("new", "scenes/mine.toml", "--robot", "urdf", "--urdf", "robot.urdf", "--srdf",
             "robot.srdf", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    data: dict[str, Any] = tomllib.loads((tmp_path / "scenes" / "mine.toml").read_text())
    assert data["robot"]["srdf"] == "../robot.srdf"
    ck = _cli("check", "scenes/mine.toml", cwd=tmp_path)
    assert ck.returncode == 0, ck.stderr
    assert any(x.strip().startswith("srdf") and "disabled pairs" in x
               for x in ck.stdout.splitlines()), ck.stdout
