"""The verdict: :class:`Report` and :class:`Violation`, and their text and JSON forms."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from typing import Any

MAX_VIOLATIONS = 1000  # listed; the rest are counted in a note
TRIM = 12  # list items kept in a context
DEPTH = 5  # nesting kept in a context


@dataclass(frozen=True)
class Violation:
    """One broken rule: the invariant id, where, why (one line), and what to draw."""

    invariant: str  # one of verifier.INVARIANTS
    seq: int | None  # the event's seq; None for the header or the file as a whole
    message: str  # one line
    point: list[int] | None = None  # the lattice point involved, if any
    context: dict[str, Any] | None = None  # for the first violation: event, known set, plan
    check: str | None = None  # the finer rule inside the invariant

    def as_dict(self) -> dict[str, Any]:
        return {"invariant": self.invariant, "check": self.check, "seq": self.seq,
                "message": self.message, "point": self.point, "context": self.context}


@dataclass
class Report:
    """The result of checking one trace."""

    accepted: bool
    violations: list[Violation] = field(default_factory=list)
    events: int = 0
    header: dict[str, Any] | None = None
    notes: list[str] = field(default_factory=list)
    ground_truth: bool = False  # the header's world was evaluated (invariant 11)

    @property
    def status(self) -> str:
        return "ACCEPTED" if self.accepted else "REJECTED"

    def as_dict(self, trace: str | None = None) -> dict[str, Any]:
        """The --json object (see docs/verifier.md)."""
        out: dict[str, Any] = {}
        if trace is not None:
            out["trace"] = trace
        out.update({"status": self.status, "accepted": self.accepted, "events": self.events,
                    "ground_truth": self.ground_truth,
                    "violations": [v.as_dict() for v in self.violations],
                    "notes": list(self.notes)})
        return out

    def lines(self, trace: str) -> tuple[str, list[str]]:
        """(status line for stdout, diagnostic lines for stderr)."""
        if self.accepted:
            scope = "" if self.ground_truth else "; without ground truth"
            head = f"ACCEPTED {trace} ({self.events} events{scope})"
        else:
            n = len(self.violations)
            head = (f"REJECTED {trace} ({n} violation{'s' if n != 1 else ''}, "
                    f"{self.events} events)")
        diag = []
        for v in self.violations:
            where = "header" if v.seq is None else f"seq {v.seq}"
            diag.append(f"{trace}: {v.invariant} at {where}: {v.message}")
            if v.context:
                for key, val in v.context.items():
                    diag.append(f"    {key}: {dumps(val)}")
        diag.extend(f"{trace}: note: {n}" for n in self.notes)
        return head, diag


def dumps(v: Any) -> str:
    """Compact JSON that never fails (a context is already trimmed)."""
    try:
        return json.dumps(v, separators=(",", ":"))
    except (TypeError, ValueError, RecursionError):
        return repr(v)[:200]


def trim(v: Any, depth: int = 0) -> Any:
    """A bounded copy of a JSON value for a context: long lists cut, deep nesting cut."""
    if depth >= DEPTH:
        return "..."
    if isinstance(v, dict):
        return {str(k): trim(x, depth + 1) for k, x in list(v.items())[:32]}
    if isinstance(v, list | tuple):
        items = [trim(x, depth + 1) for x in list(v[:TRIM])]
        if len(v) > TRIM:
            items.append(f"... {len(v) - TRIM} more")
        return items
    if isinstance(v, int) and not isinstance(v, bool) and not -10**15 < v < 10**15:
        return f"{str(v)[:8]}...({len(str(v))} digits)"
    if isinstance(v, str) and len(v) > 200:
        return v[:200] + "..."
    return v
