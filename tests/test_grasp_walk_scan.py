"""The B_T walks against a full scan of the lattice, on each side (docs/spatial.md, "B_T
without a full scan").

Random small chains (``graspcert.campaigns.chains.spatial_chain``: revolute and
prismatic joints, tilted axes and rpy) with a random tool point off the tip's axes; the
object is put near the tool point of a random lattice configuration (at up to twice
the tolerance from it, sometimes exactly on it), so that the balls' pruning is close
to the grasps.  The producer's ``grasp_targets`` must equal its own exact grasp test on
every lattice point (``grasps``), and the verifier's ``grasp_walk`` must return the
codes its own ``grasp_verdicts`` gives on every point (sure: 1; possible: 1 or 2).
"""

from __future__ import annotations

import itertools
from typing import Any

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from graspcert.reference.spatial import SpatialArmWorld
from graspcert.verifier.world.urdf_grasps import grasp_walk
from tests.support.agree import load_chain, verifier_world
from tests.support.strategies import spatial_chains

OFFSET = st.integers(-60, 60).map(lambda i: i / 1000)


@st.composite
def scenes(draw: Any) -> tuple[dict[str, Any], tuple[float, float, float], int,
                               tuple[float, float, float], float]:
    """A chain with a tool point, a direction and distance for the object, a row seed."""
    chain = draw(spatial_chains())
    tool = (draw(OFFSET), draw(OFFSET), draw(OFFSET))
    chain["scenario"]["robot"]["tool"] = list(tool)
    seed = draw(st.integers(0, 10 ** 6))
    direction = (draw(st.floats(-1, 1)), draw(st.floats(-1, 1)), draw(st.floats(-1, 1)))
    tol = draw(st.sampled_from((0.001, 0.01, 0.03, 0.1)))
    return chain, tool, seed, direction, tol


@settings(max_examples=40, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.filter_too_much, HealthCheck.too_slow])
@given(scenes(), st.sampled_from((0.0, 0.5, 1.0, 1.5, 2.0)))
def test_walks_equal_a_full_scan(scene: tuple[dict[str, Any], tuple[float, float, float],
                                              int, tuple[float, float, float], float],
                                 how_far: float) -> None:
    chain, _, seed, direction, tol = scene
    sc = load_chain(chain)
    w = sc.world
    assert isinstance(w, SpatialArmWorld)
    lat = sc.lattice
    rows = np.array(list(itertools.product(*(range(p) for p in lat.points))), dtype=np.int64)
    pick = rows[seed % len(rows)][None]
    d = np.array(direction)
    norm = float(np.linalg.norm(d))
    d = d / norm if norm > 1e-6 else np.array([1.0, 0.0, 0.0])
    at = w.tool_points(pick)[0] + how_far * tol * d
    obj = (float(at[0]), float(at[1]), float(at[2]))
    # the producer: its walk equals its exact test on every lattice point
    grasps = w.grasps(rows, obj, tol)
    assert w.grasp_targets(obj, tol) == [tuple(int(v) for v in r) for r in rows[grasps]]
    # the verifier: its walk equals its own verdicts on every lattice point
    world, vlat = verifier_world(sc)
    verdict = world.grasp_verdicts(rows, obj, tol)
    codes = np.ravel_multi_index(tuple(rows.T), lat.points)
    sure, maybe = grasp_walk(world, vlat, obj, tol)
    assert sure.tolist() == codes[verdict == 1].tolist()
    assert maybe.tolist() == codes[verdict >= 1].tolist()
    assert (verdict == 1).tolist() == grasps.tolist()
