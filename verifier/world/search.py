"""The one search the verifier makes (invariant 11, "cannot be grasped" as a last
resort): breadth first over the whole lattice with the true world, when the geometry
left a configuration the proof rests on undecided, or an object's grasps were not
settled (docs/accepted.md, C5).  It judges the world, not the proof.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from graspcert.verifier.lattice import Lattice, Point, distinct
from graspcert.verifier.world.common import FREE, UNSURE, IntRows, Verdicts, World

MAX_SEARCH = 2_000_000  # lattice points: the full-knowledge search runs up to this size
MAX_MOVES = 100_000  # and with at most this many neighbours per point
CHUNK = 1 << 16


def classify_points(world: World, pts: Sequence[Point], n: int) -> Verdicts:
    """Verdicts for a list of lattice points (all inside X)."""
    rows = np.array(pts, dtype=np.int64).reshape(-1, n)
    return world.classify(rows)


def strides_of(lattice: Lattice) -> IntRows:
    """Row-major strides: the flat index of a point is its dot product with them."""
    n = lattice.n
    strides = np.ones(n, dtype=np.int64)
    for i in range(n - 2, -1, -1):
        strides[i] = strides[i + 1] * lattice.points[i + 1]
    return strides


def reachable_targets(world: World, lattice: Lattice, q0: Point,
                      targets: Sequence[Point], *, unsure_free: bool) -> list[Point] | None:
    """Full-knowledge search: the targets reachable from q0 in the world.

    Breadth-first over the whole lattice with the true world (the one search the
    verifier makes: it judges the world, not the proof).  None when the lattice is
    larger than MAX_SEARCH points.  With ``unsure_free`` the UNSURE points count as
    free, so an empty answer proves that no target is reachable whatever the rounding
    (the test for "cannot be grasped"); without, they count as blocked, so a reported
    target is reachable whatever the rounding.
    """
    size = lattice.size
    if size > MAX_SEARCH:
        return None
    n = lattice.n
    dims = np.array(lattice.points, dtype=np.int64)
    strides = strides_of(lattice)
    free = np.empty(size, dtype=bool)
    for start in range(0, size, CHUNK):
        flat = np.arange(start, min(start + CHUNK, size), dtype=np.int64)
        rows = (flat[:, None] // strides[None, :]) % dims[None, :]
        verdict = world.classify(rows)
        free[start:start + len(flat)] = ((verdict == FREE) | (verdict == UNSURE)
                                         if unsure_free else verdict == FREE)
    seen = np.zeros(size, dtype=bool)
    found: list[IntRows] = []
    s0 = int(np.dot(np.array(q0, dtype=np.int64), strides))
    if not free[s0]:
        return []
    seen[s0] = True
    frontier = np.array([s0], dtype=np.int64)
    moves = np.array(lattice.moves(), dtype=np.int64).reshape(-1, n)
    steps = moves @ strides
    while len(frontier):
        for lo in range(0, len(frontier), CHUNK // len(moves) + 1):
            part = frontier[lo:lo + CHUNK // len(moves) + 1]
            rows = (part[:, None] // strides[None, :]) % dims[None, :]
            nb = rows[:, None, :] + moves[None, :, :]
            ok = np.all((nb >= 0) & (nb < dims), axis=2)
            flat = (part[:, None] + steps[None, :])[ok]
            flat = distinct(flat[free[flat] & ~seen[flat]])
            seen[flat] = True
            found.append(flat)
        frontier = np.concatenate(found) if found else np.zeros(0, dtype=np.int64)
        found = []
    out = []
    for t in targets:
        if seen[int(np.dot(np.array(t, dtype=np.int64), strides))]:
            out.append(t)
    return out
