"""PI's planners (reference/planner.py, docs/model.md "PI") against brute force.

Every planner named by ``options.planner`` must give, on every call, a shortest path
under the known forbidden set (checked against a breadth-first search) or a closed
certificate holding exactly one endpoint.  The adaptive planner keeps a learned
heuristic between calls, so it is also driven through sequences of calls in which
the known set grows, the start moves and the target changes, as in a run.
"""

from __future__ import annotations

import itertools

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from graspcert.reference.lattice import Lattice, Point
from graspcert.reference.planner import (
    PLANNERS,
    AdaptivePlanner,
    AStarPlanner,
    Path,
    Unreachable,
    make_planner,
)
from graspcert.reference.planner_bits import BitLattice, bits_of, members
from tests.reference.test_parts import _bfs as bfs  # the breadth-first oracle

SETTINGS = settings(max_examples=80, deadline=None, derandomize=True,
                    suppress_health_check=[HealthCheck.too_slow])


def _check(lat: Lattice, s: Point, t: Point, known: set[int],
           res: Path | Unreachable) -> None:
    """The answer is what PI promises: a shortest valid path, or a closed certificate."""
    dist = bfs(lat, s, known)
    if t in dist:
        assert isinstance(res, Path), "a path exists but the planner claims none"
        assert res.points[0] == s and res.points[-1] == t
        assert len(res.points) - 1 == dist[t], "not a shortest path"
        for a, b in itertools.pairwise(res.points):
            assert lat.adjacent(a, b) and lat.flat(b) not in known
        return
    assert isinstance(res, Unreachable), "no path exists but the planner gives one"
    cert = set(res.points)
    inside, outside = (s, t) if res.contains == "start" else (t, s)
    assert inside in cert and outside not in cert
    for p in cert:
        for m in lat.moves.tolist():
            q = tuple(a + b for a, b in zip(p, m, strict=True))
            assert q in cert or not lat.contains(q) or lat.flat(q) in known, "not closed"


@st.composite
def lattices(draw: st.DrawFn) -> Lattice:
    n = draw(st.integers(2, 3))
    pts = draw(st.lists(st.integers(2, 7), min_size=n, max_size=n))
    return Lattice((0.0,) * n, (1.0,) * n, tuple(pts), draw(st.sampled_from(["axis", "full"])))


def _cells(lat: Lattice) -> list[Point]:
    return list(itertools.product(*(range(p) for p in lat.points)))


