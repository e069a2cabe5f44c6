"""Ground truth for ``cspace`` worlds: closed boxes and closed balls in joint units,
decided **exactly** (invariant 11).  Every header number stands for its decimal
(:func:`graspcert.verifier.lattice.exact`); a box becomes an integer index interval per joint;
a ball is evaluated in float64 and re-evaluated in Fractions whenever the float result
is within a safe margin of its surface (the margin grows with the joint limits, since
a joint value is rounded by ulps of them however small it is, and is at least 1e-9).
"""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import numpy.typing as npt

from graspcert.verifier.lattice import Lattice, exact, ratio
from graspcert.verifier.world.common import (
    BROAD_ROWS,
    FORBIDDEN,
    FREE,
    Floats,
    IntRows,
    Verdicts,
    joint_values,
)
from graspcert.verifier.world.spec import WorldSpec

ExactBall = tuple[tuple[Fraction, ...], Fraction, Floats, float]  # centre, r², as floats
BOX_CELLS = 1 << 16  # row x box x joint comparisons made in one numpy batch
FEW = 4  # obstacles: with at most this many, no broad phase (it would gain nothing)
PAINT_MAX = 1 << 20  # lattice points: up to this, a box-only world is painted at once



class CSpaceWorld:
    """Closed boxes and balls in joint units, decided exactly."""

    def __init__(self, spec: WorldSpec, lattice: Lattice, *, broad_phase: bool = True) -> None:
        self.lattice = lattice
        lows, highs = [], []
        # (x - lower) / step = (x_n l_d - l_n x_d) s_d / (x_d l_d s_n) for x = x_n / x_d,
        # lower = l_n / l_d, step = s_n / s_d: exact, in integers
        axes = [(b.numerator, b.denominator, s.numerator, s.denominator)
                for b, s in zip(map(exact, lattice.lower), lattice.steps, strict=True)]
        for lo, hi in spec.boxes:
            a, b = [], []
            for i, (ln, ld, sn, sd) in enumerate(axes):
                # indices k with lo <= lower + k*step <= hi, exactly
                (xn, xd), (yn, yd) = ratio(lo[i]), ratio(hi[i])
                kmin = -((ln * xd - xn * ld) * sd // (xd * ld * sn))  # the ceiling
                kmax = (yn * ld - ln * yd) * sd // (yd * ld * sn)
                top = lattice.points[i]
                a.append(min(max(kmin, -1), top))
                b.append(min(max(kmax, -1), top))
            lows.append(a)
            highs.append(b)
        self.box_lo = np.array(lows, dtype=np.int64).reshape(-1, lattice.n)
        self.box_hi = np.array(highs, dtype=np.int64).reshape(-1, lattice.n)
        self.balls: list[ExactBall] = [(tuple(exact(c) for c in center), exact(r) ** 2,
                                        np.array(center, dtype=np.float64), float(r))
                                       for center, r in spec.balls]
        self.broad_phase = broad_phase
        # each ball's box in joint units, widened by 1e-6 of the magnitudes involved
        n = lattice.n
        cen = np.array([b[2] for b in self.balls], dtype=np.float64).reshape(-1, n)
        rad = np.array([b[3] for b in self.balls], dtype=np.float64).reshape(-1, 1)
        span = np.array([abs(lo) + abs(hi) for lo, hi in zip(lattice.lower, lattice.upper,
                                                             strict=True)], dtype=np.float64)
        wide = rad + 1e-6 * (np.abs(cen) + rad + span[None, :]) + 1e-300
        self.ball_lo, self.ball_hi = cen - wide, cen + wide

    def painted(self) -> Verdicts | None:
        """Every point's verdict + 1, for truth.judge, when X has at most PAINT_MAX
        points and every obstacle is a box: FREE, then each box's index intervals
        (exact integers) painted FORBIDDEN.  None otherwise (then points are classified
        as they are sensed)."""
        lat = self.lattice
        if self.balls or lat.size > PAINT_MAX:
            return None
        out = np.full(lat.points, FREE + 1, dtype=np.int8)
        for lo, hi in zip(self.box_lo.tolist(), self.box_hi.tolist(), strict=True):
            out[tuple(slice(max(a, 0), b + 1) for a, b in zip(lo, hi, strict=True))] = \
                FORBIDDEN + 1
        flat: Verdicts = out.reshape(-1)
        return flat

    def classify(self, rows: IntRows) -> Verdicts:
        """FREE or FORBIDDEN, exactly.  With the broad phase, each BROAD_ROWS
        consecutive rows test only the boxes whose index intervals meet their own
        (integers: exact) and the balls whose bounding box, widened by 1e-6 of the
        magnitudes involved, meets their float joint values (an exact value is within
        ulps of its float, so a ball dropped holds none of the rows)."""
        hit = np.zeros(len(rows), dtype=bool)
        few = len(self.box_lo) + len(self.balls) <= FEW  # then blocks would gain nothing
        step = BROAD_ROWS if self.broad_phase and not few else max(len(rows), 1)
        for start in range(0, len(rows), step):
            part = rows[start:start + step]
            hit[start:start + len(part)] = self._classify_part(part)
        return hit.astype(np.int8)

    def _classify_part(self, rows: IntRows) -> npt.NDArray[np.bool_]:
        hit = np.zeros(len(rows), dtype=bool)
        if not len(rows):
            return hit
        box_lo, box_hi = self.box_lo, self.box_hi
        balls = list(range(len(self.balls)))
        if self.broad_phase and len(box_lo) + len(balls) > FEW:
            lo, hi = rows.min(axis=0), rows.max(axis=0)
            meet = ((box_lo <= hi) & (box_hi >= lo)).all(axis=1)
            box_lo, box_hi = box_lo[meet], box_hi[meet]
            if balls:
                vals = joint_values(self.lattice, rows)
                vlo, vhi = vals.min(axis=0), vals.max(axis=0)
                balls = np.flatnonzero(((self.ball_lo <= vhi) & (self.ball_hi >= vlo))
                                       .all(axis=1)).tolist()
        # every row against every box left, in BOX_CELLS-sized blocks of boxes (integers)
        per = max(1, BOX_CELLS // max(1, len(rows) * self.lattice.n))
        for b in range(0, len(box_lo), per):
            lo_b, hi_b = box_lo[None, b:b + per, :], box_hi[None, b:b + per, :]
            r = rows[:, None, :]
            hit |= ((r >= lo_b) & (r <= hi_b)).all(axis=2).any(axis=1)  # type: ignore[call-overload]
        if balls:
            with np.errstate(all="ignore"):
                hit = self._balls(rows, hit, [self.balls[b] for b in balls])
        return hit

    def _balls(self, rows: IntRows, hit: npt.NDArray[np.bool_],
               balls: list[ExactBall]) -> npt.NDArray[np.bool_]:
        """Ball membership: float64 where it is clear, exact Fractions near the surface.

        The float test decides only where it is clearly far from the surface (its band is
        at least 1e-9 absolute, and 1e-9 relative to the joint limits, far above the float
        error of the values, also when a step underflows); anything else (close,
        overflowed to inf, NaN) is decided exactly.
        """
        vals = joint_values(self.lattice, rows)
        # a value lower + k*step is rounded by up to an ulp of |lower| + |upper|, however
        # small the value itself is: the band grows with the joint's limits
        lat = self.lattice
        span = np.array([abs(lo) + abs(hi) for lo, hi in zip(lat.lower, lat.upper, strict=True)],
                        dtype=np.float64)
        for exact_c, exact_r2, c, r in balls:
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
