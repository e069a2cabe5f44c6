"""The broad phase changes no decision (docs/model.md "Worlds", docs/verifier.md).

Each side's world drops, per group of rows, the obstacles that provably cannot touch
them; with ``broad_phase`` off it tests every obstacle as before.  On every lattice
point of a scene, in lattice order and shuffled (so a group's rows lie far apart), the
two must give identical answers, on the producer's side and on the verifier's, and
the two sides must agree with each other.  The scenes are the honest sweep's (which
favour exact touching) and scenes of many small obstacles, some of them touching the
straight arm or a lattice value exactly.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
import random
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from graspcert.campaigns.scenes import honest_scene
from graspcert.reference.algorithm import header_fields
from graspcert.reference.scenario import Scenario, ScenarioError, parse
from graspcert.traces.io import header_record
from graspcert.verifier import world as vw
from graspcert.verifier.records import type_header
from graspcert.verifier.world.spec import type_world

MAX_POINTS = 5_000


def _rows(sc: Scenario, shuffle: int | None) -> np.ndarray:
    lat = sc.lattice
    rows = np.array(list(itertools.product(*(range(p) for p in lat.points))), dtype=np.int64)
    if shuffle is not None:
        rows = rows[np.random.default_rng(shuffle).permutation(len(rows))]
    return rows


def _verifier_worlds(sc: Scenario) -> tuple[Any, Any]:
    hdr, problems = type_header(header_record(header_fields(sc)))
    assert hdr is not None and type_world(hdr) is not None, problems
    cls = vw.CSpaceWorld if type_world(hdr).kind == "cspace" else vw.PlanarArmWorld
    return (cls(type_world(hdr), hdr.lattice),
            cls(type_world(hdr), hdr.lattice, broad_phase=False))


def _same_decisions(sc: Scenario, shuffle: int | None = None) -> int:
    """Both sides, broad phase on and off: identical answers; returns the forbidden count."""
    rows = _rows(sc, shuffle)
    world = sc.world
    assert getattr(world, "broad_phase", False), "the broad phase is on by default"
    off = dataclasses.replace(world, broad_phase=False)  # type: ignore[type-var]
    new, old = world.forbidden(rows), off.forbidden(rows)
    differ = np.flatnonzero(new != old)
    assert not len(differ), f"producer: first {rows[differ[0]].tolist()} differs"
    v_new, v_old = (w.classify(rows) for w in _verifier_worlds(sc))
    differ = np.flatnonzero(v_new != v_old)
    assert not len(differ), f"verifier: first {rows[differ[0]].tolist()} differs"
    assert not (v_new == vw.UNSURE).any()
    assert (new == (v_new == vw.FORBIDDEN)).all(), "the two sides disagree"
    return int(new.sum())


@pytest.mark.parametrize("seed", range(40))
def test_sweep_scenes(seed: int) -> None:
    """The honest sweep's first 40 scenes (each has at most 4,096 lattice points)."""
    sc = parse(honest_scene(seed))
    assert math.prod(sc.lattice.points) <= MAX_POINTS
    _same_decisions(sc, shuffle=seed if seed % 2 else None)


def _many_arm(rng: random.Random, count: int) -> dict[str, Any]:
    """A 2- or 3-link arm among ``count`` small circles and squares, a few of them
    touching the arm straight up (pi/2 and 0 are lattice values) exactly."""
    n = rng.choice((2, 3))
    links = [rng.choice((0.5, 0.75, 1.0)) for _ in range(n)]
    reach = sum(links)
    obstacles: list[dict[str, Any]] = []
    for _ in range(count):
        c = (round(rng.uniform(-1.5, 1.5) * reach, 3), round(rng.uniform(-1.5, 1.5) * reach, 3))
        size = rng.choice((0.01, 0.02, 0.05, 0.1))
        if rng.random() < 0.05:  # tangent to the arm straight up (q = (pi/2, 0, ...))
            c = (size, round(rng.uniform(0.1, reach), 3))
        if math.dist(c, (0.0, 0.0)) <= size + 0.05:
            continue  # never the base
        if rng.random() < 0.5:
            obstacles.append({"circle": {"center": list(c), "radius": size}})
        else:  # a square with its lower edge on y = c_y - size
            x, y = c
            obstacles.append({"polygon": [[x - size, y - size], [x + size, y - size],
                                          [x + size, y + size], [x - size, y + size]]})
    points = rng.choice((9, 13, 17))
    return {"name": "many", "space": {"lower": [-math.pi] * n, "upper": [math.pi] * n,
                                      "points": [points] * n},
            "robot": {"kind": "planar-arm", "links": links,
                      "self_collision": rng.random() < 0.5},
            "obstacles": obstacles, "sensor": {"radius": 3 * math.pi / (points - 1)},
            "start": {"q": [0.0] * n}, "targets": {"configurations": [[math.pi / 2] * n]}}


