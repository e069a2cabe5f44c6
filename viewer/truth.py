"""Ground truth for the viewer: the true obstacles and the arm, rebuilt from a trace header.

The viewer is not part of the trusted core, so it may re-evaluate the world with the
reference code: :func:`reference.scenario.parse` rebuilds the lattice and the world from
``header["scenario"]``.  A trace from another producer may name a robot kind the
reference does not know (a real robot, say); then there is no ground truth and the
viewer draws only what the trace itself says (the known forbidden set, the paths, ...).

Nothing here is used to judge a trace: that is the verifier's job.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from reference.scenario import ROBOT_KINDS, Scenario, ScenarioError, parse
from reference.world import Circle, PlanarArmWorld, Polygon, point_in_polygon

BoolArray = npt.NDArray[np.bool_]
FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]

MAX_TRUTH_2D = 4_000_000  # lattice points evaluated for the 2-joint image
MAX_TRUTH_3D = 2_000_000  # ... and for the 3-joint surface
_CHUNK = 1 << 20


@dataclass(frozen=True)
class GroundTruth:
    """The scenario behind a trace, when the reference can rebuild it."""

    scenario: Scenario

    @property
    def arm(self) -> PlanarArmWorld | None:
        w = self.scenario.world
        return w if isinstance(w, PlanarArmWorld) else None

    def forbidden_grid(self, axes: Sequence[int]) -> BoolArray | None:
        """True forbidden set on the whole lattice, axes permuted to ``axes``.

        ``axes`` must name every joint once (a projection of the truth would be
        misleading, so none is drawn).  Returns None when the lattice is too big.
        """
        lat = self.scenario.lattice
        if sorted(axes) != list(range(lat.dim)):
            return None
        limit = MAX_TRUTH_2D if lat.dim <= 2 else MAX_TRUTH_3D
        if lat.size > limit:
            return None
        out = np.zeros(lat.size, dtype=bool)
        for start in range(0, lat.size, _CHUNK):
            flats = np.arange(start, min(start + _CHUNK, lat.size), dtype=np.int64)
            out[start : start + len(flats)] = self.scenario.world.forbidden(
                lat.unflat_many(flats)
            )
        grid = out.reshape(lat.points)
        return np.transpose(grid, tuple(axes))

    def arm_joints(self, pts: IntArray) -> FloatArray | None:
        """Workspace positions (m, n+1, 2) of the base and every joint end, or None."""
        arm = self.arm
        if arm is None or len(pts) == 0:
            return None
        return arm.joints(np.asarray(pts, dtype=np.int64).reshape(-1, arm.lattice.dim))

    def circles(self) -> tuple[Circle, ...]:
        arm = self.arm
        return arm.circles if arm is not None else ()

    def polygons(self) -> tuple[Polygon, ...]:
        arm = self.arm
        return arm.polygons if arm is not None else ()

    def reach(self) -> float:
        arm = self.arm
        return float(sum(arm.links)) if arm is not None else 0.0

    def obstacle_fill(self, step: float) -> FloatArray:
        """Workspace grid points (spacing ``step``) inside an obstacle, to shade them."""
        arm = self.arm
        if arm is None or not (arm.circles or arm.polygons):
            return np.zeros((0, 2))
        r = self.reach() * 1.1
        bx, by = arm.base
        g = np.arange(-r, r + step / 2, step)
        xx, yy = np.meshgrid(g + bx, g + by)
        pts = np.stack([xx.ravel(), yy.ravel()], axis=1)
        inside = np.zeros(len(pts), dtype=bool)
        for c in arm.circles:
            inside |= np.sum((pts - np.array(c.center)) ** 2, axis=1) <= c.radius**2
        for poly in arm.polygons:
            inside |= point_in_polygon(pts, poly)
        out: FloatArray = pts[inside]
        return out

    def object(self) -> tuple[tuple[float, float], float] | None:
        """The object to grasp and its tolerance, when B_T was formed from one."""
        tg = self.scenario.spec.get("targets", {})
        obj = tg.get("object")
        if not isinstance(obj, list) or len(obj) != 2:
            return None
        return (float(obj[0]), float(obj[1])), float(tg.get("tolerance", 0.0))


def rebuild(header: dict[str, Any]) -> tuple[GroundTruth | None, str]:
    """The ground truth of a trace header, or None and the reason there is none."""
    spec = header.get("scenario")
    if not isinstance(spec, dict):
        return None, "the header has no scenario"
    robot = spec.get("robot")
    kind = robot.get("kind") if isinstance(robot, dict) else None
    if kind not in ROBOT_KINDS:
        return None, f"robot kind {kind!r} is not one the reference can evaluate"
    try:
        sc = parse(spec)
    except ScenarioError as e:
        return None, f"the scenario in the header does not rebuild ({e})"
    except Exception as e:  # a malformed header from another producer: draw without truth
        return None, f"the scenario in the header does not rebuild ({e.__class__.__name__})"
    return GroundTruth(sc), ""


def surface(grid: BoolArray) -> IntArray:
    """Index rows of the forbidden cells of a 3-D grid that touch a free cell or X's border."""
    padded = np.pad(grid, 1, constant_values=False)
    inner = padded[1:-1, 1:-1, 1:-1]
    enclosed = inner.copy()
    for axis in range(3):
        for shift in (-1, 1):
            enclosed &= np.roll(padded, shift, axis=axis)[1:-1, 1:-1, 1:-1]
    return np.argwhere(grid & ~enclosed).astype(np.int64)
