"""A campaign's rows as the report reads them, and how their values are written.

:func:`read_row` makes one row (a mapping with the columns of ``results.csv``, numbers
as numbers or as their decimal text) a :class:`Run`: the fields the report uses,
numbers as float or None, the grid values as a hashable cell.  :func:`show`,
:func:`order`, :func:`number`, :func:`stats` and :func:`plural` are how the summary and
the plots alike write and sort those values.
"""

from __future__ import annotations

import json
import math
import statistics
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

CLAIMS = ("grasped", "cannot-grasp")
DASH = "—"

Value = None | bool | int | float | str  # a grid value, hashable


@dataclass(frozen=True)
class Run:
    """One row, read: the fields the report uses, numbers as float or None."""

    run: str
    scenario: str
    outcome: str
    claim: str | None
    invariant: str | None
    error: str | None
    trace: str | None
    cell: tuple[Value, ...]  # the grid values, in the order of the grid keys
    moves: float | None
    path_changes: float | None
    sensor_calls: float | None
    known_forbidden: float | None
    omniscient: float | None
    breadth_first: float | None
    cpu_s: float | None
    scene: tuple[str | None, ...] = ()  # scenario, family, seed, index: which world it is

    @property
    def ok(self) -> bool:
        return self.outcome == "ok"

    @property
    def moves_ratio(self) -> float | None:
        """Moves / the omniscient shortest path, where that path has a move."""
        return _ratio(self.moves, self.omniscient)

    @property
    def bf_ratio(self) -> float | None:
        """Breadth-first moves / the Algorithm's moves, where the Algorithm moved."""
        return _ratio(self.breadth_first, self.moves)

    @property
    def bound_ratio(self) -> float | None:
        """Path changes / known forbidden points, where some point is known."""
        return _ratio(self.path_changes, self.known_forbidden)


def read_row(i: int, row: Mapping[str, object], keys: Sequence[str]) -> Run:
    """The ``i``-th row (from 0) as a :class:`Run`."""
    return Run(
        run=_text(row.get("run")) or f"row {i + 1}",
        scenario=_text(row.get("scenario")) or DASH,
        outcome=_text(row.get("outcome")) or "unknown",
        claim=_text(row.get("claim")),
        invariant=_text(row.get("invariant")),
        error=_text(row.get("error")),
        trace=_text(row.get("trace")),
        cell=tuple(grid_value(row.get(k)) for k in keys),
        moves=_number(row.get("moves")),
        path_changes=_number(row.get("path_changes")),
        sensor_calls=_number(row.get("sensor_calls")),
        known_forbidden=_number(row.get("known_forbidden")),
        omniscient=_number(row.get("omniscient")),
        breadth_first=_number(row.get("breadth_first")),
        cpu_s=_number(row.get("cpu_s")),
        scene=tuple(_text(row.get(k)) for k in ("scenario", "family", "seed", "index")),
    )


def grid_value(v: object) -> Value:
    """A grid value as a hashable cell component: scalars as they are (NaN and blank text
    as None), anything else (a list, a table) as its JSON text."""
    if v is None or isinstance(v, bool | int | str):
        return None if v == "" else v
    if isinstance(v, float):
        return None if math.isnan(v) else v
    return json.dumps(v, sort_keys=True, default=str)


def _text(v: object) -> str | None:
    if v is None or v == "":
        return None
    return " ".join(str(v).split())  # one line


def _number(v: object) -> float | None:
    if isinstance(v, bool) or v is None:
        return None
    if isinstance(v, int | float):
        f = float(v)
    elif isinstance(v, str):
        try:
            f = float(v)
        except ValueError:
            return None
    else:
        return None
    return f if math.isfinite(f) else None


def _ratio(a: float | None, b: float | None) -> float | None:
    return None if a is None or b is None or b <= 0 else a / b


# ----- formatting


def show(v: Value) -> str:
    """A grid value as the summary and the plots write it (TOML spelling)."""
    if v is None:
        return DASH
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return repr(v)
    return str(v)


def order(v: Value) -> tuple[int, float, str]:
    """Sort key of grid values: numbers by value, then booleans, text, blanks last."""
    if v is None:
        return (3, 0.0, "")
    if isinstance(v, bool):
        return (1, 0.0, show(v))
    if isinstance(v, int | float):
        return (0, float(v), "")
    return (2, 0.0, v)


def number(v: float) -> str:
    """A statistic for the table: integers as integers, else three significant digits
    (no exponent above 100)."""
    if v.is_integer() and abs(v) < 1e15:
        return str(int(v))
    if abs(v) >= 100:
        return f"{v:.0f}"
    return f"{v:.3g}"


def stats(values: Sequence[float]) -> str:
    """``median (min–max)``; a single value when all are equal; a dash when none."""
    if not values:
        return DASH
    lo, hi = min(values), max(values)
    if lo == hi:
        return number(lo)
    return f"{number(statistics.median(values))} ({number(lo)}–{number(hi)})"


def plural(n: int, one: str, many: str | None = None) -> str:
    """``n`` and the noun: ``1 run``, ``2 runs`` (``many`` when the plural is not
    ``one`` + s)."""
    return f"{n} {one if n == 1 else (many or one + 's')}"
