"""An event's fields are exactly those the trace format lists for its type.

Each event type of a real trace, with one field added that the format does not know,
or with one of its required fields taken out, is REJECTED with a "format" violation
that names the type and the field (docs/trace-format.md).
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from graspcert import verifier

EXAMPLE = Path(__file__).resolve().parents[2] / "traces" / "examples" / "sealed-start.jsonl"
REQUIRED = {"select": ("target", "index", "n_bt"), "algorithm1": ("call", "from", "target"),
            "sense": ("at", "forbidden"), "procedure1": ("removed", "n_bt"),
            "plan": ("from", "to", "result"), "procedure2": ("removed", "n_bt"),
            "moves": ("points",), "blocked": ("at", "next"), "end": ("claim", "grasp", "totals")}


def _lines() -> list[str]:
    return EXAMPLE.read_text("utf-8").splitlines()


def _first(kind: str) -> int:
    return next(i for i, line in enumerate(_lines()) if json.loads(line).get("type") == kind)


def _messages(lines: list[str]) -> list[tuple[str, str]]:
    report = verifier.check_lines(lines)
    assert not report.accepted
    return [(v.invariant, v.message) for v in report.violations]


def test_the_example_is_accepted() -> None:
    assert verifier.check_lines(_lines()).accepted


@pytest.mark.parametrize("kind", sorted(REQUIRED))
def test_an_unknown_field_is_refused(kind: str) -> None:
    lines = _lines()
    i = _first(kind)
    rec = json.loads(lines[i])
    rec["extra"] = 1
    lines[i] = json.dumps(rec)
    got = _messages(lines)
    assert got[0][0] == "format"
    assert f"{kind}.extra: unknown field" in got[0][1]


@pytest.mark.parametrize(("kind", "key"), [(k, f) for k, fs in sorted(REQUIRED.items())
                                           for f in fs])
def test_a_missing_field_is_refused(kind: str, key: str) -> None:
    lines = _lines()
    i = _first(kind)
    rec = json.loads(lines[i])
    del rec[key]
    lines[i] = json.dumps(rec)
    got = _messages(lines)
    assert got[0][0] == "format"
    assert f"{kind}.{key}: missing" in got[0][1]
