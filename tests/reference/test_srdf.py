"""``robot.srdf`` of a ``kind = "urdf"`` robot (docs/scenarios.md, "Spatial arms";
docs/spatial.md, "SRDF"): disabled pairs kept or dropped, ``[start] state``, the
header's keys, every bad input refused on one line by the command line, and a run
with an SRDF that the verifier accepts with ground truth."""

from __future__ import annotations

import copy
import hashlib
import json
import shutil
import subprocess
import sys
from pathlib import Path
from typing import Any

import jsonschema
import pytest

from graspcert.authoring import check
from graspcert.reference.scenario import ScenarioError, parse
from graspcert.reference.urdf import BUILTIN_COVER_PAIRS
from graspcert.traces.io import read_all, schema
from tests.support import ROOT, edited, subprocess_env
from tests.support.traces import explain, produce, verify, verify_cli

SRDF = ROOT / "tests" / "data" / "panda.srdf"
READY = [0.0, -0.3, 0.0, -1.9, 0.0, 2.8, 0.8]  # the state "ready" of tests/data/panda.srdf

# a small Panda scene: 3 points per joint around "ready", no obstacle
PANDA: dict[str, Any] = {
    "name": "p",
    "space": {"lower": [-0.2, -0.5, -0.2, -2.1, -0.2, 2.6, 0.6],
              "upper": [0.2, -0.1, 0.2, -1.7, 0.2, 3.0, 1.0], "points": [3] * 7},
    "robot": {"kind": "urdf", "urdf": "panda", "srdf": "panda.srdf"},
    "obstacles": [{"sphere": {"center": [0.0, 0.9, 0.5], "radius": 0.05}}],
    "sensor": {"radius": 0.25},
    "start": {"state": "ready"},
    "targets": {"configurations": [[0.2, -0.1, 0.2, -1.7, 0.2, 3.0, 1.0]]},
}
# with the base at panda_link1, panda_link0 is outside the arm's body
PANDA1 = edited(PANDA, ("robot.base", "panda_link1"),
                ("space.lower", PANDA["space"]["lower"][1:]),
                ("space.upper", PANDA["space"]["upper"][1:]), ("space.points", [3] * 6),
                ("targets.configurations", [PANDA["targets"]["configurations"][0][1:]]))

SRDF_PAIRS = {("panda_link0", "panda_link1"), ("panda_link0", "panda_link2"),
              ("panda_link0", "panda_link3"), ("panda_link0", "panda_link4"),
              ("panda_link1", "panda_link2"), ("panda_link1", "panda_link3"),
              ("panda_hand", "panda_link7")}


def _folder(tmp_path: Path, srdf_text: str | None = None) -> Path:
    if srdf_text is None:
        shutil.copy(SRDF, tmp_path / "panda.srdf")
    else:
        (tmp_path / "panda.srdf").write_text(srdf_text, encoding="utf-8")
    return tmp_path


def _pairs(spec: dict[str, Any]) -> set[tuple[str, str]]:
    return {(a, b) for a, b in spec["robot"]["allowed_pairs"]}


def _covers(body_has_link0: bool) -> set[tuple[str, str]]:
    return {(min(a, b), max(a, b)) for a, b in BUILTIN_COVER_PAIRS["panda"]
            if body_has_link0 or "panda_link0" not in (a, b)}


# ------------------------------------------------------------ pairs, kept and dropped

def test_the_disabled_pairs_join_the_allowed_pairs(tmp_path: Path) -> None:
    sc = parse(PANDA, folder=_folder(tmp_path))
    assert _pairs(sc.spec) == SRDF_PAIRS | _covers(True)
    assert sc.robot is not None and sc.robot.srdf is not None
    assert sc.robot.srdf.dropped == 0
    assert len(sc.robot.srdf.pairs) == 7
    # panda_link0-panda_link2 and panda_hand-panda_link7 are cover pairs already
    assert sc.robot.srdf_new == 5
    # the world allows them: each is in the world's set, as a frozenset
    assert frozenset({"panda_link0", "panda_link4"}) in sc.robot.allowed_pairs


