"""The two baselines (campaigns/baselines.py, docs/campaigns-baselines.md).

Three kinds of check: tiny scenes worked out by hand (the working is written beside
each), a brute-force comparison on random small cspace lattices (the omniscient
distance against networkx shortest paths; the breadth-first exploration against a
plain queue-and-networkx simulation written below), and the statuses.
"""

from __future__ import annotations

import itertools
from collections import deque
from collections.abc import Sequence
from typing import Any

import networkx as nx
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import graspcert
from graspcert.campaigns.baselines import (
    Baseline,
    BreadthFirstRun,
    breadth_first,
    breadth_first_run,
    omniscient,
)
from graspcert.reference.lattice import Point
from graspcert.reference.scenario import Scenario, parse
from tests.support.strategies import cspace_scenarios
from tests.support.traces import drawn_scenario

SETTINGS = settings(max_examples=80, deadline=None,
                    suppress_health_check=[HealthCheck.filter_too_much, HealthCheck.too_slow])


def _scene(points: list[int], q0: list[int], targets: list[list[int]],
           forbidden: Sequence[Sequence[int]] = (), adjacency: str = "axis") -> Scenario:
    """A cspace scene on the integer lattice (step 1): each forbidden point is a
    one-point closed box."""
    n = len(points)
    return parse({
        "name": "hand-made",
        "space": {"lower": [0.0] * n, "upper": [p - 1.0 for p in points], "points": points,
                  "adjacency": adjacency},
        "robot": {"kind": "cspace"},
        "obstacles": [{"box": {"lower": [float(c) for c in p], "upper": [float(c) for c in p]}}
                      for p in forbidden],
        "sensor": {"radius": 1.5 if adjacency == "axis" else n**0.5 * 1.01},
        "start": {"q": [float(c) for c in q0]},
        "targets": {"configurations": [[float(c) for c in t] for t in targets]},
    })


# --------------------------------------------------------------------------------------
# worked by hand


def test_line_walks_back_and_forth() -> None:
    """A line of 5 points, q0 = 2, target 4.  BFS order: 2 | 1, 3 | 0, 4 (the moves are
    -1 then +1).  Travel: 2->1 is 1; 1->3 goes through 2: 2; 3->0 through 2, 1: 3;
    0->4 through 1, 2, 3: 4.  Total 10, five vertices visited.  Omniscient: 2."""
    sc = _scene([5], [2], [[4]])
    run = breadth_first_run(sc)
    assert (run.moves, run.status, run.visited, run.reached) == (10, "ok", 5, (4,))
    assert breadth_first(sc) == Baseline(10, "ok")
    assert omniscient(sc) == Baseline(2, "ok")


def test_several_targets_stop_at_the_first_stood_on() -> None:
    """The same line with B_T = [4, 0]: 0 comes before 4 in BFS order, so the robot
    stops there: 1 + 2 + 3 = 6.  The order of B_T does not matter."""
    assert breadth_first(_scene([5], [2], [[4], [0]])) == Baseline(6, "ok")
    assert omniscient(_scene([5], [2], [[4], [0]])) == Baseline(2, "ok")


def test_square_axis() -> None:
    """3x3, axis moves in the order (-1,0), (0,-1), (0,1), (1,0), q0 = (1,1), target
    (2,2).  Level 1: (0,1) (1,0) (1,2) (2,1); level 2: (0,0) (0,2) from (0,1), (2,0)
    from (1,0), (2,2) from (1,2).  Travel: 1, then 2 + 2 + 2 (each time through the
    centre); (2,1)->(0,0) is 3 (via the centre and (1,0)); (0,0)->(0,2) is 2 via
    (0,1); (0,2)->(2,0) is 4 (the lattice distance); (2,0)->(2,2) is 2 via (2,1).
    Total 1 + 6 + 3 + 2 + 4 + 2 = 18.  Omniscient: 2."""
    sc = _scene([3, 3], [1, 1], [[2, 2]])
    assert breadth_first(sc) == Baseline(18, "ok")
    assert omniscient(sc) == Baseline(2, "ok")


def test_square_full() -> None:
    """3x3, full moves in lexicographic order, q0 = (1,1), target (2,2): level 1 is
    all eight, (2,2) last.  Travel: (0,0) 1, (0,1) 1, (0,2) 1, (1,0) 2 (via (0,1),
    a diagonal), (1,2) 2 and (2,0) 2 (via the centre), (2,1) 1, (2,2) 1: total 11.
    Omniscient: 1 (one diagonal move)."""
    sc = _scene([3, 3], [1, 1], [[2, 2]], adjacency="full")
    assert breadth_first(sc) == Baseline(11, "ok")
    assert omniscient(sc) == Baseline(1, "ok")


