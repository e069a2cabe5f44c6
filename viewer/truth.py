"""Ground truth for the viewer: the true obstacles and the arm, rebuilt from a trace header.

The viewer does not use the producer.  It rebuilds the lattice and the world from the header with
the verifier, used as a library: :func:`graspcert.verifier.world.spec.type_header_and_world` types
the header (its lattice) and its world (the :class:`~graspcert.verifier.world.spec.WorldSpec` of the
obstacles, the arm and the object), and :func:`graspcert.verifier.world.build` gives the world that
classifies lattice points and poses the arm.  A trace from another producer may name a robot kind
the verifier does not evaluate (a real robot, say), or hold a world the verifier refuses to type;
then there is no ground truth and the viewer draws only what the trace itself says (the known
forbidden set, the paths, ...).

The world answers FREE or FORBIDDEN, decided exactly (for a planar arm: float64 where
a proven margin settles it, else the verifier's exact path); UNSURE only for a
configuration whose sign is still undecided at the verifier's precision cap, which no
configuration is expected to reach.  The picture would draw such a point as forbidden.

Nothing here is used to judge a trace: that is the verifier's job.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from graspcert.verifier import world as vw
from graspcert.verifier.lattice import Lattice
from graspcert.verifier.world.spec import WorldSpec, type_header_and_world

BoolArray = npt.NDArray[np.bool_]
FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]

# the robot kinds whose world the verifier evaluates (verifier.world.spec.KINDS)
WORLD_KINDS = ("cspace", "planar-arm", "urdf")
MAX_TRUTH_2D = 4_000_000  # lattice points evaluated for the 2-joint image
MAX_TRUTH_3D = 2_000_000  # ... and for the 3-joint surface
MAX_TRUTH_SPATIAL = 250_000  # ... for a spatial arm, whose points cost far more each
_CHUNK = 1 << 20

Circle = tuple[tuple[float, float], float]  # (centre, radius)
Polygon = tuple[tuple[float, float], ...]  # vertices, in order


@dataclass(frozen=True)
class GroundTruth:
    """The world behind a trace, as the verifier rebuilds it from the header."""

    lattice: Lattice
    spec: WorldSpec
    world: vw.World

    @property
    def arm(self) -> vw.PlanarArmWorld | None:
        w = self.world
        return w if isinstance(w, vw.PlanarArmWorld) else None

    @property
    def base(self) -> tuple[float, float]:
        """The arm's base in the workspace."""
        return self.spec.base

    def forbidden_grid(self, axes: Sequence[int]) -> BoolArray | None:
        """True forbidden set on the whole lattice, axes permuted to ``axes``.

        ``axes`` must name every joint once (a projection of the truth would be
        misleading, so none is drawn).  Returns None when the lattice is too big.
        UNSURE points (undecided at the precision cap; none expected) count as forbidden.
        """
        lat = self.lattice
        if sorted(axes) != list(range(lat.n)):
            return None
        limit = MAX_TRUTH_2D if lat.n <= 2 else MAX_TRUTH_3D
        if self.spec.kind == "urdf":
            limit = MAX_TRUTH_SPATIAL
        size = lat.size
        if size > limit:
            return None
        out = np.zeros(size, dtype=bool)
        for start in range(0, size, _CHUNK):
            flats = np.arange(start, min(start + _CHUNK, size), dtype=np.int64)
            rows = np.stack(np.unravel_index(flats, lat.points), axis=1).astype(np.int64)
            out[start : start + len(flats)] = self.world.classify(rows) != vw.FREE
        grid = out.reshape(lat.points)
        return np.transpose(grid, tuple(axes))

    def arm_joints(self, pts: IntArray) -> FloatArray | None:
        """Workspace positions (m, n+1, 2) of the base and every joint end, or None."""
        arm = self.arm
        if arm is None or len(pts) == 0:
            return None
        xs, ys = arm.joints(np.asarray(pts, dtype=np.int64).reshape(-1, self.lattice.n))
        out: FloatArray = np.stack([xs, ys], axis=-1).astype(np.float64)
        return out

    def circles(self) -> tuple[Circle, ...]:
        return self.spec.circles if self.arm is not None else ()

    def polygons(self) -> tuple[Polygon, ...]:
        return self.spec.polygons if self.arm is not None else ()

    def reach(self) -> float:
        return float(sum(self.spec.links)) if self.arm is not None else 0.0

    def obstacle_fill(self, step: float) -> FloatArray:
        """Workspace grid points (spacing ``step``) inside an obstacle, to shade them."""
        circles, polygons = self.circles(), self.polygons()
        if not (circles or polygons):
            return np.zeros((0, 2))
        r = self.reach() * 1.1
        bx, by = self.base
        g = np.arange(-r, r + step / 2, step)
        xx, yy = np.meshgrid(g + bx, g + by)
        pts = np.stack([xx.ravel(), yy.ravel()], axis=1)
        inside = np.zeros(len(pts), dtype=bool)
        for center, radius in circles:
            inside |= np.sum((pts - np.array(center)) ** 2, axis=1) <= radius**2
        for poly in polygons:
            inside |= point_in_polygon(pts, poly)
        out: FloatArray = pts[inside]
        return out

    def object(self) -> tuple[tuple[float, float], float] | None:
        """The object to grasp and its tolerance, when B_T was formed from one."""
        obj = self.spec.grasp_object
        if obj is None:
            return None
        return (float(obj[0]), float(obj[1])), float(self.spec.grasp_tolerance)


def point_in_polygon(pts: FloatArray, poly: Polygon) -> BoolArray:
    """Even-odd rule: which workspace points (k, 2) lie inside a simple polygon (for shading)."""
    x, y = pts[:, 0], pts[:, 1]
    inside = np.zeros(len(pts), dtype=bool)
    m = len(poly)
    for i in range(m):
        (x1, y1), (x2, y2) = poly[i], poly[(i + 1) % m]
        if y1 == y2:
            continue
        straddle = (y1 > y) != (y2 > y)
        xc = x1 + (y - y1) * (x2 - x1) / (y2 - y1)
        inside ^= straddle & (x < xc)
    return inside


def rebuild(header: dict[str, Any]) -> tuple[GroundTruth | None, str]:
    """The ground truth of a trace header, or None and the reason there is none."""
    spec = header.get("scenario")
    if not isinstance(spec, dict):
        return None, "the header has no scenario"
    robot = spec.get("robot")
    kind = robot.get("kind") if isinstance(robot, dict) else None
    if kind not in WORLD_KINDS:
        return None, f"robot kind {kind!r} is not one the verifier can evaluate"
    try:
        typed, spec_w, problems = type_header_and_world(header)
        if typed is None or spec_w is None:
            why = problems[-1] if problems else "no world"
            return None, f"the scenario in the header does not rebuild ({why})"
        world = vw.build(spec_w, typed.lattice)
    except Exception as e:  # a malformed header from another producer: draw without truth
        msg = " ".join(str(e).split())[:120] or e.__class__.__name__
        return None, f"the scenario in the header does not rebuild ({msg})"
    return GroundTruth(typed.lattice, spec_w, world), ""


def surface(grid: BoolArray) -> IntArray:
    """Index rows of the forbidden cells of a 3-D grid that touch a free cell or X's border."""
    padded = np.pad(grid, 1, constant_values=False)
    inner = padded[1:-1, 1:-1, 1:-1]
    enclosed = inner.copy()
    for axis in range(3):
        for shift in (-1, 1):
            enclosed &= np.roll(padded, shift, axis=axis)[1:-1, 1:-1, 1:-1]
    return np.argwhere(grid & ~enclosed).astype(np.int64)