def test_pairs_outside_the_body_are_dropped_and_counted(tmp_path: Path) -> None:
    sc = parse(PANDA1, folder=_folder(tmp_path))
    assert sc.robot is not None and sc.robot.srdf is not None
    assert sc.robot.srdf.dropped == 4  # the four naming panda_link0
    assert _pairs(sc.spec) == {p for p in SRDF_PAIRS if "panda_link0" not in p} | _covers(False)
    facts = dict(check(sc).facts)
    assert facts["srdf"].startswith(
        "panda.srdf: 7 disabled pairs; 3 kept (2 added to the allowed pairs), 4 dropped")
    assert "ready" in facts["srdf"] and "wrist-only" in facts["srdf"]


def test_the_scenarios_own_pairs_are_kept_too(tmp_path: Path) -> None:
    sc = parse(edited(PANDA, ("robot.allowed_pairs", [["panda_link2", "panda_link5"]])),
               folder=_folder(tmp_path))
    assert ("panda_link2", "panda_link5") in _pairs(sc.spec)
    assert _pairs(sc.spec) >= SRDF_PAIRS


# ------------------------------------------------------------ the start state

def test_the_start_state_sets_the_start(tmp_path: Path) -> None:
    sc = parse(PANDA, folder=_folder(tmp_path))
    assert sc.q0 == (1,) * 7
    assert sc.spec["start"] == {"q": READY}  # the header holds the values, not the name
    assert sc.start_state == "ready"
    assert "(state 'ready' of the SRDF)" in dict(check(sc).facts)["start"]


def test_state_joints_off_the_chain_are_ignored(tmp_path: Path) -> None:
    sc = parse(PANDA1, folder=_folder(tmp_path))  # panda_joint1 is above the base
    assert sc.q0 == (1,) * 6


def test_a_robot_name_that_differs_is_a_warning(tmp_path: Path) -> None:
    text = SRDF.read_text(encoding="utf-8").replace('<robot name="panda">',
                                                     '<robot name="fr3">')
    sc = parse(PANDA, folder=_folder(tmp_path, text))
    assert any("for robot 'fr3'" in w for w in check(sc).warnings)
    assert not any("for robot" in w for w in check(parse(PANDA, folder=_folder(
        tmp_path))).warnings)


# ------------------------------------------------------------ the header

def test_the_header_records_the_srdf_and_parses_again_without_it(tmp_path: Path) -> None:
    sc = parse(PANDA, folder=_folder(tmp_path))
    r = sc.spec["robot"]
    assert r["srdf"] == "panda.srdf"
    assert r["srdf_sha256"] == hashlib.sha256(SRDF.read_bytes()).hexdigest()
    assert list(r)[-2:] == ["srdf", "srdf_sha256"]
    spec = copy.deepcopy(sc.spec)
    (tmp_path / "panda.srdf").unlink()
    again = parse(spec, folder=tmp_path)  # the SRDF is not read: its pairs are listed
    assert again.spec == sc.spec
    assert again.robot is not None and again.robot.srdf is None


def test_a_scenario_without_srdf_has_no_srdf_keys() -> None:
    sc = parse(edited(PANDA, ("robot.srdf", None), ("start", {"q": READY})))
    assert "srdf" not in sc.spec["robot"] and "srdf_sha256" not in sc.spec["robot"]


@pytest.mark.parametrize(("robot", "needle"), [
    ({"srdf_sha256": "ab"}, "robot.srdf_sha256: expected a lowercase hex SHA-256"),
    ({"srdf": None}, "robot.srdf_sha256: only with robot.srdf"),
])
def test_a_header_srdf_must_be_well_formed(robot: dict[str, Any], needle: str,
                                           tmp_path: Path) -> None:
    spec = copy.deepcopy(parse(PANDA, folder=_folder(tmp_path)).spec)
    for k, v in robot.items():
        if v is None:
            del spec["robot"][k]
        else:
            spec["robot"][k] = v
    with pytest.raises(ScenarioError) as e:
        parse(spec)
    assert needle in str(e.value)


