"""The scene families (campaigns/families.py, docs/campaigns-families.md): pinned golden
scenes, independence of indices, every family's scenes load, run and are ACCEPTED by
the verifier, and the parameters' validation."""

from __future__ import annotations

import hashlib
import json
import math
import subprocess
import sys
import tomllib
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from graspcert import api, verifier
from graspcert.campaigns.families import FAMILIES, FamilyError, Param, generate
from graspcert.campaigns.scenes import Draw
from graspcert.campaigns.toml_out import dumps
from graspcert.reference.scenario import parse
from tests.support import ROOT, subprocess_env

CHEAP = ("cspace-clutter", "planar-clutter")  # generated in milliseconds
SETTINGS = settings(max_examples=25, deadline=None, derandomize=True)


def digest(data: dict[str, Any]) -> str:
    """SHA-256 of the scene as canonical JSON (floats by repr, keys sorted)."""
    return hashlib.sha256(json.dumps(data, sort_keys=True).encode()).hexdigest()


def plain(v: object) -> Iterator[type]:
    """The types of every value in a nested scenario dict."""
    yield type(v)
    if isinstance(v, dict):
        for k, x in v.items():
            yield type(k)
            yield from plain(x)
    elif isinstance(v, list):
        for x in v:
            yield from plain(x)


# ------------------------------------------------------------------ determinism

# (family, seed, index, params) -> SHA-256 of the scene; pinned: a change of any drawn
# value, of the stream or of the order of draws changes these (and then the campaigns
# made with the old code are no longer reproducible: say so in the change).
GOLDEN = {
    ("cspace-clutter", 1, 0, None):
        "9d8d0e99aa01725e0bbf1f563f751f4fa9ffc9f739e3e532dfcf4c8f89290636",
    ("cspace-clutter", 7, 12345, (("min_joints", 5), ("adjacency", "full"))):
        "ceb3603cb55bd5b4e9ed44170b706ced12b0a0296aa30b96dbc7d7ad2795d665",
    ("planar-clutter", 1, 0, None):
        "c66c228ba5273a33ce46342d5a5a986e2be7a56e6d7753c47e6eb7dc71eccea8",
    ("planar-clutter", 3, 42, (("target", "object"), ("max_links", 2))):
        "13349b3269d9358116680331f208833e57018f84873f99b790e0c309805ae9bf",
    ("spatial-shelf", 1, 0, None):
        "e95d0c7ac1ce9a03714ad5a41033b7846704e2b9341e79d9c7cbb5a698871bfc",
    ("spatial-shelf", 2, 5, (("arm", "panda"), ("sides", False))):
        "2e32845e8a5d84991eec6edaccf85c794e7e7aaea8526ff4f39fa1e4cbe9577f",
}


@pytest.mark.parametrize("key", list(GOLDEN), ids=lambda k: f"{k[0]}-{k[1]}-{k[2]}")
def test_golden_scenes(key: tuple[str, int, int, Any]) -> None:
    family, seed, index, params = key
    data = generate(family, seed, index, dict(params or ()))
    assert digest(data) == GOLDEN[key]


def test_golden_readable() -> None:
    """The same pins in words, so that a changed digest can be read."""
    c = generate("cspace-clutter", 1, 0)
    assert c["name"] == "cspace-clutter-s1-00000"
    assert c["space"]["points"] == [8, 8, 8, 8] and c["start"]["q"] == [3.0, 0.0, 7.0, 5.0]
    p = generate("planar-clutter", 1, 0)
    assert p["robot"]["links"] == [0.6, 0.55, 0.7, 0.85]
    assert p["start"]["q"] == [2.0, -2.0, 2.0, -2.0]
    assert p["targets"] == {"object": p["targets"]["object"], "tolerance": 0.135,
                            "max_targets": 20}
    s = generate("spatial-shelf", 1, 0)
    assert s["robot"]["urdf"] == "ur5" and s["targets"]["object"] == [-0.47, -0.14, 0.41]
    assert s["description"] == (
        "spatial-shelf (seed 1, index 0): ur5 (5x5x5x4x3x2 lattice), self-collision on; "
        "a shelf 30 to 55 cm ahead, 66 cm wide, 1 board at [29] cm, top at 80 cm, sides, "
        "2 boxes on the boards; sensor radius 0.6")


