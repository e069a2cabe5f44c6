"""Ground truth for ``planar-arm`` worlds (invariant 11, preliminary condition 6).

Joint i turns link i relative to link i-1 (the first from the x axis), the chain
starts at ``base``.  A configuration is forbidden iff a closed link segment meets a
closed disc or a closed simple polygon region, or (self_collision) two links i,
j >= i+2 share a point; touching counts as meeting.  Decided **exactly**: a float64
pass settles each test beyond a margin that bounds its error (a proven bound plus
TOLERANCE = 1e-9 of the magnitudes involved, see :func:`_arm_error` and
:func:`_segments`); the tests it leaves open are decided by
:mod:`graspcert.verifier.world.planar_exact` (interval signs, symbolic zero test).  UNSURE only
where a sign is undecided at CAP_BITS bits (none expected).

The file is over 600 lines on purpose: the float pass and the proof of its error bound
(the margins) are read together, line against line.

API of :class:`PlanarArmWorld` (besides ``classify``, ``margin``, ``tip_margin``,
``tip_gaps``, :func:`grasp_scan`):

* ``grasp_verdicts(rows, obj, tol) -> int8 array``: 0 not a grasp, 1 a grasp
  (|tip - obj| <= tol exactly), 2 undecided.
* ``exact_decided: int``: configurations (and grasp tests) decided on the exact path;
  ``undecided_count: int`` and ``undecided: list[Point]`` (the first KEEP_UNDECIDED)
  those left undecided.  They count evaluations (a point classified twice counts
  twice) and live on the world instance, never in the module.
* ``describe() -> str``: one line for the verifier's note.
* ``margin``: the arm's own float margin (a bound on its float error); the per-test
  margins add 1e-9 of the obstacle's (``circle_margin``, ``edge_margin``) or the
  object's (``tip_margin``) coordinates.  Beyond them the float answer stands; within
  them the exact path decides.

Every evaluation is a numpy batch over index rows; nothing is cached, so memory
stays bounded by the batch.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from fractions import Fraction

import numpy as np
import numpy.typing as npt

from graspcert.verifier.lattice import Lattice, Point, exact
from graspcert.verifier.world.common import (
    BROAD_ROWS,
    CAP_BITS,
    FORBIDDEN,
    FREE,
    KEEP_UNDECIDED,
    LIBM,
    TINY,
    TOLERANCE,
    UNSURE,
    Floats,
    IntRows,
    U,
    Verdicts,
    joint_values,
    to_float,
)
from graspcert.verifier.world.planar_exact import (
    XY,
    ExactArm,
    IntervalCache,
    Scalar,
    Undecided,
    disc_meets,
    joint_at,
    polygon_meets,
    segments_meet,
    sign,
)
from graspcert.verifier.world.search import strides_of
from graspcert.verifier.world.spec import WorldSpec

ROUNDING = 1e-11  # planar-arm float64 path: an orientation's rounding, relative to scale²
PRECISION_CAP = CAP_BITS  # planar-arm exact path: interval bits before a sign is undecided
MAX_GRASP_SCAN = 20_000_000  # lattice points scanned for the grasps of an object
CHUNK = 1 << 16
SCALE_CAP = 2.0 ** 400  # beyond, the float pass is off: its quantities are at most
# quadratic in lengths below 4 S, so below 2^805 here, far from overflowing





def _cross(ax: Floats, ay: Floats, bx: Floats, by: Floats) -> Floats:
    out: Floats = ax * by - ay * bx
    return out


def _point_segment(px: Floats, py: Floats, ax: Floats, ay: Floats, bx: Floats,
                   by: Floats) -> Floats:
    """Distance from points P to segments AB (broadcasting; a zero-length AB is a point)."""
    dx, dy = bx - ax, by - ay
    ll = dx * dx + dy * dy
    t = ((px - ax) * dx + (py - ay) * dy) / np.where(ll > 0, ll, 1.0)
    t = np.minimum(np.maximum(t, 0.0), 1.0)
    ex, ey = ax + t * dx - px, ay + t * dy - py
    out: Floats = np.sqrt(ex * ex + ey * ey)
    return out


Seg = tuple[Floats, Floats, Floats, Floats]
Mask = npt.NDArray[np.bool_]


def _segments(a: Seg, b: Seg, margin: float | Floats, lever_a: float,
              lever_b: float, floor: float) -> tuple[Mask, Mask, Floats, Floats]:
    """Segments a = AB and b = CD (broadcasting): (surely apart, surely crossing,
    distance from A to b, distance from B to b), in float64.

    The float joints of the arm may be off their exact positions by up to its error
    E <= ``margin`` (:func:`_arm_error`), an obstacle's vertices by an ulp of their
    coordinates (``margin`` adds 1e-9 of them); ``lever_a`` (``lever_b``) is 2
    ``margin`` when segment a (b) moves with the arm, else 0.  An orientation o1 = AB
    x AC is *robust* when |o1| exceeds ``margin * |AB| + lever_a * |AC| + floor``:
    moving the points changes it by at most (e_A + e_B)|AC| + (e_A + e_C)|AB| + (e_A +
    e_B)(e_A + e_C), the first two within the margins; ``floor`` (ROUNDING S^2, S the
    world's scale) covers the rest: the product of errors (E <= 2^-20 S), an obstacle
    edge's own ulps times a lever below 2 S, and the rounding of o1 and of the lengths
    (a few ulps of products below 4 S^2).  So a robust sign is the exact sign.

    *Surely crossing*: each segment's endpoints on opposite sides of the other's line,
    robustly, so the exact segments cross too.  *Surely apart*: one segment on one side
    of the other's line, robustly (so the exact segments do not meet and their
    distance is the least endpoint-to-segment distance), and that distance beyond
    ``margin`` (distances are 1-Lipschitz in the points; their rounding, a few ulps of
    S, is inside the margins' 1e-9 of the magnitudes).
    """
    ax, ay, bx, by = a
    cx, cy, dx, dy = b
    abx, aby, cdx, cdy = bx - ax, by - ay, dx - cx, dy - cy
    lab = np.sqrt(abx * abx + aby * aby)
    lcd = np.sqrt(cdx * cdx + cdy * cdy)
    acx, acy = cx - ax, cy - ay
    lac = np.sqrt(acx * acx + acy * acy)
    adx, ady = dx - ax, dy - ay
    lad = np.sqrt(adx * adx + ady * ady)
    bcx, bcy = cx - bx, cy - by
    lbc = np.sqrt(bcx * bcx + bcy * bcy)

    def side(o: Floats, thr: Floats) -> npt.NDArray[np.int8]:
        out: npt.NDArray[np.int8] = np.where(o > thr, 1, np.where(o < -thr, -1, 0)).astype(np.int8)
        return out

    s1 = side(_cross(abx, aby, acx, acy), margin * lab + lever_a * lac + floor)
    s2 = side(_cross(abx, aby, adx, ady), margin * lab + lever_a * lad + floor)
    s3 = side(_cross(cdx, cdy, -acx, -acy), margin * lcd + lever_b * lac + floor)
    s4 = side(_cross(cdx, cdy, -bcx, -bcy), margin * lcd + lever_b * lbc + floor)
    crossing: Mask = (s1 * s2 < 0) & (s3 * s4 < 0)
    separated = (s1 * s2 > 0) | (s3 * s4 > 0)
    a_to_b = _point_segment(ax, ay, cx, cy, dx, dy)
    b_to_b = _point_segment(bx, by, cx, cy, dx, dy)
    dist = np.minimum(
        np.minimum(_point_segment(cx, cy, ax, ay, bx, by), _point_segment(dx, dy, ax, ay, bx, by)),
        np.minimum(a_to_b, b_to_b),
    )
    apart: Mask = separated & (dist > margin)  # NaN: not apart
    return apart, crossing, a_to_b, b_to_b


def _arm_error(spec: WorldSpec, lattice: Lattice) -> float:
    """A proven bound E on how far the float64 joints of the arm (:meth:`joints`) lie
    from their exact positions, for the numbers actually given (docs/model.md,
    "Numbers"; the facts are those of :mod:`graspcert.verifier.world.urdf_bound`).

    A joint value lower + k*step is within eps_q = 5u M + 4 TINY of the exact one,
    M = |lower| + (points - 1)|step| (the decimal's rounding, the step's, the product's
    and the sum's).  The cumulative angle theta_i (``np.cumsum``) adds one rounding of
    at most u times a partial sum per term, so it is within sum_{j<=i} eps_q,j + i u
    Theta_i, Theta_i = sum_{j<=i} M_j; cosine and sine are 1-Lipschitz and numpy's are
    within LIBM, so each l_j cos theta_j is within l_j (eps_theta,j + LIBM + 3u) (with
    the length's own rounding and the product's).  The sums base + sum_j l_j (cos, sin)
    add n + 2 roundings of at most u R, R = |base| + sum l.  Computed from
    non-negative terms and multiplied by 1.001 for its own rounding; inf when a
    number is beyond float64 (then the float pass is off)."""
    with np.errstate(all="ignore"):
        big = [abs(lo) + (p - 1) * abs(to_float(st))
               for lo, p, st in zip(lattice.lower, lattice.points, lattice.steps, strict=True)]
        reach = abs(spec.base[0]) + abs(spec.base[1]) + sum(abs(x) for x in spec.links)
        error, eps_theta, theta = 0.0, 0.0, 0.0
        for i, (m, length) in enumerate(zip(big, spec.links, strict=True)):
            theta += m
            eps_theta += 5 * U * m + 4 * TINY + (i + 1) * U * theta
            error += abs(length) * (min(eps_theta, 2.0) + LIBM + 3 * U)
        error += (len(spec.links) + 2) * (U * reach + TINY)
    return 1.001 * error if math.isfinite(error) else math.inf


@dataclass(frozen=True)
class Obstacles:
    """Some of a planar world's circles and polygons (all, or those the broad phase
    keeps), with the indices they have in the world."""

    circles: IntRows
    cx: Floats
    cy: Floats
    cr: Floats
    circle_margin: Floats
    polygons: IntRows
    edges: tuple[Floats, Floats, Floats, Floats]  # each (1, edges of these polygons)
    first: IntRows  # polygon j owns edges first[j] .. first[j + 1] - 1
    edge_margin: Floats  # (1, edges)


FEW_TESTS = 8  # up to this many circles and polygon edges in all skip the broad phase

class PlanarArmWorld:
    """A planar serial arm among circles and simple polygons, decided exactly.

    The float64 fast path tests all circles, and all edges of all polygons, at once
    per link (arrays of shape (configurations, links, obstacles)); each test is
    settled (surely meets, surely apart) beyond its margin, or left open.  A
    configuration no settled test makes forbidden and with an open test (or whose
    float geometry is not finite) goes to the exact path, which decides exactly its
    open tests (:mod:`graspcert.verifier.world.planar_exact`): UNSURE only if a sign is still
    undecided at the precision cap.
    """

    def __init__(self, spec: WorldSpec, lattice: Lattice, *, broad_phase: bool = True) -> None:
        self.lattice = lattice
        self.broad_phase = broad_phase
        self.links = np.array(spec.links, dtype=np.float64)
        self.base = spec.base
        self.self_collision = spec.self_collision
        self.cx = np.array([c[0][0] for c in spec.circles], dtype=np.float64)
        self.cy = np.array([c[0][1] for c in spec.circles], dtype=np.float64)
        self.cr = np.array([c[1] for c in spec.circles], dtype=np.float64)
        ex1: list[float] = []
        ey1: list[float] = []
        ex2: list[float] = []
        ey2: list[float] = []
        first: list[int] = []
        for poly in spec.polygons:
            first.append(len(ex1))
            m = len(poly)
            for e in range(m):
                (x1, y1), (x2, y2) = poly[e], poly[(e + 1) % m]
                ex1.append(x1)
                ey1.append(y1)
                ex2.append(x2)
                ey2.append(y2)
        cols = [np.array(v, dtype=np.float64)[None, :] for v in (ex1, ey1, ex2, ey2)]
        self.edges: tuple[Floats, Floats, Floats, Floats] = (cols[0], cols[1], cols[2], cols[3])
        self.first_edge = np.array(first, dtype=np.int64)  # polygon j owns edges first[j]..
        # margins (distance units) within which a float test is left open: the arm's
        # own (a bound on its float error), and per circle / per edge / for the object
        # plus TOLERANCE times their coordinates
        # the scale: every length and coordinate the float pass forms is below it
        reach = abs(spec.base[0]) + abs(spec.base[1]) + sum(abs(x) for x in spec.links)
        coords = [abs(c[0][0]) + abs(c[0][1]) + abs(c[1]) for c in spec.circles]
        coords += [abs(x) + abs(y) for poly in spec.polygons for x, y in poly]
        if spec.grasp_object is not None:
            coords.append(sum(abs(x) for x in spec.grasp_object) + abs(spec.grasp_tolerance))
        self.scale = max(1.0, reach, *coords)
        error = _arm_error(spec, lattice)
        # off (every test exact) when no bound can be given (docs/model.md, "Numbers")
        self.float_ok = self.scale <= SCALE_CAP and error <= 2.0 ** -20 * self.scale
        self.margin = TOLERANCE * max(1.0, reach) + error
        self.floor = ROUNDING * self.scale ** 2 if self.float_ok else math.inf
        self.circle_margin = self.margin + TOLERANCE * (np.abs(self.cx) + np.abs(self.cy)
                                                        + self.cr)
        e_x1, e_y1, e_x2, e_y2 = self.edges
        self.edge_margin: Floats = self.margin + TOLERANCE * np.maximum(
            np.abs(e_x1) + np.abs(e_y1), np.abs(e_x2) + np.abs(e_y2))
        self.all_obstacles = self._obstacles(np.arange(len(self.cr)),
                                             np.arange(len(self.first_edge)))
        # the broad phase's boxes [xmin, xmax, ymin, ymax]: a circle's, and a polygon's
        # (its vertices'), each widened by its own margin
        cm = self.circle_margin
        self.circle_box = np.stack([self.cx - self.cr - cm, self.cx + self.cr + cm,
                                    self.cy - self.cr - cm, self.cy + self.cr + cm], axis=1)
        self.polygon_box = np.zeros((len(first), 4), dtype=np.float64)
        if first:
            em = np.maximum.reduceat(self.edge_margin[0], self.first_edge)
            self.polygon_box = np.stack([
                np.minimum.reduceat(np.minimum(e_x1, e_x2)[0], self.first_edge) - em,
                np.maximum.reduceat(np.maximum(e_x1, e_x2)[0], self.first_edge) + em,
                np.minimum.reduceat(np.minimum(e_y1, e_y2)[0], self.first_edge) - em,
                np.maximum.reduceat(np.maximum(e_y1, e_y2)[0], self.first_edge) + em],
                axis=1)
        obj = spec.grasp_object
        self.tip_margin = (self.grasp_margin(obj, spec.grasp_tolerance) if obj is not None
                           else self.margin)
        # the exact model: every header number as its decimal
        self.q_links = [exact(x) for x in spec.links]
        self.q_base = (exact(spec.base[0]), exact(spec.base[1]))
        self.q_circles = [(exact(c[0][0]), exact(c[0][1]), exact(c[1]) ** 2)
                          for c in spec.circles]
        self.q_polygons = [[(exact(x), exact(y)) for x, y in poly] for poly in spec.polygons]
        self.trig = IntervalCache()
        # counters of the exact path (per world: evaluations, not distinct points)
        self.exact_decided = 0  # configurations (and grasp tests) decided exactly
        self.undecided_count = 0  # ... left undecided at the precision cap
        self.undecided: list[Point] = []  # the first few of those

    def grasp_margin(self, obj: tuple[float, ...], tol: float) -> float:
        """The margin of a float grasp test (inf, the test off, without a float pass)."""
        if not self.float_ok:
            return math.inf
        return self.margin + TOLERANCE * (abs(obj[0]) + abs(obj[1]) + tol)

    def describe(self) -> str:
        """One line for the verifier's note: how planar-arm geometry was decided."""
        first = f", first {list(self.undecided[0])}" if self.undecided else ""
        return (f"planar-arm geometry decided exactly: float64 where a margin settles it "
                f"(the arm's {self.margin:.3g} plus 1e-9 of the coordinates involved), else "
                f"interval arithmetic ({self.exact_decided} configurations; "
                f"{self.undecided_count} undecided{first})")

    def joints(self, rows: IntRows) -> tuple[Floats, Floats]:
        """Forward kinematics: x and y of the base and every link's far end, shape (k, n+1)."""
        theta = np.cumsum(joint_values(self.lattice, rows), axis=1)
        x = np.cumsum(self.links[None, :] * np.cos(theta), axis=1) + self.base[0]
        y = np.cumsum(self.links[None, :] * np.sin(theta), axis=1) + self.base[1]
        k = len(rows)
        xs = np.concatenate([np.full((k, 1), self.base[0]), x], axis=1)
        ys = np.concatenate([np.full((k, 1), self.base[1]), y], axis=1)
        return xs, ys

    def classify(self, rows: IntRows) -> Verdicts:
        """FREE or FORBIDDEN, exactly; UNSURE only where a sign is undecided at the cap."""
        if len(rows) == 0:
            return np.zeros(0, dtype=np.int8)
        with np.errstate(all="ignore"):
            return self._classify(rows)

    def _pairs(self) -> list[tuple[int, int]]:
        n = self.lattice.n
        return [(i, j) for i in range(n) for j in range(i + 2, n)] if self.self_collision else []

    def _obstacles(self, circles: IntRows, polygons: IntRows) -> Obstacles:
        """The circles and polygons of the given indices, as the float pass wants them."""
        ends = np.append(self.first_edge, self.edges[0].shape[1]).astype(np.int64)
        counts: IntRows = np.diff(ends)[polygons]
        starts = np.cumsum(counts) - counts
        edge = (np.repeat(self.first_edge[polygons] - starts, counts)
                + np.arange(int(counts.sum()), dtype=np.int64))
        x1, y1, x2, y2 = (e[:, edge] for e in self.edges)
        return Obstacles(circles, self.cx[circles], self.cy[circles], self.cr[circles],
                         self.circle_margin[circles], polygons, (x1, y1, x2, y2),
                         starts.astype(np.int64), self.edge_margin[:, edge])

    def _near(self, xs: Floats, ys: Floats) -> Obstacles:
        """The broad phase: the circles and polygons whose box meets the box that some
        link sweeps over these rows, widened by twice the arm's margin (the exact
        joints lie within the margin of the float ones, :func:`_arm_error`) and 1e-9
        of its coordinates.  A closed link that meets a disc or a polygon region has a
        point in it, so in its box: one whose box is apart from every link's is met by
        no link of these rows, exactly.  A non-finite joint keeps everything."""
        lo_x = np.minimum(xs[:, :-1], xs[:, 1:]).min(axis=0)
        hi_x = np.maximum(xs[:, :-1], xs[:, 1:]).max(axis=0)
        lo_y = np.minimum(ys[:, :-1], ys[:, 1:]).min(axis=0)
        hi_y = np.maximum(ys[:, :-1], ys[:, 1:]).max(axis=0)
        links = np.stack([lo_x, hi_x, lo_y, hi_y], axis=1)  # (n, 4); NaN stays NaN
        grow = 2 * self.margin + TOLERANCE * np.abs(links)
        links = links + np.array([-1.0, 1.0, -1.0, 1.0]) * grow

        def meets(boxes: Floats) -> IntRows:
            b, lk = boxes[:, None, :], links[None, :, :]
            apart = ((b[..., 0] > lk[..., 1]) | (b[..., 1] < lk[..., 0])
                     | (b[..., 2] > lk[..., 3]) | (b[..., 3] < lk[..., 2]))  # NaN: not apart
            out: IntRows = np.flatnonzero(~apart.all(axis=1))
            return out

        return self._obstacles(meets(self.circle_box), meets(self.polygon_box))

    def _classify(self, rows: IntRows) -> Verdicts:
        if not self.float_ok:  # no bound on the float pass: every test exactly
            every = self._all_tests()
            return np.array([self._exact_verdict(r, every) for r in rows.tolist()],
                            dtype=np.int8)
        # the broad phase pays only with many obstacles (a circle is one test, an edge one)
        if not self.broad_phase or len(self.cx) + self.edges[0].shape[1] <= FEW_TESTS:
            xs, ys = self.joints(rows)
            return self._classify_among(rows, xs, ys, self.all_obstacles)
        out = np.zeros(len(rows), dtype=np.int8)
        for start in range(0, len(rows), BROAD_ROWS):
            part = rows[start:start + BROAD_ROWS]
            xs, ys = self.joints(part)
            out[start:start + len(part)] = self._classify_among(part, xs, ys,
                                                                self._near(xs, ys))
        return out

    def _classify_among(self, rows: IntRows, xs: Floats, ys: Floats,
                        near: Obstacles) -> Verdicts:
        """The float pass and the exact path over the given obstacles (and the arm's own
        links): the verdict is the world's when no other obstacle can meet a link."""
        k = len(rows)
        n = self.lattice.n
        broken = np.asarray(~(np.isfinite(xs) & np.isfinite(ys)).all(axis=1), dtype=bool)
        # every link of every configuration as one column: shape (k * n, 1)
        ax, ay = xs[:, :-1].reshape(-1, 1), ys[:, :-1].reshape(-1, 1)
        bx, by = xs[:, 1:].reshape(-1, 1), ys[:, 1:].reshape(-1, 1)
        hit = np.zeros(k, dtype=bool)
        open_c = np.zeros((k, n, len(near.cr)), dtype=bool)
        open_p = np.zeros((k, n, len(near.first)), dtype=bool)
        if len(near.cr):
            gap = _point_segment(near.cx[None, :], near.cy[None, :], ax, ay, bx, by) - near.cr
            m = near.circle_margin[None, :]
            hit |= (gap < -m).reshape(k, -1).any(axis=1)
            open_c = ~(gap > m) & ~(gap < -m)  # NaN is open
            open_c = open_c.reshape(k, n, -1)
        if len(near.first):
            sure, apart = self._polygons(ax, ay, bx, by, near)
            hit |= sure.reshape(k, -1).any(axis=1)
            open_p = (~sure & ~apart).reshape(k, n, -1)
        pairs = self._pairs()
        open_s = np.zeros((k, len(pairs)), dtype=bool)
        lever = 2 * self.margin
        for col, (i, j) in enumerate(pairs):
            seg_i = (xs[:, i], ys[:, i], xs[:, i + 1], ys[:, i + 1])
            seg_j = (xs[:, j], ys[:, j], xs[:, j + 1], ys[:, j + 1])
            apart, crossing, _, _ = _segments(seg_i, seg_j, lever, lever, lever, self.floor)
            hit |= crossing
            open_s[:, col] = ~apart & ~crossing
        hit &= ~broken  # a non-finite float answer settles nothing
        out = np.where(hit, FORBIDDEN, FREE).astype(np.int8)
        need = ~hit & (broken | open_c.any(axis=(1, 2)) | open_p.any(axis=(1, 2))
                       | open_s.any(axis=1))
        for r in np.flatnonzero(need).tolist():
            if broken[r]:
                tests = self._all_tests()
            else:
                tests = ([("c", int(i), int(near.circles[c]))
                          for i, c in zip(*np.nonzero(open_c[r]), strict=True)]
                         + [("p", int(i), int(near.polygons[p]))
                            for i, p in zip(*np.nonzero(open_p[r]), strict=True)]
                         + [("s", *pairs[int(c)]) for c in np.flatnonzero(open_s[r])])
            out[r] = self._exact_verdict(rows[r].tolist(), tests)
        return out

    def _polygons(self, ax: Floats, ay: Floats, bx: Floats, by: Floats,
                  near: Obstacles) -> tuple[Mask, Mask]:
        """(surely meets, surely apart) per link and polygon, shapes (k*n, polygons)."""
        x1, y1, x2, y2 = near.edges
        first = near.first
        em = near.edge_margin
        apart, crossing, a_edge, b_edge = _segments((ax, ay, bx, by), near.edges, em,
                                                    2 * self.margin, 0.0, self.floor)
        clear = np.logical_and.reduceat(apart, first, axis=1)  # (k*n, polygons)
        crosses = np.logical_or.reduceat(crossing, first, axis=1)

        def deep(px: Floats, py: Floats, to_edges: Floats) -> Mask:
            # inside by the even-odd rule, and farther than the margin from every edge:
            # the exact point is then inside too (the segment between them meets no
            # edge), and the float ray test is right (its error is far below the
            # horizontal distance to a straddled edge, which is at least the distance)
            straddle = (y1 > py) != (y2 > py)
            xc = x1 + (py - y1) * (x2 - x1) / np.where(y1 != y2, y2 - y1, 1.0)
            odd = np.add.reduceat((straddle & (px < xc)).astype(np.int64), first, axis=1) % 2
            far = np.logical_and.reduceat(to_edges > em, first, axis=1)
            out: Mask = (odd == 1) & far
            return out

        sure = crosses | deep(ax, ay, a_edge) | deep(bx, by, b_edge)
        return sure, clear & ~sure

    # ------------------------------------------------------------ the exact path

    def _all_tests(self) -> list[tuple[str, int, int]]:
        n = self.lattice.n
        return ([("c", i, c) for i in range(n) for c in range(len(self.q_circles))]
                + [("p", i, p) for i in range(n) for p in range(len(self.q_polygons))]
                + [("s", i, j) for i, j in self._pairs()])

    def _exact_arm(self, row: list[int]) -> ExactArm:
        lat = self.lattice
        thetas: list[Fraction] = []
        acc = Fraction(0)
        for i, k in enumerate(row):
            acc += lat.value(i, k)
            thetas.append(acc)
        return ExactArm(thetas, self.q_links, self.q_base, self.trig)

    def _undecided(self, row: list[int]) -> None:
        self.undecided_count += 1
        if len(self.undecided) < KEEP_UNDECIDED:
            self.undecided.append(tuple(row))

    def _exact_verdict(self, row: list[int], tests: list[tuple[str, int, int]]) -> int:
        """FORBIDDEN if one of the tests meets, exactly; FREE if none; else UNSURE."""
        arm = self._exact_arm(row)
        cap = PRECISION_CAP
        open_ = False
        for kind, i, j in tests:
            try:
                if kind == "c":
                    cx, cy, r2 = self.q_circles[j]
                    meets = disc_meets(arm, i, (cx, cy), r2, self.q_links[i] ** 2, cap)
                elif kind == "p":
                    meets = polygon_meets(arm, i, self.q_polygons[j], cap)
                else:
                    meets = segments_meet(arm, (joint_at(i), joint_at(i + 1)),
                                           (joint_at(j), joint_at(j + 1)), cap)
            except Undecided:
                open_ = True
                continue
            if meets:
                self.exact_decided += 1
                return FORBIDDEN
        if open_:
            self._undecided(row)
            return UNSURE
        self.exact_decided += 1
        return FREE

    def tip_gaps(self, rows: IntRows, obj: tuple[float, ...]) -> Floats:
        """Distance from the gripper tip (the last link's end) to the object in float64
        (NaN: unknown); within :attr:`tip_margin` of the exact distance."""
        with np.errstate(all="ignore"):
            xs, ys = self.joints(rows)
            out: Floats = np.hypot(xs[:, -1] - obj[0], ys[:, -1] - obj[1])
        return out

    def grasp_verdicts(self, rows: IntRows, obj: tuple[float, ...], tol: float) -> Verdicts:
        """Per row: 1 if the tip is within ``tol`` of ``obj`` (|tip - obj| <= tol,
        exactly), 0 if not, 2 if undecided at the precision cap."""
        if len(rows) == 0:
            return np.zeros(0, dtype=np.int8)
        gaps = self.tip_gaps(rows, obj)
        m = self.grasp_margin(obj, tol)
        out = np.where(gaps <= tol - m, 1, 0).astype(np.int8)
        for r in np.flatnonzero(~(gaps <= tol - m) & ~(gaps > tol + m)).tolist():
            out[r] = self._exact_grasp(rows[r].tolist(), obj, tol)
        return out

    def _exact_grasp(self, row: list[int], obj: tuple[float, ...], tol: float) -> int:
        arm = self._exact_arm(row)
        ox, oy, t2 = exact(obj[0]), exact(obj[1]), exact(tol) ** 2
        n = self.lattice.n

        def gap(p: Sequence[XY]) -> Scalar:
            dx, dy = p[n][0] - ox, p[n][1] - oy
            return dx * dx + dy * dy - t2

        try:
            s = sign(gap, arm, PRECISION_CAP)
        except Undecided:
            self._undecided(row)
            return 2
        self.exact_decided += 1
        return 1 if s <= 0 else 0


def grasp_scan(world: PlanarArmWorld, lattice: Lattice, obj: tuple[float, ...],
               tol: float) -> tuple[IntRows, IntRows] | None:
    """The grasps of an object, by a scan of the whole lattice (no search), exactly.

    Returns the flat indices, in increasing (lexicographic) order, of the
    configurations whose gripper tip is within ``tol`` of the object (|tip - obj| <=
    tol, decided exactly: :meth:`PlanarArmWorld.grasp_verdicts`), and of those possibly
    within it: the same plus any left undecided at the precision cap (none expected).
    None when X has more than MAX_GRASP_SCAN points.  The float64 scan runs over the
    prefixes (all joints but the last), each joined with every value of the last joint
    in one broadcast, after dropping the prefixes whose end is surely not within tol
    of the circle the last link's tip sweeps round it (|end - obj| - l_n beyond tol
    plus three margins: by the triangle inequality no tip of theirs is a grasp);
    configurations within the tip margin of the tolerance are decided exactly.
    """
    size = lattice.size
    if size > MAX_GRASP_SCAN:
        return None
    n, last = lattice.n, lattice.points[-1]
    with np.errstate(all="ignore"):
        v_last = (float(lattice.lower[-1]) + np.arange(last, dtype=np.int64).astype(np.float64)
                  * to_float(lattice.steps[-1]))
    dims = np.array(lattice.points, dtype=np.int64)
    all_strides = strides_of(lattice)
    strides = all_strides[:-1] // last
    n_prefix = size // last
    step = max(1, CHUNK // last)
    margin = world.grasp_margin(obj, tol)
    sure: list[IntRows] = []
    maybe: list[IntRows] = []
    with np.errstate(all="ignore"):
        for start in range(0, n_prefix, step):
            pflat = np.arange(start, min(start + step, n_prefix), dtype=np.int64)
            k = len(pflat)
            if n > 1:
                prow = (pflat[:, None] // strides[None, :]) % dims[None, :-1]
                theta = np.cumsum(joint_values(lattice, np.concatenate(
                    [prow, np.zeros((k, 1), dtype=np.int64)], axis=1))[:, :-1], axis=1)
                links = world.links[None, :-1]
                px = np.cumsum(links * np.cos(theta), axis=1)[:, -1]
                py = np.cumsum(links * np.sin(theta), axis=1)[:, -1]
                a = theta[:, -1]
                # the tip lies l_n from the prefix's end e: a grasp needs | |e - obj| -
                # l_n | <= tol, so a prefix beyond that by three margins (e's error,
                # l_n's and the float steps') has none; NaN is kept
                far = np.abs(np.hypot((px + world.base[0]) - obj[0], (py + world.base[1])
                                      - obj[1]) - world.links[-1]) > tol + 3 * margin
                pflat, px, py, a = pflat[~far], px[~far], py[~far], a[~far]
                k = len(pflat)
            else:
                px = py = a = np.zeros(k)
            for lo in range(0, last, CHUNK):  # the last joint in blocks: bounded memory
                hi = min(lo + CHUNK, last)
                angle = a[:, None] + v_last[None, lo:hi]
                x = (px[:, None] + world.links[-1] * np.cos(angle)) + world.base[0]
                y = (py[:, None] + world.links[-1] * np.sin(angle)) + world.base[1]
                gaps = np.hypot(x - obj[0], y - obj[1]).ravel()
                flat = (pflat[:, None] * last
                        + np.arange(lo, hi, dtype=np.int64)[None, :]).ravel()
                yes = gaps <= tol - margin
                near = flat[~yes & ~(gaps > tol + margin)]  # NaN is near
                if len(near):
                    rows = (near[:, None] // all_strides[None, :]) % dims[None, :]
                    verdict = np.zeros(len(flat), dtype=np.int8)
                    verdict[yes] = 1
                    verdict[np.searchsorted(flat, near)] = world.grasp_verdicts(rows, obj, tol)
                    sure.append(flat[verdict == 1])
                    maybe.append(flat[verdict >= 1])
                else:
                    sure.append(flat[yes])
                    maybe.append(flat[yes])
    return np.concatenate(sure), np.concatenate(maybe)