def test_square_round_a_post() -> None:
    """3x3 axis with (1,1) forbidden, q0 = (0,0), target (2,2).  Levels: (0,1) (1,0) |
    (0,2) (2,0) | (1,2) (2,1) | (2,2).  Every travel but the last goes back round the
    corner (0,0): 1, 2, 3, 4, 5, 6, then (2,1)->(2,2) is 1.  Total 22.  Omniscient: 4."""
    sc = _scene([3, 3], [0, 0], [[2, 2]], forbidden=[[1, 1]])
    run = breadth_first_run(sc)
    assert (run.moves, run.status, run.visited, run.depth) == (22, "ok", 8, 4)
    assert omniscient(sc) == Baseline(4, "ok")


def test_unreachable_counts_the_exhausting_walk() -> None:
    """A line of 5 with 3 forbidden, q0 = 1, target 4: the robot visits 1, 0, 2 (travel
    1 + 2) and the queue empties: unreachable after 3 moves.  Omniscient: no moves."""
    sc = _scene([5], [1], [[4]], forbidden=[[3]])
    run = breadth_first_run(sc)
    assert (run.moves, run.status, run.visited) == (3, "unreachable", 3)
    assert omniscient(sc) == Baseline(None, "unreachable")


def test_forbidden_target_is_never_reached() -> None:
    """The only target is forbidden: the robot exhausts the free line 0..3 from q0 = 1
    (1, 0, 2, 3: travel 1 + 2 + 1 = 4) and reports unreachable."""
    sc = _scene([5], [1], [[4]], forbidden=[[4]])
    assert breadth_first(sc) == Baseline(4, "unreachable")
    assert omniscient(sc) == Baseline(None, "unreachable")


def test_start_on_a_target() -> None:
    sc = _scene([3, 3], [1, 1], [[2, 2], [1, 1]])
    assert breadth_first(sc) == Baseline(0, "ok")
    assert omniscient(sc) == Baseline(0, "ok")


def test_limits() -> None:
    """The first line scene visits 5 vertices and has 5 lattice points."""
    sc = _scene([5], [2], [[4]])
    assert breadth_first(sc, limit=5) == Baseline(10, "ok")
    assert breadth_first(sc, limit=4) == Baseline(None, "too-large")
    assert breadth_first(sc, limit=0) == Baseline(None, "too-large")
    assert omniscient(sc, limit=5) == Baseline(2, "ok")
    assert omniscient(sc, limit=4) == Baseline(None, "too-large")
    # unreachable needs the whole component (3 vertices) within the limit
    blocked = _scene([5], [1], [[4]], forbidden=[[3]])
    assert breadth_first(blocked, limit=3) == Baseline(3, "unreachable")
    assert breadth_first(blocked, limit=2) == Baseline(None, "too-large")
    for bad in (-1, 2.5, True):
        with pytest.raises(ValueError, match="limit"):
            breadth_first(sc, limit=bad)  # type: ignore[arg-type]
        with pytest.raises(ValueError, match="limit"):
            omniscient(sc, limit=bad)  # type: ignore[arg-type]


def test_big_builtin_is_too_large_for_the_omniscient_search() -> None:
    sc = graspcert.load_scenario("six-joint-giga")  # 32^6 points
    assert omniscient(sc) == Baseline(None, "too-large")


# --------------------------------------------------------------------------------------
# brute force


def _step(p: Point, m: Point) -> Point:
    return tuple(a + b for a, b in zip(p, m, strict=True))


def _free_graph(sc: Scenario) -> nx.Graph:
    lat = sc.lattice
    pts = np.array(list(itertools.product(*(range(p) for p in lat.points))), dtype=np.int64)
    free = {tuple(int(v) for v in p) for p, f in zip(pts, sc.world.forbidden(pts),
                                                    strict=True) if not f}
    g = nx.Graph()
    g.add_nodes_from(free)
    g.add_edges_from((p, _step(p, m)) for p in free for m in map(tuple, lat.moves.tolist())
                     if _step(p, m) in free)
    return g


def _nx_omniscient(sc: Scenario) -> int | None:
    dist = nx.single_source_shortest_path_length(_free_graph(sc), sc.q0)
    reach = [dist[t] for t in sc.targets if t in dist]
    return min(reach) if reach else None


