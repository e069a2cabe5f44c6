"""PI: planning on known information (preliminary condition 2, Algorithm 1 STEP 3).

PI answers with a shortest path (in moves) on known information, or "unreachable"
with a certificate, a closed set of lattice points (``reference/planner_contract.py``:
:class:`Path`, :class:`Unreachable`).

Both planners run two A* searches, one from each endpoint towards the other, in
lockstep; for ``astar`` the first to reach its goal gives the path, for
``adaptive`` the two meet and give the length; the first to run out of open points
has, as its closed set, the certificate, the smaller side (``adaptive``'s work
within a factor ``RATIO + 1`` of it).
Keys are (f, h), h the obstacle-free distance (L1 for axis moves, L-infinity for
full moves) or a learned lower bound.
State is dictionaries keyed by the touched points only: memory grows with what the
searches touch, never with the lattice (up to 10^9 points, kept implicit; networkx
would need it materialised).  docs/model.md "PI" explains both planners:

* ``astar`` (:class:`AStarPlanner`, ``reference/planner_astar.py``): the planner as
  it was before the adaptive one, kept as the baseline; NumPy batches of one key, a
  fresh search every plan, the path the search met first;
* ``adaptive`` (:class:`AdaptivePlanner`, ``reference/planner_adaptive.py``), the
  default: one point per step, newest first among equal keys, partial expansion, the
  sides stopping where they meet; a table of lower bounds of d(., q^T) learned from
  every plan for the same target (Adaptive A*, Koenig & Likhachev 2005), valid while
  the known set only grows; and the path fixed by the tie order, each step decided
  exactly.  On a lattice of at most ``BITS_LIMIT`` points it plans by breadth-first
  layers instead, a set of points as the bits of one integer
  (``reference/planner_bits.py``): the same paths and certificates.

This module is the face: the planners' names (:data:`PLANNERS`) and
:func:`make_planner`, with the names above re-exported.
"""

from __future__ import annotations

from graspcert.reference.lattice import Lattice
from graspcert.reference.options import PLANNERS
from graspcert.reference.planner_adaptive import RATIO, AdaptivePlanner
from graspcert.reference.planner_astar import AStarPlanner
from graspcert.reference.planner_contract import Path, Unreachable

__all__ = ["PLANNERS", "RATIO", "AStarPlanner", "AdaptivePlanner", "Path", "Unreachable",
           "make_planner"]




def make_planner(name: str, lattice: Lattice) -> AStarPlanner | AdaptivePlanner:
    """The planner an ``options.planner`` value names."""
    if name == "astar":
        return AStarPlanner(lattice)
    if name == "adaptive":
        return AdaptivePlanner(lattice)
    raise ValueError(f"unknown planner {name!r}")
