"""Two yardsticks for a run's moves: the omniscient shortest path and the physical
breadth-first exploration the paper argues against (a campaign's ``[compare]``).

Both count moves on the configuration lattice (one move = one step to an adjacent
point, ``Lattice.moves``), the unit of the Algorithm's ``moves``.

* :func:`omniscient`: the shortest truly free path from q0 to the nearest target of
  B_T, with the whole world known in advance (a dense breadth-first search of the
  lattice, so only for lattices of at most ``limit`` points).
* :func:`breadth_first`: the paper's "Review of related works": a robot that explores
  by breadth-first search must *go* to every vertex whose neighbours it considers,
  and the travel from one such vertex to the next is what makes the total "very big".
  The exact definition is in :func:`breadth_first_run` and docs/campaigns-baselines.md.

Only the world's ``forbidden`` (a batch of index rows in, a bool per row out) is used,
so cspace, planar-arm and urdf worlds are all handled the same way.  Everything is
integer index rows and flat indices; nothing here decides geometry.
"""

from __future__ import annotations

import contextlib
import heapq
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from graspcert.reference.lattice import IntArray, Lattice, Point
from graspcert.reference.scenario import Scenario

OK = "ok"
UNREACHABLE = "unreachable"
TOO_LARGE = "too-large"
STATUSES = (OK, UNREACHABLE, TOO_LARGE)

OMNISCIENT_LIMIT = 5_000_000  # lattice points
BREADTH_FIRST_LIMIT = 200_000  # vertices visited
CHUNK_ROWS = 1 << 20  # index rows per world query (bounds memory, not the answer)
EXPAND_ROWS = 1 << 15  # candidate rows per batch of a BFS level (how soon it can stop)
DENSE_MARKS = 1 << 25  # lattices up to this many points keep their marks in a bool array

BoolArray = npt.NDArray[np.bool_]


@dataclass(frozen=True)
class Baseline:
    """A baseline's moves (None when not computed) and why: ``ok``, ``unreachable``
    (no target of B_T is reachable from q0) or ``too-large`` (beyond the limit)."""

    moves: int | None
    status: str


def _check_limit(limit: int) -> None:
    if isinstance(limit, bool) or not isinstance(limit, int) or limit < 0:
        raise ValueError(f"limit: expected a whole number >= 0, got {limit!r}")


def _free_rows(sc: Scenario, rows: IntArray) -> BoolArray:
    """``~sc.world.forbidden`` over index rows, CHUNK_ROWS at a time."""
    out = np.empty(len(rows), dtype=bool)
    for start in range(0, len(rows), CHUNK_ROWS):
        block = rows[start:start + CHUNK_ROWS]
        out[start:start + len(block)] = ~np.asarray(sc.world.forbidden(block), dtype=bool)
    return out


def _target_flats(sc: Scenario) -> IntArray:
    lat = sc.lattice
    if not sc.targets:
        return np.zeros(0, dtype=np.int64)
    return np.unique(lat.flat_many(np.array(sc.targets, dtype=np.int64)))


# --------------------------------------------------------------------------------------
# the omniscient shortest path


def omniscient(sc: Scenario, limit: int = OMNISCIENT_LIMIT) -> Baseline:
    """Moves of the shortest truly free path from q0 to the nearest target of B_T.

    Full knowledge: every lattice point is asked of the world once (in batches), then a
    breadth-first search over the free points spreads from q0 one move at a time, on
    whole arrays (one shifted copy per move of ``Lattice.moves``), and stops at the
    first distance that reaches a target.  ``too-large`` when the lattice has more than
    ``limit`` points; ``unreachable`` (moves None) when no target is in q0's free
    component.  q0 is free (the scenario reader refuses a forbidden start), so a target
    equal to q0 gives 0.
    """
    _check_limit(limit)
    lat = sc.lattice
    if lat.size > limit:
        return Baseline(None, TOO_LARGE)
    shape = lat.points
    free = np.empty(lat.size, dtype=bool)
    for start in range(0, lat.size, CHUNK_ROWS):
        flats = np.arange(start, min(start + CHUNK_ROWS, lat.size), dtype=np.int64)
        free[start:start + len(flats)] = _free_rows(sc, lat.unflat_many(flats))
    free = free.reshape(shape)
    goal = np.zeros(lat.size, dtype=bool)
    goal[_target_flats(sc)] = True
    goal = goal.reshape(shape)
    seen = np.zeros(shape, dtype=bool)
    front = np.zeros(shape, dtype=bool)
    front[sc.q0] = seen[sc.q0] = True
    shifts = [(tuple(slice(max(0, -k), n - max(0, k)) for k, n in zip(m, shape, strict=True)),
               tuple(slice(max(0, k), n - max(0, -k)) for k, n in zip(m, shape, strict=True)))
              for m in lat.moves.tolist()]
    d = 0
    while front.any():
        if (front & goal).any():
            return Baseline(d, OK)
        d += 1
        nxt = np.zeros(shape, dtype=bool)
        for src, dst in shifts:
            nxt[dst] |= front[src]
        nxt &= free & ~seen
        seen |= nxt
        front = nxt
    return Baseline(None, UNREACHABLE)


