"""The lattice's batch answers against their definitions, point by point.

``Codes.ball_and_codes`` keeps, per axis and index, the mask of the stencil rows that
stay in X near a side; ``Codes.first_jump`` finds the first step of a long list that is
not one lattice move from integer rows.  Both are compared here with a plain Python
reading of the definitions, over random lattices, stencils, centres and paths.
"""

from __future__ import annotations

import itertools

from hypothesis import given, settings
from hypothesis import strategies as st

from graspcert.verifier.lattice import Codes, Lattice

Point = tuple[int, ...]


@st.composite
def lattices(draw: st.DrawFn, most: int = 7) -> Lattice:
    n = draw(st.integers(1, 4))
    points = tuple(draw(st.lists(st.integers(2, most), min_size=n, max_size=n)))
    adjacency = draw(st.sampled_from(["axis", "full"]))
    return Lattice((0.0,) * n, (1.0,) * n, points, adjacency)


@settings(max_examples=150, deadline=None)
@given(st.data())
def test_the_ball_is_the_stencil_rows_that_stay_in_x(data: st.DataObject) -> None:
    lat = data.draw(lattices())
    n = lat.n
    offset = st.tuples(*[st.integers(-3, 3)] * n)
    stencil = sorted(set(data.draw(st.lists(offset, min_size=1, max_size=40))) | {(0,) * n})
    codes = Codes(lat, stencil)
    inside = st.tuples(*[st.integers(0, p - 1) for p in lat.points])
    # many centres in turn: a mask kept for one centre is reused by the next on that index
    for c in data.draw(st.lists(inside, min_size=1, max_size=12)):
        rows, got = codes.ball_and_codes(c)
        want = sorted(tuple(a + b for a, b in zip(c, d, strict=True)) for d in stencil)
        want = [p for p in want if lat.inside(p)]
        assert [tuple(r) for r in rows.tolist()] == want
        assert got.tolist() == [codes.code(p) for p in want]


def _first_jump(lat: Lattice, pts: list[Point]) -> int | None:
    return next((i for i in range(1, len(pts)) if not lat.adjacent(pts[i - 1], pts[i])), None)


@settings(max_examples=200, deadline=None)
@given(st.data())
def test_first_jump_is_the_first_step_that_is_no_move(data: st.DataObject) -> None:
    lat = data.draw(lattices(most=40))  # room for walks long enough to be batched
    n = lat.n
    moves = lat.moves()
    start = tuple(p // 2 for p in lat.points)
    # a walk of lattice moves (it may leave X), then some steps replaced by anything
    path = [start]
    for m in data.draw(st.lists(st.sampled_from(moves), min_size=0, max_size=40)):
        path.append(tuple(a + b for a, b in zip(path[-1], m, strict=True)))
    for i in data.draw(st.lists(st.integers(0, len(path) - 1), max_size=3)):
        path[i] = data.draw(st.tuples(*[st.integers(-2, 9)] * n))
    codes = Codes(lat, [(0,) * n])
    assert codes.first_jump(path) == _first_jump(lat, path)


def test_first_jump_on_long_lists_of_both_adjacencies() -> None:
    for adjacency in ("axis", "full"):
        lat = Lattice((0.0, 0.0), (1.0, 1.0), (30, 30), adjacency)
        codes = Codes(lat, [(0, 0)])
        walk = [(k, 0) for k in range(20)]
        assert codes.first_jump(walk) is None
        diagonal = [(k, k) for k in range(20)]
        assert codes.first_jump(diagonal) == (1 if adjacency == "axis" else None)
        for bad in ((5, 5), (4, 0), (6, 1)):
            path = [*walk[:5], bad, *walk[6:]]
            assert codes.first_jump(path) == _first_jump(lat, path)
        assert codes.first_jump([(0, 0)] * 15) == 1  # standing still is no move
        assert _first_jump(lat, list(itertools.repeat((0, 0), 15))) == 1
