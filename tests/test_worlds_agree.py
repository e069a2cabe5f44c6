"""The producer and the verifier judge every configuration the same way.

Each side decides planar-arm geometry exactly with its own code (the producer with
python-flint balls, the verifier with mpmath intervals, both with a symbolic zero
test), so on every lattice point of a scene the two answers must be identical: a
disagreement is a bug on one side, whatever the float64 pass said.  The scenes are
the honest sweep's arm scenes (``graspcert.campaigns.scenes.honest_scene``), which
favour exact touching: joint limits of exactly ±π, edges on y = 0 and x = 0, obstacles
at the straight arm's joints.
The grasp sets of an object must agree too.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from graspcert.campaigns.scenes import honest_kind, honest_scene, lattice_size
from graspcert.reference.algorithm import header_fields
from graspcert.reference.scenario import Scenario, parse
from graspcert.reference.world import PlanarArmWorld as ReferenceArm
from graspcert.traces.io import header_record
from graspcert.verifier import world as vw
from graspcert.verifier.records import type_header
from graspcert.verifier.world.spec import type_world

MAX_POINTS = 5_000  # every lattice point is judged by both sides


def _both(sc: Scenario) -> tuple[np.ndarray, vw.World]:
    hdr, problems = type_header(header_record(header_fields(sc)))
    assert hdr is not None and type_world(hdr) is not None, problems
    lat = sc.lattice
    rows = np.array(list(itertools.product(*(range(p) for p in lat.points))), dtype=np.int64)
    return rows, vw.build(type_world(hdr), hdr.lattice)


def _is_arm(seed: int) -> bool:
    return honest_kind(seed) == "planar-arm"


def _arm_scene(seed: int) -> Scenario:
    """The honest scene of an arm seed (every arm lattice has at most 4,096 points)."""
    spec = honest_scene(seed)
    assert spec["robot"]["kind"] == "planar-arm" and lattice_size(spec) <= MAX_POINTS
    return parse(spec)


def _agree(seed: int) -> None:
    sc = _arm_scene(seed)
    rows, world = _both(sc)
    producer = sc.world.forbidden(rows)
    verdict = world.classify(rows)
    assert not (verdict == vw.UNSURE).any(), "the verifier left a configuration undecided"
    differ = np.flatnonzero(producer != (verdict == vw.FORBIDDEN))
    assert not len(differ), (f"seed {seed}: {len(differ)} configurations judged differently, "
                             f"first {rows[differ[0]].tolist()}")


@pytest.mark.parametrize("seed", [s for s in range(100) if _is_arm(s)])
def test_agree_on_the_sweep_seeds(seed: int) -> None:
    """Every arm scene among the honest sweep's first 100 seeds, all lattice points."""
    _agree(seed)


# 20 examples, every one an arm scene the loader takes: about as many scenes as 40 seeds
# of any kind gave when a configuration space or a refused scene was passed over
@settings(max_examples=20, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(100, 2**31).filter(_is_arm))
def test_agree_on_random_seeds(seed: int) -> None:
    """The arm scenes of random seeds beyond the first 100, all lattice points."""
    _agree(seed)


@pytest.mark.parametrize("seed", list(itertools.islice(
    (s for s in range(400) if _is_arm(s) and "object" in honest_scene(s)["targets"]), 8)))
def test_grasp_sets_agree(seed: int) -> None:
    """The first 8 arm scenes of the sweep whose target is an object."""
    sc = _arm_scene(seed)
    assert isinstance(sc.world, ReferenceArm)
    rows, world = _both(sc)
    assert isinstance(world, vw.PlanarArmWorld)
    tg = sc.spec["targets"]
    obj, tol = (float(tg["object"][0]), float(tg["object"][1])), float(tg["tolerance"])
    producer = sc.world.grasps(rows, obj, tol)
    verdict = world.grasp_verdicts(rows, obj, tol)
    assert not (verdict == 2).any()
    assert (producer == (verdict == 1)).all(), seed