# --------------------------------------------------------------------------------------
# the physical breadth-first exploration


@dataclass(frozen=True)
class BreadthFirstRun:
    """What :func:`breadth_first_run` found, with the figures behind it."""

    moves: int | None  # total travel; None when too-large
    status: str
    visited: int  # vertices the robot stood on to consider their neighbours
    depth: int  # BFS depth of the last level reached
    queried: int  # lattice points asked of the world
    searched: int  # A* vertex expansions over all travels (the cost of the travel)
    reached: Point | None  # the target stood on (status ok)

    def baseline(self) -> Baseline:
        return Baseline(self.moves, self.status)


class _Marks:
    """Flat indices already discovered (free or forbidden): a bool array on a small
    lattice, else a sorted array merged once per batch."""

    def __init__(self, size: int, dense_cap: int) -> None:
        self.dense: BoolArray | None = np.zeros(size, dtype=bool) if size <= dense_cap else None
        self.sorted = np.zeros(0, dtype=np.int64)

    def new(self, flats: IntArray) -> BoolArray:
        """True where a flat index is not marked yet."""
        if self.dense is not None:
            out: BoolArray = ~self.dense[flats]
            return out
        pos = np.searchsorted(self.sorted, flats)
        hit = pos < len(self.sorted)
        hit[hit] = self.sorted[pos[hit]] == flats[hit]
        return ~hit

    def add(self, flats: IntArray) -> None:
        """Mark flat indices that are not marked yet (and distinct)."""
        if self.dense is not None:
            self.dense[flats] = True
        elif len(flats):  # two sorted runs: the stable sort (timsort) merges them
            self.sorted = np.sort(np.concatenate([self.sorted, np.sort(flats)]),
                                  kind="stable")


@dataclass(frozen=True)
class _Level:
    rows: IntArray  # the next BFS level in queue order (cut after a target, if any)
    found: bool  # its last row is a target of B_T
    too_large: bool  # it holds more than ``room`` vertices before any target
    queried: int  # lattice points asked of the world for it


