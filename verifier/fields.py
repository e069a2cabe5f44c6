"""Typed JSON values of the trace format: the one place a field is read as a number, a
string, a point or a list of points, each refusal naming the field (invariant 1,
"format"; docs/trace-format.md).  Used by the record layer (:mod:`graspcert.verifier.records`)
and by the world's spec (:mod:`graspcert.verifier.world.spec`)."""

from __future__ import annotations

import json
import math
import operator
import struct
from itertools import chain
from typing import Any

import numpy as np

from graspcert.verifier.lattice import IntRows, Point

_LIST, _INT = frozenset({list}), frozenset({int})  # not bool: type(True) is bool
PACK_FROM = 13  # lists of at least this many points are packed into rows while typed


class Points(list[Point]):
    """A typed list of points; ``rows``: its int64 rows (len, n), read-only, if typing
    packed them (at least PACK_FROM points, all within int64), else None."""

    __slots__ = ("rows",)
    rows: IntRows | None


def _packed(v: list[list[Any]], n: int) -> IntRows | None:
    """The lists as int64 rows; None if an item is no int (or bool: struct takes it as
    0 or 1) within int64: a float, string, null or list fails the packing."""
    try:
        packed = struct.pack(f"{len(v) * n}q", *chain.from_iterable(v))
    except struct.error:
        return None
    out: IntRows = np.frombuffer(packed, dtype=np.int64).reshape(len(v), n)
    return out


class FormatError(ValueError):
    """A record that is not what the trace format says; the message names the field."""


def kind_of(v: Any) -> str:
    return {dict: "object", list: "array", str: "string", bool: "boolean",
            int: "number", float: "number"}.get(type(v), "null")


def num(v: Any, key: str) -> float:
    if type(v) not in (int, float):
        raise FormatError(f"{key}: expected a number, got {short(v)}")
    try:
        f = float(v)
    except OverflowError:
        raise FormatError(f"{key}: number out of range") from None
    if not math.isfinite(f):
        raise FormatError(f"{key}: expected a finite number")
    if type(v) is int and int(f) != v:  # e.g. 2^53 + 1: no float64 stands for it
        raise FormatError(f"{key}: the integer {short(v)} has no exact float64 value")
    return f


def nums(v: Any, key: str, length: int | None = None) -> tuple[float, ...]:
    if type(v) is not list or not v:
        raise FormatError(f"{key}: expected a non-empty list of numbers")
    if length is not None and len(v) != length:
        raise FormatError(f"{key}: expected {length} numbers, got {len(v)}")
    return tuple(num(x, f"{key}[{i}]") for i, x in enumerate(v))


def string(v: Any, key: str) -> str:
    if type(v) is not str:
        raise FormatError(f"{key}: expected a string, got {short(v)}")
    return v


def choice(v: Any, key: str, choices: tuple[str, ...]) -> str:
    if type(v) is not str or v not in choices:
        raise FormatError(f"{key}: expected one of {', '.join(choices)}, got {short(v)}")
    return v


def obj(v: Any, key: str) -> dict[str, Any]:
    if type(v) is not dict:
        raise FormatError(f"{key}: expected an object, got {short(v)}")
    return v


def need(d: dict[str, Any], key: str, where: str) -> Any:
    if key not in d:
        raise FormatError(f"{where}.{key}: missing" if where else f"{key}: missing")
    return d[key]


def short(v: Any) -> str:
    try:
        s = json.dumps(v)
    except (ValueError, TypeError, RecursionError):
        s = kind_of(v)
    return s if len(s) <= 40 else s[:37] + "..."


def count(v: Any, key: str, minimum: int = 0) -> int:
    if type(v) is not int or v < minimum:
        raise FormatError(f"{key}: expected a whole number >= {minimum}, got {short(v)}")
    return v


def point(v: Any, n: int, key: str) -> Point:
    if type(v) is not list or len(v) != n:
        raise FormatError(f"{key}: expected a point of {n} integers, got {short(v)}")
    for x in v:
        if type(x) is not int:
            raise FormatError(f"{key}: expected a point of {n} integers, got {short(v)}")
    return tuple(v)


def points(v: Any, n: int, key: str, *, nonempty: bool = False, is_set: bool = False,
           bools: bool = True) -> Points:
    """Points of n integers each (``is_set``: in lexicographic order, each once).
    ``bools=False``: the record holds no JSON true or false (its line has neither word),
    so a list that packs into int64 rows is all ints, with no test of each item."""
    if type(v) is not list:
        raise FormatError(f"{key}: expected a list of points, got {short(v)}")
    if nonempty and not v:
        raise FormatError(f"{key}: expected at least one point")
    # checked at once by C loops: lists of n items, all ints
    if not (set(map(type, v)) <= _LIST and set(map(len, v)) <= {n}):
        raise _refusal(v, n, key)
    rows = _packed(v, n) if len(v) >= PACK_FROM else None
    if (rows is None or bools) and not set(map(type, chain.from_iterable(v))) <= _INT:
        raise _refusal(v, n, key)
    out = Points(map(tuple, v))
    out.rows = rows
    if is_set and not all(map(operator.lt, out, out[1:])):
        for i in range(1, len(out)):
            if not out[i - 1] < out[i]:
                what = "repeated" if out[i - 1] == out[i] else "out of lexicographic order"
                raise FormatError(f"{key}[{i}]: point {list(out[i])} is {what} (a set is "
                                  "listed in lexicographic order, each point once)")
    return out


def _refusal(v: list[Any], n: int, key: str) -> FormatError:
    """The error naming the first item of ``v`` that is not a point of n integers."""
    i, p = next(((i, p) for i, p in enumerate(v) if type(p) is not list or len(p) != n
                 or not all(type(x) is int for x in p)), (0, v))
    return FormatError(f"{key}[{i}]: expected a point of {n} integers, got {short(p)}")
