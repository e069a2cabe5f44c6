"""A naive pure-Python version of the Algorithm, as a yardstick for benchmarks only.

Same Algorithm, Algorithm 1 and Procedures as :mod:`graspcert.reference.algorithm`, but with
the textbook pieces: a dict-and-heap A* that expands one point at a time (forward
only; "unreachable" when its open list runs dry), and a sensor that asks the world
about one stencil point at a time.  It writes no trace.  The benchmark reports how
far ahead of it the reference is.
"""

from __future__ import annotations

import heapq
import time
from dataclasses import dataclass

import numpy as np

from graspcert.reference.lattice import Point
from graspcert.reference.scenario import Scenario


class TimeBudgetExceeded(Exception):
    pass


@dataclass
class NaiveResult:
    claim: str
    moves: int
    path_changes: int
    seconds: float


def naive_run(sc: Scenario, budget_s: float = 120.0) -> NaiveResult:
    lat = sc.lattice
    moves = [tuple(m) for m in lat.moves.tolist()]
    stencil = [tuple(d) for d in sc.stencil.tolist()]
    axis = lat.adjacency == "axis"
    t0 = time.perf_counter()

    def forbidden(p: Point) -> bool:
        return bool(sc.world.forbidden(np.array([p], dtype=np.int64))[0])

    def h(p: Point, t: Point) -> int:
        d = [abs(a - b) for a, b in zip(p, t, strict=True)]
        return sum(d) if axis else max(d)

    def astar(s: Point, t: Point, known: set[Point]) -> list[Point] | None:
        parent: dict[Point, Point | None] = {s: None}
        g = {s: 0}
        heap = [(h(s, t), 0, s)]
        closed: set[Point] = set()
        while heap:
            if time.perf_counter() - t0 > budget_s:
                raise TimeBudgetExceeded
            _, gp, p = heapq.heappop(heap)
            if p in closed:
                continue
            closed.add(p)
            if p == t:
                path = [p]
                while parent[path[-1]] is not None:
                    path.append(parent[path[-1]])  # type: ignore[arg-type]
                return path[::-1]
            for m in moves:
                q = tuple(a + b for a, b in zip(p, m, strict=True))
                if not lat.contains(q) or q in known or q in closed:
                    continue
                if gp + 1 < g.get(q, 1 << 60):
                    g[q] = gp + 1
                    parent[q] = p
                    heapq.heappush(heap, (gp + 1 + h(q, t), -(gp + 1), q))
        return None

    def sense(c: Point) -> set[Point]:
        out = set()
        for d in stencil:
            q = tuple(a + b for a, b in zip(c, d, strict=True))
            if lat.contains(q) and forbidden(q):
                out.add(q)
        return out

    targets = list(sc.targets)
    pos = sc.q0
    known: set[Point] = set()
    n_moves = n_changes = 0
    try:
        while targets:
            q_t = targets[0]
            if sc.options.memory == "per-call":
                known = set()
            q_n = pos
            while True:
                q = sense(q_n)
                known |= q
                targets = [t for t in targets if t not in q]
                if q_t not in targets:
                    break
                path = astar(q_n, q_t, known)
                if path is None:
                    targets.remove(q_t)
                    break
                in_bt = set(targets)
                if pos in in_bt:
                    return NaiveResult("grasped", n_moves, n_changes, time.perf_counter() - t0)
                stop = None
                for nxt in path[1:]:
                    if forbidden(nxt):
                        stop = pos
                        n_changes += 1
                        break
                    pos = nxt
                    n_moves += 1
                    if pos in in_bt:
                        return NaiveResult("grasped", n_moves, n_changes,
                                           time.perf_counter() - t0)
                assert stop is not None
                q_n = stop
    except TimeBudgetExceeded:
        return NaiveResult("timeout", n_moves, n_changes, time.perf_counter() - t0)
    return NaiveResult("cannot-grasp", n_moves, n_changes, time.perf_counter() - t0)
