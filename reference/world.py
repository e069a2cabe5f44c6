"""Ground-truth worlds: which lattice configurations are forbidden.

The algorithm never calls these directly; it sees them through the sensor
(:mod:`reference.sensor`).  Both worlds answer a batch of index rows with one
vectorised NumPy evaluation.  This is the one place where geometry happens: the
answer is a boolean per integer point, and nothing downstream sees a float.

* :class:`CSpaceWorld`: obstacles given directly in configuration space (closed
  boxes and closed balls), any number of joints.  Boxes become integer index ranges
  once, exactly; balls are tested in float64 and, within a rounding margin of the
  boundary, again in exact rational arithmetic, so the answer is exact.
* :class:`PlanarArmWorld`: an n-link planar arm among closed circles and simple
  polygons in the workspace, with optional self-collision of non-adjacent links.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from fractions import Fraction

import numpy as np
import numpy.typing as npt

from reference.lattice import IntArray, Lattice, exact

BoolArray = npt.NDArray[np.bool_]
FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class Box:
    lower: tuple[float, ...]
    upper: tuple[float, ...]


@dataclass(frozen=True)
class Ball:
    center: tuple[float, ...]
    radius: float


@dataclass(frozen=True)
class Circle:
    center: tuple[float, float]
    radius: float


@dataclass(frozen=True)
class Polygon:
    vertices: tuple[tuple[float, float], ...]


# --------------------------------------------------------------------------------------
# configuration-space obstacles


def _box_index_ranges(lattice: Lattice, box: Box) -> tuple[IntArray, IntArray]:
    """Closed box -> the integer index range it covers on each axis (exact)."""
    lo_k, hi_k = [], []
    for i in range(lattice.dim):
        base, step, n = exact(lattice.lower[i]), lattice.steps[i], lattice.points[i]
        lo = math.ceil((exact(box.lower[i]) - base) / step)
        hi = math.floor((exact(box.upper[i]) - base) / step)
        # clamp to the lattice in Python ints (a huge box, or a tiny step, gives indices
        # beyond int64): lo into [0, n], hi into [-1, n - 1], so an empty range stays
        # empty and a range covering the whole axis becomes [0, n - 1]
        lo_k.append(min(max(lo, 0), n))
        hi_k.append(min(max(hi, -1), n - 1))
    return np.array(lo_k, dtype=np.int64), np.array(hi_k, dtype=np.int64)


@dataclass
class CSpaceWorld:
    """Forbidden = inside any closed box or closed ball of configuration space."""

    lattice: Lattice
    boxes: tuple[Box, ...] = ()
    balls: tuple[Ball, ...] = ()
    _ranges: list[tuple[IntArray, IntArray]] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        self._ranges = [_box_index_ranges(self.lattice, b) for b in self.boxes]

    def forbidden(self, pts: IntArray) -> BoolArray:
        pts = np.asarray(pts, dtype=np.int64).reshape(-1, self.lattice.dim)
        out = np.zeros(len(pts), dtype=bool)
        for lo, hi in self._ranges:
            out |= np.all((pts >= lo) & (pts <= hi), axis=1)
        if self.balls:
            vals = self.lattice.values(pts)
            for ball in self.balls:
                out |= self._in_ball(pts, vals, ball)
        return out

    def _in_ball(self, pts: IntArray, vals: FloatArray, ball: Ball) -> BoolArray:
        c = np.array(ball.center, dtype=np.float64)
        d2 = np.sum((vals - c[None, :]) ** 2, axis=1)
        r2 = ball.radius**2
        inside: BoolArray = d2 <= r2
        # float rounding can only matter within a tiny band round the sphere: decide
        # those points exactly.  The band is fixed by the lattice, not by the batch (the
        # same point gets the same answer in any batch): a joint value lower + k*step is
        # rounded by up to an ulp of |lower| + |upper|, however small the value is.
        span = sum((abs(lo) + abs(hi)) ** 2 for lo, hi in zip(self.lattice.lower,
                                                               self.lattice.upper, strict=True))
        scale = float(np.sum(c**2)) + r2 + span * len(c) + 1.0
        near = np.abs(d2 - r2) <= 1e-9 * scale
        for j in np.flatnonzero(near):
            inside[j] = self._in_ball_exact(pts[j], ball)
        return inside

    def _in_ball_exact(self, p: IntArray, ball: Ball) -> bool:
        lat = self.lattice
        total = Fraction(0)
        for i, k in enumerate(p.tolist()):
            v = exact(lat.lower[i]) + k * lat.steps[i]
            total += (v - exact(ball.center[i])) ** 2
        return total <= exact(ball.radius) ** 2


# --------------------------------------------------------------------------------------
# planar arm


def forward_kinematics(
    angles: FloatArray, links: tuple[float, ...], base: tuple[float, float]
) -> FloatArray:
    """Joint positions, shape (m, n+1, 2): joint i's angle is relative to link i-1."""
    theta = np.cumsum(angles, axis=1)
    steps = np.stack(
        [np.cos(theta) * np.array(links), np.sin(theta) * np.array(links)], axis=2
    )
    pos = np.zeros((angles.shape[0], len(links) + 1, 2))
    pos[:, 0, :] = base
    pos[:, 1:, :] = base + np.cumsum(steps, axis=1)
    return pos


def _cross(ax: FloatArray, ay: FloatArray, bx: FloatArray, by: FloatArray) -> FloatArray:
    return ax * by - ay * bx


