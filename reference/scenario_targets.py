"""Scenario files, the targets: joint values snapped to the lattice, and the list B_T.

``[targets]`` gives B_T as ``configurations`` (joint values, each snapped exactly to
a lattice point, in file order) or as an ``object`` with a ``tolerance``: every
lattice point that grasps it, in lattice order (a planar arm's lattice scanned in
chunks, a URDF arm's by the pruned walk of its joint prefixes, docs/spatial.md "B_T
without a full scan").  ``max_targets`` keeps a deterministic subsample
(docs/scenarios.md).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from graspcert.reference.lattice import Lattice, Point, exact
from graspcert.reference.scenario_fields import (
    TABLE_KEYS,
    ScenarioError,
    numbers,
    positive,
    require,
    table,
)
from graspcert.reference.scenario_robots import as_spatial
from graspcert.reference.sensor import World
from graspcert.reference.world import PlanarArmWorld

SNAP_TOLERANCE = 1e-6  # of a lattice step
MAX_ENUMERATED = 20_000_000  # lattice points scanned for object targets


def snap(lattice: Lattice, key: str, values: tuple[float, ...]) -> Point:
    """Joint values -> lattice index, or an error naming the nearest lattice values.

    Exact: the value, the joint's lower limit and the step are the decimals of the
    scenario, so a value far outside a tiny lattice cannot overflow a float index.
    """
    if len(values) != lattice.dim:
        raise ScenarioError(f"{key}: expected {lattice.dim} numbers, got {len(values)}")
    tol = exact(SNAP_TOLERANCE)
    out = []
    for i, v in enumerate(values):
        base, step = exact(lattice.lower[i]), lattice.steps[i]
        k = (exact(v) - base) / step
        if k < -tol or k > lattice.points[i] - 1 + tol:
            raise ScenarioError(
                f"{key}[{i}]: {v} is outside X "
                f"([{lattice.lower[i]}, {lattice.upper[i]}])"
            )
        kk = round(k)
        if abs(k - kk) > tol:
            below = float(base + math.floor(k) * step)
            above = float(base + math.ceil(k) * step)
            raise ScenarioError(
                f"{key}[{i}]: {v} is not a lattice value; nearest are "
                f"{below:.9g} and {above:.9g}"
            )
        out.append(int(kk))
    return tuple(out)


def subsample(targets: list[Point], max_targets: int) -> list[Point]:
    """Deterministic subsample: the points at ranks floor(i*N/m), i = 0..m-1."""
    n = len(targets)
    if n <= max_targets:
        return targets
    return [targets[(i * n) // max_targets] for i in range(max_targets)]


def _object_targets(lattice: Lattice, world: PlanarArmWorld, obj: tuple[float, float],
                    tol: float) -> list[Point]:
    """Every lattice configuration whose gripper tip lies within tol of the object.

    Exact (``PlanarArmWorld.grasps``): a tip at exactly the tolerance is a target.
    """
    if lattice.size > MAX_ENUMERATED:
        raise ScenarioError(
            f"targets.object: the lattice has {lattice.size} points, more than the "
            f"{MAX_ENUMERATED} scanned for grasp configurations; list targets.configurations"
        )
    found: list[np.ndarray] = []
    nearest = math.inf  # the tip's least distance to the object (floats: for the message)
    chunk = 1 << 20
    for start in range(0, lattice.size, chunk):
        flats = np.arange(start, min(start + chunk, lattice.size), dtype=np.int64)
        pts = lattice.unflat_many(flats)
        found.append(pts[world.grasps(pts, obj, tol)])
        gap = world.tips(pts) - np.asarray(obj, dtype=np.float64)
        nearest = min(nearest, float(np.sqrt(np.einsum("ij,ij->i", gap, gap).min())))
    allp = np.concatenate(found) if found else np.zeros((0, lattice.dim), dtype=np.int64)
    if not len(allp):
        raise ScenarioError(
            f"targets: the target list B_T is empty: no lattice configuration puts the "
            f"tip within {tol:g} of targets.object; the nearest the tip comes to the "
            f"object is {nearest:.4g}, over all {lattice.size:,} configurations: move the "
            "object within reach or raise targets.tolerance")
    return [tuple(int(x) for x in row) for row in allp]


def read_targets(
    data: dict[str, Any], lattice: Lattice, world: World
) -> tuple[list[Point], dict[str, Any]]:
    """B_T and the header's ``targets`` (normalised) from ``[targets]``."""
    tg = table(data, "targets", TABLE_KEYS["targets"])
    spec: dict[str, Any] = {}
    if ("configurations" in tg) == ("object" in tg):
        raise ScenarioError("targets: give exactly one of configurations or object")
    if "configurations" in tg:
        if "tolerance" in tg:
            raise ScenarioError("targets.tolerance: only with targets.object")
        raw = tg["configurations"]
        if not isinstance(raw, list):
            raise ScenarioError("targets.configurations: expected a list of configurations")
        targets: list[Point] = []
        seen: set[Point] = set()
        for i, c in enumerate(raw):
            key = f"targets.configurations[{i}]"
            p = snap(lattice, key, numbers(key, c, lattice.dim))
            if p in seen:
                raise ScenarioError(f"{key}: repeats an earlier target {list(p)}")
            seen.add(p)
            targets.append(p)
        spec["configurations"] = [list(numbers("", c)) for c in raw]
    elif (arm := as_spatial(world)) is not None:
        from graspcert.reference.spatial_grasp import Nearest  # a URDF arm's, loaded

        obj = numbers("targets.object", tg["object"], 3)
        tol = positive("targets.tolerance", require(tg, "tolerance", "targets"))
        # docs/spatial.md "B_T without a full scan": a pruned walk of the joint prefixes
        near = Nearest()
        targets = list(arm.grasp_targets((obj[0], obj[1], obj[2]), tol, near))
        if not targets:
            raise ScenarioError(f"targets: the target list B_T is empty: no lattice "
                                f"configuration puts the tool point within {tol:g} of "
                                f"targets.object; {near.phrase()}")
        spec["object"] = list(obj)
        spec["tolerance"] = tol
    else:
        if not isinstance(world, PlanarArmWorld):
            raise ScenarioError("targets.object: only for a planar-arm or urdf robot")
        obj = numbers("targets.object", tg["object"], 2)
        tol = positive("targets.tolerance", require(tg, "tolerance", "targets"))
        targets = _object_targets(lattice, world, (obj[0], obj[1]), tol)
        spec["object"] = list(obj)
        spec["tolerance"] = tol
    if "max_targets" in tg:
        m = tg["max_targets"]
        if isinstance(m, bool) or not isinstance(m, int) or m < 1:
            raise ScenarioError(f"targets.max_targets: expected a whole number >= 1, got {m!r}")
        targets = subsample(targets, m)
        spec["max_targets"] = m
    if not targets:
        raise ScenarioError("targets: the target list B_T is empty")
    return targets, spec