@pytest.mark.parametrize("drop", ["srdf", "srdf_sha256"])
def test_the_verifier_takes_the_srdf_keys_together(drop: str, tmp_path: Path) -> None:
    recs = produce(parse(PANDA, folder=_folder(tmp_path)), tmp_path / "t.jsonl")
    ok = verify(recs)
    assert ok.accepted and ok.ground_truth, explain(ok)
    del recs[0]["scenario"]["robot"][drop]
    bad = verify(recs)
    assert not bad.accepted
    assert "scenario.robot.srdf: srdf and srdf_sha256 come together" in explain(bad)


@pytest.mark.parametrize(("change", "ok"), [
    ({}, True),
    ({"srdf_sha256": "A" * 64}, False),  # not lowercase hex
    ({"srdf": None}, False),  # the hash without the path
    ({"srdf_sha256": None}, False),  # the path without the hash
])
def test_the_schema_states_the_srdf_keys(change: dict[str, Any], ok: bool,
                                         tmp_path: Path) -> None:
    recs = produce(parse(PANDA, folder=_folder(tmp_path)), tmp_path / "t.jsonl")
    robot = recs[0]["scenario"]["robot"]
    for k, v in change.items():
        if v is None:
            del robot[k]
        else:
            robot[k] = v
    errors = list(jsonschema.Draft202012Validator(schema()).iter_errors(recs[0]))
    assert (not errors) == ok, errors[:1]


# ------------------------------------------------------------ the command line

def _cli(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "graspcert", *args], capture_output=True,
                          text=True, env=subprocess_env(), timeout=300)


def _toml(sc: dict[str, Any]) -> str:
    """A scenario mapping as TOML (tables of strings, numbers, lists)."""
    out: list[str] = [f"name = {json.dumps(sc['name'])}"]
    for table in ("space", "robot", "sensor", "start", "targets"):
        out.append(f"[{table}]")
        out += [f"{k} = {json.dumps(v)}" for k, v in sc[table].items()]
    for ob in sc["obstacles"]:
        ((shape, body),) = ob.items()
        out.append("[[obstacles]]")
        out.append(f"{shape} = {{ " + ", ".join(f"{k} = {json.dumps(v)}"
                                               for k, v in body.items()) + " }")
    return "\n".join(out) + "\n"


def _srdf_with(old: str, new: str) -> str:
    text = SRDF.read_text(encoding="utf-8")
    assert old in text
    return text.replace(old, new)


BAD: list[tuple[str, dict[str, Any], str | None, str]] = [
    ("missing file", edited(PANDA, ("robot.srdf", "nope.srdf")), None,
     "robot.srdf: "),
    ("malformed", PANDA, _srdf_with("</robot>", ""), "robot.srdf: panda.srdf: not readable XML"),
    ("not an srdf", PANDA, '<?xml version="1.0"?>\n<srdf name="panda"/>\n',
     "robot.srdf: panda.srdf: not an SRDF (the root element is <srdf>"),
    ("unknown link", PANDA,
     _srdf_with('link1="panda_link1" link2="panda_link3"', 'link1="panda_link1" link2="link9"'),
     "robot.srdf: panda.srdf: <disable_collisions> 6: link2 'link9' is not a link of the URDF"),
    ("pair without link2", PANDA,
     _srdf_with('link1="panda_link1" link2="panda_link3"', 'link1="panda_link1"'),
     "robot.srdf: panda.srdf: <disable_collisions> 6: <disable_collisions> without a link2="),
    ("unknown state joint", PANDA,
     _srdf_with('name="panda_joint5" value="0"/>\n    <joint name="panda_joint6" value="2.8"/>\n'
                "  </group_state>\n  <group_state name=\"open\"",
                'name="joint5" value="0"/>\n  </group_state>\n  <group_state name="open"'),
     "robot.srdf: panda.srdf: <group_state> 'wrist-only': joint 'joint5' is not a joint"),
    ("state value not a number", PANDA,
     _srdf_with('value="0.035"', 'value="wide"'), "value 'wide' is not a number"),
    ("pair with itself", PANDA,
     _srdf_with('link1="panda_link1" link2="panda_link3"',
                'link1="panda_link3" link2="panda_link3"'),
     "robot.srdf: panda.srdf: <disable_collisions> 6: pairs the link 'panda_link3' with itself"),
    ("state in two groups", edited(PANDA, ("start.state", "open")),
     _srdf_with('<group_state name="wrist-only"', '<group_state name="open"'),
     "start.state: panda.srdf has 2 <group_state> named 'open' (groups 'panda_arm', 'hand')"),
    ("unknown state", edited(PANDA, ("start.state", "home")), None,
     "start.state: panda.srdf has no <group_state> 'home' (its states: 'open', 'ready', "
     "'wrist-only')"),
    ("state and q", edited(PANDA, ("start.q", READY)), None,
     "start: give q or state, not both"),
    ("state joint missing", edited(PANDA, ("start.state", "wrist-only")), None,
     "start.state: 'wrist-only' of panda.srdf does not give the chain joints 'panda_joint1', "
     "'panda_joint2', 'panda_joint3', 'panda_joint4', 'panda_joint7'"),
    ("off the lattice", PANDA,
     _srdf_with('name="panda_joint4" value="-1.9"', 'name="panda_joint4" value="-1.85"'),
     "start.state[3]: -1.85 is not a lattice value; nearest are -1.9 and -1.7 (joint "
     "'panda_joint4' of state 'ready' in panda.srdf)"),
    ("state without srdf", edited(PANDA, ("robot.srdf", None)), None,
     "start.state: needs robot.srdf"),
]


