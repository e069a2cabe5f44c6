"""Placing a scene: ``graspcert check`` lists every pair that meets at a forbidden
start (with an ``allowed_pairs`` line for the link pairs), ``run`` names how many.

The arms here are stacks of spheres on one vertical axis, every joint turning about
that axis: each sphere stays where it is whatever the joints do, so which pairs meet
is known from the heights alone (the oracle in the test).
"""

from __future__ import annotations

import json
import re
import subprocess
import sys
import tomllib
from itertools import combinations
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from graspcert.reference.scenario import ScenarioError, StartForbidden, parse
from tests.support import ROOT, subprocess_env
from tests.support.urdf_text import joint, link, robot

R = 0.1  # every sphere's radius


def stack_urdf(heights: list[float]) -> str:
    """Links l1..ln, sphere i at height ``heights[i]`` on the z axis; joints j1..jn
    revolute about z, all at the origin (b is the root, without collision)."""
    body = link("b")
    parent = "b"
    for i, z in enumerate(heights, 1):
        body += link(f"l{i}", f'<collision><origin xyz="0 0 {z:g}"/><geometry>'
                              f'<sphere radius="{R:g}"/></geometry></collision>')
        body += joint(f"j{i}", "revolute", parent, f"l{i}", '<axis xyz="0 0 1"/>')
        parent = f"l{i}"
    return robot(body)


def stack_scene(heights: list[float], obstacle_heights: list[float],
                allowed: list[list[str]] | None = None) -> dict[str, Any]:
    n = len(heights)
    return {
        "name": "stack",
        "space": {"lower": [-1.0] * n, "upper": [1.0] * n, "points": [3] * n},
        "robot": {"kind": "urdf", "urdf": "stack.urdf", "tip": f"l{n}",
                  "allowed_pairs": allowed or []},
        "obstacles": [{"sphere": {"center": [0.0, 0.0, z], "radius": R}}
                      for z in obstacle_heights],
        "sensor": {"radius": 1.0},
        "start": {"q": [0.0] * n},
        "targets": {"configurations": [[1.0] * n]},
    }


def expected(heights: list[float], obstacle_heights: list[float]) -> set[str]:
    """The oracle: two spheres meet when their centres are at most 2R apart; adjacent
    links are never tested."""
    out = set()
    for (i, a), (j, b) in combinations(enumerate(heights, 1), 2):
        if j > i + 1 and abs(a - b) <= 2 * R:
            out.add(f"links 'l{i}' and 'l{j}' meet")
    for i, a in enumerate(heights, 1):
        for k, z in enumerate(obstacle_heights):
            if abs(a - z) <= 2 * R:
                out.add(f"link 'l{i}' meets obstacles[{k}] (sphere)")
    return out


def _toml(data: dict[str, Any]) -> str:
    from graspcert.campaigns.toml_out import dumps
    return dumps(data)


def _cli(*args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "graspcert", *args], cwd=cwd,
                          capture_output=True, text=True, env=subprocess_env(), timeout=120)


@settings(max_examples=15, deadline=None)
@given(heights=st.lists(st.sampled_from([0.0, 0.15, 0.3, 1.0]), min_size=3, max_size=5),
       obstacles=st.lists(st.sampled_from([0.0, 0.3, 2.0]), max_size=2))
def test_every_meeting_pair_is_named(heights: list[float], obstacles: list[float],
                                     tmp_path_factory: pytest.TempPathFactory) -> None:
    folder = tmp_path_factory.mktemp("stack")
    (folder / "stack.urdf").write_text(stack_urdf(heights))
    want = expected(heights, obstacles)
    data = stack_scene(heights, obstacles)
    if not want:
        parse(data, folder=folder)  # a free start loads
        return
    with pytest.raises(StartForbidden) as e:
        parse(data, folder=folder)
    assert {m.phrase for m in e.value.meetings} == want
    assert "\n" not in str(e.value)
    if len(want) > 1:
        assert f"({len(want)} pairs in all; graspcert check lists every one)" in str(e.value)
    link_pairs = {tuple(m.links) for m in e.value.meetings if m.links}
    assert {tuple(p) for p in e.value.suggested_pairs()} == link_pairs
    if link_pairs and len(link_pairs) == len(want):  # allowing them frees the start
        parse(stack_scene(heights, obstacles, e.value.suggested_pairs()), folder=folder)


