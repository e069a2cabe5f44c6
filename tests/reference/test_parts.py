"""Unit and table tests of the pieces the Algorithm calls: lattice, stencil, worlds, PI."""

from __future__ import annotations

import itertools
import warnings
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from graspcert.reference.lattice import Lattice, exact
from graspcert.reference.planner import AStarPlanner, Path, Unreachable
from graspcert.reference.sensor import StencilError, ball_stencil, check_radius_covers_moves
from graspcert.reference.world import (
    Ball,
    Box,
    Circle,
    CSpaceWorld,
    PlanarArmWorld,
    Polygon,
    polygon_area2,
    polygon_is_simple,
    segments_meet,
)

# ------------------------------------------------------------------------- lattice


def test_flat_encoding_is_lexicographic_and_invertible() -> None:
    lat = Lattice((0.0, 0.0, 0.0), (1.0, 1.0, 1.0), (3, 4, 5))
    pts = list(itertools.product(range(3), range(4), range(5)))
    flats = [lat.flat(p) for p in pts]
    assert flats == sorted(flats) == list(range(60))
    assert all(lat.unflat(f) == p for f, p in zip(flats, pts, strict=True))
    assert (lat.unflat_many(np.array(flats)) == np.array(pts)).all()


def test_moves() -> None:
    assert len(Lattice((0.0,) * 3, (1.0,) * 3, (3, 3, 3), "axis").moves) == 6
    assert len(Lattice((0.0,) * 3, (1.0,) * 3, (3, 3, 3), "full").moves) == 26


def test_exact_reads_decimals() -> None:
    assert exact(0.1) == Fraction(1, 10)
    assert Lattice((0.0,), (1.0,), (11,)).steps == (Fraction(1, 10),)


# ------------------------------------------------------------------------- stencil


@settings(max_examples=60, deadline=None)
@given(st.integers(1, 4), st.integers(2, 9), st.integers(1, 30), st.integers(1, 6))
def test_stencil_is_the_exact_ball(n: int, pts: int, r_tenths: int, span: int) -> None:
    lat = Lattice((0.0,) * n, (float(span),) * n, (pts,) * n)
    r = r_tenths / 10
    assume(Fraction(r_tenths, 10) <= 5 * Fraction(span, pts - 1))  # a ball of at most 11^n
    st_ = {tuple(d) for d in ball_stencil(lat, r).tolist()}
    step = Fraction(span, pts - 1)
    reach = int(Fraction(r_tenths, 10) / step)
    brute = {
        d for d in itertools.product(range(-reach - 1, reach + 2), repeat=n)
        if sum((x * step) ** 2 for x in d) <= Fraction(r_tenths, 10) ** 2
        and all(abs(x) < pts for x in d)  # offsets that can land in X
    }
    assert st_ == brute
    assert (0,) * n in st_


def test_stencil_boundary_is_included() -> None:
    """A radius of exactly two steps holds the offset (2, 0)."""
    lat = Lattice((0.0, 0.0), (1.0, 1.0), (11, 11))
    s = {tuple(d) for d in ball_stencil(lat, 0.2).tolist()}
    assert (2, 0) in s and (0, -2) in s and (2, 1) not in s and (1, 1) in s


def test_radius_must_cover_a_move() -> None:
    lat = Lattice((0.0, 0.0), (1.0, 1.0), (11, 11), "full")
    check_radius_covers_moves(lat, 0.15)  # the diagonal is 0.1414…
    with pytest.raises(StencilError, match=r"use at least 0\.1414"):
        check_radius_covers_moves(lat, 0.14)


def test_the_least_radius_is_named_in_its_short_form() -> None:
    """The radius the message names is enough, within 1e-9 of the least one, and in the
    fewest digits (issue 22): 0.1414213563, not 0.14142135623730953."""
    lat = Lattice((0.0, 0.0), (1.0, 1.0), (11, 11), "full")
    with pytest.raises(StencilError, match=r"use at least 0\.1414213563$"):
        check_radius_covers_moves(lat, 0.14)
    check_radius_covers_moves(lat, 0.1414213563)
    with pytest.raises(StencilError):
        check_radius_covers_moves(lat, 0.1414213562)
    axis = Lattice((0.0,), (3.0,), (11,))  # a step of exactly 0.3: the message says 0.3
    with pytest.raises(StencilError, match=r"use at least 0\.3$"):
        check_radius_covers_moves(axis, 0.25)


