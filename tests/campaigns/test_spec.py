"""The campaign spec (campaigns/spec.py) and the TOML writer (campaigns/toml_out.py).

Table tests of bad specs (each must name its key in one line), the expansion of a spec
into runs (order, ids, grid values applied, stable digests), and the writer's round
trip through tomllib, on random mappings and on every built-in scenario as run.
"""

from __future__ import annotations

import math
import tomllib
from pathlib import Path
from typing import Any

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from graspcert import load_scenario, scenarios
from graspcert.campaigns.spec import SpecError, apply_grid, expand, load, parse
from graspcert.campaigns.toml_out import TomlWriteError, dumps

# ---------------------------------------------------------------- the TOML writer

_keys = st.text(st.characters(codec="utf-8", exclude_categories=("Cs",)), min_size=1,
                max_size=8)
_scalars = (st.booleans() | st.integers(-(2**63), 2**63 - 1)
            | st.floats(allow_nan=False) | st.text(max_size=20))
_values = st.recursive(_scalars, lambda inner: st.lists(inner, max_size=4)
                       | st.dictionaries(_keys, inner, max_size=4), max_leaves=20)


@settings(max_examples=200, deadline=None, derandomize=True)
@given(st.dictionaries(_keys, _values, max_size=6))
def test_toml_round_trip(data: dict[str, Any]) -> None:
    assert tomllib.loads(dumps(data)) == data


def test_toml_special_floats_and_refusals() -> None:
    back = tomllib.loads(dumps({"a": math.inf, "b": -math.inf, "c": 1e-5, "d": 3.0}))
    assert back["a"] == math.inf and back["b"] == -math.inf and back["c"] == 1e-5
    assert isinstance(back["d"], float)
    assert math.isnan(tomllib.loads(dumps({"n": math.nan}))["n"])
    with pytest.raises(TomlWriteError, match="NoneType"):
        dumps({"x": None})


@pytest.mark.parametrize("name", [n for n in scenarios.names()
                                  if n not in ("panda-shelf", "panda-vendor-shelf")])
def test_every_builtin_scenario_as_run_round_trips(name: str) -> None:
    """What an external producer is given: the scenario as run, written as TOML."""
    spec = load_scenario(name).spec
    assert tomllib.loads(dumps(spec)) == spec


# ---------------------------------------------------------------- bad specs

BAD: list[tuple[str, str]] = [
    ('scenarios = ["two-link-reach"]', "name: missing"),
    ('name = ""\nscenarios = ["two-link-reach"]', "name: missing"),
    ('name = "x"', "no runs"),
    ('name = "x"\nscenarios = "two-link-reach"', "scenarios: expected a list"),
    ('name = "x"\nscenarios = ["no-such-thing"]', "neither a file"),
    ('name = "x"\nscenarios = ["nothing/*.toml"]', "matches no file"),
    ('name = "x"\nscenarios = ["two-link-reach"]\nbogus = 1', "bogus: unknown key"),
    ('name = "x"\nscenarios = ["two-link-reach"]\n[grid]\nsensor.radius = [1]',
     "quote dotted keys"),
    ('name = "x"\nscenarios = ["two-link-reach"]\n[grid]\n"radius" = [1]',
     "grid.radius: expected a dotted"),
    ('name = "x"\nscenarios = ["two-link-reach"]\n[grid]\n"sensor.radius" = []',
     "non-empty list"),
    # a grid key is checked against the loader's tables before anything runs (issue 22)
    ('name = "x"\nscenarios = ["two-link-reach"]\n[grid]\n"sensor.raduis" = [0.2]',
     "grid.sensor.raduis: not a scenario key: [sensor] has no 'raduis' (its keys: radius)"),
    ('name = "x"\nscenarios = ["two-link-reach"]\n[grid]\n"sensr.radius" = [0.2]',
     "grid.sensr.radius: not a scenario key: there is no [sensr] (scenario keys: description,"),
    ('name = "x"\nscenarios = ["two-link-reach"]\n[grid]\n"options.planer" = ["astar"]',
     "(its keys: memory, planner, target_order)"),
    ('name = "x"\nscenarios = ["two-link-reach"]\n[grid]\n"robot.linkz" = [1]',
     "[robot] has no 'linkz'"),
    ('name = "x"\nscenarios = ["two-link-reach"]\n[grid]\n"obstacles.box" = [1]',
     "obstacles is a list of tables"),
    ('name = "x"\nscenarios = ["two-link-reach"]\n[grid]\n"name.x" = [1]',
     "name is a string, not a table"),
    ('name = "x"\nscenarios = ["two-link-reach"]\n[compare]\nomniscient = 1',
     "compare.omniscient: expected true or false"),
    ('name = "x"\nscenarios = ["two-link-reach"]\n[compare]\nbest = true',
     "compare.best: unknown key"),
    ('name = "x"\nscenarios = ["two-link-reach"]\ntimeout = 0', "timeout: expected a positive"),
    ('name = "x"\nscenarios = ["two-link-reach"]\ntimeout = true', "timeout: expected"),
    ('name = "x"\nscenarios = ["two-link-reach"]\n[producer]\ncommand = "p {scenario}"',
     "must name {trace}"),
    ('name = "x"\nscenarios = ["two-link-reach"]\n[producer]\ncommand = "p {trace} {x}"',
     "unknown placeholder {x}"),
    ('name = "x"\nscenarios = ["two-link-reach"]\n[producer]\ncommand = "p \'{trace}"',
     "cannot split"),
    ('name = "x"\nscenarios = ["two-link-reach"]\n[producer]\ncmd = "p {trace}"',
     "producer.cmd: unknown key"),
    ('name = "x"\n[generate]\nfamily = "nope"', "generate.family: unknown family"),
    ('name = "x"\n[generate]\nfamily = "cspace-clutter"\ncount = 0',
     "generate.count: expected at least 1"),
    ('name = "x"\n[generate]\nfamily = "cspace-clutter"\nseed = -1',
     "generate.seed: expected at least 0"),
    ('name = "x"\n[generate]\nfamily = "cspace-clutter"\nbogus = 1', "generate.bogus"),
    ('name = "x"\ngenerate = 3', "generate: expected a table"),
    ("name = [", "not valid TOML"),
]


