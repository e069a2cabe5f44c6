"""Table tests: each built-in scenario's expected claim and the shape of its run;
the stored example traces equal a fresh run byte for byte and follow the schema."""

from __future__ import annotations

import contextlib
import gzip
import re
import subprocess
import sys
import warnings
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import jsonschema
import numpy as np
import pytest

import graspcert
from graspcert import scenarios, verifier
from graspcert.reference.scenario import ScenarioError, load, parse
from graspcert.traces.io import read_all, schema
from tests.support import EXAMPLES, ROOT, edited, subprocess_env
from tests.support.traces import builtin

# name -> (claim, what the run must show)
EXPECTED = {
    "two-link-reach": ("grasped", lambda t: t["path_changes"] == 0 and t["plans"] == 1),
    "two-link-detour": ("grasped", lambda t: t["path_changes"] >= 3),
    "colliding-object": ("cannot-grasp", lambda t: t["targets_left"] == 0),
    "walled-target": ("cannot-grasp", lambda t: t["path_changes"] >= 10),
    "sealed-start": ("cannot-grasp", lambda t: t["path_changes"] >= 5),
    "three-link-clutter": ("grasped", lambda t: t["path_changes"] >= 5),
    "four-joint-maze": ("grasped", lambda t: t["path_changes"] >= 50),
    "six-joint-giga": ("grasped", lambda t: t["path_changes"] >= 3 and t["moves"] <= 60),
    # spatial arms from URDF (tests/reference/test_spatial_scenarios.py has more)
    "panda-shelf": ("grasped", lambda t: t["path_changes"] >= 1),
    "ur5-enclosed": ("cannot-grasp", lambda t: t["path_changes"] >= 10),
    "ur5-self-collision": ("cannot-grasp", lambda t: t["path_changes"] >= 10),
    "ur5-bottles": ("cannot-grasp", lambda t: t["path_changes"] >= 3 and t["targets_left"] == 0),
    # vendors' arms as example-robot-data installs them (the robots extra): meshes, SRDFs
    "panda-vendor-shelf": ("grasped", lambda t: t["path_changes"] >= 1),
    "ur5-vendor-wall": ("grasped", lambda t: t["path_changes"] >= 1),
}

# built-ins without a stored example trace: six-joint-giga's trace is about 1 MB,
# panda-shelf takes seconds to load (its B_T walk) and carries the Panda's URDF, and
# the vendors' arms' traces would carry the vendors' mesh files (which reach this
# project only as an installed package)
NO_EXAMPLE = {"six-joint-giga", "panda-shelf", "panda-vendor-shelf", "ur5-vendor-wall"}


def test_every_builtin_has_an_expectation() -> None:
    assert sorted(EXPECTED) == scenarios.names()
    assert len(EXPECTED) >= 11


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_builtin_claim(name: str, tmp_path: Path) -> None:
    claim, shape = EXPECTED[name]
    res = graspcert.run(builtin(name), tmp_path / "t.jsonl")
    end = read_all(tmp_path / "t.jsonl")[-1]
    assert end["type"] == "end"
    assert res.claim == claim == end["claim"]
    assert shape(end["totals"]), end["totals"]


def _kinds(path: Path) -> list[str]:
    return [r["type"] for r in read_all(path)]


def test_colliding_object_is_emptied_by_procedure1() -> None:
    recs = read_all(EXAMPLES / "colliding-object.jsonl")
    removed = sum(len(r["removed"]) for r in recs if r["type"] == "procedure1")
    assert removed == len(recs[0]["targets"])
    assert "procedure2" not in _kinds(EXAMPLES / "colliding-object.jsonl")


def test_walled_target_drops_targets_with_certificates_on_the_target_side() -> None:
    recs = read_all(EXAMPLES / "walled-target.jsonl")
    certs = [r["certificate"] for r in recs if r["type"] == "plan" and r["result"] == "unreachable"]
    assert certs and all(c["contains"] == "target" for c in certs)
    assert sum(r["type"] == "procedure2" for r in recs) == len(certs)


