"""The honest sweep as a test: no honest run is REJECTED, and its claim is the true one.

The benchmark (``benchmarks/honest_sweep.py``) runs the sweep's 1,300 seeds; this test
runs a sample of them: the first three seeds of each of the sweep's 23 families
(:data:`FAMILIES`: ``cspace n`` for 2 to 6 joints, ``arm n links, <limits>,
self-collision on|off`` for 2 to 4 links, limits ``±π``, ``part π`` and ``no π``), 69
scenes among seeds 0 to 181 (:data:`SAMPLE`; a test below checks that it is that).
Each scene (``graspcert.campaigns.scenes.honest_scene``: every one loads) is run by the
reference and its trace checked by the verifier with ground truth; the trace must be
ACCEPTED. Where the lattice is small enough for the omniscient oracle
(``tests.support.oracle.reaches_a_target``, a breadth-first search of q0's truly free
component that stops at the first target: at most ORACLE_POINTS points and ORACLE_EDGES
point-neighbour pairs, which leaves out only the larger 5- and 6-joint lattices with full
adjacency, about 8 % of the scenes), the claim must also be the oracle's: grasped exactly
when some initial target lies in q0's truly free component.
"""

from __future__ import annotations

import functools
import hashlib
import json
import math
import tomllib
from collections import Counter, defaultdict
from pathlib import Path

import pytest
from hypothesis import given, settings

import graspcert
from graspcert import verifier
from graspcert.campaigns.scenes import (
    PI,
    Spec,
    family,
    honest_draws,
    honest_kind,
    honest_scene,
    lattice_size,
    limits_label,
)
from graspcert.campaigns.toml_out import dumps
from graspcert.reference.scenario import parse
from tests.support.oracle import reaches_a_target
from tests.support.strategies import honest_scenes

PER_FAMILY = 3
FAMILIES = frozenset(
    [f"cspace {n}" for n in range(2, 7)]
    + [f"arm {n} links, {lim}, self-collision {sc}" for n in (2, 3, 4)
       for lim in ("±π", "part π", "no π") for sc in ("on", "off")])
# the first PER_FAMILY seeds of each family (test_sample_is_the_first_seeds_of_each_family)
SAMPLE = (0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20, 21, 22,
          23, 24, 25, 26, 27, 28, 29, 30, 31, 33, 34, 35, 37, 38, 40, 41, 42, 44, 47, 48, 50,
          51, 52, 53, 56, 61, 63, 64, 65, 77, 78, 79, 81, 83, 84, 86, 92, 95, 96, 97, 98,
          113, 126, 129, 134, 181)
# SHA-256 of the first 100 scenes as canonical JSON: a change to any drawn value, to the
# stream or to which draws the loader refuses changes it (then say so in the change: the
# benchmark's results and a seed named in a report no longer reproduce)
FIRST_100 = "813f3092ff5528be3875ed04d31bac45948861141b96c4c56172761c2c9838c5"
ORACLE_POINTS = 5000
ORACLE_EDGES = 200_000  # points x neighbours per point
MIX_SEEDS = range(500)  # the first 500 of the benchmark's default sweep (1300)
# the tests of the generator share one worker, so that they draw MIX_SEEDS once
GENERATOR = pytest.mark.xdist_group("honest-generator")


@functools.cache
def _mix() -> tuple[Spec, ...]:
    """The scenes of MIX_SEEDS, drawn once per process (each draw asks the loader)."""
    return tuple(honest_scene(s) for s in MIX_SEEDS)


def _oracle_fits(spec: Spec) -> bool:
    space = spec["space"]
    n = len(space["points"])
    neighbours = 3**n - 1 if space["adjacency"] == "full" else 2 * n
    size = lattice_size(spec)
    return size <= ORACLE_POINTS and size * neighbours <= ORACLE_EDGES


def _violations(report: verifier.Report) -> str:
    return "\n".join(f"  {v.invariant}/{v.check} at seq {v.seq}: {v.message}"
                     for v in report.violations[:5])


@pytest.mark.parametrize("seed", SAMPLE)
def test_honest_scene_accepted_and_claim_true(seed: int, tmp_path: Path) -> None:
    spec = honest_scene(seed)
    fam = family(spec)
    sc = parse(spec)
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


@GENERATOR
def test_sample_is_the_first_seeds_of_each_family() -> None:
    """SAMPLE is what the module docstring says: every family, its first seeds."""
    first: dict[str, list[int]] = defaultdict(list)
    for seed, spec in enumerate(_mix()[:max(SAMPLE) + 1]):
        if len(first[family(spec)]) < PER_FAMILY:
            first[family(spec)].append(seed)
    assert set(first) == FAMILIES
    expect = tuple(sorted(s for seeds in first.values() for s in seeds))
    assert expect == SAMPLE, f"SAMPLE should be {expect}"


@GENERATOR
def test_first_scenes_are_pinned() -> None:
    """The first 100 seeds give the scenes they gave when FIRST_100 was written."""
    text = json.dumps(list(_mix()[:100]), sort_keys=True)
    assert hashlib.sha256(text.encode()).hexdigest() == FIRST_100


@GENERATOR
def test_scene_is_a_function_of_the_seed_and_round_trips() -> None:
    for seed in range(100):
        spec = honest_scene(seed)
        assert spec == _mix()[seed]
        assert json.loads(json.dumps(spec)) == spec
        assert tomllib.loads(dumps(spec)) == spec, seed
        assert spec["name"] == f"sweep-{seed}"
        assert spec["robot"]["kind"] == honest_kind(seed)


def test_a_refused_draw_is_drawn_again_from_the_same_stream() -> None:
    """A seed whose first draw the loader refuses keeps its kind and gets the next draw
    the loader takes; the loader's message says why the first was refused."""
    redrawn = [(s, spec, why) for s in range(60) for spec, why in [honest_draws(s)] if why]
    assert redrawn, "some of the first 60 seeds are redrawn"
    for seed, spec, why in redrawn:
        assert all(w.startswith(("start.q:", "targets:")) for w in why), why
        assert spec["robot"]["kind"] == honest_kind(seed)
        parse(spec)


@GENERATOR
def test_scene_mix_covers_the_families() -> None:
    specs = _mix()
    arms = [s for s in specs if s["robot"]["kind"] == "planar-arm"]
    cspace = [s for s in specs if s["robot"]["kind"] == "cspace"]
    assert set(Counter(family(s) for s in specs)) == FAMILIES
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
@given(spec=honest_scenes)
def test_loader_takes_every_scene(spec: Spec) -> None:
    """Any seed's scene loads (the generator draws again while the loader refuses)."""
    sc = parse(spec)
    assert sc.name == spec["name"] and sc.targets