@SETTINGS
@given(lattices(), st.sampled_from(PLANNERS), st.sampled_from([1, 4, 256]), st.data())
def test_every_planner_is_shortest_or_certifies(lat: Lattice, name: str, batch: int,
                                                data: st.DataObject) -> None:
    cells = _cells(lat)
    blocked = data.draw(st.sets(st.sampled_from(cells), max_size=len(cells) // 2))
    free = [c for c in cells if c not in blocked]
    if len(free) < 2:
        return
    s, t = data.draw(st.sampled_from(free)), data.draw(st.sampled_from(free))
    known = {lat.flat(b) for b in blocked}
    planner = make_planner(name, lat)
    planner.batch = batch
    _check(lat, s, t, known, planner.plan(s, t, known))


def _tie_path(lat: Lattice, s: Point, t: Point, known: set[int], order: list[int]) -> list[Point]:
    """The tie order by brute force: exact distances to t by breadth-first search, then
    from s the first move of ``order`` that stays on a shortest path, made most recent."""
    dist = bfs(lat, t, known)
    order = list(order)
    moves = lat.moves.tolist()
    out = [s]
    while out[-1] != t:
        cur = out[-1]
        for j, m in enumerate(order):
            nxt = tuple(a + b for a, b in zip(cur, moves[m], strict=True))
            if dist.get(nxt, -1) == dist[cur] - 1:
                order.insert(0, order.pop(j))
                out.append(nxt)
                break
    return out


@SETTINGS
@given(lattices(), st.sampled_from([1, 4]), st.booleans(), st.sampled_from([0, 10**6]),
       st.data())
def test_adaptive_stays_shortest_through_a_run(lat: Lattice, ratio: int, fresh_sets: bool,
                                               layers: int, data: st.DataObject) -> None:
    """A run's sequence of calls: the known set grows, the robot moves along its path,
    and now and then the target changes (or, ``fresh_sets``, the known set is a new,
    possibly smaller one, as with per-call memory); every answer is checked, and every
    path is the one the tie order picks (brute force, :func:`_tie_path`), whatever the
    planner learned before; by the search (``layers_limit`` 0) and by layers."""
    cells = _cells(lat)
    planner = AdaptivePlanner(lat, ratio=ratio, layers_limit=layers)
    known: set[int] = set()
    s = data.draw(st.sampled_from(cells))
    t = data.draw(st.sampled_from(cells))
    for _ in range(data.draw(st.integers(1, 8))):
        if data.draw(st.booleans()) and fresh_sets:
            known = set(data.draw(st.sets(st.sampled_from(sorted(known)))) if known else set())
        grow = data.draw(st.sets(st.sampled_from(cells), max_size=max(1, len(cells) // 6)))
        known.update(lat.flat(p) for p in grow if p not in (s, t))
        if data.draw(st.integers(0, 4)) == 0:
            t = data.draw(st.sampled_from([c for c in cells if lat.flat(c) not in known]))
        order = list(planner.ties.before(lat, s))
        planner.ties.last = []  # ``before`` already applied the moves made
        res = planner.plan(s, t, known)
        _check(lat, s, t, known, res)
        if isinstance(res, Path):
            assert res.points == _tie_path(lat, s, t, known, order)
        if isinstance(res, Path):  # the robot goes part of the way
            s = res.points[data.draw(st.integers(0, len(res.points) - 1))]


def test_adaptive_learns_and_forgets() -> None:
    """After a plan the table raises some heuristic values; another target or a known
    set that is not the grown old one clears it."""
    lat = Lattice((0.0, 0.0), (1.0, 1.0), (12, 12))
    wall = {lat.flat((6, j)) for j in range(10)}
    planner = AdaptivePlanner(lat, layers_limit=0)  # the search (layers learn nothing)
    first = planner.plan((0, 0), (11, 0), wall)
    assert isinstance(first, Path) and len(first.points) - 1 == 11 + 2 * 10
    assert planner.bounds, "nothing was learned"
    d0 = lat.distance
    assert any(h > d0(lat.unflat(p), (11, 0)) for p, h in planner.bounds.items())
    again = planner.plan((0, 1), (11, 0), wall)
    assert isinstance(again, Path) and again.expanded < first.expanded
    # the same target on a new, smaller known set (per-call memory): the table learned
    # on the larger set must be dropped (with it, this plan is 10 moves, not 8)
    lat = Lattice((0.0, 0.0), (1.0, 1.0), (9, 4))
    big = {lat.flat(p) for p in [(0, 1), (1, 0), (2, 0), (2, 1), (3, 2), (4, 0), (5, 2),
                                 (7, 2), (7, 3)]}
    small = {lat.flat(p) for p in [(0, 1), (1, 0), (3, 2), (4, 0)]}
    planner = AdaptivePlanner(lat, ratio=1, layers_limit=0)
    planner.plan((8, 0), (2, 2), big)
    fresh = planner.plan((8, 0), (2, 2), small)
    assert isinstance(fresh, Path) and len(fresh.points) - 1 == 8


def test_certificate_is_the_smaller_side_for_every_planner() -> None:
    lat = Lattice((0.0, 0.0), (1.0, 1.0), (20, 10))
    known = {lat.flat((3, j)) for j in range(10)}
    for name in PLANNERS:
        res = make_planner(name, lat).plan((0, 5), (19, 5), known)
        assert isinstance(res, Unreachable) and res.contains == "start"
        assert len(res.points) == 30
        res = make_planner(name, lat).plan((19, 5), (0, 5), known)
        assert isinstance(res, Unreachable) and res.contains == "target"
        assert len(res.points) == 30


def test_make_planner_names() -> None:
    lat = Lattice((0.0,), (1.0,), (3,))
    assert isinstance(make_planner("astar", lat), AStarPlanner)
    assert isinstance(make_planner("adaptive", lat), AdaptivePlanner)
    assert set(PLANNERS) == {"astar", "adaptive"}


def test_tie_order_keeps_going_the_way_the_robot_went() -> None:
    """Among shortest paths PI takes the move the robot made last (docs/model.md "PI"):
    the path runs straight and turns once; after the robot has gone along it, the next
    plan keeps its latest direction first."""
    lat = Lattice((0.0, 0.0), (1.0, 1.0), (7, 7))
    for ratio, layers in itertools.product((1, 4), (0, 10**6)):
        planner = AdaptivePlanner(lat, ratio=ratio, layers_limit=layers)
        first = planner.plan((0, 0), (2, 2), set())
        assert isinstance(first, Path)
        # fresh: the lattice's move order, (0, 1) before (1, 0); then straight on
        assert first.points == [(0, 0), (0, 1), (0, 2), (1, 2), (2, 2)]
        # the robot went to (1, 2) (last move (1, 0)); from there to (4, 4): (1, 0) first
        again = planner.plan((1, 2), (4, 4), set())
        assert isinstance(again, Path)
        assert again.points == [(1, 2), (2, 2), (3, 2), (4, 2), (4, 3), (4, 4)]


@SETTINGS
@given(lattices(), st.data())
def test_bit_layers_are_breadth_first_distances(lat: Lattice, data: st.DataObject) -> None:
    """``planner_bits``: a set as bits and back, one layer as the neighbours of a set
    (plain: every move of ``Lattice.moves`` that stays in X), and the layers from a
    root as breadth-first distances avoiding the known points."""
    cells = _cells(lat)
    bl = BitLattice(lat)
    some = data.draw(st.sets(st.sampled_from(cells)))
    flats = sorted(lat.flat(p) for p in some)
    assert members(bits_of(flats, lat.size), lat.size).tolist() == flats
    near = set()
    for p in some:
        for m in lat.moves.tolist():
            q = tuple(a + b for a, b in zip(p, m, strict=True))
            if lat.contains(q):
                near.add(lat.flat(q))
    spread = set(members(bl.spread(bits_of(flats, lat.size)), lat.size).tolist())
    assert spread - set(flats) == near - set(flats)
    known = {lat.flat(p) for p in data.draw(st.sets(st.sampled_from(cells)))}
    root = data.draw(st.sampled_from(cells))
    if lat.flat(root) in known:
        return
    layers = bl.layers(lat.flat(root), bl.all & ~bits_of(known, lat.size))
    assert layers is not None
    dist = bfs(lat, root, known)
    for b, layer in enumerate(layers):
        assert set(members(layer, lat.size).tolist()) == {
            lat.flat(p) for p, d in dist.items() if d <= b}
    assert len(layers) - 1 == max(dist.values())


@SETTINGS
@given(lattices(), st.sampled_from([1, 8]), st.data())
def test_layers_answer_as_the_search_does(lat: Lattice, ratio: int,
                                          data: st.DataObject) -> None:
    """A run's calls answered by the search and by layers: the same paths, and the
    same certificates (``contains`` and points), whatever the search learned."""
    cells = _cells(lat)
    by_search = AdaptivePlanner(lat, ratio=ratio, layers_limit=0)
    by_layers = AdaptivePlanner(lat, ratio=ratio)
    known: set[int] = set()
    s, t = data.draw(st.sampled_from(cells)), data.draw(st.sampled_from(cells))
    for _ in range(data.draw(st.integers(1, 8))):
        grow = data.draw(st.sets(st.sampled_from(cells), max_size=max(1, len(cells) // 4)))
        known.update(lat.flat(p) for p in grow if p not in (s, t))
        if data.draw(st.integers(0, 4)) == 0:
            t = data.draw(st.sampled_from([c for c in cells if lat.flat(c) not in known]))
        a, b = by_search.plan(s, t, known), by_layers.plan(s, t, known)
        assert type(a) is type(b) and a.points == b.points
        if isinstance(a, Unreachable):
            assert isinstance(b, Unreachable) and a.contains == b.contains
        else:
            s = a.points[data.draw(st.integers(0, len(a.points) - 1))]