@pytest.mark.parametrize(("sc", "srdf_text", "needle"),
                         [b[1:] for b in BAD], ids=[b[0] for b in BAD])
def test_cli_refuses_a_bad_srdf_on_one_line(sc: dict[str, Any], srdf_text: str | None,
                                            needle: str, tmp_path: Path) -> None:
    _folder(tmp_path, srdf_text)
    (tmp_path / "s.toml").write_text(_toml(sc), encoding="utf-8")
    out = tmp_path / "t.jsonl"
    r = _cli("run", str(tmp_path / "s.toml"), "-o", str(out))
    lines = r.stderr.strip().splitlines()
    assert r.returncode == 2 and len(lines) == 1, r.stderr
    assert needle in lines[0], lines[0]
    assert not out.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["panda.srdf", "s.toml"]


def test_cli_check_reports_the_srdf(tmp_path: Path) -> None:
    _folder(tmp_path)
    (tmp_path / "s.toml").write_text(_toml(PANDA1), encoding="utf-8")
    r = _cli("check", str(tmp_path / "s.toml"), "--json")
    assert r.returncode == 0, r.stderr
    facts = json.loads(r.stdout)["facts"]
    assert "3 kept (2 added to the allowed pairs), 4 dropped" in facts["srdf"]


def test_a_run_with_an_srdf_is_accepted_with_ground_truth(tmp_path: Path) -> None:
    _folder(tmp_path)
    (tmp_path / "s.toml").write_text(_toml(PANDA), encoding="utf-8")
    out = tmp_path / "t.jsonl"
    r = _cli("run", str(tmp_path / "s.toml"), "-o", str(out))
    assert r.returncode == 0, r.stderr
    header = read_all(out)[0]
    jsonschema.validate(header, schema())
    robot = header["scenario"]["robot"]
    assert robot["srdf_sha256"] == hashlib.sha256(SRDF.read_bytes()).hexdigest()
    assert {tuple(p) for p in robot["allowed_pairs"]} >= SRDF_PAIRS
    # the trace alone: moved away from the SRDF, it still checks, with ground truth
    alone = tmp_path / "alone"
    alone.mkdir()
    shutil.move(str(out), alone / "t.jsonl")
    (tmp_path / "panda.srdf").unlink()
    v = verify_cli(str(alone / "t.jsonl"), "--json", timeout=300)
    assert v.returncode == 0, v.stdout + v.stderr
    rep = json.loads(v.stdout.splitlines()[0])
    assert rep["status"] == "ACCEPTED" and rep["accepted"], rep
    assert rep["ground_truth"] is True