def test_least_radius_for_a_tiny_step_is_found_at_once() -> None:
    """A step whose square underflows float64: the least radius is still named (this
    used to walk up from 0 one subnormal at a time, for ever)."""
    lat = Lattice((0.0, 0.0), (1e-300, 1e-300), (41, 41))  # steps of 2.5e-302
    with pytest.raises(StencilError, match=r"use at least 2\.5e-302$"):
        check_radius_covers_moves(lat, 1e-303)
    check_radius_covers_moves(lat, 2.5e-302)
    assert len(ball_stencil(lat, 2.5e-302)) == 5


# ------------------------------------------------------------------------- worlds


def test_cspace_box_faces_on_lattice_values_are_closed() -> None:
    lat = Lattice((0.0, 0.0), (1.0, 1.0), (11, 11))
    w = CSpaceWorld(lat, boxes=(Box((0.3, 0.3), (0.5, 0.7)),))
    pts = np.array([[3, 3], [5, 7], [2, 3], [6, 7], [4, 8]])
    assert w.forbidden(pts).tolist() == [True, True, False, False, False]


@pytest.mark.parametrize(
    ("lattice", "box", "inside"),
    [
        # a box far larger than X covers the lattice (its indices do not fit int64)
        (Lattice((0.0, 0.0), (4.0, 4.0), (41, 41)), Box((-1e20, 1.0), (1e20, 1.1)),
         [False, True, True, True, False]),
        (Lattice((0.0, 0.0), (4.0, 4.0), (41, 41)), Box((-1e100, -1e100), (1e100, 1e100)),
         [True, True, True, True, True]),
        # a tiny step: the box is ~1e300 steps away, beyond X, and covers nothing
        (Lattice((0.0, 0.0), (1e-300, 4.0), (41, 41)), Box((1.0, 1.0), (2.0, 1.1)),
         [False] * 5),
        (Lattice((0.0, 0.0), (1e-300, 4.0), (41, 41)), Box((-1.0, 1.0), (2.0, 1.1)),
         [False, True, True, True, False]),
        # entirely below or above X on one axis
        (Lattice((0.0, 0.0), (4.0, 4.0), (41, 41)), Box((-1e100, 1.0), (-1e99, 1.1)),
         [False] * 5),
        (Lattice((0.0, 0.0), (4.0, 4.0), (41, 41)), Box((1e99, 1.0), (1e100, 1.1)),
         [False] * 5),
    ],
)
def test_cspace_box_beyond_the_lattice(lattice: Lattice, box: Box, inside: list[bool]) -> None:
    w = CSpaceWorld(lattice, boxes=(box,))
    pts = np.array([[0, 9], [0, 10], [20, 11], [40, 10], [40, 12]])
    assert w.forbidden(pts).tolist() == inside


def test_cspace_ball_surface_is_exact() -> None:
    # (0.3, 0.4) is at distance exactly 0.5 from the origin
    lat = Lattice((0.0, 0.0), (1.0, 1.0), (11, 11))
    w = CSpaceWorld(lat, balls=(Ball((0.0, 0.0), 0.5),))
    assert w.forbidden(np.array([[3, 4], [4, 3], [5, 0], [4, 4], [5, 1]])).tolist() == [
        True, True, True, False, False]


def _arm(links: tuple[float, ...], **kw: object) -> PlanarArmWorld:
    n = len(links)
    lat = Lattice((-np.pi,) * n, (np.pi,) * n, (9,) * n)  # steps of 45 degrees
    return PlanarArmWorld(lat, links, **kw)  # type: ignore[arg-type]


