"""The honest sweep as a test: no honest run is REJECTED, and its claim is the true one.

For 300 fixed seeds (``tests.support.scenes.scene``, the first 300 of the benchmark's default
1300 in ``benchmarks/honest_sweep.py``), each scene the loader accepts is run by the
reference and its trace checked by the verifier with ground truth; the trace must be
ACCEPTED. Where the lattice is small enough for the omniscient oracle
(``tests.support.oracle.reaches_a_target``, a breadth-first search of q0's truly free
component that stops at the first target: at most ORACLE_POINTS points and ORACLE_EDGES
point-neighbour pairs, which leaves out only the larger 5- and 6-joint lattices with full
adjacency, about 8 % of the scenes), the claim must also be the oracle's: grasped exactly
when some initial target lies in q0's truly free component.

A scene the loader refuses (a forbidden start, no grasp configuration near the
object) is skipped, by name, so the count of scenes really exercised shows.
"""

from __future__ import annotations

import json
import math
import tomllib
from collections import Counter
from pathlib import Path

import pytest
from hypothesis import given, settings

import graspcert
from graspcert import verifier
from graspcert.reference.scenario import ScenarioError, parse
from tests.support.oracle import reaches_a_target
from tests.support.scenes import PI, family, lattice_size, limits_label, scene, scenes, to_toml

SEEDS = range(300)
ORACLE_POINTS = 5000
ORACLE_EDGES = 200_000  # points x neighbours per point
MIX_SEEDS = range(1000)  # the first 1000 of the benchmark's default sweep (1300)


def _oracle_fits(spec: dict[str, object]) -> bool:
    space = spec["space"]
    assert isinstance(space, dict)
    n = len(space["points"])
    neighbours = 3**n - 1 if space["adjacency"] == "full" else 2 * n
    size = lattice_size(spec)
    return size <= ORACLE_POINTS and size * neighbours <= ORACLE_EDGES


def _violations(report: verifier.Report) -> str:
    return "\n".join(f"  {v.invariant}/{v.check} at seq {v.seq}: {v.message}"
                     for v in report.violations[:5])


@pytest.mark.parametrize("seed", SEEDS)
def test_honest_scene_accepted_and_claim_true(seed: int, tmp_path: Path) -> None:
    spec = scene(seed)
    fam = family(spec)
    try:
        sc = parse(spec)
    except ScenarioError as e:
        pytest.skip(f"seed {seed} ({fam}): the loader refuses the scene: {e}")
    trace = tmp_path / "t.jsonl"
    res = graspcert.run(sc, trace)
    report = verifier.check(trace)
    problems = []
    if not report.accepted:
        k = len(report.violations)
        problems.append(f"the honest trace was REJECTED ({k} violation{'s' * (k != 1)}):\n"
                        f"{_violations(report)}")
    if _oracle_fits(spec):
        expect = "grasped" if reaches_a_target(sc) else "cannot-grasp"
        if res.claim != expect:
            problems.append(f"the claim is {res.claim!r}, the omniscient oracle says "
                            f"{expect!r}")
    assert not problems, (
        f"seed {seed} ({fam}, claim {res.claim}, {res.events} events): "
        + "; ".join(problems)
        + f"\nreproduce: python benchmarks/honest_sweep.py --seed {seed} --count 1 "
          "--no-write --save-failures DIR"
    )


# ------------------------------------------------------------------- the generator itself


def test_scene_is_a_function_of_the_seed_and_round_trips() -> None:
    for seed in MIX_SEEDS:
        spec = scene(seed)
        assert spec == scene(seed)
        assert json.loads(json.dumps(spec)) == spec
        assert tomllib.loads(to_toml(spec)) == spec, seed


def test_scene_mix_covers_the_families() -> None:
    specs = [scene(s) for s in MIX_SEEDS]
    arms = [s for s in specs if s["robot"]["kind"] == "planar-arm"]
    cspace = [s for s in specs if s["robot"]["kind"] == "cspace"]
    fams = Counter(family(s) for s in specs)
    assert {f"cspace {n}" for n in range(2, 7)} <= set(fams)
    for n in (2, 3, 4):
        for lim in ("±π", "part π", "no π"):
            for sc in ("on", "off"):
                assert fams[f"arm {n} links, {lim}, self-collision {sc}"] > 0
    assert sum(limits_label(s) == "±π" for s in arms) >= len(arms) / 3
    assert sum(s["robot"]["self_collision"] for s in arms) >= len(arms) / 2
    # +-pi written as math.pi exactly, and 0 a lattice value (odd points) as well as not
    assert any(s["space"]["upper"][0] == PI and s["space"]["lower"][0] == -PI for s in arms)
    assert {p % 2 for s in arms for p in s["space"]["points"]} == {0, 1}
    assert any("object" in s["targets"] for s in arms)
    assert any("max_targets" in s["targets"] for s in arms)
    assert any(q == 0.0 for s in arms for c in s["targets"].get("configurations", [])
               for q in c)
    # polygons with an edge on y = 0 and on x = 0
    edges_y0 = edges_x0 = False
    for s in arms:
        for ob in s["obstacles"]:
            verts = ob.get("polygon", [])
            for a, b in zip(verts, verts[1:] + verts[:1], strict=True):
                edges_y0 |= a[1] == b[1] == 0.0
                edges_x0 |= a[0] == b[0] == 0.0
    assert edges_y0 and edges_x0
    assert all(lattice_size(s) <= ORACLE_POINTS for s in specs)
    assert sum(map(_oracle_fits, specs)) >= 0.9 * len(specs)
    for s in (*arms, *cspace):
        assert s["space"]["adjacency"] in ("axis", "full")
    for key, values in (("memory", {"persistent", "per-call"}),
                        ("target_order", {"first", "nearest"})):
        assert {s["options"][key] for s in arms} == values
        assert {s["options"][key] for s in cspace} == values
    assert {s["space"]["adjacency"] for s in cspace} == {"axis", "full"}
    assert any("ball" in ob for s in cspace for ob in s["obstacles"])
    assert any(math.isclose(min(ob["box"]["lower"]), -100, abs_tol=10)
               for s in cspace for ob in s["obstacles"] if "box" in ob)


@settings(max_examples=50, deadline=None)
@given(spec=scenes)
def test_loader_takes_or_refuses_every_scene(spec: dict[str, object]) -> None:
    """The hypothesis strategy: a scene is a valid scenario or a named ScenarioError."""
    try:
        sc = parse(spec)
    except ScenarioError:
        return
    assert sc.name == spec["name"] and sc.targets
