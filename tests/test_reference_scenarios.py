"""Table tests: each built-in scenario's expected claim and the shape of its run;
the stored example traces equal a fresh run byte for byte and follow the schema."""

from __future__ import annotations

import gzip
from pathlib import Path

import jsonschema
import pytest

import graspcert
import scenarios
from traces.io import read_all, schema

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = ROOT / "traces" / "examples"

# name -> (claim, what the run must show)
EXPECTED = {
    "two-link-reach": ("grasped", lambda t: t["path_changes"] == 0 and t["plans"] == 1),
    "two-link-detour": ("grasped", lambda t: t["path_changes"] >= 3),
    "colliding-object": ("cannot-grasp", lambda t: t["targets_left"] == 0),
    "walled-target": ("cannot-grasp", lambda t: t["path_changes"] >= 10),
    "sealed-start": ("cannot-grasp", lambda t: t["path_changes"] >= 5),
    "three-link-clutter": ("grasped", lambda t: t["path_changes"] >= 5),
    "four-joint-maze": ("grasped", lambda t: t["path_changes"] >= 50),
    "six-joint-giga": ("grasped", lambda t: t["path_changes"] >= 50),
}


def test_every_builtin_has_an_expectation() -> None:
    assert sorted(EXPECTED) == scenarios.names()
    assert len(EXPECTED) >= 8


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_builtin_claim(name: str, tmp_path: Path) -> None:
    claim, shape = EXPECTED[name]
    res = graspcert.run(graspcert.load_scenario(name), tmp_path / "t.jsonl")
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
    assert {p.stem for p in EXAMPLES.glob("*.jsonl")} == set(scenarios.names()) - {"six-joint-giga"}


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
    from reference.scenario import parse

    recs = read_all(EXAMPLES / "walled-target.jsonl")
    sc = parse(recs[0]["scenario"])
    graspcert.run(sc, tmp_path / "again.jsonl")
    again = (tmp_path / "again.jsonl").read_bytes()
    assert again == (EXAMPLES / "walled-target.jsonl").read_bytes()
