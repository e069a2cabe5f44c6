"""The 2-D slice through the robot's configuration, for spaces of more than two joints.

A projection of an n-joint run on two or three joints piles the whole known forbidden
set, every path and every sensor ball onto one picture, and cannot show the true
obstacles at all (a point of the projection stands for a whole line or plane of the
lattice, some of it forbidden and some free).  The slice shows instead the plane of the
lattice through the robot's current configuration q over two chosen joints ``a`` and
``b``: every other joint held at its value in q.  In that plane everything is exact:

* the true obstacles of the plane, decided by the verifier's world model
  (:mod:`graspcert.viewer.truth`), as an image with one pixel per lattice point;
* the known forbidden points that lie in the plane (the union of the Q(q^i) reported,
  which PI must avoid, Algorithm 1 STEP 3);
* the robot itself, which is always in its own plane.

The plane changes whenever a joint other than ``a`` and ``b`` moves, so the viewer
redraws the truth and the known points of the new plane at that move.  The current
plan, the trajectory, q0 and q^T are drawn as their projections on (a, b), since they
leave the plane; docs/viewer.md says which entities are exact and which projected.

Nothing here judges a trace.  The coordinates follow :class:`graspcert.viewer.draw.Projection`
in 2-D: x = k[a] + 1/2 and y = (extent_b - 1 - k[b]) + 1/2, joint ``b`` growing upwards.
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from graspcert.verifier import world as vw
from graspcert.viewer.truth import GroundTruth

IntArray = npt.NDArray[np.int64]
BoolArray = npt.NDArray[np.bool_]
Point = tuple[int, ...]
Key = tuple[int, ...]

# lattice points the viewer classifies for slices over a whole trace; beyond this the
# slice's truth is no longer drawn (a long run on a big plane of a spatial arm would
# otherwise cost minutes), and the event log says so
MAX_SLICE_TRUTH = 4_000_000
MAX_SLICE_TRUTH_SPATIAL = 150_000
MAX_PLANE = 1_000_000  # points of one plane: beyond this no truth image is drawn


def parse_slice(text: str, n: int) -> tuple[int, int]:
    """``"0,1"`` -> (0, 1): two distinct joints of an n-joint space (ValueError otherwise)."""
    try:
        joints = tuple(int(x) for x in text.split(","))
    except ValueError:
        raise ValueError(f"--slice {text}: expected two joint numbers like 0,1") from None
    if len(joints) != 2:
        raise ValueError(f"--slice {text}: give two joints")
    if joints[0] == joints[1]:
        raise ValueError(f"--slice {text}: a joint is named twice")
    bad = [j for j in joints if not 0 <= j < n]
    if bad:
        raise ValueError(f"--slice {text}: joint {bad[0]} does not exist (the space has {n})")
    return joints[0], joints[1]


@dataclass(frozen=True)
class Plane:
    """The lattice plane over joints ``axes`` = (a, b); the other joints are fixed."""

    sizes: tuple[int, ...]
    axes: tuple[int, int]

    @property
    def others(self) -> tuple[int, ...]:
        return tuple(j for j in range(len(self.sizes)) if j not in self.axes)

    @property
    def shape(self) -> tuple[int, int]:
        return self.sizes[self.axes[0]], self.sizes[self.axes[1]]

    def key(self, q: Sequence[int]) -> Key:
        """The values of the other joints: which plane q lies in."""
        return tuple(int(q[j]) for j in self.others)

    def keys(self, pts: IntArray) -> IntArray:
        return np.asarray(pts, dtype=np.int64)[:, list(self.others)]

    def xy(self, pts: npt.ArrayLike) -> npt.NDArray[np.float32]:
        """Display coordinates of lattice points projected on (a, b)."""
        p = np.asarray(pts, dtype=np.int64).reshape(-1, len(self.sizes))
        out = np.empty((len(p), 2), dtype=np.float32)
        out[:, 0] = p[:, self.axes[0]] + 0.5
        out[:, 1] = self.shape[1] - 1 - p[:, self.axes[1]] + 0.5
        return out

    def rows(self, key: Key) -> IntArray:
        """Every lattice point of the plane ``key``, joint a slowest (a grid of shape)."""
        wa, wb = self.shape
        ia, ib = np.meshgrid(np.arange(wa), np.arange(wb), indexing="ij")
        out = np.empty((wa * wb, len(self.sizes)), dtype=np.int64)
        out[:, self.axes[0]] = ia.ravel()
        out[:, self.axes[1]] = ib.ravel()
        for j, v in zip(self.others, key, strict=True):
            out[:, j] = v
        return out


@dataclass
class KnownByPlane:
    """The known forbidden set, indexed by plane: (a, b) coordinates per key."""

    plane: Plane
    points: dict[Key, set[tuple[int, int]]] = field(default_factory=lambda: defaultdict(set))

    def add(self, pts: Iterable[Point]) -> None:
        a, b = self.plane.axes
        for p in pts:
            self.points[self.plane.key(p)].add((p[a], p[b]))

    def clear(self) -> None:
        self.points.clear()

    def lattice_points(self, key: Key) -> IntArray:
        """The known points of plane ``key`` as full lattice points (sorted)."""
        ab = sorted(self.points.get(key, ()))
        out = np.empty((len(ab), len(self.plane.sizes)), dtype=np.int64)
        if ab:
            arr = np.asarray(ab, dtype=np.int64)
            out[:, self.plane.axes[0]] = arr[:, 0]
            out[:, self.plane.axes[1]] = arr[:, 1]
            for j, v in zip(self.plane.others, key, strict=True):
                out[:, j] = v
        return out


@dataclass
class SliceTruth:
    """The true forbidden set of each plane the robot visits, within a budget of points."""

    plane: Plane
    truth: GroundTruth
    budget: int
    spent: int = 0
    cache: dict[Key, BoolArray] = field(default_factory=dict)

    def grid(self, key: Key) -> BoolArray | None:
        """Forbidden (shape of the plane, joint a first) or None once the budget is spent.

        UNSURE points (undecided at the verifier's precision cap; none expected) count
        as forbidden, as in the full 2-D truth image.
        """
        if key in self.cache:
            return self.cache[key]
        wa, wb = self.plane.shape
        if wa * wb > MAX_PLANE or self.spent + wa * wb > self.budget:
            return None
        self.spent += wa * wb
        free = np.asarray(self.truth.world.classify(self.plane.rows(key)) == vw.FREE)
        grid: BoolArray = ~free.reshape(wa, wb)
        self.cache[key] = grid
        return grid


def slice_budget(truth: GroundTruth) -> int:
    return MAX_SLICE_TRUTH_SPATIAL if truth.spec.kind == "urdf" else MAX_SLICE_TRUTH
