"""docs/api.md's examples, run as doctests in a folder of their own: what the page
shows is what the API does (issue 22)."""

from __future__ import annotations

import doctest
from pathlib import Path

import pytest

import graspcert
from graspcert.reference.lattice import exact

PAGE = Path(__file__).resolve().parent.parent / "docs" / "api.md"


def test_the_api_page_runs(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    res = doctest.testfile(str(PAGE), module_relative=False,
                           optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert res.attempted >= 20 and res.failed == 0


def test_all_names_the_public_api_and_each_resolves() -> None:
    import graspcert.api

    assert set(graspcert.__all__) == {*graspcert.api.__all__, "__version__"}
    for name in graspcert.__all__:
        assert getattr(graspcert, name) is not None
    page = PAGE.read_text("utf-8")
    for name in graspcert.api.__all__:
        assert f"`{name}" in page, name  # each is documented


@pytest.mark.parametrize("name", ["sealed-start", "walled-target", "four-joint-maze"])
def test_the_trajectory_is_q0_and_the_traces_moves(tmp_path: Path, name: str) -> None:
    sc = graspcert.load_scenario(name)
    result = graspcert.run(sc, tmp_path / "t.jsonl")
    moves = [tuple(p) for r in graspcert.read_trace(tmp_path / "t.jsonl")
             if r["type"] == "moves" for p in r["points"]]
    assert result.trajectory == (sc.q0, *moves)
    values = result.joint_values()
    assert len(values) == len(result.trajectory)
    lo, steps = sc.lattice.lower, sc.lattice.steps
    for p, v in zip(result.trajectory[::17], values[::17], strict=True):
        assert v == tuple(float(exact(a) + k * s)
                          for a, k, s in zip(lo, p, steps, strict=True))


def test_edit_scenario_refuses_a_key_through_a_value() -> None:
    sc = graspcert.load_scenario("sealed-start")
    with pytest.raises(graspcert.ScenarioError, match=r"^name\.x: name is not a table$"):
        graspcert.edit_scenario(sc, {"name.x": 1})
    assert graspcert.edit_scenario(sc, {"options.memory": "per-call"}).options.memory == \
        "per-call"