def test_same_in_a_fresh_interpreter() -> None:
    """Nothing depends on the process: string hashing (PYTHONHASHSEED), import order or
    what was drawn before give the same scene in another interpreter."""
    code = ("import json, hashlib; from graspcert.campaigns.families import generate; "
            "print(hashlib.sha256(json.dumps(generate('planar-clutter', 1, 0), "
            "sort_keys=True).encode()).hexdigest())")
    for hashseed in ("0", "12345"):
        out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                             check=True, env={**subprocess_env(), "PYTHONHASHSEED": hashseed})
        assert out.stdout.strip() == GOLDEN[("planar-clutter", 1, 0, None)]


@SETTINGS
@given(family=st.sampled_from(CHEAP), seed=st.integers(0, 2**40),
       index=st.integers(0, 10**6))
def test_deterministic_and_named(family: str, seed: int, index: int) -> None:
    a = generate(family, seed, index)
    assert a == generate(family, seed, index)
    assert a["name"] == f"{family}-s{seed}-{index:05d}"
    assert a["description"].startswith(f"{family} (seed {seed}, index {index}): ")


def test_index_independence() -> None:
    """Index i gives the same scene whatever was generated before, in any order; and
    indices and seeds give different scenes."""
    for family in FAMILIES:
        forward = [generate(family, 4, i) for i in range(6)]
        backward = [generate(family, 4, i) for i in reversed(range(6))][::-1]
        assert forward == backward
        assert generate(family, 4, 17) == generate(family, 4, 17)
        bodies = {json.dumps({k: v for k, v in d.items() if k not in ("name", "description")},
                             sort_keys=True) for d in forward}
        assert len(bodies) == len(forward)
        assert generate(family, 5, 0)["obstacles"] != forward[0]["obstacles"]


def test_params_change_the_scene_only_where_they_apply() -> None:
    """A parameter that the family reads changes its scenes; the stream does not
    depend on the parameters' order in the mapping."""
    a = generate("cspace-clutter", 1, 3, {"obstacles": 2, "targets": 3})
    b = generate("cspace-clutter", 1, 3, {"targets": 3, "obstacles": 2})
    assert a == b
    assert len(a["obstacles"]) == 2 and len(a["targets"]["configurations"]) == 3


# -------------------------------------------------------------- scenes are valid


@SETTINGS
@given(family=st.sampled_from(CHEAP), seed=st.integers(0, 2**31),
       index=st.integers(0, 99_999))
def test_scenes_load_and_are_plain_toml_data(family: str, seed: int, index: int) -> None:
    data = generate(family, seed, index)
    assert set(plain(data)) <= {dict, list, str, int, float, bool}
    assert tomllib.loads(dumps(data)) == data  # what tomllib.loads would give
    sc = parse(data)  # the start is free and B_T is not empty, or this raises
    assert sc.name == data["name"] and sc.targets


# (family, params, seed, indices): a handful per family, run by the reference and
# checked by the verifier; between them they show both claims
RUNS = [
    ("cspace-clutter", {}, 1, range(0, 10)),
    ("cspace-clutter", {"adjacency": "full", "min_joints": 3, "max_joints": 3}, 2, range(4)),
    ("planar-clutter", {}, 1, range(0, 8)),
    ("planar-clutter", {"self_collision": False, "adjacency": "full"}, 2, range(3)),
    ("spatial-shelf", {}, 1, range(0, 6)),
    ("spatial-shelf", {"arm": "panda"}, 1, [0, 2, 6, 8]),  # the cheaper ones of 0 .. 9
]


@pytest.mark.parametrize(("family", "params", "seed", "indices"), RUNS,
                         ids=[f"{r[0]}-{i}" for i, r in enumerate(RUNS)])
def test_scenes_run_and_are_accepted(family: str, params: dict[str, object], seed: int,
                                     indices: Sequence[int], tmp_path: Path) -> None:
    claims = set()
    for i in indices:
        data = generate(family, seed, i, params)
        trace = tmp_path / f"{data['name']}.jsonl.gz"
        result = api.run(parse(data), trace)
        report = verifier.check(trace)
        assert report.accepted, (data["name"], [v.message for v in report.violations])
        assert report.ground_truth
        claims.add(result.claim)
    if len(indices) >= 4:
        assert claims == {"grasped", "cannot-grasp"}


