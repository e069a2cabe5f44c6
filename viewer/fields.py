"""A record's fields read tolerantly, and written back as short text.

The viewer reads a field only as far as drawing needs it: an integer is a JSON integer
(not a bool, not a float) that fits in int64, the type numpy and Rerun take; a point
is a list of n of them.  Anything else is refused with a one-line reason, and the event
that holds it is skipped with a WARN line (:meth:`graspcert.viewer.record.TraceViewer.observe`).
This is not the verifier's typing, :func:`graspcert.verifier.records.type_event`, which refuses
much more and accepts a coordinate beyond int64; :mod:`graspcert.viewer.run` says why the viewer
keeps its own.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from typing import Any

import numpy as np
import numpy.typing as npt

I64 = 2**63  # coordinates, counts and seq must fit in int64 (what numpy and Rerun take)

IntArray = npt.NDArray[np.int64]
Point = tuple[int, ...]


def short(value: Any, width: int = 40) -> str:
    """A JSON value as short text, for messages and the event log."""
    try:
        text = json.dumps(value, separators=(",", ":"))
    except (TypeError, ValueError, RecursionError):
        text = repr(value)
    return text if len(text) <= width else text[: width - 1] + "…"


def integer(x: Any, what: str, lo: int = -I64 + 1) -> int:
    """A JSON integer (not a bool, not a float) in [lo, 2^63)."""
    if type(x) is not int:
        raise TypeError(f"{what} is not an integer: {short(x)}")
    if not lo <= x < I64:
        raise ValueError(f"{what} is out of range: {short(x)}")
    return x


def int_list(raw: Any, what: str, n: int | None = None) -> tuple[int, ...]:
    """A list of integers (of ``n`` of them, if given): one lattice point, a size list."""
    if not isinstance(raw, list | tuple) or (n is not None and len(raw) != n):
        size = "" if n is None else f"{n} "
        raise ValueError(f"{what}: a list of {size}integers expected, got {short(raw)}")
    return tuple(integer(x, what) for x in raw)


def points(raw: Any, n: int, what: str = "points") -> IntArray:
    """A list of lattice points, each a list of n JSON integers in int64, as rows."""
    if not isinstance(raw, list):
        raise TypeError(f"{what}: a list of points expected, got {short(raw)}")
    for p in raw:
        if not isinstance(p, list) or len(p) != n or any(type(x) is not int for x in p):
            raise ValueError(f"{what}: a point of {n} integers expected, got {short(p)}")
    try:
        return np.array(raw, dtype=np.int64).reshape(len(raw), n)
    except OverflowError:
        raise ValueError(f"{what}: a coordinate beyond 64 bits") from None


def as_points(rows: IntArray) -> list[Point]:
    """Rows of :func:`points` as tuples (the keys of the run's sets and maps)."""
    return [tuple(int(x) for x in p) for p in rows.tolist()]


def fmt(p: Sequence[int] | None) -> str:
    """A point for the event log: ``[1,2]``."""
    return "None" if p is None else "[" + ",".join(str(int(x)) for x in p) + "]"
