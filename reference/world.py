"""Ground-truth worlds: which lattice configurations are forbidden.

The algorithm never calls these directly; it sees them through the sensor
(:mod:`graspcert.reference.sensor`).  Both worlds answer a batch of index rows with one
vectorised NumPy evaluation.  This is the one place the algorithm's geometry is
called from (the planar arm's predicates are :mod:`graspcert.reference.arm_geometry` and
:mod:`graspcert.reference.exact_trig`): the answer is a boolean per integer point, and nothing
downstream sees a float.

* :class:`CSpaceWorld`: obstacles given directly in configuration space (closed
  boxes and closed balls), any number of joints.  Boxes become integer index ranges
  once, exactly; balls are tested in float64 and, within a rounding margin of the
  boundary, again in exact rational arithmetic, so the answer is exact.
* :class:`PlanarArmWorld`: an n-link planar arm among closed circles and simple
  polygons in the workspace, with optional self-collision of non-adjacent links;
  decided exactly too: float64 with rigorous error radii, and exact trigonometric
  sums (:mod:`graspcert.reference.exact_trig`) for the configurations float cannot settle.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from fractions import Fraction

import numpy as np
import numpy.typing as npt

from graspcert.reference.arm_geometry import (
    REL,
    TINY,
    ArmModel,
    Check,
    DiscCheck,
    EdgeCheck,
    ExactGeometry,
    GraspCheck,
    SelfCheck,
    exact_joints,
    float_checks,
    joint_radii,
)
from graspcert.reference.exact_trig import UndecidedSign
from graspcert.reference.lattice import IntArray, Lattice, exact, nearest_float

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


BROAD_ROWS = 256  # rows that share one broad-phase query (consecutive rows lie near)
BROAD_PAIRS = 1 << 22  # rows x obstacles judged in one NumPy array


def _row_groups(n: int) -> list[slice]:
    """Consecutive slices of at most BROAD_ROWS rows: each is one broad-phase query."""
    return [slice(s, min(s + BROAD_ROWS, n)) for s in range(0, n, BROAD_ROWS)]


@dataclass
class CSpaceWorld:
    """Forbidden = inside any closed box or closed ball of configuration space.

    With ``broad_phase`` (the default) each group of BROAD_ROWS consecutive rows first
    keeps the obstacles that can hold one of its points: boxes whose index ranges meet
    the group's own index ranges (integers, exact), balls whose bounding box, widened
    by far more than any rounding, meets the group's value ranges.  An obstacle
    dropped so holds none of the group's points exactly, so the answer is the one
    without it (``docs/model.md``, "Worlds").
    """

    lattice: Lattice
    boxes: tuple[Box, ...] = ()
    balls: tuple[Ball, ...] = ()
    broad_phase: bool = True
    _box_lo: IntArray = field(init=False, repr=False)
    _box_hi: IntArray = field(init=False, repr=False)
    _ball_lo: FloatArray = field(init=False, repr=False)
    _ball_hi: FloatArray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        d = self.lattice.dim
        ranges = [_box_index_ranges(self.lattice, b) for b in self.boxes]
        self._box_lo = np.array([lo for lo, _ in ranges], dtype=np.int64).reshape(-1, d)
        self._box_hi = np.array([hi for _, hi in ranges], dtype=np.int64).reshape(-1, d)
        # a ball's box in joint units, widened by 1e-6 of every magnitude involved: the
        # float centre, radius and joint values are within ulps of their decimals
        c = np.array([b.center for b in self.balls], dtype=np.float64).reshape(-1, d)
        r = np.array([b.radius for b in self.balls], dtype=np.float64)[:, None]
        span = np.array([abs(lo) + abs(hi) for lo, hi in zip(self.lattice.lower,
                                                            self.lattice.upper, strict=True)],
                        dtype=np.float64)
        widen = 1e-6 * (np.abs(c) + r + span[None, :]) + 1e-300
        self._ball_lo, self._ball_hi = c - r - widen, c + r + widen

    def forbidden(self, pts: IntArray) -> BoolArray:
        pts = np.asarray(pts, dtype=np.int64).reshape(-1, self.lattice.dim)
        out = np.zeros(len(pts), dtype=bool)
        groups = _row_groups(len(pts)) if self.broad_phase else [slice(0, len(pts))]
        for rows in groups:
            out[rows] = self._forbidden_group(pts[rows])
        return out

    def _forbidden_group(self, pts: IntArray) -> BoolArray:
        out = np.zeros(len(pts), dtype=bool)
        if len(pts) == 0:
            return out
        boxes = np.arange(len(self._box_lo))
        if self.broad_phase and len(boxes):
            lo, hi = pts.min(axis=0), pts.max(axis=0)
            boxes = np.flatnonzero(np.all((self._box_lo <= hi) & (self._box_hi >= lo), axis=1))
        for start in range(0, len(boxes), max(1, BROAD_PAIRS // len(pts))):
            part = boxes[start:start + max(1, BROAD_PAIRS // len(pts))]
            lo_b, hi_b = self._box_lo[part], self._box_hi[part]
            inside = np.all((pts[:, None, :] >= lo_b[None]) & (pts[:, None, :] <= hi_b[None]),
                            axis=2)
            out |= inside.any(axis=1)
        if self.balls:
            vals = self.lattice.values(pts)
            balls: list[int] = list(range(len(self.balls)))
            if self.broad_phase:  # a NaN value (an infinite step) keeps every ball
                vlo, vhi = vals.min(axis=0), vals.max(axis=0)
                balls = np.flatnonzero(~np.any((self._ball_lo > vhi) | (self._ball_hi < vlo),
                                               axis=1)).tolist()
            for j in balls:
                out |= self._in_ball(pts, vals, self.balls[j])
        return out

    def _in_ball(self, pts: IntArray, vals: FloatArray, ball: Ball) -> BoolArray:
        c = np.array(ball.center, dtype=np.float64)
        # float rounding can only matter within a tiny band round the sphere: decide
        # those points exactly.  The band is fixed by the lattice, not by the batch (the
        # same point gets the same answer in any batch): a joint value lower + k*step is
        # rounded by up to 8u·(|lower| + |upper|), however small the value is, and
        # the sum of n squares by (n + 19)·u of |lower| + |upper| + |centre| squared,
        # far below 1e-9 of the scale for any n of a lattice (docs/model.md, "Worlds").
        # Squares are taken in NumPy (no OverflowError for 1e200); a square or a sum that
        # overflows, and a NaN, is decided exactly too.
        with np.errstate(over="ignore", invalid="ignore"):
            diff = vals - c[None, :]
            d2 = np.sum(diff * diff, axis=1)
            r = np.float64(ball.radius)
            r2 = r * r
            inside: BoolArray = d2 <= r2
            span_j = np.array([abs(lo) + abs(hi) for lo, hi in zip(
                self.lattice.lower, self.lattice.upper, strict=True)], dtype=np.float64)
            scale = np.sum(c * c) + r2 + np.sum(span_j * span_j) * len(c) + 1.0
            near = ~(np.abs(d2 - r2) > 1e-9 * scale) | ~np.isfinite(d2)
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
    """Joint positions, shape (m, n+1, 2): joint i's angle is relative to link i-1.
    A non-finite angle or an overflow gives inf or NaN, quietly: the world's float
    checks take it as unsure."""
    with np.errstate(over="ignore", invalid="ignore"):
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


def _point_in_polygon_exact(p: tuple[Fraction, Fraction],
                            verts: list[tuple[Fraction, Fraction]]) -> bool:
    """Even-odd rule in exact rationals, with orientation signs instead of a division.

    Only used for the base, where a point on the boundary is caught by the edge checks
    anyway (the first link starts there)."""
    inside = False
    x, y = p
    for (xa, ya), (xb, yb) in zip(verts, verts[1:] + verts[:1], strict=True):
        if (ya > y) == (yb > y):
            continue
        o = (xb - xa) * (y - ya) - (yb - ya) * (x - xa)
        # left of an upward edge, or right of a downward one: the ray to +x crosses it
        if (o > 0) if yb > ya else (o < 0):
            inside = not inside
    return inside


def _obstacle_boxes(checks: tuple[Check, ...]) -> tuple[int, IntArray, FloatArray]:
    """The broad phase's view of the leading disc and edge checks: how many there are,
    the link of each, and the box of its disc or edge as [xmin, xmax, ymin, ymax],
    widened by REL of the magnitudes involved (the float conversion of a decimal, the
    square root of r² and the subtraction of a radius round by far less)."""
    boxes: list[tuple[float, float, float, float]] = []
    sizes: list[float] = []
    links: list[int] = []
    for c in checks:
        if isinstance(c, DiscCheck):
            x, y = nearest_float(c.center[0]), nearest_float(c.center[1])
            r = math.sqrt(nearest_float(c.r2))
            boxes.append((x - r, x + r, y - r, y + r))
            sizes.append(abs(x) + abs(y) + r)
        elif isinstance(c, EdgeCheck):
            xs = (nearest_float(c.a[0]), nearest_float(c.b[0]))
            ys = (nearest_float(c.a[1]), nearest_float(c.b[1]))
            boxes.append((min(xs), max(xs), min(ys), max(ys)))
            sizes.append(max(map(abs, xs + ys)))
        else:
            break
        links.append(c.link)
    box = np.array(boxes, dtype=np.float64).reshape(-1, 4)
    widen = REL * np.array(sizes, dtype=np.float64)[:, None] + TINY
    box = box + np.array([-1.0, 1.0, -1.0, 1.0]) * widen
    return len(boxes), np.array(links, dtype=np.int64), box


EXACT_BLOCK = 1 << 12  # rows judged together: bounds the memory of the three-valued masks


@dataclass
class PlanarArmWorld:
    """Forbidden = a link meets an obstacle, or two non-adjacent links meet.

    The answer is exact for the model of ``docs/model.md`` ("Worlds"): the scene's
    numbers are their decimals, joint values lower + k·step exactly, links closed
    segments, obstacles closed, touching counts as meeting.  Each configuration is
    first judged in float64 with rigorous error radii (:mod:`graspcert.reference.arm_geometry`);
    the few that float cannot settle are judged exactly
    (:mod:`graspcert.reference.exact_trig`).  Counters (cumulative over the world's life):

    * ``exact_decided``: configurations :meth:`forbidden` sent to the exact path;
    * ``exact_grasps``: configurations :meth:`grasps` sent to the exact path;
    * ``exact_checks``: single predicates (link vs disc, link vs edge, link vs link,
      tip vs object) evaluated exactly;
    * ``exact_signs``: exact signs computed (each one an arb evaluation, or none for
      an exact zero).

    A sign that 16384 bits cannot settle raises
    :class:`graspcert.reference.exact_trig.UndecidedSign` naming the configuration (never seen:
    a run would not be trustworthy past it).
    """

    lattice: Lattice
    links: tuple[float, ...]
    base: tuple[float, float] = (0.0, 0.0)
    circles: tuple[Circle, ...] = ()
    polygons: tuple[Polygon, ...] = ()
    self_collision: bool = True
    broad_phase: bool = True
    exact_decided: int = field(default=0, init=False, compare=False)
    exact_grasps: int = field(default=0, init=False, compare=False)
    exact_checks: int = field(default=0, init=False, compare=False)
    exact_signs: int = field(default=0, init=False, compare=False)
    _arm: ArmModel = field(init=False, repr=False, compare=False)
    _radii: FloatArray = field(init=False, repr=False, compare=False)
    _checks: tuple[Check, ...] = field(init=False, repr=False, compare=False)
    _base_inside: bool = field(init=False, repr=False, compare=False)
    _obstacle_checks: int = field(init=False, repr=False, compare=False)
    _check_link: IntArray = field(init=False, repr=False, compare=False)
    _check_box: FloatArray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        lat = self.lattice
        self._arm = ArmModel(
            lower=tuple(exact(x) for x in lat.lower),
            steps=lat.steps,
            links=tuple(exact(x) for x in self.links),
            base=(exact(self.base[0]), exact(self.base[1])),
        )
        self._radii = joint_radii(lat.lower, lat.upper, self.links, self.base)
        verts = [[(exact(x), exact(y)) for x, y in p.vertices] for p in self.polygons]
        self._checks = self._make_checks(verts)
        self._obstacle_checks, self._check_link, self._check_box = _obstacle_boxes(self._checks)
        self._base_inside = any(_point_in_polygon_exact(self._arm.base, v) for v in verts)

    def _make_checks(self, verts: list[list[tuple[Fraction, Fraction]]]) -> tuple[Check, ...]:
        """Every check, in kind order (discs, edges, self): ``verts`` are the polygons'
        exact vertices."""
        n = len(self.links)
        checks: list[Check] = []
        for c in self.circles:
            center = (exact(c.center[0]), exact(c.center[1]))
            checks += [DiscCheck(i, center, exact(c.radius) ** 2) for i in range(n)]
        for v in verts:
            for a, b in zip(v, v[1:] + v[:1], strict=True):
                checks += [EdgeCheck(i, a, b) for i in range(n)]
        if self.self_collision:
            checks += [SelfCheck(i, j) for i in range(n) for j in range(i + 2, n)]
        return tuple(checks)

    def joints(self, pts: IntArray) -> FloatArray:
        """Joint positions in the workspace for index rows, shape (m, n+1, 2) (float64,
        for display; decisions use :meth:`forbidden` and :meth:`grasps`)."""
        return forward_kinematics(self.lattice.values(pts), self.links, self.base)

    def tips(self, pts: IntArray) -> FloatArray:
        return self.joints(pts)[:, -1, :]

    def forbidden(self, pts: IntArray) -> BoolArray:
        """Exact: some link meets a closed disc or a closed polygon region, or (with
        self_collision) two links without a shared joint meet.

        A polygon region is met iff some link meets one of its edges or the base lies
        in it: the arm is connected and starts at the base, so an arm that crosses no
        edge lies wholly inside or wholly outside.
        """
        pts = np.asarray(pts, dtype=np.int64).reshape(-1, self.lattice.dim)
        if self._base_inside:
            return np.ones(len(pts), dtype=bool)
        if not self.broad_phase:
            out, sent = self._any_check(pts, self._checks)
            self.exact_decided += sent
            return out
        out = np.zeros(len(pts), dtype=bool)
        for rows in _row_groups(len(pts)):
            res, sent = self._any_check(pts[rows], self._nearby_checks(pts[rows]))
            out[rows] = res
            self.exact_decided += sent
        return out

    def _nearby_checks(self, pts: IntArray) -> tuple[Check, ...]:
        """The checks that can hold for some row of ``pts``: every self-collision check,
        and the link-obstacle checks whose obstacle's box meets the box of that link
        over the rows (the broad phase).

        Both boxes are widened beyond every error: a link's by the radii of its two
        joints (:func:`graspcert.reference.arm_geometry.joint_radii`, a proven bound on the float
        joint positions) and REL of its coordinates; an obstacle's (:func:`_obstacle_boxes`)
        by REL of its own.  A check dropped so is false in exact arithmetic (its link
        and its disc or edge lie in disjoint boxes), so :meth:`forbidden` gives the
        answer it gives without the broad phase.  A non-finite position keeps all.
        """
        k = self._obstacle_checks
        if k == 0 or len(pts) == 0:
            return self._checks
        pos = self.joints(pts)  # (m, n + 1, 2)
        with np.errstate(invalid="ignore", over="ignore"):
            lo, hi = pos.min(axis=0), pos.max(axis=0)  # per joint, (n + 1, 2); NaN stays
            rad = np.maximum(self._radii[:-1], self._radii[1:])[:, None]  # per link
            link_lo = np.minimum(lo[:-1], lo[1:])
            link_hi = np.maximum(hi[:-1], hi[1:])
            link_lo = link_lo - (rad * (1 + REL) + REL * np.abs(link_lo) + TINY)
            link_hi = link_hi + (rad * (1 + REL) + REL * np.abs(link_hi) + TINY)
            box, lk = self._check_box, self._check_link
            apart = ((box[:, 0] > link_hi[lk, 0]) | (box[:, 1] < link_lo[lk, 0])
                     | (box[:, 2] > link_hi[lk, 1]) | (box[:, 3] < link_lo[lk, 1]))
        keep = np.flatnonzero(~apart).tolist()
        return tuple(self._checks[i] for i in keep) + self._checks[k:]

    def grasps(self, pts: IntArray, obj: tuple[float, float], tolerance: float) -> BoolArray:
        """Exact: the gripper tip P_n lies within ``tolerance`` of ``obj`` (closed)."""
        pts = np.asarray(pts, dtype=np.int64).reshape(-1, self.lattice.dim)
        check = GraspCheck((exact(obj[0]), exact(obj[1])), exact(tolerance) ** 2)
        out, sent = self._any_check(pts, (check,))
        self.exact_grasps += sent
        return out

    def forbidden_exact(self, pts: IntArray) -> BoolArray:
        """:meth:`forbidden` by the exact path alone, every check, no float (slow: for
        tests and audits; counts nothing)."""
        pts = np.asarray(pts, dtype=np.int64).reshape(-1, self.lattice.dim)
        saved = (self.exact_checks, self.exact_signs)
        out = np.array([self._base_inside or self._exact_any(k, list(self._checks))
                        for k in pts], dtype=bool).reshape(len(pts))
        self.exact_checks, self.exact_signs = saved
        return out

    def _any_check(self, pts: IntArray, checks: tuple[Check, ...]) -> tuple[BoolArray, int]:
        """Whether any check holds, per row, and how many rows needed the exact path."""
        out = np.zeros(len(pts), dtype=bool)
        sent = 0
        for start in range(0, len(pts), EXACT_BLOCK):
            block = pts[start:start + EXACT_BLOCK]
            res, n_exact = self._any_check_block(block, checks)
            out[start:start + len(block)] = res
            sent += n_exact
        return out, sent

    def _any_check_block(self, pts: IntArray,
                         checks: tuple[Check, ...]) -> tuple[BoolArray, int]:
        if not checks or len(pts) == 0:
            return np.zeros(len(pts), dtype=bool), 0
        tri = float_checks(self.joints(pts), self._radii, checks)  # (rows, checks)
        out: BoolArray = np.any(tri.true, axis=1)
        unsure = tri.unsure
        rows = np.flatnonzero(~out & np.any(unsure, axis=1))
        for row in rows.tolist():
            todo = [c for c, u in zip(checks, unsure[row].tolist(), strict=True) if u]
            out[row] = self._exact_any(pts[row], todo)
        return out, len(rows)

    def _exact_any(self, k: IntArray, checks: list[Check]) -> bool:
        """The checks float left unsure, in exact arithmetic, for one configuration."""
        g = ExactGeometry()
        joints = exact_joints(self._arm, k.tolist())
        try:
            for c in checks:
                self.exact_checks += 1
                if c(g, joints):
                    return True
            return False
        except UndecidedSign as e:
            raise UndecidedSign(
                f"planar arm: configuration {k.tolist()} cannot be decided ({e})"
            ) from None
        finally:
            self.exact_signs += g.signs