def test_sealed_start_certificate_is_on_the_robot_side() -> None:
    recs = read_all(EXAMPLES / "sealed-start.jsonl")
    certs = [r["certificate"] for r in recs if r["type"] == "plan" and r["result"] == "unreachable"]
    assert certs and all(c["contains"] == "start" for c in certs)
    assert len(certs) == len(recs[0]["targets"])


def test_six_joint_lattice_is_a_billion_points() -> None:
    sc = graspcert.load_scenario("six-joint-giga")
    assert sc.lattice.size == 32**6 > 10**9


@pytest.mark.parametrize("path", sorted(EXAMPLES.glob("*.jsonl")), ids=lambda p: p.stem)
def test_example_trace_regenerates_byte_for_byte(path: Path, tmp_path: Path) -> None:
    out = tmp_path / path.name
    graspcert.run(graspcert.load_scenario(path.stem), out)
    assert out.read_bytes() == path.read_bytes(), (
        f"{path.name} differs from a fresh run: if the change is intended, "
        "run python scripts/regen_examples.py"
    )


def test_examples_cover_the_small_builtins() -> None:
    assert {p.stem for p in EXAMPLES.glob("*.jsonl")} == set(scenarios.names()) - NO_EXAMPLE


@pytest.mark.parametrize("path", sorted(EXAMPLES.glob("*.jsonl")), ids=lambda p: p.stem)
def test_example_traces_follow_the_schema(path: Path) -> None:
    v = jsonschema.Draft202012Validator(schema())
    recs = read_all(path)
    for r in recs:
        v.validate(r)
    assert recs[0]["type"] == "header" and recs[-1]["type"] == "end"


def test_gzip_trace_is_deterministic_and_readable(tmp_path: Path) -> None:
    sc = graspcert.load_scenario("two-link-detour")
    a, b = tmp_path / "a.jsonl.gz", tmp_path / "b.jsonl.gz"
    graspcert.run(sc, a)
    graspcert.run(sc, b)
    assert a.read_bytes() == b.read_bytes()
    assert gzip.decompress(a.read_bytes()) == (EXAMPLES / "two-link-detour.jsonl").read_bytes()


def test_trace_header_rebuilds_the_same_run(tmp_path: Path) -> None:
    """A trace is self-contained: its header's scenario re-runs to the same trace."""
    from graspcert.reference.scenario import parse

    recs = read_all(EXAMPLES / "walled-target.jsonl")
    sc = parse(recs[0]["scenario"])
    graspcert.run(sc, tmp_path / "again.jsonl")
    again = (tmp_path / "again.jsonl").read_bytes()
    assert again == (EXAMPLES / "walled-target.jsonl").read_bytes()


# ------------------------------------------------------------ path changes as documented


