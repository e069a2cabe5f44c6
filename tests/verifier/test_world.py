"""The verifier's own geometry (ground truth) and its exact sensor ball.

They are written independently of the reference; these tests compare the two on
whole lattices.  cspace answers must agree exactly; planar-arm answers must agree
wherever the verifier is sure (it decides every configuration exactly; the
reference's float answers may differ only within its own tolerance).
"""

from __future__ import annotations

import itertools
from collections import deque
from fractions import Fraction
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

import graspcert
from graspcert.reference.scenario import Scenario
from graspcert.reference.sensor import ball_stencil
from graspcert.verifier import world as vw
from graspcert.verifier.header import ball_gap
from graspcert.verifier.lattice import Ball, Lattice, exact
from graspcert.verifier.records import Header, type_header
from graspcert.verifier.world.planar import grasp_scan
from graspcert.verifier.world.search import reachable_targets, strides_of
from graspcert.verifier.world.spec import type_world
from tests.support.traces import cspace_worlds, drawn_scenario

PLANAR = ["two-link-reach", "two-link-detour", "colliding-object", "walled-target",
          "three-link-clutter"]


def header_of(sc: Scenario) -> Header:
    rec: dict[str, Any] = {
        "type": "header", "format": "graspcert-trace", "version": 1,
        "producer": {"name": "test", "version": "0"}, "scenario": sc.spec,
        "stencil": sc.stencil.tolist(), "q0": list(sc.q0),
        "targets": [list(t) for t in sc.targets]}
    hdr, problems = type_header(rec)
    assert hdr is not None and not problems, problems
    return hdr


def world_of(spec: dict[str, Any]) -> tuple[Scenario, Header]:
    """The scenario of a drawn spec and its header as the verifier reads it (with its
    world); a spec the scenario parser refuses is skipped."""
    sc = drawn_scenario(spec)
    hdr = header_of(sc)
    assert type_world(hdr) is not None
    return sc, hdr


def all_rows(points: tuple[int, ...]) -> np.ndarray:
    return np.array(list(itertools.product(*(range(p) for p in points))), dtype=np.int64)


# ------------------------------------------------------------------------ the sensor ball