def plain_breadth_first(sc: Scenario) -> tuple[int, str, int]:
    """The definition, directly: a FIFO queue; the robot goes to each vertex it takes
    from the queue by a shortest path (networkx) in the graph of the vertices it has
    visited plus that vertex; it asks the world one point at a time."""
    lat = sc.lattice
    moves = [tuple(m) for m in lat.moves.tolist()]
    targets = set(sc.targets)
    queue = deque([sc.q0])
    discovered = {sc.q0}
    visited = nx.Graph()
    here = None
    total = 0
    while queue:
        v = queue.popleft()
        visited.add_node(v)
        visited.add_edges_from((v, _step(v, m)) for m in moves if _step(v, m) in visited)
        if here is not None:
            total += nx.shortest_path_length(visited, here, v)
        here = v
        if v in targets:
            return total, "ok", visited.number_of_nodes()
        for m in moves:
            u = _step(v, m)
            if lat.contains(u) and u not in discovered:
                discovered.add(u)
                if not sc.world.forbidden(np.array([u], dtype=np.int64))[0]:
                    queue.append(u)
    return total, "unreachable", visited.number_of_nodes()


def _agrees_with_plain(sc: Scenario) -> BreadthFirstRun:
    moves, status, visited = plain_breadth_first(sc)
    run = breadth_first_run(sc)
    assert (run.moves, run.status, run.visited) == (moves, status, visited)
    return run


@SETTINGS
@given(cspace_scenarios())
def test_omniscient_matches_networkx(data: dict[str, Any]) -> None:
    sc = drawn_scenario(data)
    expect = _nx_omniscient(sc)
    got = omniscient(sc)
    assert got == (Baseline(expect, "ok") if expect is not None
                   else Baseline(None, "unreachable"))


@SETTINGS
@given(cspace_scenarios())
def test_breadth_first_matches_plain_simulation(data: dict[str, Any]) -> None:
    sc = drawn_scenario(data)
    run = _agrees_with_plain(sc)
    # the sorted-array marks (for huge lattices) give the same run
    assert breadth_first_run(sc, dense_cap=0) == run
    om = omniscient(sc)
    assert (om.status == "ok") == (run.status == "ok")  # both complete searches
    if run.status == "ok":
        assert om.moves is not None and run.moves is not None
        assert om.moves <= run.moves
        assert run.moves >= run.visited - 1  # each new vertex costs at least one move
    # the limit: exactly the vertices visited is enough, one fewer is too few
    assert breadth_first(sc, limit=run.visited) == run.baseline()
    assert breadth_first(sc, limit=run.visited - 1) == Baseline(None, "too-large")


@st.composite
def walled_scenarios(draw: Any) -> dict[str, Any]:
    """Larger lattices (2 joints up to 30 x 30, or 3 up to 9^3) crossed by long thin
    walls: the robot's travel between BFS vertices is long and winds round them."""
    n = draw(st.integers(2, 3))
    points = [draw(st.integers(8, 30 if n == 2 else 9)) for _ in range(n)]
    adjacency = draw(st.sampled_from(["axis", "full"]))
    walls = []
    for _ in range(draw(st.integers(1, 6))):
        axis = draw(st.integers(0, n - 1))
        lo = [float(draw(st.integers(0, p - 1))) for p in points]
        hi = [float(draw(st.integers(int(a), p - 1))) for a, p in zip(lo, points, strict=True)]
        hi[axis] = lo[axis]  # one lattice layer thick
        walls.append({"box": {"lower": lo, "upper": hi}})
    pick = st.tuples(*(st.integers(0, p - 1) for p in points))
    return {
        "name": "walled",
        "space": {"lower": [0.0] * n, "upper": [p - 1.0 for p in points], "points": points,
                  "adjacency": adjacency},
        "robot": {"kind": "cspace"},
        "obstacles": walls,
        "sensor": {"radius": 1.8},
        "start": {"q": [float(c) for c in draw(pick)]},
        "targets": {"configurations": [[float(c) for c in t] for t in
                                       draw(st.lists(pick, min_size=1, max_size=3,
                                                     unique=True))]},
    }


@settings(max_examples=40, deadline=None,
          suppress_health_check=[HealthCheck.filter_too_much, HealthCheck.too_slow])
@given(walled_scenarios())
def test_breadth_first_round_walls_matches_plain_simulation(data: dict[str, Any]) -> None:
    _agrees_with_plain(drawn_scenario(data))


@pytest.mark.parametrize("name", ["two-link-reach", "ur5-enclosed"])
def test_breadth_first_on_arm_worlds_matches_plain_simulation(name: str) -> None:
    """A planar arm (grasped) and a URDF arm (unreachable): the same world queries."""
    _agrees_with_plain(graspcert.load_scenario(name))
