"""Producer against verifier on a urdf scene: both worlds judge the same rows alike
(tests/test_spatial_agree.py, tests/test_mesh_agree.py)."""

from __future__ import annotations

from typing import Any

import numpy as np
from hypothesis import assume

from graspcert.reference.algorithm import header_fields
from graspcert.reference.scenario import Scenario, ScenarioError, load
from graspcert.traces.io import header_record
from graspcert.verifier import world as vw
from graspcert.verifier.lattice import Lattice as VerLattice
from graspcert.verifier.records import type_header
from graspcert.verifier.world.spec import type_world
from graspcert.verifier.world.urdf import SpatialWorld
from tests.support.strategies import written


def verifier_world(sc: Scenario) -> tuple[SpatialWorld, VerLattice]:
    """The verifier's world, from the header the producer would write."""
    hdr, problems = type_header(header_record(header_fields(sc)))
    assert hdr is not None and type_world(hdr) is not None, problems
    world = vw.build(type_world(hdr), hdr.lattice)
    assert isinstance(world, SpatialWorld)
    return world, hdr.lattice


def agree(sc: Scenario, rows: np.ndarray) -> None:
    """The producer's ``forbidden`` (which raises if it cannot decide) equals the
    verifier's ``classify`` on every row, and the verifier leaves none UNSURE."""
    world, _ = verifier_world(sc)
    producer = sc.world.forbidden(rows)
    verdict = world.classify(rows)
    unsure = np.flatnonzero(verdict == vw.UNSURE)
    assert not len(unsure), f"the verifier left {rows[unsure[0]].tolist()} undecided"
    differ = np.flatnonzero(producer != (verdict == vw.FORBIDDEN))
    assert not len(differ), (f"{len(differ)} configurations judged differently, first "
                             f"{rows[differ[0]].tolist()} (producer: {producer[differ[0]]})")


def load_chain(chain: dict[str, Any]) -> Scenario:
    """A drawn chain's scenario; a start inside an obstacle, or no target, draws again."""
    with written(chain) as path:
        try:
            return load(path)
        except ScenarioError as e:
            assume("is forbidden" not in str(e) and "is empty" not in str(e))
            raise


def ur5_among(name: str, *obstacles: dict[str, Any]) -> dict[str, Any]:
    """A small UR5 scenario (7·3·3·2·2·2 points, a configuration target) among the given
    obstacles: the obstacle tests' (tests/test_posed_boxes.py, test_mesh_obstacles.py,
    test_cylinder_obstacles.py) common scene."""
    return {"name": name, "space": {"lower": [0.0, -1.5, 0.3, -2.4, -1.8, -0.3],
                                    "upper": [3.6, -0.3, 1.5, -1.2, -1.2, 0.3],
                                    "points": [7, 3, 3, 2, 2, 2]},
            "robot": {"kind": "urdf", "urdf": "ur5"}, "obstacles": list(obstacles),
            "sensor": {"radius": 1.3}, "start": {"q": [0.0, -0.9, 0.9, -2.4, -1.8, -0.3]},
            "targets": {"configurations": [[3.6, -0.3, 1.5, -1.2, -1.2, 0.3]]}}


def oracle_agrees(scene: Any) -> int:
    """Both sides' verdicts on a Scene3 (tests/support/exact_oracle.py), broad phase on
    and off, equal the oracle's on every lattice point it decides, with none left
    UNSURE; the number of those points."""
    from tests.support.exact_oracle import forbidden3
    from tests.support.extreme_scenes import producer_world
    from tests.support.extreme_scenes import verifier_world as scene_world

    known = [(r, t) for r in scene.rows() if (t := forbidden3(scene, r)) is not None]
    pts = np.array([r for r, _ in known], dtype=np.int64)
    want = [bool(t) for _, t in known]
    for broad in (True, False):
        assert producer_world(scene, broad).forbidden(pts).tolist() == want, (broad, scene)
        ver = scene_world(scene, broad).classify(pts)
        assert (ver == vw.FORBIDDEN).tolist() == want and not (ver == vw.UNSURE).any(), scene
    return len(known)


def drawn(sc: Any, folder: Any, entity: str, archetype: str) -> dict[str, Any]:
    """Run ``sc``, record its trace for Rerun (``save_rrd``) and read back the first
    value of each ``archetype:`` component logged at ``entity`` (empty if none)."""
    from rerun.chunk import RrdReader

    from graspcert.api import run
    from graspcert.viewer.record import save_rrd

    trace, rrd = folder / "t.jsonl", folder / "t.rrd"
    run(sc, trace)
    save_rrd(trace, rrd)
    found: dict[str, Any] = {}
    for ch in RrdReader(rrd).stream().to_chunks():
        if ch.entity_path == entity:
            batch = ch.to_record_batch()
            found = {n: batch.column(n).to_pylist()[0] for n in batch.schema.names
                     if n.startswith(f"{archetype}:")}
    return found