@pytest.mark.parametrize(("text", "message"), BAD)
def test_a_bad_spec_names_its_key(tmp_path: Path, text: str, message: str) -> None:
    with pytest.raises(SpecError) as e:
        expand(parse(text, tmp_path))
    assert message in str(e.value)
    assert "\n" not in str(e.value)


@pytest.mark.parametrize("key", ["sensor.radius", "options.planner", "options.target_order",
                                 "targets.max_targets", "start.q", "space.points",
                                 "robot.links", "robot.self_collision", "robot.urdf",
                                 "robot.tool"])
def test_every_kind_of_scenario_key_is_a_grid_key(tmp_path: Path, key: str) -> None:
    spec = parse(f'name = "x"\nscenarios = ["two-link-reach"]\n[grid]\n"{key}" = [1]',
                 tmp_path)
    assert spec.grid_keys == [key]


def test_producer_paths_resolve_against_the_spec_folder(tmp_path: Path) -> None:
    """The command runs in a fresh temporary folder: a relative path in it means the
    spec's folder (issue 22: the docs' own ``./my-planner`` could not work)."""
    (tmp_path / "planner.py").write_text("", encoding="utf-8")
    (tmp_path / "conf").mkdir()
    cmd = ("./my-planner python3 planner.py conf ../x http://host/p -o {trace} "
           "--scenario {scenario} graspcert")
    spec = parse(f'name = "x"\nscenarios = ["two-link-reach"]\n[producer]\ncommand = "{cmd}"',
                 tmp_path)
    here = tmp_path.resolve()
    assert spec.producer == (str(here / "my-planner"), "python3", str(here / "planner.py"),
                             str(here / "conf"), str(here.parent / "x"), "http://host/p",
                             "-o", "{trace}", "--scenario", "{scenario}", "graspcert")


def test_load_refuses_what_is_not_a_file(tmp_path: Path) -> None:
    with pytest.raises(SpecError, match="no such file"):
        load(tmp_path / "missing.toml")
    with pytest.raises(SpecError, match="is a directory"):
        load(tmp_path)


# ---------------------------------------------------------------- expansion


def test_expand_orders_sources_then_grid(tmp_path: Path) -> None:
    (tmp_path / "scenes").mkdir()
    base = tomllib.loads(scenarios.path("two-link-reach").read_text("utf-8"))
    for n in ("b", "a"):
        (tmp_path / "scenes" / f"{n}.toml").write_text(
            dumps({**base, "name": f"scene-{n}"}), encoding="utf-8")
    spec = parse('name = "t"\nscenarios = ["scenes/*.toml", "two-link-detour"]\n'
                 '[grid]\n"sensor.radius" = [0.3, 0.5]\n'
                 '"options.planner" = ["astar", "adaptive"]\n', tmp_path)
    runs = expand(spec)
    assert [r.run for r in runs] == [f"{i:05d}" for i in range(12)]
    assert [r.data["name"] for r in runs[::4]] == ["scene-a", "scene-b", "two-link-detour"]
    assert [r.source for r in runs[::4]] == ["scenes/a.toml", "scenes/b.toml", "two-link-detour"]
    assert [(r.grid["sensor.radius"], r.grid["options.planner"]) for r in runs[:4]] == [
        (0.3, "astar"), (0.3, "adaptive"), (0.5, "astar"), (0.5, "adaptive")]
    assert runs[1].data["sensor"]["radius"] == 0.3
    assert runs[1].data["options"]["planner"] == "adaptive"
    assert len({r.key for r in runs}) == len(runs)
    assert [r.key for r in expand(spec)] == [r.key for r in runs]  # stable


def test_apply_grid_makes_tables_and_leaves_the_source_alone() -> None:
    base = {"name": "n", "sensor": {"radius": 1.0}}
    out = apply_grid(base, {"options.memory": "per-call", "sensor.radius": 2.0})
    assert out == {"name": "n", "sensor": {"radius": 2.0}, "options": {"memory": "per-call"}}
    assert base == {"name": "n", "sensor": {"radius": 1.0}}
    with pytest.raises(SpecError, match=r"grid\.name\.x: name is not a table"):
        apply_grid(base, {"name.x": 1})
