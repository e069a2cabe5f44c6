"""Scenario files, the typed fields: each TOML value read by its rules, or one error.

Every reader takes the key it reads and names it in its :class:`ScenarioError`, so
that the command line can print one line and exit 2.  The number rule is the
verifier's: finite, and at most 1e100 in magnitude (docs/scenarios.md, "Rules worth
knowing"; docs/model.md, "Numbers are bounded").
"""

from __future__ import annotations

import copy
import math
from collections.abc import Callable
from typing import Any

NUMBER_LIMIT = 1e100  # |x| <= this for every number: the verifier's GEOMETRY_LIMIT


# the keys a scenario and each of its tables may hold: the loader refuses any other, and
# a campaign's grid keys are checked against them before anything runs (campaigns/spec.py)
SCENARIO_KEYS = frozenset({"name", "description", "space", "robot", "obstacles", "sensor",
                           "start", "targets", "options"})
TABLE_KEYS: dict[str, frozenset[str]] = {
    "space": frozenset({"lower", "upper", "points", "adjacency"}),
    "sensor": frozenset({"radius"}),
    "start": frozenset({"q", "state"}),
    "targets": frozenset({"configurations", "object", "tolerance", "max_targets"}),
    "options": frozenset({"memory", "target_order", "planner"}),
}
ARM_KEYS = frozenset({"kind", "links", "base", "self_collision"})  # [robot], cspace/planar
# [robot] of kind urdf, and what a trace header adds so that its scenario can be parsed
# again (the text replaces the URDF file; with srdf_sha256 the SRDF is not read: its
# pairs are in allowed_pairs)
URDF_KEYS = frozenset({"kind", "urdf", "base", "tip", "tool", "self_collision",
                       "allowed_pairs", "fixed_joints", "srdf",
                       "urdf_text", "urdf_sha256", "joints", "srdf_sha256", "meshes"})

Stage = Callable[[str], None]  # told what a long load is doing (a progress line)
STAGE_EVERY = 1000  # obstacles read between two reports


def quiet(stage: str) -> None:
    """The default :data:`Stage`: says nothing."""


class ScenarioError(ValueError):
    """A scenario that cannot be run; the message names the key."""


def set_dotted(data: dict[str, Any], key: str, value: Any) -> str | None:
    """Set the dotted ``key`` (``"sensor.radius"``) of a scenario mapping to a copy of
    ``value``, making the tables on the way; returns None, or the dotted name of a key
    on the way that holds something other than a table (then nothing is set)."""
    *tables, last = key.split(".")
    t = data
    for i, part in enumerate(tables):
        nxt = t.setdefault(part, {})
        if not isinstance(nxt, dict):
            return ".".join(tables[:i + 1])
        t = nxt
    t[last] = copy.deepcopy(value)
    return None


def check_choice(key: str, value: object, choices: tuple[str, ...]) -> str:
    """``value`` if it is one of the strings ``choices``."""
    if not isinstance(value, str) or value not in choices:
        raise ScenarioError(f"{key}: expected one of {', '.join(choices)}, got {value!r}")
    return value


def table(data: dict[str, Any], key: str, allowed: set[str] | frozenset[str],
          where: str = "") -> dict[str, Any]:
    """The table ``data[key]``, present, with no key outside ``allowed`` (``where``: the
    name of the table holding it, for the messages)."""
    full = f"{where}{key}"
    if key not in data:
        raise ScenarioError(f"[{full}]: missing table")
    t = data[key]
    if not isinstance(t, dict):
        raise ScenarioError(f"[{full}]: expected a table")
    no_unknown(t, allowed, full)
    return t


def no_unknown(t: dict[str, Any], allowed: set[str] | frozenset[str], where: str) -> None:
    """Every key of ``t`` is in ``allowed``."""
    extra = sorted(set(t) - allowed)
    if extra:
        raise ScenarioError(
            f"{where}.{extra[0]}: unknown key (allowed: {', '.join(sorted(allowed))})"
            if where else f"{extra[0]}: unknown key (allowed: {', '.join(sorted(allowed))})"
        )


def _show_int(v: int) -> str:
    s = str(v)
    return s if len(s) <= 24 else f"{s[:8]}... (an integer of {len(s.lstrip('-'))} digits)"


def number(key: str, v: object) -> float:
    """A finite number within NUMBER_LIMIT in magnitude, as a float.

    The limit is the verifier's (verifier/records.py, GEOMETRY_LIMIT): within it no
    square, sum or product the geometry forms overflows float64.
    """
    if isinstance(v, bool) or not isinstance(v, int | float):
        raise ScenarioError(f"{key}: expected a number, got {v!r}")
    if isinstance(v, int):
        if abs(v) > 10**101:  # far beyond the limit, and perhaps beyond float64
            raise ScenarioError(f"{key}: {_show_int(v)} is beyond the limit |x| <= 1e100")
        f = float(v)
        shown = _show_int(v)
        if int(f) != v and abs(f) <= NUMBER_LIMIT:  # e.g. 2^53 + 1: no float64 stands for it
            raise ScenarioError(f"{key}: the integer {shown} has no exact float64 value")
    else:
        f = v
        shown = repr(v)
    if not math.isfinite(f):
        raise ScenarioError(f"{key}: expected a finite number, got {v!r}")
    if not abs(f) <= NUMBER_LIMIT:
        raise ScenarioError(f"{key}: {shown} is beyond the limit |x| <= 1e100")
    return f


def numbers(key: str, v: object, length: int | None = None) -> tuple[float, ...]:
    """A list of :func:`number`, of ``length`` entries when it is given."""
    if not isinstance(v, list):
        raise ScenarioError(f"{key}: expected a list of numbers, got {v!r}")
    if length is not None and len(v) != length:
        raise ScenarioError(f"{key}: expected {length} numbers, got {len(v)}")
    return tuple(number(f"{key}[{i}]", x) for i, x in enumerate(v))


def positive(key: str, v: object) -> float:
    """A :func:`number` above 0."""
    f = number(key, v)
    if f <= 0:
        raise ScenarioError(f"{key}: must be > 0, got {v!r}")
    return f


def require(t: dict[str, Any], key: str, where: str) -> Any:
    """``t[key]``, which must be there."""
    if key not in t:
        raise ScenarioError(f"{where}.{key}: missing")
    return t[key]