def _many_cspace(rng: random.Random, count: int) -> dict[str, Any]:
    """Two or three joints on [0, 4], steps of 0.25: boxes and balls whose faces,
    centres and radii sit on quarter steps (so they hit lattice points exactly)."""
    n = rng.choice((2, 3))
    obstacles: list[dict[str, Any]] = []
    for _ in range(count):
        c = [rng.randrange(-4, 20) * 0.25 for _ in range(n)]
        size = rng.choice((0.25, 0.5, 0.75))
        if rng.random() < 0.5:
            obstacles.append({"box": {"lower": c, "upper": [x + size for x in c]}})
        else:
            obstacles.append({"ball": {"center": c, "radius": size}})
    obstacles = [o for o in obstacles if not _covers_origin(o)]
    return {"name": "many", "space": {"lower": [0.0] * n, "upper": [4.0] * n,
                                      "points": [17] * n},
            "robot": {"kind": "cspace"}, "obstacles": obstacles, "sensor": {"radius": 0.5},
            "start": {"q": [0.0] * n}, "targets": {"configurations": [[4.0] * n]}}


def _covers_origin(o: dict[str, Any]) -> bool:
    if "box" in o:
        return all(x <= 0.0 for x in o["box"]["lower"])
    return math.dist(o["ball"]["center"], [0.0] * len(o["ball"]["center"])) <= o["ball"]["radius"]


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 2**31), count=st.integers(20, 300), arm=st.booleans(),
       shuffle=st.booleans())
def test_many_obstacles(seed: int, count: int, arm: bool, shuffle: bool) -> None:
    sc = _parsed((_many_arm if arm else _many_cspace)(random.Random(seed), count))
    if sc is None:
        return  # a start or a target inside an obstacle
    _same_decisions(sc, shuffle=seed if shuffle else None)


def _parsed(spec: dict[str, Any]) -> Scenario | None:
    try:
        return parse(spec)
    except ScenarioError:
        return None


def test_the_broad_phase_drops_obstacles() -> None:
    """Not vacuous: for one sensor ball far from most obstacles, the producer's planar
    world keeps only a few of its link-obstacle checks."""
    sc = next(sc for seed in range(50) if (sc := _parsed(_many_arm(random.Random(seed), 300))))
    world = sc.world
    rows = np.array([sc.q0], dtype=np.int64)
    kept = world._nearby_checks(rows)  # type: ignore[union-attr]
    assert len(kept) < len(world._checks) // 10  # type: ignore[union-attr]


def test_load_reports_its_stages() -> None:
    """The loader tells a progress callback what it is doing (graspcert run shows it)."""
    spec = _many_arm(random.Random(3), 0)
    spec["obstacles"] = [{"circle": {"center": [10.0 + i / 100, 5.0], "radius": 0.001}}
                         for i in range(2_500)]
    stages: list[str] = []
    parse(spec, on_stage=stages.append)
    assert stages[0] == "reading obstacles: 0 of 2,500"
    assert "reading obstacles: 2,000 of 2,500" in stages
    assert any(s.startswith("building the world: ") for s in stages)
    assert stages[-1] == "forming B_T"