def _expand(sc: Scenario, level: IntArray, marks: _Marks, goals: IntArray,
            room: int) -> _Level:
    """The next BFS level, in queue order.

    The vertices of ``level`` are expanded in order and each one's neighbours in
    ``Lattice.moves`` order; a neighbour inside X and not discovered before joins at
    its first occurrence.  Every such neighbour is asked of the world once (in
    batches of EXPAND_ROWS: the answer does not depend on the order) and marked; the
    free ones form the next level.  The batches stop early once the outcome is known:
    at the first free target (the robot will stop there) or once more than ``room``
    free vertices precede any target (the robot would visit too many).
    """
    lat = sc.lattice
    moves = lat.moves
    per = max(1, EXPAND_ROWS // len(moves))
    out: list[IntArray] = []
    count = queried = 0
    for start in range(0, len(level), per):
        cand = (level[start:start + per, None, :] + moves[None, :, :]).reshape(-1, lat.dim)
        cand = cand[lat.inside_mask(cand)]
        flats = lat.flat_many(cand)
        keep = marks.new(flats)
        cand, flats = cand[keep], flats[keep]
        _, first = np.unique(flats, return_index=True)
        first.sort()
        cand, flats = cand[first], flats[first]
        marks.add(flats)
        queried += len(cand)
        free = _free_rows(sc, cand)
        cand, flats = cand[free], flats[free]
        hits = np.flatnonzero(np.isin(flats, goals))
        if len(hits):
            cut = int(hits[0]) + 1
            if count + cut > room:
                return _Level(cand[:0], False, True, queried)
            out.append(cand[:cut])
            return _Level(np.concatenate(out), True, False, queried)
        count += len(cand)
        if count > room:
            return _Level(cand[:0], False, True, queried)
        out.append(cand)
    rows = np.concatenate(out) if out else np.zeros((0, lat.dim), dtype=np.int64)
    return _Level(rows, False, False, queried)


@dataclass
class _Walker:
    """The robot's travel: from where it stands to the next vertex, through the
    vertices it has visited, by A*.  The heuristic is the lattice distance to the goal
    (L1 for axis moves, L-infinity for full ones): no path is shorter, and one move
    changes it by at most one (it is consistent), so the first time the goal is
    generated, from a vertex taken at the least f, its distance is the shortest.

    Vertices are encoded as flat indices of the lattice padded by one layer on every
    side, so ``x + offset`` is a neighbour with no bounds check: a step off X lands in
    the padding, which is never visited.
    """

    visited: set[int]
    coords: dict[int, Point]
    strides: tuple[int, ...]
    moves: tuple[tuple[int, int, int], ...]  # axis moves: (padded flat offset, axis, sign)
    full: tuple[tuple[int, tuple[int, ...]], ...]  # full moves: (padded flat offset, move)
    offsets: frozenset[int]
    twos: dict[int, tuple[int, ...]]  # o1 + o2 -> the first offsets o1 of such pairs
    axis: bool
    full_arr: IntArray  # the moves as rows
    here: int = -1
    expanded: int = 0  # A* vertex expansions, over all travels

    @classmethod
    def make(cls, lattice: Lattice) -> _Walker:
        strides = [1] * lattice.dim
        for i in range(lattice.dim - 2, -1, -1):
            strides[i] = strides[i + 1] * (lattice.points[i + 1] + 2)
        rows = [tuple(row) for row in lattice.moves.tolist()]
        full = tuple((sum(m * s for m, s in zip(row, strides, strict=True)), row)
                     for row in rows)
        axis = tuple((o, next(i for i, m in enumerate(row) if m), sum(row)) for o, row in full)
        ones = frozenset(o for o, _ in full)
        twos: dict[int, list[int]] = {}
        for o1 in ones:
            for o2 in ones:
                if o1 + o2 and o1 + o2 not in ones:
                    twos.setdefault(o1 + o2, []).append(o1)
        return cls(set(), {}, tuple(strides), axis, full, ones,
                   {k: tuple(v) for k, v in twos.items()}, lattice.adjacency == "axis",
                   lattice.moves)

    def step_to(self, p: Point) -> int:
        """Go to p (discovered, free, adjacent to a visited vertex); its travel length."""
        f = sum((c + 1) * s for c, s in zip(p, self.strides, strict=True))
        n = 0 if self.here < 0 else self._travel(self.here, f, p)
        self.visited.add(f)
        self.coords[f] = p
        self.here = f
        return n

    def _travel(self, src: int, dst: int, goal: Point) -> int:
        """Moves from src (visited) to dst (not yet) through visited vertices.

        One and two moves are looked up first (``dst - src`` is a move, or the sum of
        two with the vertex between visited: equal padded flat indices are equal
        points, since every point met lies in the padded box); A* for the rest.
        """
        visited, coords = self.visited, self.coords
        if dst - src in self.offsets:
            return 1
        if any(src + o1 in visited for o1 in self.twos.get(dst - src, ())):
            return 2
        d0 = [b - a for a, b in zip(coords[src], goal, strict=True)]
        h0 = sum(map(abs, d0)) if self.axis else max(map(abs, d0))
        best = {src: 0}
        heap = [(h0, h0, src)]  # (f, h, vertex): ties go to the vertex nearer the goal
        while heap:
            f, h, x = heapq.heappop(heap)
            g = f - h
            if g > best[x]:
                continue  # a stale entry
            self.expanded += 1
            g += 1
            d = [b - a for a, b in zip(coords[x], goal, strict=True)]  # goal - x
            if self.axis:
                for o, i, sign in self.moves:
                    y = x + o
                    if y == dst:
                        return g
                    if y in visited and g < best.get(y, sys.maxsize):
                        best[y] = g
                        # one coordinate moves by one: |d_i - sign| = |d_i| -+ 1
                        hy = h - 1 if d[i] * sign > 0 else h + 1
                        heapq.heappush(heap, (g + hy, hy, y))
            else:  # every child's L-infinity distance in one array operation
                hs: list[int] = np.abs(np.array(d)[None, :] - self.full_arr).max(axis=1).tolist()
                for (o, _), hy in zip(self.full, hs, strict=True):
                    y = x + o
                    if y == dst:
                        return g
                    if y in visited and g < best.get(y, sys.maxsize):
                        best[y] = g
                        heapq.heappush(heap, (g + hy, hy, y))
        raise AssertionError("the next BFS vertex is adjacent to a visited one")


def breadth_first_run(sc: Scenario, limit: int = BREADTH_FIRST_LIMIT, *,
                      dense_cap: int = DENSE_MARKS) -> BreadthFirstRun:
    """The physical breadth-first exploration, with its figures.

    The definition (docs/campaigns-baselines.md):

    1. The robot stands on q0; the queue holds q0; q0 is discovered.
    2. It takes the next vertex v of the queue (first in, first out) and goes to it
       from where it stands by a shortest path through the vertices it has already
       visited (stood on to consider their neighbours), v itself being the last
       point; the length of that path is added to the moves.  v is then visited.
    3. If v is a target of B_T it stops: status ``ok``, the moves so far.
    4. Standing on v it considers v's neighbours in ``Lattice.moves`` order: one
       inside X and not yet discovered is discovered, and asked of the world (the
       sensor covers one move); a free one joins the queue, a forbidden one is known
       and never asked again.
    5. Back to 2; when the queue is empty: ``unreachable``, the moves it travelled to
       exhaust q0's free component.

    ``too-large`` (moves None) when more than ``limit`` vertices would be visited.
    Travel never passes a vertex that is only discovered (so the robot stands on a
    target only when the queue hands it one, and the moves are well defined whatever
    shortest path is taken).

    The computation goes level by level (the BFS levels in queue order): the world is
    asked about a whole level's new neighbours in batches, then the robot walks the
    level; see :class:`_Walker` for the travel.  ``dense_cap`` chooses the marks'
    representation (tests use it to exercise both); it does not change the answer.
    """
    _check_limit(limit)
    lat = sc.lattice
    goals = _target_flats(sc)
    marks = _Marks(lat.size, dense_cap)
    level = np.array([sc.q0], dtype=np.int64).reshape(1, lat.dim)
    marks.add(lat.flat_many(level))
    walker = _Walker.make(lat)
    moves = visited = depth = 0
    queried = 1  # q0 (the reader checked it is free)
    found = bool(np.isin(lat.flat_many(level), goals)[0])
    while True:
        if visited + len(level) > limit:  # q0 itself when limit = 0; else _expand saw it
            return BreadthFirstRun(None, TOO_LARGE, visited, depth, queried, walker.expanded,
                                   None)
        rows: list[list[int]] = level.tolist()
        for row in rows:
            moves += walker.step_to(tuple(row))
        visited += len(rows)
        if found:
            return BreadthFirstRun(moves, OK, visited, depth, queried, walker.expanded,
                                   tuple(rows[-1]))
        nxt = _expand(sc, level, marks, goals, limit - visited)
        queried += nxt.queried
        if nxt.too_large:
            return BreadthFirstRun(None, TOO_LARGE, visited, depth + 1, queried,
                                   walker.expanded, None)
        if not len(nxt.rows):
            return BreadthFirstRun(moves, UNREACHABLE, visited, depth, queried,
                                   walker.expanded, None)
        level, found = nxt.rows, nxt.found
        depth += 1


def breadth_first(sc: Scenario, limit: int = BREADTH_FIRST_LIMIT) -> Baseline:
    """Moves of the physical breadth-first exploration (:func:`breadth_first_run`)."""
    return breadth_first_run(sc, limit).baseline()


# --------------------------------------------------------------------------------------
# the figures in docs/campaigns-baselines.md


def _random_cspace(seed: int) -> dict[str, object]:
    """A small random cspace scene for the measurement: 2-4 joints and axis or full
    moves (the six combinations in turn), 3-8 random boxes, three random targets."""
    rng = np.random.default_rng(seed)
    n = 2 + seed % 3
    side = {2: 60, 3: 20, 4: 10}[n]
    boxes = []
    for _ in range(int(rng.integers(3, 9))):
        lo = rng.integers(0, side, size=n)
        hi = np.minimum(lo + rng.integers(0, side // 2, size=n), side - 1)
        boxes.append({"box": {"lower": lo.astype(float).tolist(),
                              "upper": hi.astype(float).tolist()}})
    return {"name": f"random-cspace-{seed}",
            "space": {"lower": [0.0] * n, "upper": [side - 1.0] * n, "points": [side] * n,
                      "adjacency": ("axis", "full")[seed // 3 % 2]},
            "robot": {"kind": "cspace"}, "obstacles": boxes, "sensor": {"radius": 2.01},
            "start": {"q": rng.integers(0, side, size=n).astype(float).tolist()},
            "targets": {"configurations": rng.integers(0, side, size=(3, n))
                        .astype(float).tolist()}}


def _open_box(n: int, side: int, adjacency: str) -> dict[str, object]:
    """A larger measurement scene: one box in the middle, q0 and the target at opposite
    corners (the exploration fills most of the lattice)."""
    return {"name": f"open-{n}d-{side}-{adjacency}",
            "space": {"lower": [0.0] * n, "upper": [side - 1.0] * n, "points": [side] * n,
                      "adjacency": adjacency},
            "robot": {"kind": "cspace"},
            "obstacles": [{"box": {"lower": [side / 3] * n, "upper": [side / 2] * n}}],
            "sensor": {"radius": 2.5}, "start": {"q": [0.0] * n},
            "targets": {"configurations": [[side - 1.0] * n]}}


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m graspcert.campaigns.baselines [--random K] [--open]``: the cost table
    (CPU seconds are process time, baselines only) of docs/campaigns-baselines.md."""
    import argparse

    from graspcert import scenarios
    from graspcert.reference.algorithm import Run
    from graspcert.reference.scenario import ScenarioError, load, parse
    from graspcert.traces.io import TraceWriter

    ap = argparse.ArgumentParser(description="CPU seconds and visited vertices of the "
                                 "baselines on the built-ins and random cspace lattices")
    ap.add_argument("--random", type=int, default=6, help="random cspace scenes (default 6)")
    ap.add_argument("--open", action="store_true",
                    help="also larger open lattices (2-6 joints, up to ~1.6e5 points)")
    a = ap.parse_args(argv)
    scenes: list[Scenario] = [load(scenarios.path(name)) for name in scenarios.names()]
    seed = 0
    while len(scenes) < len(scenarios.names()) + a.random:
        with contextlib.suppress(ScenarioError):  # a forbidden start: the next seed
            scenes.append(parse(_random_cspace(seed)))
        seed += 1
    if a.open:
        scenes += [parse(_open_box(n, side, adj)) for n, side, adj in
                   [(2, 400, "axis"), (2, 400, "full"), (3, 60, "axis"), (3, 50, "full"),
                    (4, 16, "full"), (5, 9, "full"), (6, 7, "full")]]
    print("| scenario | lattice | points | Algorithm | omniscient | CPU s | breadth-first "
          "| visited | queried | A* expansions | CPU s |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for sc in scenes:
        t0 = time.process_time()
        om = omniscient(sc)
        t1 = time.process_time()
        bf = breadth_first_run(sc)
        t2 = time.process_time()
        res = Run(sc, TraceWriter(None)).algorithm()  # the Algorithm's moves, beside them
        show = [f"{b.moves} ({b.status})" if b.status != OK else str(b.moves)
                for b in (om, bf.baseline())]
        lat = sc.lattice
        shape = "×".join(map(str, lat.points)) + f" {lat.adjacency}"
        algo = f"{res.counts.moves}" + (" (cannot grasp)" if res.claim != "grasped" else "")
        print(f"| {sc.name} | {shape} | {lat.size:,} | {algo} | {show[0]} | {t1 - t0:.2f} "
              f"| {show[1]} | {bf.visited:,} | {bf.queried:,} | {bf.searched:,} | {t2 - t1:.2f} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
