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