@settings(max_examples=60, deadline=None)
@given(n=st.integers(1, 3), data=st.data())
def test_ball_count_matches_brute_force(n: int, data: st.DataObject) -> None:
    lower = [data.draw(st.sampled_from([0.0, -1.0, 0.3, -2.5])) for _ in range(n)]
    span = [data.draw(st.sampled_from([1.0, 0.7, 3.0, 6.0, 0.25])) for _ in range(n)]
    points = [data.draw(st.integers(2, 40)) for _ in range(n)]
    lat = Lattice(tuple(lower), tuple(round(lo + s, 10) for lo, s in zip(lower, span,
                                                                           strict=True)),
                  tuple(points), "axis")
    radius = data.draw(st.sampled_from([0.1, 0.15, 0.25, 0.3, 0.5, 1.0, 1.5]))
    ball = Ball.of(lat, radius)
    r2 = exact(radius) ** 2
    reach = [min(int(exact(radius) / s) + 1, p - 1) for s, p in zip(lat.steps, points,
                                                                     strict=True)]
    brute = {d for d in itertools.product(*(range(-k, k + 1) for k in reach))
             if sum((x * s) ** 2 for x, s in zip(d, lat.steps, strict=True)) <= r2}
    assume(len(brute) < 5000)
    assert all(ball.contains(d) for d in brute)  # clipped to |d_i| <= points_i - 1
    assert ball_gap(ball, sorted(brute)) is None
    if len(brute) > 1:
        some = sorted(brute)[len(brute) // 2]
        miss = ball_gap(ball, sorted(brute - {some}))
        assert miss is not None and miss in brute


def test_stencil_reads_header_numbers_as_decimals() -> None:
    """0.3 is 3/10: a radius of exactly two steps of 0.15 holds the points two steps away."""
    lat = Lattice((-3.0,), (3.0,), (41,), "axis")
    assert lat.steps[0] == Fraction(3, 20)
    ball = Ball.of(lat, 0.3)
    assert ball.contains((2,)) and not ball.contains((3,))
    assert ball_gap(ball, [(-2,), (-1,), (0,), (1,), (2,)]) is None


@pytest.mark.parametrize("name", sorted(set(PLANAR) | {"four-joint-maze", "sealed-start",
                                                       "six-joint-giga"}))
def test_stencil_agrees_with_reference(name: str) -> None:
    sc = graspcert.load_scenario(name)
    hdr = header_of(sc)
    ball = Ball.of(hdr.lattice, hdr.radius)
    ref = {tuple(int(x) for x in r) for r in ball_stencil(sc.lattice, sc.radius).tolist()}
    assert all(ball.contains(d) for d in ref)
    assert ball_gap(ball, sorted(ref)) is None


# ------------------------------------------------------------------------ cspace


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(spec=cspace_worlds())
def test_cspace_world_agrees_exactly(spec: dict[str, Any]) -> None:
    sc, hdr = world_of(spec)
    mine = vw.build(type_world(hdr), hdr.lattice)
    rows = all_rows(sc.lattice.points)
    ref = sc.world.forbidden(rows)
    got = mine.classify(rows)
    assert not np.any(got == vw.UNSURE)
    bad = np.flatnonzero((got == vw.FORBIDDEN) != ref)
    assert len(bad) == 0, f"disagree at {rows[bad[:5]].tolist()}"
    # a box-only world is painted at once, with the same verdicts (truth.judge's map)
    painted = mine.painted()
    assert (painted is None) == bool(type_world(hdr).balls)
    if painted is not None:
        assert np.array_equal(painted, got + 1)


def _bfs(sc: Scenario) -> set[tuple[int, ...]]:
    lat = sc.lattice
    free = {tuple(int(v) for v in r): not f
            for r, f in zip(all_rows(lat.points), sc.world.forbidden(all_rows(lat.points)),
                            strict=True)}
    seen = {sc.q0} if free[sc.q0] else set()
    todo = deque(seen)
    moves = [tuple(m) for m in lat.moves.tolist()]
    while todo:
        p = todo.popleft()
        for m in moves:
            q = tuple(a + b for a, b in zip(p, m, strict=True))
            if q in free and free[q] and q not in seen:
                seen.add(q)
                todo.append(q)
    return seen


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(spec=cspace_worlds())
def test_full_knowledge_search_agrees_with_bfs(spec: dict[str, Any]) -> None:
    sc, hdr = world_of(spec)
    found = reachable_targets(vw.build(type_world(hdr), hdr.lattice), hdr.lattice, hdr.q0,
                                 list(hdr.targets), unsure_free=False)
    comp = _bfs(sc)
    assert found == [t for t in hdr.targets if t in comp]


# ------------------------------------------------------------------------ planar arm


@pytest.mark.parametrize("name", PLANAR)
def test_planar_world_agrees_where_sure(name: str) -> None:
    sc = graspcert.load_scenario(name)
    hdr = header_of(sc)
    assert type_world(hdr) is not None
    mine = vw.build(type_world(hdr), hdr.lattice)
    rows = all_rows(sc.lattice.points)
    ref = sc.world.forbidden(rows)
    got = mine.classify(rows)
    wrong = np.flatnonzero(((got == vw.FORBIDDEN) & ~ref) | ((got == vw.FREE) & ref))
    assert len(wrong) == 0, f"disagree at {rows[wrong[:5]].tolist()}"
    assert np.count_nonzero(got == vw.UNSURE) <= len(rows) // 1000


def _arm(links: list[float], obstacles: list[dict[str, Any]], selfc: bool = True) -> vw.World:
    from graspcert.verifier.world.spec import WorldSpec

    lat = Lattice((-3.0,) * len(links), (3.0,) * len(links), (61,) * len(links), "axis")
    circles = tuple((tuple(o["circle"]["center"]), o["circle"]["radius"])
                    for o in obstacles if "circle" in o)
    polys = tuple(tuple(tuple(v) for v in o["polygon"]) for o in obstacles if "polygon" in o)
    spec = WorldSpec("planar-arm", circles=circles, polygons=polys,
                     links=tuple(links), base=(0.0, 0.0), self_collision=selfc)
    return vw.build(spec, lat)


def test_planar_geometry_cases() -> None:
    straight = np.array([[30, 30]])  # both joints at 0: the arm lies on the x axis to (1.8, 0)
    touch = _arm([1.0, 0.8], [{"circle": {"center": [1.0, 0.5], "radius": 0.5}}])
    assert touch.classify(straight)[0] == vw.FORBIDDEN  # tangent to the circle: touching
    hit = _arm([1.0, 0.8], [{"circle": {"center": [1.0, 0.4], "radius": 0.5}}])
    assert hit.classify(straight)[0] == vw.FORBIDDEN
    miss = _arm([1.0, 0.8], [{"circle": {"center": [1.0, 0.6], "radius": 0.5}}])
    assert miss.classify(straight)[0] == vw.FREE
    around = _arm([1.0, 0.8], [{"polygon": [[-1, -1], [3, -1], [3, 1], [-1, 1]]}])
    assert around.classify(straight)[0] == vw.FORBIDDEN  # the whole arm inside, no crossing
    cross = _arm([1.0, 0.8], [{"polygon": [[0.5, -1], [0.6, -1], [0.6, 1], [0.5, 1]]}])
    assert cross.classify(straight)[0] == vw.FORBIDDEN
    beside = _arm([1.0, 0.8], [{"polygon": [[0.5, 0.1], [0.6, 0.1], [0.6, 1], [0.5, 1]]}])
    assert beside.classify(straight)[0] == vw.FREE
    # joints (0, 2.5, 2.5): link 3 comes back across link 1 (non-adjacent links meet)
    crossing = np.array([[30, 55, 55]])
    assert _arm([1.0, 0.8, 1.0], [], selfc=True).classify(crossing)[0] == vw.FORBIDDEN
    assert _arm([1.0, 0.8, 1.0], [], selfc=False).classify(crossing)[0] == vw.FREE


@settings(max_examples=40, deadline=None,
          suppress_health_check=[HealthCheck.filter_too_much, HealthCheck.too_slow])
@given(n=st.integers(1, 4), data=st.data())
def test_grasp_scan_agrees_with_the_tip_of_every_point(n: int, data: st.DataObject) -> None:
    """The prefix-broadcast scan of the object's grasps gives exactly the points whose
    tip_gaps (the per-target check's geometry) fall within the tolerance bands."""
    points = data.draw(st.lists(st.integers(2, 9), min_size=n, max_size=n))
    links = data.draw(st.lists(st.sampled_from([0.3, 0.5, 1.0, 1.25]), min_size=n,
                               max_size=n))
    obj = (data.draw(st.sampled_from([0.0, 0.4, -1.1])), data.draw(st.sampled_from([0.0, 0.9])))
    tol = data.draw(st.sampled_from([0.05, 0.3, 1.0]))
    spec = {"name": "scan", "space": {"lower": [-3.0] * n, "upper": [3.0] * n,
                                      "points": points},
            "robot": {"kind": "planar-arm", "links": links, "base": [0.2, -0.1]},
            "sensor": {"radius": 10.0}, "start": {"q": [-3.0] * n},
            "targets": {"object": list(obj), "tolerance": tol}}
    sc, hdr = world_of(spec)
    world = vw.build(type_world(hdr), hdr.lattice)
    assert isinstance(world, vw.PlanarArmWorld)
    scan = grasp_scan(world, hdr.lattice, obj, tol)
    assert scan is not None
    rows = np.array(list(itertools.product(*[range(p) for p in points])), dtype=np.int64)
    gaps = world.tip_gaps(rows, obj)
    flat = np.arange(len(rows))
    # exact: sure and possible grasps are the same set, the rows grasp_verdicts calls 1,
    # and it lies between the float bands
    assert scan[0].tolist() == scan[1].tolist()
    assert scan[0].tolist() == flat[world.grasp_verdicts(rows, obj, tol) == 1].tolist()
    assert set(flat[gaps <= tol - world.tip_margin].tolist()) <= set(scan[0].tolist())
    assert set(scan[1].tolist()) <= set(flat[~(gaps > tol + world.tip_margin)].tolist())
    # and the producer's own B_T (its geometry, its scan) is the sure set here
    codes = [int(np.dot(t, strides_of(hdr.lattice))) for t in sc.targets]
    assert set(scan[0].tolist()) <= set(codes) <= set(scan[1].tolist())


def test_ball_band_grows_with_the_joint_limits() -> None:
    """Joint values lower + k*step are rounded by an ulp of |lower| + |upper|: with
    lower = -1e15 and step 0.1 the float value of 0.3 is 0.5.  Both worlds must still
    put the lattice point of 0.3 inside a ball of radius 0.05 round 0.3 (exactly), and
    the reference the same in any batch."""
    spec = {"name": "wide", "space": {"lower": [-1e15], "upper": [1e15],
                                      "points": [2 * 10**16 + 1]},
            "robot": {"kind": "cspace"},
            "obstacles": [{"ball": {"center": [0.3], "radius": 0.05}}],
            "sensor": {"radius": 0.1}, "start": {"q": [1.0]},
            "targets": {"configurations": [[0.0]]}}
    sc, hdr = world_of(spec)
    k = 10**16 + 3  # the value 0.3 exactly
    assert hdr.lattice.value(0, k) == Fraction(3, 10)
    assert sc.world.forbidden(np.array([[k]])).tolist() == [True]
    assert sc.world.forbidden(np.array([[0], [k], [k + 1]])).tolist() == [False, True, False]
    mine = vw.build(type_world(hdr), hdr.lattice)
    got = mine.classify(np.array([[k], [k + 1], [k - 1], [k + 6]], dtype=np.int64)).tolist()
    assert got == [vw.FORBIDDEN, vw.FREE, vw.FREE, vw.FREE]


@settings(max_examples=200, deadline=None)
@given(n=st.integers(1, 3), data=st.data())
def test_box_index_intervals_are_the_exact_ones(n: int, data: st.DataObject) -> None:
    """A c-space box's index interval per joint, found in integers, is ceil and floor of
    (bound - lower) / step in exact rationals, for decimals on and off the lattice,
    negative, tiny and huge, clamped to -1 .. points."""
    from graspcert.verifier.world.cspace import CSpaceWorld
    from graspcert.verifier.world.spec import WorldSpec
    nums = st.sampled_from([0.0, -1.0, 0.3, -2.5, 1e-7, 1e12, -3e15, 0.1, 2.0000001, 7.25])
    lower = [data.draw(nums) for _ in range(n)]
    upper = [lo + data.draw(st.sampled_from([1.0, 0.7, 3.0, 1e-5, 1e13])) for lo in lower]
    assume(all(u > lo for lo, u in zip(lower, upper, strict=True)))  # as typing requires
    points = [data.draw(st.integers(2, 50)) for _ in range(n)]
    lat = Lattice(tuple(lower), tuple(upper), tuple(points), "axis")
    boxes = []
    for _ in range(data.draw(st.integers(1, 3))):
        a = [data.draw(nums) for _ in range(n)]
        boxes.append((tuple(a), tuple(x + data.draw(st.sampled_from([0.0, 0.5, 1e3])) for x in a)))
    w = CSpaceWorld(WorldSpec("cspace", boxes=tuple(boxes), balls=()), lat)
    for j, (lo, hi) in enumerate(boxes):
        for i in range(n):
            base, step, top = exact(lower[i]), lat.steps[i], points[i]
            want_lo = min(max(-((base - exact(lo[i])) // step), -1), top)
            want_hi = min(max((exact(hi[i]) - base) // step, -1), top)
            assert (int(w.box_lo[j, i]), int(w.box_hi[j, i])) == (want_lo, want_hi)
