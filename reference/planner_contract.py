"""PI's contract: what a plan on known information answers (preliminary condition 2).

Unknown points count as allowed; known forbidden points and points outside X are
blocked.  The answer is either a shortest path (in moves), :class:`Path`, or
"unreachable" with a certificate, :class:`Unreachable`: a set S of lattice points
that holds exactly one endpoint and is *closed*, i.e. every neighbour of every point
of S is in S, known forbidden, or outside X.  A checker verifies S by looking at
neighbours only.  Both planners (``reference/planner.py``) answer in these terms.
"""

from __future__ import annotations

from dataclasses import dataclass

from graspcert.reference.lattice import Point


@dataclass(frozen=True)
class Path:
    """PI result 1: a path from the current point to the target, both included."""

    points: list[Point]
    expanded: int


@dataclass(frozen=True)
class Unreachable:
    """PI result 2: no path on known information; ``points`` is the closed set."""

    contains: str  # "start" (the robot is sealed in) or "target" (the target is)
    points: list[Point]
    expanded: int
