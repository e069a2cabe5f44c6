"""Ground truth (invariant "ground-truth"): the verifier's own model of the world.

The header of a trace recorded in simulation holds the world: obstacles, and for a
planar arm its links.  This module re-evaluates it independently of the producer,
to confirm what the sensor reported (preliminary condition 6), that the robot never
stood in a forbidden configuration, and that "cannot be grasped" is true.

* ``cspace``: closed boxes and closed balls in joint units, decided **exactly**: every
  header number stands for its decimal (:func:`verifier.lattice.exact`); a box becomes
  an integer index interval per joint; a ball is evaluated in float64 and re-evaluated in Fractions
  whenever the float result is within a safe margin of the boundary.
* ``planar-arm``: joint i turns link i relative to link i-1 (the first from the x
  axis), the chain starts at ``base``.  A configuration is forbidden iff a link
  segment meets a closed circle or a closed simple polygon, or (self_collision) two
  non-adjacent links meet.  This needs sines and cosines, so it runs in float64 and
  answers FREE, FORBIDDEN or UNSURE: UNSURE when the geometry is within
  :attr:`PlanarArmWorld.margin` of touching (TOLERANCE = 1e-9 relative to the scene's
  largest magnitude, see :func:`_margin`).  The checker flags a mismatch only
  against a sure answer.

Every evaluation is a numpy batch over index rows; nothing is cached, so memory
stays bounded by the batch.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from fractions import Fraction
from typing import Protocol

import numpy as np
import numpy.typing as npt

from verifier.lattice import Lattice, Point, exact
from verifier.records import WorldSpec

FREE, FORBIDDEN, UNSURE = 0, 1, 2
TOLERANCE = 1e-9  # planar-arm geometry: relative margin within which we do not judge
MAX_SEARCH = 2_000_000  # lattice points: the full-knowledge search runs up to this size
MAX_MOVES = 100_000  # and with at most this many neighbours per point
MAX_GRASP_SCAN = 20_000_000  # lattice points scanned for the grasps of an object
CHUNK = 1 << 16

IntRows = npt.NDArray[np.int64]
Verdicts = npt.NDArray[np.int8]
Floats = npt.NDArray[np.float64]


class World(Protocol):
    """Classifies index rows (inside X) as FREE, FORBIDDEN or UNSURE."""

    def classify(self, rows: IntRows) -> Verdicts: ...


def build(spec: WorldSpec, lattice: Lattice) -> World:
    """The world a header describes."""
    if spec.kind == "cspace":
        return CSpaceWorld(spec, lattice)
    return PlanarArmWorld(spec, lattice)


def _values(lattice: Lattice, rows: IntRows) -> Floats:
    """Joint values of index rows in float64 (error ~1 ulp of the value)."""
    lo = np.array(lattice.lower, dtype=np.float64)
    st = np.array([float(s) for s in lattice.steps], dtype=np.float64)
    out: Floats = lo[None, :] + rows.astype(np.float64) * st[None, :]
    return out


# ---------------------------------------------------------------------------- cspace


class CSpaceWorld:
    """Closed boxes and balls in joint units, decided exactly."""

    def __init__(self, spec: WorldSpec, lattice: Lattice) -> None:
        self.lattice = lattice
        lows, highs = [], []
        for lo, hi in spec.boxes:
            a, b = [], []
            for i in range(lattice.n):
                # indices k with lo <= lower + k*step <= hi, exactly
                base = exact(lattice.lower[i])
                s = lattice.steps[i]
                kmin = math.ceil((exact(lo[i]) - base) / s)
                kmax = math.floor((exact(hi[i]) - base) / s)
                top = lattice.points[i]
                a.append(min(max(kmin, -1), top))
                b.append(min(max(kmax, -1), top))
            lows.append(a)
            highs.append(b)
        self.box_lo = np.array(lows, dtype=np.int64).reshape(-1, lattice.n)
        self.box_hi = np.array(highs, dtype=np.int64).reshape(-1, lattice.n)
        self.balls = [(tuple(exact(c) for c in center), exact(r) ** 2,
                       np.array(center, dtype=np.float64), float(r))
                      for center, r in spec.balls]

    def classify(self, rows: IntRows) -> Verdicts:
        hit = np.zeros(len(rows), dtype=bool)
        for lo, hi in zip(self.box_lo, self.box_hi, strict=True):
            hit |= ((rows >= lo) & (rows <= hi)).all(axis=1)
        if self.balls and len(rows):
            with np.errstate(all="ignore"):
                hit = self._balls(rows, hit)
        return hit.astype(np.int8)

    def _balls(self, rows: IntRows, hit: npt.NDArray[np.bool_]) -> npt.NDArray[np.bool_]:
        """Ball membership: float64 where it is clear, exact Fractions near the surface.

        The float test decides only where it is clearly far from the surface (its band is
        at least 1e-9 absolute, and 1e-9 relative to the joint limits, far above the float
        error of the values, also when a step underflows); anything else (close,
        overflowed to inf, NaN) is decided exactly.
        """
        vals = _values(self.lattice, rows)
        # a value lower + k*step is rounded by up to an ulp of |lower| + |upper|, however
        # small the value itself is: the band grows with the joint's limits
        lat = self.lattice
        span = np.array([abs(lo) + abs(hi) for lo, hi in zip(lat.lower, lat.upper, strict=True)],
                        dtype=np.float64)
        for exact_c, exact_r2, c, r in self.balls:
            d2 = np.sum((vals - c[None, :]) ** 2, axis=1)
            scale = np.sum((np.abs(vals) + np.abs(c[None, :]) + span[None, :] + 1.0) ** 2,
                           axis=1) + r * r
            near = ~(np.abs(d2 - r * r) > 1e-9 * scale)  # NaN and inf land here
            hit |= (d2 <= r * r) & ~near
            for j in np.flatnonzero(near & ~hit).tolist():
                hit[j] = self._in_ball(rows[j].tolist(), exact_c, exact_r2)
        return hit

    def _in_ball(self, k: list[int], c: tuple[Fraction, ...], r2: Fraction) -> bool:
        lat = self.lattice
        return sum((lat.value(i, k[i]) - c[i]) ** 2 for i in range(lat.n)) <= r2


# ---------------------------------------------------------------------------- planar arm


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


def _segments(a: tuple[Floats, Floats, Floats, Floats], b: tuple[Floats, Floats, Floats, Floats],
              margin: float | Floats) -> tuple[Floats, npt.NDArray[np.bool_], Floats, Floats]:
    """Segments a = AB and b = CD (broadcasting): (distance, robust proper crossing,
    distance from A to b, distance from B to b).

    The distance is 0 for a proper crossing and otherwise the least endpoint-to-segment
    distance, which is exact for every other way two segments can meet.  A crossing is
    *robust* when each segment's endpoints lie on opposite sides of the other's line by
    more than ``margin``.  Signs are multiplied, not the orientations themselves, which
    could overflow or underflow.
    """
    ax, ay, bx, by = a
    cx, cy, dx, dy = b
    abx, aby, cdx, cdy = bx - ax, by - ay, dx - cx, dy - cy
    o1 = _cross(abx, aby, cx - ax, cy - ay)
    o2 = _cross(abx, aby, dx - ax, dy - ay)
    o3 = _cross(cdx, cdy, ax - cx, ay - cy)
    o4 = _cross(cdx, cdy, bx - cx, by - cy)
    proper = (np.sign(o1) * np.sign(o2) < 0) & (np.sign(o3) * np.sign(o4) < 0)
    lab = np.sqrt(abx * abx + aby * aby)
    lcd = np.sqrt(cdx * cdx + cdy * cdy)
    robust = (proper & (np.minimum(np.abs(o1), np.abs(o2)) > margin * lab)
              & (np.minimum(np.abs(o3), np.abs(o4)) > margin * lcd))
    a_to_b = _point_segment(ax, ay, cx, cy, dx, dy)
    b_to_b = _point_segment(bx, by, cx, cy, dx, dy)
    dist = np.minimum(
        np.minimum(_point_segment(cx, cy, ax, ay, bx, by), _point_segment(dx, dy, ax, ay, bx, by)),
        np.minimum(a_to_b, b_to_b),
    )
    dist = np.where(proper, 0.0, dist)
    return dist, robust, a_to_b, b_to_b


def _arm_margin(spec: WorldSpec, lattice: Lattice) -> float:
    """The distance within which float64 geometry of the arm alone is not trusted.

    Relative, not absolute: TOLERANCE (1e-9) times the arm's reach from the origin,
    plus what an angle's rounding can move the arm (its reach times a few ulps of the
    largest cumulative joint angle, per joint).  Each obstacle, and the object, adds
    TOLERANCE times its own coordinates (:class:`PlanarArmWorld`).  Float64 rounds
    ~1e-16 relative per operation, so a sure answer is many orders of magnitude clear
    of rounding, at any scale.
    """
    reach = abs(spec.base[0]) + abs(spec.base[1]) + sum(spec.links)  # inf if beyond float64
    theta = sum(max(abs(lo), abs(hi)) for lo, hi in zip(lattice.lower, lattice.upper,
                                                         strict=True))
    n = max(lattice.n, 1)
    return TOLERANCE * reach + reach * 8 * n * float(np.spacing(max(theta, 1.0)))


class PlanarArmWorld:
    """A planar serial arm among circles and simple polygons (float64, with a margin).

    All circles, and all edges of all polygons, are tested at once per link: arrays of
    shape (configurations, obstacles) or (configurations, edges).
    """

    def __init__(self, spec: WorldSpec, lattice: Lattice) -> None:
        self.lattice = lattice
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
        # margins (distance units) within which an answer is UNSURE: the arm's own, and
        # per circle / per edge / for the object, plus TOLERANCE times their coordinates
        self.margin = _arm_margin(spec, lattice)
        self.circle_margin = self.margin + TOLERANCE * (np.abs(self.cx) + np.abs(self.cy)
                                                        + self.cr)
        e_x1, e_y1, e_x2, e_y2 = self.edges
        self.edge_margin: Floats = self.margin + TOLERANCE * np.maximum(
            np.abs(e_x1) + np.abs(e_y1), np.abs(e_x2) + np.abs(e_y2))
        obj = spec.grasp_object
        self.tip_margin = self.margin + (TOLERANCE * (abs(obj[0]) + abs(obj[1])
                                                      + spec.grasp_tolerance)
                                         if obj is not None else 0.0)

    def joints(self, rows: IntRows) -> tuple[Floats, Floats]:
        """Forward kinematics: x and y of the base and every link's far end, shape (k, n+1)."""
        theta = np.cumsum(_values(self.lattice, rows), axis=1)
        x = np.cumsum(self.links[None, :] * np.cos(theta), axis=1) + self.base[0]
        y = np.cumsum(self.links[None, :] * np.sin(theta), axis=1) + self.base[1]
        k = len(rows)
        xs = np.concatenate([np.full((k, 1), self.base[0]), x], axis=1)
        ys = np.concatenate([np.full((k, 1), self.base[1]), y], axis=1)
        return xs, ys

    def classify(self, rows: IntRows) -> Verdicts:
        """FREE, FORBIDDEN or UNSURE; UNSURE also wherever the float geometry is not finite."""
        if len(rows) == 0:
            return np.zeros(0, dtype=np.int8)
        with np.errstate(all="ignore"):
            return self._classify(rows)

    def _classify(self, rows: IntRows) -> Verdicts:
        k = len(rows)
        xs, ys = self.joints(rows)
        broken = ~(np.isfinite(xs).all(axis=1) & np.isfinite(ys).all(axis=1))
        n = self.lattice.n
        # every link of every configuration as one column: shape (k * n, 1)
        ax, ay = xs[:, :-1].reshape(-1, 1), ys[:, :-1].reshape(-1, 1)
        bx, by = xs[:, 1:].reshape(-1, 1), ys[:, 1:].reshape(-1, 1)
        sure = np.zeros(k * n, dtype=bool)
        unsure = np.zeros(k * n, dtype=bool)
        if len(self.cr):
            gap = _point_segment(self.cx[None, :], self.cy[None, :], ax, ay, bx, by) - self.cr
            m = self.circle_margin[None, :]
            sure |= (gap < -m).any(axis=1)
            unsure |= (~(np.abs(gap) > m)).any(axis=1)  # NaN is unsure
        if len(self.first_edge):
            s, u = self._polygons(ax, ay, bx, by)
            sure |= s
            unsure |= u
        hit = sure.reshape(k, n).any(axis=1)
        near = unsure.reshape(k, n).any(axis=1)
        if self.self_collision:
            for i in range(n):
                for j in range(i + 2, n):
                    seg_i = (xs[:, i], ys[:, i], xs[:, i + 1], ys[:, i + 1])
                    seg_j = (xs[:, j], ys[:, j], xs[:, j + 1], ys[:, j + 1])
                    d, robust, _, _ = _segments(seg_i, seg_j, self.margin)
                    hit |= robust
                    near |= ~(d > self.margin)  # NaN is unsure
        out = np.where(broken, UNSURE, np.where(hit, FORBIDDEN, np.where(near, UNSURE, FREE)))
        return out.astype(np.int8)

    def _polygons(self, ax: Floats, ay: Floats, bx: Floats,
                  by: Floats) -> tuple[npt.NDArray[np.bool_], npt.NDArray[np.bool_]]:
        """(surely meets some polygon, too close to tell) for one link, shapes (k,)."""
        x1, y1, x2, y2 = self.edges
        first = self.first_edge
        em = self.edge_margin
        d, robust, a_edge, b_edge = _segments((ax, ay, bx, by), self.edges, em)
        clear = np.logical_and.reduceat(d > em, first, axis=1)  # (k, polygons); NaN: not
        crossing = np.logical_or.reduceat(robust, first, axis=1)

        def deep(px: Floats, py: Floats, to_edges: Floats) -> npt.NDArray[np.bool_]:
            # inside by the even-odd rule, and farther than the margin from every edge
            straddle = (y1 > py) != (y2 > py)
            xc = x1 + (py - y1) * (x2 - x1) / np.where(y1 != y2, y2 - y1, 1.0)
            odd = np.add.reduceat((straddle & (px < xc)).astype(np.int64), first, axis=1) % 2
            far = np.logical_and.reduceat(to_edges > em, first, axis=1)
            out: npt.NDArray[np.bool_] = (odd == 1) & far
            return out

        sure = crossing | deep(ax, ay, a_edge) | deep(bx, by, b_edge)
        return np.any(sure, axis=1), np.any(~clear, axis=1)

    def tip_gaps(self, rows: IntRows, obj: tuple[float, float]) -> Floats:
        """Distance from the gripper tip (the last link's end) to the object (NaN: unknown)."""
        with np.errstate(all="ignore"):
            xs, ys = self.joints(rows)
            out: Floats = np.hypot(xs[:, -1] - obj[0], ys[:, -1] - obj[1])
        return out


