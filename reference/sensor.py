"""The sensor system SS of preliminary condition 6, made exact on the lattice.

Y(c) is the set of lattice points of X within Euclidean distance r of c, measured in
joint units.  The ball is closed and is computed once, in exact rational arithmetic
on the decimal values of the scenario's numbers, as a list of integer offsets (the
*stencil*); from then on ``Y(c) = (c + stencil) ∩ X`` is integer arithmetic only.
Q(c) are the points of Y(c) the world reports forbidden, Z(c) the rest.
"""

from __future__ import annotations

import decimal
import math
import sys
from dataclasses import dataclass
from fractions import Fraction
from typing import Protocol

import numpy as np
import numpy.typing as npt

from graspcert.reference.lattice import IntArray, Lattice, exact, nearest_float

MAX_STENCIL = 250_000


class StencilError(ValueError):
    """The sensor radius does not fit the lattice (too small or too large)."""


def _integer_scale(lattice: Lattice, radius: float) -> tuple[list[int], int]:
    """Steps and radius multiplied by a common denominator: exact integers."""
    r = exact(radius)
    fr = [*lattice.steps, r]
    den = math.lcm(*(f.denominator for f in fr))
    ints = [int(f * den) for f in fr]
    return ints[:-1], ints[-1]


def ball_stencil(lattice: Lattice, radius: float) -> IntArray:
    """Integer offsets d with sum_i (d_i * step_i)^2 <= r^2, in lexicographic order.

    Offsets with |d_i| >= points_i can never land in X and are left out, so a huge
    radius on a small lattice stays a small stencil.
    """
    steps, rr = _integer_scale(lattice, radius)
    r2 = rr * rr
    partial: list[tuple[int, tuple[int, ...]]] = [(0, ())]
    for s, n in zip(steps, lattice.points, strict=True):
        reach = min(rr // s, n - 1)
        if len(partial) * (2 * reach + 1) > 50 * MAX_STENCIL:
            raise StencilError(
                f"the sensor ball holds more than {MAX_STENCIL} lattice points; "
                "use a smaller radius"
            )
        nxt: list[tuple[int, tuple[int, ...]]] = []
        for acc, pre in partial:
            for d in range(-reach, reach + 1):
                v = acc + (d * s) ** 2
                if v <= r2:
                    nxt.append((v, (*pre, d)))
        partial = nxt
        if len(partial) > MAX_STENCIL:
            raise StencilError(
                f"the sensor ball holds more than {MAX_STENCIL} lattice points; "
                "use a smaller radius"
            )
    rows = sorted(off for _, off in partial)
    return np.array(rows, dtype=np.int64).reshape(-1, lattice.dim)


def _sqrt_estimate(x: Fraction) -> float:
    """A float within an ulp or two of sqrt(x), x > 0, however small or large x is.

    ``math.sqrt(float(x))`` for ordinary x; when float(x) underflows (the square of a
    tiny step) the root is taken in decimal arithmetic, which has no such limit, so the
    caller's one-ulp-at-a-time search starts next to the answer.
    """
    f = nearest_float(x)
    if sys.float_info.min <= f < math.inf:
        return math.sqrt(f)
    with decimal.localcontext() as ctx:
        ctx.prec = 40
        ctx.Emax = decimal.MAX_EMAX
        root = (decimal.Decimal(x.numerator) / decimal.Decimal(x.denominator)).sqrt()
    return float(root)  # inf when even the root is beyond float64


def _short_enough(need: float, worst: Fraction) -> float:
    """The radius to suggest: ``need`` (the least float that is enough) in the fewest
    significant digits that are still enough, no more than a relative 1e-9 above it."""
    for digits in range(1, 18):
        for rounding in (decimal.ROUND_FLOOR, decimal.ROUND_CEILING):
            cand = float(decimal.Context(prec=digits, rounding=rounding).create_decimal(need))
            if cand <= need * (1 + 1e-9) and exact(cand) ** 2 >= worst:
                return cand
    return need


def check_radius_covers_moves(lattice: Lattice, radius: float) -> None:
    """The theorem needs the blocked next point inside Y(q*): every move within r.

    The comparison is exact, so a radius written as the decimal step (0.3 for a
    step of exactly 3/10) can fall short of it; the message names the smallest
    float radius that is enough.
    """
    worst: Fraction = max(
        sum(((m * s) ** 2 for m, s in zip(row, lattice.steps, strict=True)), Fraction(0))
        for row in lattice.moves.tolist()
    )
    if exact(radius) ** 2 < worst:
        need = _sqrt_estimate(worst)
        while need < math.inf and exact(need) ** 2 < worst:
            need = math.nextafter(need, math.inf)
        least = (f"use at least {_short_enough(need, worst)!r}" if need < math.inf
                 else "no float64 radius is that large")
        raise StencilError(
            f"{radius!r} is less than one lattice move (the ball must hold the blocked "
            f"next point); {least}"
        )


class World(Protocol):
    """Ground truth, seen by the algorithm only through the sensor."""

    def forbidden(self, pts: IntArray) -> npt.NDArray[np.bool_]:
        """For index rows inside X: True where the configuration is forbidden."""
        ...


@dataclass
class Sensor:
    """SS: reads the world over the stencil at the current point (one numpy call)."""

    lattice: Lattice
    world: World
    stencil: IntArray
    calls: int = 0

    def sense(self, c: tuple[int, ...]) -> IntArray:
        """Algorithm 1 STEP 1: return Q(c) as index rows, lexicographically sorted."""
        self.calls += 1
        y = np.asarray(c, dtype=np.int64)[None, :] + self.stencil
        y = y[self.lattice.inside_mask(y)]
        return y[self.world.forbidden(y)]

    def probe(self, pts: IntArray) -> npt.NDArray[np.bool_]:
        """STEP 4: is each next point of the path forbidden? (contact check ahead)."""
        return self.world.forbidden(pts)