def test_params_reach_the_scene() -> None:
    c = generate("cspace-clutter", 9, 1, {"min_joints": 4, "max_joints": 4, "lattice": 81,
                                          "obstacles": 0, "adjacency": "full"})
    assert c["space"]["points"] == [3, 3, 3, 3] and c["obstacles"] == []
    assert c["space"]["adjacency"] == "full"
    assert c["sensor"]["radius"] >= 2.0  # sqrt(4) steps: the diagonal move
    p = generate("planar-clutter", 9, 1, {"min_links": 3, "max_links": 3,
                                          "target": "object", "self_collision": False,
                                          "joint_limit": 2})  # a whole number: a number
    assert len(p["robot"]["links"]) == 3 and not p["robot"]["self_collision"]
    assert "object" in p["targets"] and p["space"]["upper"] == [2.0, 2.0, 2.0]
    q = generate("planar-clutter", 9, 1, {"target": "configurations", "targets": 5})
    assert len(q["targets"]["configurations"]) == 5
    s = generate("spatial-shelf", 9, 1, {"arm": "panda", "sides": False, "items": 0,
                                         "boards": 1})
    assert s["robot"]["urdf"] == "panda" and len(s["space"]["points"]) == 7
    assert len(s["obstacles"]) == 3  # a board, the top and the back
    assert len(generate("spatial-shelf", 9, 1, {"items": 4, "boards": 1})["obstacles"]) == 9


def test_walls_make_free_targets_unreachable(tmp_path: Path) -> None:
    """Walls only (one lattice value thick, some sealed): some scenes cannot grasp
    although every target is free, so the claim rests on the certificates of
    unreachability that the verifier checks."""
    unreachable = 0
    for i in range(3):
        data = generate("cspace-clutter", 3, i, {"wall_share": 1.0, "ball_share": 0.0,
                                                 "obstacles": 3, "max_joints": 3})
        sc = parse(data)
        result = api.run(sc, tmp_path / f"{i}.jsonl")
        assert verifier.check(tmp_path / f"{i}.jsonl").accepted
        free = not sc.world.forbidden(np.array(sc.targets, dtype=np.int64)).any()
        unreachable += result.claim == "cannot-grasp" and free
    assert unreachable >= 2


# ------------------------------------------------------------------- params


def one_line(e: pytest.ExceptionInfo[FamilyError]) -> str:
    msg = str(e.value)
    assert "\n" not in msg and msg
    return msg


@pytest.mark.parametrize(("family", "params", "needles"), [
    ("cspace-clutter", {"max_joints": 7}, ["cspace-clutter", "'max_joints'",
                                           "a whole number from 2 to 6", "got 7"]),
    ("cspace-clutter", {"max_joints": 3.0}, ["'max_joints'", "whole number", "3.0"]),
    ("cspace-clutter", {"obstacles": True}, ["'obstacles'", "from 0 to 40", "True"]),
    ("cspace-clutter", {"sensor": "2"}, ["'sensor'", "a number from 1 to 8", "'2'"]),
    ("cspace-clutter", {"sensor": math.nan}, ["'sensor'", "nan"]),
    ("cspace-clutter", {"lattice": 10**400}, ["'lattice'", "from 64 to 1000000"]),
    ("cspace-clutter", {"adjacency": "diagonal"}, ["'adjacency'", 'one of "axis", "full"']),
    ("cspace-clutter", {"obstacle": 3}, ["unknown parameter 'obstacle'", "obstacles"]),
    ("cspace-clutter", {"min_joints": 5, "max_joints": 3}, ["'min_joints' (5)",
                                                            "'max_joints' (3)"]),
    ("cspace-clutter", {"ball_share": 0.75, "wall_share": 0.5}, ["'ball_share' (0.75)",
                                                                 "at most 1"]),
    ("planar-clutter", {"max_links": 5}, ["planar-clutter", "'max_links'", "2 to 4"]),
    ("planar-clutter", {"self_collision": 1}, ["'self_collision'", "true or false"]),
    ("planar-clutter", {"tolerance": 0.0}, ["'tolerance'", "from 0.005 to 0.5"]),
    ("spatial-shelf", {"arm": "kuka"}, ["spatial-shelf", "'arm'", '"ur5", "panda"']),
    ("spatial-shelf", {"boards": 0}, ["'boards'", "from 1 to 4", "got 0"]),
])
def test_bad_params_one_line(family: str, params: dict[str, object],
                             needles: list[str]) -> None:
    with pytest.raises(FamilyError) as e:
        generate(family, 1, 0, params)
    msg = one_line(e)
    for needle in needles:
        assert needle in msg, msg