def _documented_path_changes(text: str) -> list[tuple[bool, int]]:
    """(is "about", N) for every "N path changes" / "about N path changes" in a text."""
    flat = re.sub(r"\s+", " ", text)
    return [(bool(m.group(1)), int(m.group(2)))
            for m in re.finditer(r"(about )?(\d+) path changes", flat)]


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_documented_path_changes_match_the_run(name: str, tmp_path: Path) -> None:
    """The description (`graspcert scenarios`) and docs/scenarios.md say what the run does."""
    sc = builtin(name)
    docs = (ROOT / "docs" / "scenarios.md").read_text(encoding="utf-8")
    row = next(line for line in docs.splitlines() if line.startswith(f"| `{name}`"))
    claims = _documented_path_changes(sc.spec["description"]) + _documented_path_changes(row)
    if not claims:
        return
    graspcert.run(sc, tmp_path / "t.jsonl")
    actual = read_all(tmp_path / "t.jsonl")[-1]["totals"]["path_changes"]
    for about, n in claims:
        assert (abs(n - actual) <= actual // 10) if about else n == actual, (name, n, actual)


def test_six_joint_giga_says_4_path_changes() -> None:
    sc = graspcert.load_scenario("six-joint-giga")
    assert _documented_path_changes(sc.spec["description"]) == [(False, 4)]


# ------------------------------------------------------------ extreme numbers

CSPACE: dict[str, Any] = {
    "name": "t",
    "space": {"lower": [0.0, 0.0], "upper": [4.0, 4.0], "points": [41, 41]},
    "robot": {"kind": "cspace"},
    "obstacles": [{"box": {"lower": [1.0, 1.0], "upper": [2.0, 1.1]}},
                  {"ball": {"center": [3.0, 1.0], "radius": 0.3}}],
    "sensor": {"radius": 0.15},
    "start": {"q": [0.5, 0.5]},
    "targets": {"configurations": [[3.5, 3.5], [0.5, 3.0]]},
}
ARM: dict[str, Any] = {
    "name": "a",
    "space": {"lower": [-3.0, -3.0], "upper": [3.0, 3.0], "points": [61, 61]},
    "robot": {"kind": "planar-arm", "links": [1.0, 0.8], "base": [0.0, 0.0]},
    "obstacles": [{"circle": {"center": [0.0, 1.5], "radius": 0.3}},
                  {"polygon": [[1.2, -0.6], [1.6, -0.6], [1.6, -0.2]]}],
    "sensor": {"radius": 0.25},
    "start": {"q": [0.0, 0.0]},
    "targets": {"object": [0.9, 1.1], "tolerance": 0.06},
}


def _with(base: dict[str, Any], *changes: tuple[str, Any]) -> dict[str, Any]:
    """A copy of base with dotted keys set ("obstacles.0.box.lower.1")."""
    return edited(base, *changes)


@contextlib.contextmanager
def _no_float_trouble() -> Iterator[None]:
    """Any RuntimeWarning, and any float overflow, invalid operation or division by
    zero in NumPy, is an error."""
    with warnings.catch_warnings(), np.errstate(over="raise", invalid="raise", divide="raise"):
        warnings.simplefilter("error")
        yield


BEYOND = [
    # every number is refused beyond the verifier's limit |x| <= 1e100
    ("space.lower.0", -1e308, CSPACE, "space.lower[0]: -1e+308 is beyond the limit |x| <= 1e100"),
    ("space.upper.0", 1e300, CSPACE, "space.upper[0]: 1e+300 is beyond the limit |x| <= 1e100"),
    ("space.upper.1", 10**400, CSPACE, "space.upper[1]: 10000000... (an integer of 401 digits) "
     "is beyond the limit"),
    ("space.upper.1", 2 * 10**100, CSPACE, "space.upper[1]: 2" + "0" * 7),
    ("obstacles.0.box.lower.0", -1.1e100, CSPACE, "obstacles[0].box.lower[0]: -1.1e+100 is beyond"),
    ("obstacles.0.box.upper.1", 1e300, CSPACE, "obstacles[0].box.upper[1]: 1e+300 is beyond"),
    ("obstacles.1.ball.center.0", 1e200, CSPACE, "obstacles[1].ball.center[0]: 1e+200 is beyond"),
    ("obstacles.1.ball.radius", 1e308, CSPACE, "obstacles[1].ball.radius: 1e+308 is beyond"),
    ("sensor.radius", 1e300, CSPACE, "sensor.radius: 1e+300 is beyond"),
    ("start.q.0", 1e308, CSPACE, "start.q[0]: 1e+308 is beyond"),
    ("targets.configurations.1.1", -1e308, CSPACE,
     "targets.configurations[1][1]: -1e+308 is beyond"),
    ("robot.links.1", 1e308, ARM, "robot.links[1]: 1e+308 is beyond"),
    ("robot.base.0", 1e308, ARM, "robot.base[0]: 1e+308 is beyond"),
    ("obstacles.0.circle.center.1", 1e308, ARM, "obstacles[0].circle.center[1]: 1e+308 is beyond"),
    ("obstacles.0.circle.radius", 1e101, ARM, "obstacles[0].circle.radius: 1e+101 is beyond"),
    ("obstacles.1.polygon", [[1e308, 1e308], [-1e308, 1e308], [0, -1e308]], ARM,
     "obstacles[1].polygon[0][0]: 1e+308 is beyond"),
    ("obstacles.1.polygon", [[1e150, 1e150], [-1e150, 1e150], [0, -1e150]], ARM,
     "obstacles[1].polygon[0][0]: 1e+150 is beyond"),
    ("targets.object.0", 1e308, ARM, "targets.object[0]: 1e+308 is beyond"),
    ("targets.tolerance", 1e300, ARM, "targets.tolerance: 1e+300 is beyond"),
    # an integer no float64 stands for (the verifier refuses it too)
    ("space.upper.1", 2**53 + 1, CSPACE,
     "space.upper[1]: the integer 9007199254740993 has no exact float64 value"),
    # too small for float64 arm geometry
    ("robot.links.0", 1e-300, ARM, "robot.links[0]: 1e-300 is shorter than 1e-100"),
    # degenerate polygons
    ("obstacles.1.polygon", [[2, 2], [2.5, 2], [3, 2]], ARM,
     "obstacles[1].polygon: the polygon has zero area"),
    ("obstacles.1.polygon", [[0.1, 0.1], [0.2, 0.2], [0.3, 0.3]], ARM,
     "obstacles[1].polygon: the polygon has zero area"),
    ("obstacles.1.polygon", [[2, 2], [2, 2], [2.5, 2], [2, 2.5]], ARM,
     "obstacles[1].polygon[1]: repeats vertex 0"),
    ("obstacles.1.polygon", [[2, 2], [2.5, 2], [2, 2.5], [2, 2]], ARM,
     "obstacles[1].polygon[3]: repeats vertex 0 (a polygon closes itself"),
    ("obstacles.1.polygon", [[2, 2], [2.5, 2.5], [2.5, 2], [2, 2.5]], ARM,
     "obstacles[1].polygon: the polygon is not simple"),
]


@pytest.mark.parametrize(("key", "value", "base", "needle"), BEYOND,
                         ids=[f"{b[0]}={b[1]!r:.20}" for b in BEYOND])
def test_extreme_number_is_refused_on_one_line(key: str, value: Any, base: dict[str, Any],
                                               needle: str) -> None:
    with _no_float_trouble(), pytest.raises(ScenarioError) as e:
        parse(_with(base, (key, value)))
    assert needle in str(e.value) and "\n" not in str(e.value), str(e.value)


RUNS = [
    # (what, scenario, claim): near the limit and tiny, each computed without overflow
    ("box far beyond X", _with(CSPACE, ("obstacles.0.box.lower", [-1e20, 1.0]),
                               ("obstacles.0.box.upper", [1e20, 1.1])), "cannot-grasp"),
    ("box at the limit", _with(CSPACE, ("obstacles.0.box.lower", [-1e100, 1.0]),
                               ("obstacles.0.box.upper", [1e100, 1.1])), "cannot-grasp"),
    ("step 1e-300", _with(CSPACE, ("space.upper", [1e-300, 4.0]), ("start.q", [0.0, 0.5]),
                          ("targets.configurations", [[1e-300, 3.5]])), "grasped"),
    ("subnormal step", _with(CSPACE, ("space.upper", [5e-324 * 80, 4.0]),
                             ("start.q", [0.0, 0.5]),
                             ("targets.configurations", [[5e-324 * 80, 3.5]])), "grasped"),
    ("huge lattice, huge radius", _with(
        CSPACE, ("space.lower", [-1e100, 0.0]), ("space.upper", [1e100, 4.0]),
        ("space.points", [3, 41]), ("sensor.radius", 1e100), ("start.q", [-1e100, 0.5]),
        ("obstacles.1.ball", {"center": [1e100, 1e100], "radius": 1e100}),
        ("targets.configurations", [[1e100, 3.5], [0.0, 3.0]])), "grasped"),
    ("tiny ball", _with(CSPACE, ("obstacles.1.ball.radius", 1e-100)), "grasped"),
    ("start value 1e-300", _with(CSPACE, ("start.q", [1e-300, 0.5])), "grasped"),
    ("polygon at the limit, far off", _with(
        ARM, ("obstacles.1.polygon", [[1e100, 1e100], [-1e100, 1e100], [0, 5e99]])), "grasped"),
    ("circle at the limit", _with(ARM, ("obstacles.0.circle.center", [1e100, 0.0])), "grasped"),
    ("links and tolerance at the limit", _with(
        ARM, ("robot.links", [1e100, 1e100]), ("targets.tolerance", 1e100)), "grasped"),
    ("joint limits at the limit", _with(
        ARM, ("space.lower", [-1e100, -3.0]), ("space.upper", [1e100, 3.0]),
        ("space.points", [3, 61]), ("sensor.radius", 1e100),
        ("targets", {"configurations": [[0.0, 1.2], [1e100, 1.2]]})), "grasped"),
    ("shortest links", _with(ARM, ("robot.links", [1e-100, 1e-100]), ("obstacles", []),
                             ("targets.object", [0.0, 0.0])), "grasped"),
]


@pytest.mark.parametrize(("what", "data", "claim"), RUNS, ids=[r[0] for r in RUNS])
def test_extreme_numbers_run_without_overflow(what: str, data: dict[str, Any], claim: str,
                                              tmp_path: Path) -> None:
    with _no_float_trouble():
        res = graspcert.run(parse(data), tmp_path / "t.jsonl")
    assert res.claim == claim
    report = verifier.check(tmp_path / "t.jsonl")
    if what in FLOAT_ANGLES:
        # the verifier decides the world exactly, for the decimals the header states; a
        # float64 producer turns the arm through the float next to 1e100, 1.6e83 radians
        # from 10^100, so ground truth may reject its readings (a disagreement about the
        # world only: the run itself checks)
        assert {v.invariant for v in report.violations} <= {"ground-truth"}
        assert verifier.check(tmp_path / "t.jsonl", world=False).accepted
    else:
        assert report.accepted, report.violations[:3]


FLOAT_ANGLES = {"joint limits at the limit"}


def test_polygon_covering_the_workspace_forbids_the_start() -> None:
    """Once: "grasped" with no forbidden point, as float64 orientations overflowed."""
    data = _with(ARM, ("obstacles.1.polygon", [[1e100, 1e100], [-1e100, 1e100], [0, -1e100]]))
    with _no_float_trouble(), pytest.raises(ScenarioError, match=r"start .* is forbidden"):
        parse(data)


def test_integer_too_long_for_python_is_one_line(tmp_path: Path) -> None:
    p = tmp_path / "s.toml"
    p.write_text(f"name = 't'\n[space]\nlower = [{'9' * 5000}]\n")
    with pytest.raises(ScenarioError, match="not valid TOML"):
        load(p)


@pytest.mark.parametrize(("text", "needle"), [
    ('upper = [1e300, 4.0]', "space.upper[0]: 1e+300 is beyond the limit |x| <= 1e100"),
    ('upper = [1e-300, 4.0]', "start.q[0]: 0.5 is outside X"),
])
def test_cli_refuses_extreme_numbers_on_one_line(text: str, needle: str, tmp_path: Path) -> None:
    src = "\n".join([
        'name = "t"', "[space]", "lower = [0.0, 0.0]", text, "points = [41, 41]",
        "[robot]", 'kind = "cspace"', "[[obstacles]]",
        "box = { lower = [1.0, 1.0], upper = [2.0, 1.1] }", "[sensor]", "radius = 0.15",
        "[start]", "q = [0.5, 0.5]", "[targets]", "configurations = [[3.5, 3.5]]", ""])
    (tmp_path / "s.toml").write_text(src)
    r = subprocess.run([sys.executable, "-W", "error", "-m", "graspcert", "run",
                        str(tmp_path / "s.toml"), "-o", str(tmp_path / "t.jsonl")],
                       capture_output=True, text=True, env=subprocess_env(), timeout=120)
    lines = r.stderr.strip().splitlines()
    assert r.returncode == 2 and len(lines) == 1 and needle in lines[0], r.stderr
    assert not (tmp_path / "t.jsonl").exists()