def test_check_lists_every_pair_and_the_allowed_pairs_line(tmp_path: Path) -> None:
    """Five spheres at one height and an obstacle there: 6 link pairs (the non-adjacent
    ones) and 5 obstacle pairs, all listed; the suggested line, put in the scenario
    with the obstacle moved away, makes it valid."""
    heights = [0.0] * 5
    (tmp_path / "stack.urdf").write_text(stack_urdf(heights))
    (tmp_path / "s.toml").write_text(_toml(stack_scene(heights, [0.0])))
    want = expected(heights, [0.0])
    assert len(want) == 6 + 5
    r = _cli("check", "s.toml", cwd=tmp_path)
    assert r.returncode == 2, r.stderr
    err = r.stderr.strip().splitlines()
    assert len(err) == 1 and "11 pairs in all" in err[0] and "Traceback" not in r.stderr
    listed = {ln[4:] for ln in r.stdout.splitlines() if ln.startswith("  - ")}
    assert listed == want, r.stdout
    assert "link pairs among them: 6" in r.stdout
    assert "pairs with an obstacle: 5" in r.stdout
    line = next(ln.strip() for ln in r.stdout.splitlines()
                if ln.strip().startswith("allowed_pairs = "))
    pairs = tomllib.loads(line)["allowed_pairs"]
    assert sorted(map(tuple, pairs)) == sorted(
        (f"l{i}", f"l{j}") for i, j in combinations(range(1, 6), 2) if j > i + 1)
    (tmp_path / "t.toml").write_text(_toml(stack_scene(heights, [2.0], pairs)))
    ok = _cli("check", "t.toml", cwd=tmp_path)
    assert ok.returncode == 0 and "a valid scenario" in ok.stdout, ok.stderr
    js = _cli("check", "s.toml", "--json", cwd=tmp_path)
    obj = json.loads(js.stdout)
    assert js.returncode == 2 and obj["status"] == "BAD-INPUT" and obj["exit"] == 2
    assert {m["phrase"] for m in obj["meetings"]} == want
    assert sorted(map(tuple, obj["allowed_pairs"])) == sorted(map(tuple, pairs))
    run = _cli("run", "s.toml", cwd=tmp_path)
    assert run.returncode == 2 and len(run.stderr.strip().splitlines()) == 1
    assert "11 pairs in all; graspcert check lists every one" in run.stderr
    assert not list(tmp_path.glob("*.jsonl"))  # nothing written


# --- an empty B_T says how far off the object is -------------------------------------


def _ur5_tool_distances(data: dict[str, Any], obj: list[float]) -> np.ndarray:
    """The verifier's own kinematics at every lattice point of the scenario (the UR5,
    tool point = the tip's origin): the distance from the tool point to ``obj``."""
    from graspcert.reference.urdf import BUILTIN_ARMS, builtin_path
    from graspcert.verifier.world.urdf_reader import parse_urdf
    _, base, tip = BUILTIN_ARMS["ur5"]
    arm = parse_urdf(builtin_path("ur5").read_bytes(), base, tip)
    sp = data["space"]
    axes = [np.linspace(lo, hi, n) for lo, hi, n in
            zip(sp["lower"], sp["upper"], sp["points"], strict=True)]
    q = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, len(axes))
    _, pos = arm.tip_frame(q)
    return np.asarray(np.linalg.norm(pos - np.array(obj), axis=1))


@pytest.mark.parametrize(("obj", "tol"), [([2.6, 0.0, 0.3], 0.08), ([0.6, 0.0, 0.6], 0.01),
                                          ([0.55, 0.1, 0.35], 0.005)])
def test_empty_b_t_says_how_near_the_tool_gets(obj: list[float], tol: float) -> None:
    from graspcert.authoring import template
    data = tomllib.loads(template("urdf", "x", "x.toml"))
    data["targets"]["object"], data["targets"]["tolerance"] = obj, tol
    with pytest.raises(ScenarioError) as e:
        parse(data)
    msg = str(e.value)
    assert msg.startswith("targets: the target list B_T is empty: ") and "\n" not in msg
    true_min = float(_ur5_tool_distances(data, obj).min())
    assert true_min > tol  # the scene is what the test says
    m = re.search(r"comes to the object is ([0-9.e+-]+) m, over the ([0-9,]+) config", msg)
    if m:  # a configuration examined: its distance, never below the true nearest
        assert float(m.group(1)) >= true_min * (1 - 1e-3)
        assert int(m.group(2).replace(",", "")) >= 1
    else:  # every prefix dropped: a lower bound on every distance, above the tolerance
        # (printed to 4 digits: the walk's balls drop a prefix as soon as it is out of
        # reach, so the bound can round to the tolerance itself)
        b = re.search(r"stays at least ([0-9.e+-]+) m from the object", msg)
        assert b, msg
        assert tol <= float(b.group(1)) <= true_min * (1 + 1e-3)


@pytest.mark.parametrize(("obj", "tol"), [([2.5, 1.1], 0.06), ([0.0, 0.0], 0.05),
                                          ([0.95, 1.1], 0.001)])
def test_empty_b_t_of_a_planar_arm_says_how_near_the_tip_gets(obj: list[float],
                                                               tol: float) -> None:
    data = tomllib.loads((ROOT / "scenarios" / "two-link-reach.toml").read_text())
    data["targets"]["object"], data["targets"]["tolerance"] = obj, tol
    sp, links = data["space"], data["robot"]["links"]
    a, b = (np.linspace(lo, hi, n) for lo, hi, n in
            zip(sp["lower"], sp["upper"], sp["points"], strict=True))
    q0, q1 = np.meshgrid(a, b, indexing="ij")
    x = links[0] * np.cos(q0) + links[1] * np.cos(q0 + q1)
    y = links[0] * np.sin(q0) + links[1] * np.sin(q0 + q1)
    true_min = float(np.hypot(x - obj[0], y - obj[1]).min())
    assert true_min > tol  # the scene is what the test says: no grasp
    with pytest.raises(ScenarioError) as e:
        parse(data)
    msg = str(e.value)
    assert msg.startswith("targets: the target list B_T is empty: ") and "\n" not in msg
    m = re.search(r"the nearest the tip comes to the object is ([0-9.e+-]+), over all "
                  r"3,721 configurations", msg)
    assert m is not None, msg
    assert float(m.group(1)) == pytest.approx(true_min, rel=1e-3)
