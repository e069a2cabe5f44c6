"""What every world of the verifier shares (invariant 11, ground truth): the verdicts,
the protocol a world follows, the numbers of the float passes, and the float64 joint
values of lattice rows.  The worlds are :mod:`graspcert.verifier.world.cspace`,
:mod:`graspcert.verifier.world.planar` and :mod:`graspcert.verifier.world.urdf`;
:func:`graspcert.verifier.world.build` makes the one a header describes.

The float passes' common facts (docs/spatial.md, "Numbers"): float64's unit roundoff
U; TINY, more than the absolute error of any underflow, per operation; LIBM, how far
numpy's cosine and sine may be from the exact ones (an assumption about the library,
measured by tests/verifier/test_spatial_bound.py).
"""

from __future__ import annotations

import math
from fractions import Fraction
from typing import Any, Protocol

import numpy as np
import numpy.typing as npt
from mpmath.libmp import from_rational, round_ceiling, round_floor

from graspcert.verifier.lattice import Lattice

FREE, FORBIDDEN, UNSURE = 0, 1, 2
KEEP_UNDECIDED = 5  # undecided configurations named per world
START_BITS = 128  # the first interval precision of an exact path
CAP_BITS = 16384  # the last one tried before a test is undecided
BROAD_ROWS = 256  # consecutive rows that share one broad-phase query
U = 2.0 ** -53  # float64's unit roundoff
TINY = 2.0 ** -1000  # per operation: more than any underflow's absolute error (2^-1074)
LIBM = 2.0 ** -50  # numpy's cos and sin: within 4 ulps of 1 of the exact ones
TOLERANCE = 1e-9  # the float passes: the relative margin beyond which they judge

IntRows = npt.NDArray[np.int64]
Verdicts = npt.NDArray[np.int8]
Floats = npt.NDArray[np.float64]
Rational = Fraction | int
Mpi = tuple[Any, Any]  # an mpmath interval: (lower, upper) raw mpf tuples


class World(Protocol):
    """Classifies index rows (inside X) as FREE, FORBIDDEN or UNSURE."""

    def classify(self, rows: IntRows) -> Verdicts: ...


def to_float(x: Fraction) -> float:
    """x as a float64, inf past the float range (never raises OverflowError)."""
    try:
        return float(x)
    except OverflowError:
        return math.inf


def joint_values(lattice: Lattice, rows: IntRows) -> Floats:
    """Joint values of index rows in float64: lower + k * step, each within 5 ulps of
    |lower| + k |step| of the exact value (inf or NaN where a step is beyond float64,
    which no float test accepts)."""
    lo = np.array(lattice.lower, dtype=np.float64)
    st = np.array(lattice.steps_float, dtype=np.float64)
    with np.errstate(all="ignore"):
        out: Floats = lo[None, :] + rows.astype(np.float64) * st[None, :]
    return out


def mpi_of(q: Rational, prec: int) -> Mpi:
    """The tightest interval of ``prec`` bits holding the rational q (exact if it fits)."""
    n, d = q.numerator, q.denominator
    return (from_rational(n, d, prec, round_floor), from_rational(n, d, prec, round_ceiling))