def test_arm_forward_kinematics() -> None:
    w = _arm((1.0, 1.0))
    # index 4 is angle 0, index 6 is +90 degrees
    j = w.joints(np.array([[4, 4], [6, 4], [4, 6]]))
    np.testing.assert_allclose(j[0], [[0, 0], [1, 0], [2, 0]], atol=1e-12)
    np.testing.assert_allclose(j[1], [[0, 0], [0, 1], [0, 2]], atol=1e-12)
    np.testing.assert_allclose(j[2], [[0, 0], [1, 0], [1, 1]], atol=1e-12)


@pytest.mark.parametrize(
    ("obstacle", "config", "hit"),
    [
        (Circle((1.5, 0.0), 0.1), (4, 4), True),  # on the second link
        (Circle((1.0, 0.5), 0.4), (4, 4), False),  # above the arm
        (Circle((1.0, 0.5), 0.5), (4, 4), True),  # touches the arm: closed
        (Circle((3.0, 0.0), 0.5), (4, 4), False),  # beyond the tip
        (Polygon(((0.5, -0.5), (0.6, -0.5), (0.6, 0.5), (0.5, 0.5))), (4, 4), True),  # crossed
        (Polygon(((1.9, -0.5), (2.5, -0.5), (2.5, 0.5))), (4, 4), False),
        (Polygon(((0.2, -0.1), (0.4, -0.1), (0.4, 0.1), (0.2, 0.1))), (4, 4), True),
        (Polygon(((-1.0, -1.0), (3.0, -1.0), (3.0, 1.0), (-1.0, 1.0))), (4, 4), True),  # inside
    ],
)
def test_arm_obstacles(obstacle: object, config: tuple[int, int], hit: bool) -> None:
    kw = {"circles": (obstacle,)} if isinstance(obstacle, Circle) else {"polygons": (obstacle,)}
    w = _arm((1.0, 1.0), **kw)
    assert bool(w.forbidden(np.array([config]))[0]) is hit


def test_arm_self_collision() -> None:
    # 0, +135, +135 degrees: the third link comes down through the first at x = 0.29
    w = _arm((1.0, 1.0, 1.0), self_collision=True)
    crossing = np.array([[4, 7, 7]])
    assert w.forbidden(crossing)[0]
    assert not w.forbidden(np.array([[4, 4, 4]]))[0]  # straight
    assert not w.forbidden(np.array([[4, 6, 6]]))[0]  # 0, 90, 90: a square, open at the base
    assert not _arm((1.0, 1.0, 1.0), self_collision=False).forbidden(crossing)[0]


def test_segment_test_multiplies_signs_not_orientations() -> None:
    """Orientations near 1e-170 have products that underflow to 0 (once read as "on
    the line"), and near 1e200 products that overflow (a RuntimeWarning)."""
    def seg(*xy: float) -> np.ndarray:
        return np.array(xy, dtype=np.float64)

    with np.errstate(all="raise"), warnings.catch_warnings():
        warnings.simplefilter("error")
        # B lies just above A, never touching it; their bounding boxes overlap
        assert not segments_meet(seg(0, 0), seg(1, 1e-170), seg(0.5, 1e-170), seg(0.6, 1e-170))
        assert segments_meet(seg(0, 0), seg(1, 1e-170), seg(0.5, 1e-171), seg(0.6, 1e-170))
        big = 1e100
        assert segments_meet(seg(-big, -big), seg(big, big), seg(-big, big), seg(big, -big))
        assert not segments_meet(seg(-big, -big), seg(big, big), seg(-big, big), seg(0, big))


def test_arm_inside_a_huge_polygon() -> None:
    """A triangle of vertices near 1e100 holds the whole arm: forbidden, no warning."""
    tri = Polygon(((1e100, 1e100), (-1e100, 1e100), (0.0, -1e100)))
    with np.errstate(all="raise"), warnings.catch_warnings():
        warnings.simplefilter("error")
        w = _arm((1.0, 1.0), polygons=(tri,))
        assert w.forbidden(np.array([[4, 4], [0, 8], [6, 2]])).tolist() == [True] * 3
        assert polygon_is_simple(tri)


