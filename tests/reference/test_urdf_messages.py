"""A URDF the arm model cannot read gets one line naming the element and what is
wrong, never the text of a Python exception (``KeyError('name')``, ``could not
convert string to float``), and ``graspcert run`` and ``check`` exit 2 writing
nothing."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from graspcert.reference.urdf import URDFError, loads_urdf
from tests.support import subprocess_env
from tests.support.urdf_text import joint, link, robot

SPHERE = '<collision><geometry><sphere radius="0.1"/></geometry></collision>'
GOOD_LINKS = link("b") + link("l", SPHERE)
GOOD_JOINT = joint("j", "revolute", "b", "l", '<axis xyz="0 0 1"/>')

CASES = [
    ("robot without a name", f"<robot>{GOOD_LINKS}{GOOD_JOINT}</robot>",
     "arm.urdf: the <robot> element has no name attribute"),
    ("root not robot", '<model name="r"/>', "arm.urdf: the root element is <model>, not <robot>"),
    ("link without a name", robot("<link/>" + GOOD_LINKS + GOOD_JOINT),
     "arm.urdf: <link> number 1 has no name attribute"),
    ("joint without a name", robot(GOOD_LINKS + GOOD_JOINT.replace(' name="j"', "")),
     "arm.urdf: <joint> number 1 has no name attribute"),
    ("joint without a type", robot(GOOD_LINKS + GOOD_JOINT.replace(' type="revolute"', "")),
     "joint 'j': no type attribute"),
    ("joint without a parent", robot(GOOD_LINKS + GOOD_JOINT.replace('<parent link="b"/>', "")),
     "joint 'j': no <parent link=\"…\"/>"),
    ("unknown parent link", robot(GOOD_LINKS + joint("j", "revolute", "zz", "l")),
     "joint 'j': no link named 'zz'"),
    ("revolute without limits", robot(GOOD_LINKS + joint("j", "revolute", "b", "l")
                                      .replace('<limit lower="-1" upper="1"/>', "")),
     "joint 'j': a revolute joint needs a <limit>"),
    ("a word for a limit", robot(GOOD_LINKS + GOOD_JOINT.replace('lower="-1"', 'lower="low"')),
     "joint 'j': <limit lower='low'>: not a number"),
    ("two numbers for an origin",
     robot(GOOD_LINKS + joint("j", "revolute", "b", "l", '<origin xyz="1 2"/>')),
     "joint 'j': <origin xyz='1 2'>: expected 3 numbers"),
    ("a sphere without a radius",
     robot(link("b") + link("l", "<collision><geometry><sphere/></geometry></collision>")
           + GOOD_JOINT), "link 'l': <collision> <sphere> has no radius attribute"),
    ("a cycle", robot(GOOD_LINKS + GOOD_JOINT + joint("k", "revolute", "l", "b")),
     "form a cycle"),
    ("not XML", '<robot name="r"', "arm.urdf: not readable XML"),
]


@pytest.mark.parametrize(("what", "text", "needle"), CASES, ids=[c[0] for c in CASES])
def test_urdf_problem_is_one_clear_line(what: str, text: str, needle: str) -> None:
    with pytest.raises(URDFError) as e:
        loads_urdf(text, "b", "l", where="arm.urdf")
    msg = str(e.value)
    assert needle in msg and "\n" not in msg, msg
    for leak in ("KeyError", "('name')", "could not convert", "NoneType", "Traceback"):
        assert leak not in msg, msg


def test_the_good_document_loads() -> None:
    """The cases above differ from this one by the one problem each names."""
    arm = loads_urdf(robot(GOOD_LINKS + GOOD_JOINT), "b", "l", where="arm.urdf")
    assert [j.name for j in arm.joints] == ["j"]


@pytest.mark.parametrize("command", ["run", "check"])
def test_nameless_robot_on_the_command_line(command: str, tmp_path: Path) -> None:
    (tmp_path / "arm.urdf").write_text(f"<robot>{GOOD_LINKS}{GOOD_JOINT}</robot>")
    (tmp_path / "s.toml").write_text('''name = "s"
[space]
points = [3]
[robot]
kind = "urdf"
urdf = "arm.urdf"
tip = "l"
[sensor]
radius = 1.0
[start]
q = [0.0]
[targets]
configurations = [[1.0]]
''')
    before = sorted(p.name for p in tmp_path.iterdir())
    r = subprocess.run([sys.executable, "-m", "graspcert", command, "s.toml"], cwd=tmp_path,
                       capture_output=True, text=True, env=subprocess_env(), timeout=120)
    assert r.returncode == 2 and r.stdout == ""
    assert r.stderr == ("graspcert: error: s.toml: robot.urdf: arm.urdf: the <robot> element "
                        "has no name attribute\n")
    assert sorted(p.name for p in tmp_path.iterdir()) == before


@pytest.mark.parametrize(("name", "hint"), [
    ("ur-5", "not a built-in arm either (built-ins: ur5, panda; did you mean 'ur5'?)"),
    ("pandas", "did you mean 'panda'?"),
    ("kuka", "not a built-in arm either (built-ins: ur5, panda)"),
    ("arm.urdf", None),  # a file name: no built-in to suggest
])
def test_a_missing_urdf_that_looks_like_a_built_in_names_them(
        tmp_path: Path, name: str, hint: str | None) -> None:
    """``urdf = "ur-5"`` (issue 22): the message names the built-in arms."""
    from graspcert.reference.scenario import ScenarioError, parse

    data = {"name": "u", "space": {"points": [3] * 6}, "robot": {"kind": "urdf", "urdf": name},
            "sensor": {"radius": 0.3}, "start": {"q": [0.0] * 6},
            "targets": {"configurations": [[0.0] * 6]}}
    with pytest.raises(ScenarioError) as e:
        parse(data, folder=tmp_path)
    msg = str(e.value)
    assert msg.startswith("robot.urdf: ") and "cannot read the file" in msg
    assert (hint in msg) if hint is not None else ("built-in" not in msg)
