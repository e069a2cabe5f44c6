"""The families' documented parameters and the exact arithmetic on their values.

:class:`Param` is one row of a family's parameter table (docs/campaigns-families.md):
its name, default, allowed values and meaning, and the check a campaign's value must
pass (:class:`FamilyError` otherwise).  The numbers a family draws its scenes from are
made from the parameters' values in exact rationals (:func:`dec`: the decimal a
parameter's number stands for; :func:`ceil_to`, :func:`sqrt_up`, :func:`root_floor`,
:func:`sensor_radius`), with no libm call, so that a scene is the same on any machine
(:mod:`graspcert.campaigns.families`, "Determinism").  The families themselves, their
drafts and :func:`~graspcert.campaigns.families.generate` are in
:mod:`graspcert.campaigns.families`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction

__all__ = ["ADJACENCY", "FULL_SENSOR", "SELF_COLLISION", "FamilyError", "Param", "Value",
           "ceil_to", "dec", "how_many", "root_floor", "sensor_radius", "sqrt_up"]

Value = int | float | bool | str


class FamilyError(ValueError):
    """A family, seed, index or parameter that cannot be used: one line naming it."""


# ------------------------------------------------------------------------------ params


@dataclass(frozen=True)
class Param:
    """One documented parameter of a family.

    The kind follows the default's type: a whole number (``low`` .. ``high``), a number
    (``low`` .. ``high``; a whole number is taken as a number), ``true``/``false``, or a
    string among ``choices``.  Ranges include both ends.
    """

    name: str
    default: Value
    meaning: str
    low: float | None = None
    high: float | None = None
    choices: tuple[str, ...] = ()

    @property
    def allowed(self) -> str:
        """The allowed values, in words (for errors and the parameter tables)."""
        d = self.default
        if isinstance(d, bool):
            return "true or false"
        if isinstance(d, str):
            return "one of " + ", ".join(f'"{c}"' for c in self.choices)
        kind = "a whole number" if isinstance(d, int) else "a number"
        return f"{kind} from {_show(self.low)} to {_show(self.high)}"

    def check(self, family: str, value: object) -> Value:
        """The value, checked (and a whole number made a float for a number)."""
        d = self.default
        ok: bool
        if isinstance(d, bool):
            ok = isinstance(value, bool)
        elif isinstance(d, str):
            ok = isinstance(value, str) and value in self.choices
        elif isinstance(value, bool) or not isinstance(value, int | float):
            ok = False
        else:  # compared before any conversion: a huge whole number is simply too large
            ok = (isinstance(value, int) or not isinstance(d, int)) and self._within(value)
        if not ok:
            raise FamilyError(f"{family}: parameter {self.name!r} must be {self.allowed}, "
                              f"got {value!r}")
        if isinstance(d, float) and not isinstance(d, bool):
            return float(value)  # type: ignore[arg-type]  # a number within the range
        return value  # type: ignore[return-value]  # checked just above

    def _within(self, v: float) -> bool:
        assert self.low is not None and self.high is not None
        return self.low <= v <= self.high  # False for NaN


def _show(x: float | None) -> str:
    return "?" if x is None else (str(int(x)) if float(x).is_integer() else repr(x))


# ---------------------------------------------------------------------------- numbers


def dec(x: float) -> Fraction:
    """The exact decimal a parameter's number stands for (its shortest form)."""
    return Fraction(repr(float(x)))


def ceil_to(x: Fraction, places: int) -> Fraction:
    """x rounded up to ``places`` decimals."""
    scale = 10**places
    return Fraction(math.ceil(x * scale), scale)


def sqrt_up(x: Fraction, places: int) -> Fraction:
    """The least decimal of ``places`` decimals whose square is at least x (exact)."""
    scale = 10**places
    num = x * scale * scale  # want the least k with k^2 >= num
    k = math.isqrt(math.ceil(num))
    while k * k < num:
        k += 1
    return Fraction(k, scale)


def root_floor(total: int, n: int) -> int:
    """The largest s with s^n <= total (whole numbers, no floating point)."""
    s = 1
    while (s + 1) ** n <= total:
        s += 1
    return s


def sensor_radius(step: Fraction, steps: Fraction, n: int, adjacency: str) -> Fraction:
    """The sensor radius: ``steps`` lattice steps, raised for full moves to cover the
    diagonal move (docs/scenarios.md: the ball must hold one move); 9 decimals."""
    r = ceil_to(steps * step, 9)
    if adjacency == "full":
        r = max(r, sqrt_up(n * step * step, 9))
    return r


# ------------------------------------------------------------- several families'


def how_many(noun: str, lo: int, hi: int) -> tuple[Param, Param]:
    """``min_<noun>`` and ``max_<noun>``: the number is drawn uniformly between them."""
    return (Param(f"min_{noun}", lo, f"fewest {noun}; the number of {noun} is drawn "
                  f"uniformly from min_{noun} to max_{noun}", lo, hi),
            Param(f"max_{noun}", hi, f"most {noun}", lo, hi))


ADJACENCY = Param("adjacency", "axis", "lattice moves (docs/scenarios.md)",
                  choices=("axis", "full"))
SELF_COLLISION = Param("self_collision", True,
                       "whether links of the arm may not meet each other")
FULL_SENSOR = "(with full moves at least the diagonal move"