def test_polygon_area_is_exact() -> None:
    assert polygon_area2(Polygon(((0.0, 0.0), (1.0, 0.0), (0.0, 1.0)))) == 1
    assert polygon_area2(Polygon(((2.0, 2.0), (2.5, 2.0), (3.0, 2.0)))) == 0
    # 0.1, 0.2, 0.3 are collinear as decimals, not as binary floats
    assert polygon_area2(Polygon(((0.1, 0.1), (0.2, 0.2), (0.3, 0.3)))) == 0


def test_polygon_simplicity() -> None:
    assert polygon_is_simple(Polygon(((0, 0), (1, 0), (1, 1), (0, 1))))  # type: ignore[arg-type]
    assert not polygon_is_simple(Polygon(((0, 0), (1, 1), (1, 0), (0, 1))))  # type: ignore[arg-type]


# ------------------------------------------------------------------------- planner


def _bfs(lat: Lattice, start: tuple[int, ...], known: set[int]) -> dict[tuple[int, ...], int]:
    dist = {start: 0}
    frontier = [start]
    while frontier:
        nxt = []
        for p in frontier:
            for m in lat.moves.tolist():
                q = tuple(a + b for a, b in zip(p, m, strict=True))
                if lat.contains(q) and lat.flat(q) not in known and q not in dist:
                    dist[q] = dist[p] + 1
                    nxt.append(q)
        frontier = nxt
    return dist


@settings(max_examples=150, deadline=None)
@given(
    st.integers(2, 3),
    st.sampled_from(["axis", "full"]),
    st.data(),
)
def test_planner_is_optimal_or_certifies(n: int, adj: str, data: st.DataObject) -> None:
    pts = data.draw(st.lists(st.integers(2, 7), min_size=n, max_size=n))
    lat = Lattice((0.0,) * n, (1.0,) * n, tuple(pts), adj)
    cells = list(itertools.product(*(range(p) for p in pts)))
    blocked = data.draw(st.sets(st.sampled_from(cells), max_size=len(cells) // 2))
    free = [c for c in cells if c not in blocked]
    if len(free) < 2:
        return
    s = data.draw(st.sampled_from(free))
    t = data.draw(st.sampled_from(free))
    known = {lat.flat(b) for b in blocked}
    res = AStarPlanner(lat, batch=data.draw(st.sampled_from([1, 4, 256]))).plan(s, t, known)
    dist = _bfs(lat, s, known)
    if t in dist:
        assert isinstance(res, Path)
        assert res.points[0] == s and res.points[-1] == t
        assert len(res.points) - 1 == dist[t], "not a shortest path"
        for a, b in zip(res.points, res.points[1:], strict=False):
            assert lat.adjacent(a, b) and lat.flat(b) not in known
    else:
        assert isinstance(res, Unreachable)
        S = set(res.points)
        inside = s if res.contains == "start" else t
        outside = t if res.contains == "start" else s
        assert inside in S and outside not in S
        for p in S:
            for m in lat.moves.tolist():
                q = tuple(a + b for a, b in zip(p, m, strict=True))
                assert q in S or not lat.contains(q) or lat.flat(q) in known


def test_certificate_is_the_smaller_side() -> None:
    # a wall across a 2-D lattice at column 3; the start's side is 3 columns, the
    # target's side 16: the certificate must be the start's side
    lat = Lattice((0.0, 0.0), (1.0, 1.0), (20, 10))
    known = {lat.flat((3, j)) for j in range(10)}
    res = AStarPlanner(lat).plan((0, 5), (19, 5), known)
    assert isinstance(res, Unreachable) and res.contains == "start"
    assert len(res.points) == 30
    res = AStarPlanner(lat).plan((19, 5), (0, 5), known)
    assert isinstance(res, Unreachable) and res.contains == "target"


def test_planner_memory_stays_local_on_a_billion_points() -> None:
    lat = Lattice((0.0,) * 6, (1.0,) * 6, (32,) * 6)
    res = AStarPlanner(lat).plan((0,) * 6, (5, 5, 5, 5, 5, 5), set())
    assert isinstance(res, Path) and len(res.points) == 31
    assert res.expanded < 20_000
