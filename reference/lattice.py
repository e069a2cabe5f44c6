"""The configuration lattice: the box X of inequality (1), sampled.

X is ``lower <= q <= upper``; joint ``i`` takes ``points[i]`` values, both ends
included, ``value(k) = lower + k * (upper - lower) / (points - 1)``.  The algorithm
only ever sees integer index tuples ``k``; inside the planner a point is also
encoded as one Python/NumPy integer (row-major, so numeric order equals
lexicographic order of index tuples).  Floats appear only here, at the edge, when
the world turns indices into joint values.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from fractions import Fraction
from functools import cached_property

import numpy as np
import numpy.typing as npt

Point = tuple[int, ...]


def exact(x: float) -> Fraction:
    """The exact rational a scenario number stands for: its shortest decimal form.

    ``0.4`` in a scenario means 2/5, not the nearby binary float, so that a box
    face, a sensor radius or a joint limit written in decimals lands exactly where
    the user wrote it relative to the lattice.
    """
    return Fraction(repr(float(x)))


def nearest_float(q: Fraction) -> float:
    """float(q), correctly rounded, or ±inf where ``float(q)`` would raise
    OverflowError (a Fraction beyond 1.8e308): the float passes treat it as "unsure"."""
    try:
        return float(q)
    except OverflowError:
        return float("inf") if q > 0 else float("-inf")


IntArray = npt.NDArray[np.int64]

ADJACENCIES = ("axis", "full")


@dataclass(frozen=True)
class Lattice:
    """The sampled box X with its neighbour relation."""

    lower: tuple[float, ...]
    upper: tuple[float, ...]
    points: tuple[int, ...]
    adjacency: str = "axis"

    @property
    def dim(self) -> int:
        return len(self.points)

    @cached_property
    def size(self) -> int:
        """Number of lattice points (may exceed any array we could allocate)."""
        return int(np.prod([int(p) for p in self.points], dtype=object))

    @cached_property
    def steps(self) -> tuple[Fraction, ...]:
        """Exact lattice steps, from the decimal values of the scenario's numbers."""
        return tuple(
            (exact(u) - exact(lo)) / (p - 1)
            for lo, u, p in zip(self.lower, self.upper, self.points, strict=True)
        )

    @cached_property
    def steps_f(self) -> npt.NDArray[np.float64]:
        """The steps rounded to float64 (correctly); a step beyond the float range
        (upper − lower above 1.8e308) is inf, never an OverflowError: the worlds' float
        passes leave what it touches to their exact paths."""
        return np.array([nearest_float(s) for s in self.steps], dtype=np.float64)

    @cached_property
    def strides(self) -> IntArray:
        """Row-major strides of the flat encoding."""
        s = np.ones(self.dim, dtype=np.int64)
        for i in range(self.dim - 2, -1, -1):
            s[i] = s[i + 1] * self.points[i + 1]
        return s

    @cached_property
    def points_arr(self) -> IntArray:
        return np.array(self.points, dtype=np.int64)

    @cached_property
    def moves(self) -> IntArray:
        """Neighbour offsets, lexicographically sorted: 2n (axis) or 3^n - 1 (full)."""
        if self.adjacency == "axis":
            rows = []
            for i in range(self.dim):
                for d in (-1, 1):
                    r = [0] * self.dim
                    r[i] = d
                    rows.append(r)
            rows.sort()
            return np.array(rows, dtype=np.int64).reshape(-1, self.dim)
        full = [r for r in itertools.product((-1, 0, 1), repeat=self.dim) if any(r)]
        return np.array(full, dtype=np.int64).reshape(-1, self.dim)

    # --- encoding -------------------------------------------------------------------

    def flat(self, p: Point) -> int:
        return int(np.dot(np.asarray(p, dtype=np.int64), self.strides))

    def flat_many(self, pts: IntArray) -> IntArray:
        return np.asarray(pts, dtype=np.int64) @ self.strides

    def unflat(self, f: int) -> Point:
        out = []
        for s, p in zip(self.strides.tolist(), self.points, strict=True):
            out.append((f // s) % p)
        return tuple(out)

    def unflat_many(self, fs: IntArray) -> IntArray:
        fs = np.asarray(fs, dtype=np.int64)
        return (fs[:, None] // self.strides[None, :]) % self.points_arr[None, :]

    # --- geometry at the edge ---------------------------------------------------------

    def contains(self, p: Point) -> bool:
        """Inequality (1) on the lattice: 0 <= k_i < points_i."""
        return len(p) == self.dim and all(0 <= k < n for k, n in zip(p, self.points, strict=True))

    def inside_mask(self, pts: IntArray) -> npt.NDArray[np.bool_]:
        out: npt.NDArray[np.bool_] = np.all((pts >= 0) & (pts < self.points_arr[None, :]), axis=1)
        return out

    def values(self, pts: IntArray) -> npt.NDArray[np.float64]:
        """Joint values of index rows (float64; used only by world geometry).  An
        infinite step (``steps_f``) gives inf or NaN, which the worlds leave to their
        exact paths."""
        lo = np.array(self.lower, dtype=np.float64)
        with np.errstate(over="ignore", invalid="ignore"):
            out: npt.NDArray[np.float64] = (
                lo[None, :] + np.asarray(pts, dtype=np.float64) * self.steps_f[None, :])
        return out

    def adjacent(self, a: Point, b: Point) -> bool:
        d = [y - x for x, y in zip(a, b, strict=True)]
        if self.adjacency == "axis":
            return sum(abs(x) for x in d) == 1
        return max(abs(x) for x in d) == 1

    def distance(self, a: Point, b: Point) -> int:
        """Moves between a and b with no obstacles: L1 (axis) or L-infinity (full)."""
        d = [abs(y - x) for x, y in zip(a, b, strict=True)]
        return sum(d) if self.adjacency == "axis" else max(d)
