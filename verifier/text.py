"""Words for one-line violation messages: points and counts.  Nothing here checks anything."""

from __future__ import annotations

from graspcert.verifier.lattice import Point


def fmt(p: Point | None) -> str:
    """A point for a one-line message (long numbers shortened)."""
    if p is None:
        return "null"
    parts = [str(k) if -10**12 < k < 10**12 else f"{str(k)[:6]}...({len(str(k))} digits)"
             for k in p]
    return "[" + ",".join(parts) + "]"


def more(count: int, what: str = "such points") -> str:
    """' (and k more ...)' after the first of ``count`` offenders; '' for one."""
    return f" (and {count - 1} more {what})" if count > 1 else ""