def segments_meet(
    p1: FloatArray, p2: FloatArray, p3: FloatArray, p4: FloatArray
) -> BoolArray:
    """Closed segments p1p2 and p3p4 share a point (arrays of shape (..., 2))."""
    d1 = p2 - p1
    d2 = p4 - p3
    o1 = _cross(d1[..., 0], d1[..., 1], p3[..., 0] - p1[..., 0], p3[..., 1] - p1[..., 1])
    o2 = _cross(d1[..., 0], d1[..., 1], p4[..., 0] - p1[..., 0], p4[..., 1] - p1[..., 1])
    o3 = _cross(d2[..., 0], d2[..., 1], p1[..., 0] - p3[..., 0], p1[..., 1] - p3[..., 1])
    o4 = _cross(d2[..., 0], d2[..., 1], p2[..., 0] - p3[..., 0], p2[..., 1] - p3[..., 1])
    boxes = (
        (np.minimum(p1[..., 0], p2[..., 0]) <= np.maximum(p3[..., 0], p4[..., 0]))
        & (np.minimum(p3[..., 0], p4[..., 0]) <= np.maximum(p1[..., 0], p2[..., 0]))
        & (np.minimum(p1[..., 1], p2[..., 1]) <= np.maximum(p3[..., 1], p4[..., 1]))
        & (np.minimum(p3[..., 1], p4[..., 1]) <= np.maximum(p1[..., 1], p2[..., 1]))
    )
    # the bounding-box test settles the collinear case without testing for zero; the
    # signs are multiplied, not the orientations, which could overflow or underflow
    s1, s2, s3, s4 = np.sign(o1), np.sign(o2), np.sign(o3), np.sign(o4)
    return (s1 * s2 <= 0) & (s3 * s4 <= 0) & boxes


def segment_meets_circle(p1: FloatArray, p2: FloatArray, circle: Circle) -> BoolArray:
    c = np.array(circle.center)
    d = p2 - p1
    dd = np.sum(d * d, axis=-1)
    t = np.clip(np.sum((c - p1) * d, axis=-1) / np.maximum(dd, 1e-300), 0.0, 1.0)
    closest = p1 + t[..., None] * d
    hit: BoolArray = np.sum((closest - c) ** 2, axis=-1) <= circle.radius**2
    return hit


def point_in_polygon(p: FloatArray, poly: Polygon) -> BoolArray:
    """Even-odd rule (the boundary is caught by the edge test in the caller)."""
    inside = np.zeros(p.shape[:-1], dtype=bool)
    v = poly.vertices
    x, y = p[..., 0], p[..., 1]
    for (xa, ya), (xb, yb) in zip(v, v[1:] + v[:1], strict=True):
        crosses = (ya > y) != (yb > y)
        # where the edge does not cross the point's row the quotient is unused, and may
        # be inf or NaN; where it does, it lies between xa and xb
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            xi = xa + (y - ya) * (xb - xa) / (yb - ya)
        inside ^= crosses & (x < xi)
    return inside


def segment_meets_polygon(p1: FloatArray, p2: FloatArray, poly: Polygon) -> BoolArray:
    hit = point_in_polygon(p1, poly)
    v = poly.vertices
    for a, b in zip(v, v[1:] + v[:1], strict=True):
        pa = np.broadcast_to(np.array(a), p1.shape)
        pb = np.broadcast_to(np.array(b), p1.shape)
        hit |= segments_meet(p1, p2, pa, pb)
    return hit


def polygon_area2(poly: Polygon) -> Fraction:
    """Twice the signed area (shoelace), exact on the decimal values of the vertices."""
    v = [(exact(x), exact(y)) for x, y in poly.vertices]
    return sum(
        (a[0] * b[1] - a[1] * b[0] for a, b in zip(v, v[1:] + v[:1], strict=True)),
        Fraction(0),
    )


def polygon_is_simple(poly: Polygon) -> bool:
    """No two non-neighbouring edges meet (checked once, when a scenario loads)."""
    v = [np.array(p, dtype=np.float64) for p in poly.vertices]
    n = len(v)
    edges = [(v[i], v[(i + 1) % n]) for i in range(n)]
    for i in range(n):
        for j in range(i + 1, n):
            if j == i + 1 or (i == 0 and j == n - 1):
                continue
            if bool(segments_meet(edges[i][0], edges[i][1], edges[j][0], edges[j][1])):
                return False
    return True


@dataclass
class PlanarArmWorld:
    """Forbidden = a link meets an obstacle, or two non-adjacent links meet."""

    lattice: Lattice
    links: tuple[float, ...]
    base: tuple[float, float] = (0.0, 0.0)
    circles: tuple[Circle, ...] = ()
    polygons: tuple[Polygon, ...] = ()
    self_collision: bool = True

    def joints(self, pts: IntArray) -> FloatArray:
        """Joint positions in the workspace for index rows, shape (m, n+1, 2)."""
        return forward_kinematics(self.lattice.values(pts), self.links, self.base)

    def tips(self, pts: IntArray) -> FloatArray:
        return self.joints(pts)[:, -1, :]

    def forbidden(self, pts: IntArray) -> BoolArray:
        pts = np.asarray(pts, dtype=np.int64).reshape(-1, self.lattice.dim)
        pos = self.joints(pts)
        a, b = pos[:, :-1, :], pos[:, 1:, :]
        out = np.zeros(len(pts), dtype=bool)
        for c in self.circles:
            out |= np.any(segment_meets_circle(a, b, c), axis=1)
        for poly in self.polygons:
            out |= np.any(segment_meets_polygon(a, b, poly), axis=1)
        if self.self_collision:
            n = len(self.links)
            for i in range(n):
                for j in range(i + 2, n):
                    out |= segments_meet(a[:, i], b[:, i], a[:, j], b[:, j])
        return out