# ---------------------------------------------------------------------------- search


def classify_points(world: World, pts: Sequence[Point], n: int) -> Verdicts:
    """Verdicts for a list of lattice points (all inside X)."""
    rows = np.array(pts, dtype=np.int64).reshape(-1, n)
    return world.classify(rows)


def strides_of(lattice: Lattice) -> IntRows:
    """Row-major strides: the flat index of a point is its dot product with them."""
    n = lattice.n
    strides = np.ones(n, dtype=np.int64)
    for i in range(n - 2, -1, -1):
        strides[i] = strides[i + 1] * lattice.points[i + 1]
    return strides


def grasp_scan(world: PlanarArmWorld, lattice: Lattice, obj: tuple[float, float],
               tol: float) -> tuple[IntRows, IntRows] | None:
    """The grasps of an object, by a scan of the whole lattice (no search).

    Returns the flat indices, in increasing (lexicographic) order, of the
    configurations whose gripper tip is surely within ``tol`` of the object (closer
    than tol - margin) and of those possibly within it (not farther than tol +
    margin, or not computable; margin: :attr:`PlanarArmWorld.tip_margin`).  None when X
    has more than MAX_GRASP_SCAN points.  The scan runs over the prefixes (all joints
    but the last), each joined with every value of the last joint in one broadcast;
    the tip is summed in the order of :meth:`PlanarArmWorld.tip_gaps`, so both give
    the same floats.
    """
    size = lattice.size
    if size > MAX_GRASP_SCAN:
        return None
    n, last = lattice.n, lattice.points[-1]
    v_last = (float(lattice.lower[-1])
              + np.arange(last, dtype=np.int64).astype(np.float64) * float(lattice.steps[-1]))
    dims = np.array(lattice.points[:-1], dtype=np.int64)
    strides = strides_of(lattice)[:-1] // last
    n_prefix = size // last
    step = max(1, CHUNK // last)
    sure: list[IntRows] = []
    maybe: list[IntRows] = []
    with np.errstate(all="ignore"):
        for start in range(0, n_prefix, step):
            pflat = np.arange(start, min(start + step, n_prefix), dtype=np.int64)
            k = len(pflat)
            if n > 1:
                prow = (pflat[:, None] // strides[None, :]) % dims[None, :]
                theta = np.cumsum(_values(lattice, np.concatenate(
                    [prow, np.zeros((k, 1), dtype=np.int64)], axis=1))[:, :-1], axis=1)
                links = world.links[None, :-1]
                px = np.cumsum(links * np.cos(theta), axis=1)[:, -1]
                py = np.cumsum(links * np.sin(theta), axis=1)[:, -1]
                a = theta[:, -1]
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
                sure.append(flat[gaps <= tol - world.tip_margin])
                maybe.append(flat[~(gaps > tol + world.tip_margin)])  # NaN is possible
    return np.concatenate(sure), np.concatenate(maybe)


def reachable_targets(world: World, lattice: Lattice, q0: Point,
                      targets: Sequence[Point], *, unsure_free: bool) -> list[Point] | None:
    """Full-knowledge search: the targets reachable from q0 in the world.

    Breadth-first over the whole lattice with the true world (the one search the
    verifier makes: it judges the world, not the proof).  None when the lattice is
    larger than MAX_SEARCH points.  With ``unsure_free`` the UNSURE points count as
    free, so an empty answer proves that no target is reachable whatever the rounding
    (the test for "cannot be grasped"); without, they count as blocked, so a reported
    target is reachable whatever the rounding.
    """
    size = lattice.size
    if size > MAX_SEARCH:
        return None
    n = lattice.n
    dims = np.array(lattice.points, dtype=np.int64)
    strides = strides_of(lattice)
    free = np.empty(size, dtype=bool)
    for start in range(0, size, CHUNK):
        flat = np.arange(start, min(start + CHUNK, size), dtype=np.int64)
        rows = (flat[:, None] // strides[None, :]) % dims[None, :]
        verdict = world.classify(rows)
        free[start:start + len(flat)] = ((verdict == FREE) | (verdict == UNSURE)
                                         if unsure_free else verdict == FREE)
    seen = np.zeros(size, dtype=bool)
    found: list[IntRows] = []
    s0 = int(np.dot(np.array(q0, dtype=np.int64), strides))
    if not free[s0]:
        return []
    seen[s0] = True
    frontier = np.array([s0], dtype=np.int64)
    moves = np.array(lattice.moves(), dtype=np.int64).reshape(-1, n)
    steps = moves @ strides
    while len(frontier):
        for lo in range(0, len(frontier), CHUNK // len(moves) + 1):
            part = frontier[lo:lo + CHUNK // len(moves) + 1]
            rows = (part[:, None] // strides[None, :]) % dims[None, :]
            nb = rows[:, None, :] + moves[None, :, :]
            ok = np.all((nb >= 0) & (nb < dims), axis=2)
            flat = (part[:, None] + steps[None, :])[ok]
            flat = np.unique(flat[free[flat] & ~seen[flat]])
            seen[flat] = True
            found.append(flat)
        frontier = np.concatenate(found) if found else np.zeros(0, dtype=np.int64)
        found = []
    out = []
    for t in targets:
        if seen[int(np.dot(np.array(t, dtype=np.int64), strides))]:
            out.append(t)
    return out