@pytest.mark.parametrize(("args", "needle"), [
    (("rocks", 1, 0), "unknown family 'rocks' (known: cspace-clutter, planar-clutter, "
                      "spatial-shelf)"),
    (("cspace-clutter", -1, 0), "seed must be a whole number >= 0, got -1"),
    (("cspace-clutter", 1, True), "index must be a whole number >= 0, got True"),
    (("cspace-clutter", 1, 2.0), "index must be a whole number >= 0, got 2.0"),
])
def test_bad_family_seed_index(args: tuple[Any, int, Any], needle: str) -> None:
    with pytest.raises(FamilyError) as e:
        generate(*args)
    assert needle in one_line(e)


def test_is_a_value_error() -> None:
    assert issubclass(FamilyError, ValueError)


def test_no_valid_scene_is_one_line() -> None:
    """Obstacles covering all of a small space: every start is forbidden, so the draws
    give up after their bounded attempts, with one line."""
    with pytest.raises(FamilyError) as e:
        generate("cspace-clutter", 1, 0, {"max_joints": 2, "lattice": 64, "obstacles": 40,
                                          "obstacle_size": 0.5, "ball_share": 0.0,
                                          "wall_share": 0.0})
    assert "no valid scene for seed 1, index 0" in one_line(e)


@SETTINGS
@given(data=st.data())
def test_every_param_checks_its_range(data: st.DataObject) -> None:
    """Any value just outside a numeric parameter's range, or of another type, is
    refused naming the parameter; the ends of the range are accepted."""
    family = data.draw(st.sampled_from(list(FAMILIES.values())))
    param: Param = data.draw(st.sampled_from(family.params))
    if isinstance(param.default, bool | str):
        bad = data.draw(st.sampled_from([0, 1.5, "maybe", None]))
    else:
        assert param.low is not None and param.high is not None
        bad = data.draw(st.sampled_from([param.low - 1, param.high + 1]))
        if isinstance(param.default, int):
            bad = int(bad)
        others = {k: 0.0 for k in family.shares if k != param.name}  # shares add up <= 1
        for end in (param.low, param.high):
            value = int(end) if isinstance(param.default, int) else end
            assert family.resolve({**others, param.name: value})[param.name] == value
    with pytest.raises(FamilyError) as e:
        family.resolve({param.name: bad})
    msg = one_line(e)
    assert family.name in msg and repr(param.name) in msg and param.allowed in msg


# -------------------------------------------------------------- tables and draws


def test_docs_hold_every_parameter_table() -> None:
    """docs/campaigns-families.md carries each family's table as the code makes it."""
    text = (ROOT / "docs" / "campaigns-families.md").read_text(encoding="utf-8")
    for family in FAMILIES.values():
        assert family.markdown() in text, family.name
        assert family.description in text


def test_family_tables() -> None:
    for name, family in FAMILIES.items():
        assert family.name == name and family.description
        rows = family.rows()
        assert [r[0] for r in rows] == [p.name for p in family.params]
        assert len({r[0] for r in rows}) == len(rows)
        for p in family.params:
            assert family.resolve()[p.name] == p.default
            assert p.check(name, p.default) == p.default


@SETTINGS
@given(key=st.text(max_size=20), lo=st.integers(-50, 50), width=st.integers(0, 30))
def test_draw_integers_stay_in_range(key: str, lo: int, width: int) -> None:
    d = Draw(key)
    xs = [d.integer(lo, lo + width) for _ in range(200)]
    assert all(lo <= x <= lo + width for x in xs)
    again = Draw(key)
    assert xs == [again.integer(lo, lo + width) for _ in range(200)]
    if width <= 3:
        assert set(xs) == set(range(lo, lo + width + 1))  # 200 draws see every value
