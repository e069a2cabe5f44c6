"""The producer decides planar-arm configurations exactly (docs/model.md, "Worlds").

Hand-made touching cases whose exact answer is known, the exact machinery on its own,
and properties: wherever the float path claims certainty it agrees with the exact
path, and the world's answer is the exact one on random scenes.
"""

from __future__ import annotations

import math
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest
from flint import arb, ctx
from hypothesis import given, settings
from hypothesis import strategies as st

from graspcert.reference import exact_trig
from graspcert.reference.arm_geometry import (
    REL,
    ExactGeometry,
    GraspCheck,
    exact_joints,
    float_checks,
)
from graspcert.reference.exact_trig import ExpSum, UndecidedSign, sign
from graspcert.reference.lattice import Lattice, exact
from graspcert.reference.scenario import parse
from graspcert.reference.world import Circle, PlanarArmWorld, Polygon

PI_DOWN = 3.141592653589793  # the float nearest π, just below it


def fixed_arm(values: list[float], links: list[float], **kw: object) -> PlanarArmWorld:
    """An arm whose configuration (0, …, 0) has exactly the given joint values."""
    lat = Lattice(tuple(values), tuple(v + 1.0 for v in values), (2,) * len(values))
    return PlanarArmWorld(lat, tuple(links), **kw)  # type: ignore[arg-type]


def zero(n: int) -> np.ndarray:
    return np.zeros((1, n), dtype=np.int64)


def verdict(world: PlanarArmWorld, n: int) -> bool:
    """forbidden(0, …, 0), checked against the exact path alone."""
    got = bool(world.forbidden(zero(n))[0])
    assert got == bool(world.forbidden_exact(zero(n))[0])
    return got


def ab(x: Fraction) -> arb:
    return arb(x.numerator) / arb(x.denominator)


# ------------------------------------------------------------------ exact trig sums


def test_expsum_zero_is_symbolic() -> None:
    t = Fraction(3, 7)
    z = ExpSum.polar(Fraction(1), t)
    one = ExpSum.const(Fraction(1))
    # cos² + sin² − 1 = |e^{it}|² − 1 = 0 exactly; sin(t)cos(t) − sin(2t)/2 = 0
    assert not (z.conj() * z - one)
    assert not (z.re() * z.im() - ExpSum.polar(Fraction(1), 2 * t).im() * ExpSum.const(
        Fraction(1, 2)))
    assert sign(z.conj() * z - one) == 0
    assert sign(z.im()) == 1 and sign(-z.im()) == -1


def test_expsum_sign_of_tiny_non_zero_needs_precision() -> None:
    # sin(1) minus its float: about 1e-17, far below float64's reach but not zero
    s = ExpSum.polar(Fraction(1), Fraction(1)).im()
    f = Fraction(math.sin(1.0))
    diff = s - ExpSum.const(f)
    with ctx.workprec(300):
        expected = 1 if ab(Fraction(1)).sin() > ab(f) else -1
    assert sign(diff) == expected
    assert diff  # not symbolically zero


def test_sign_cap_raises(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(exact_trig, "MAX_PRECISION", 64)  # below the first try
    with pytest.raises(UndecidedSign):
        sign(ExpSum.polar(Fraction(1), Fraction(1)).im())


def test_undecided_configuration_is_named(monkeypatch: pytest.MonkeyPatch) -> None:
    # all angles 0: the link lies along the polygon's edge line, float cannot decide
    # (the broad phase would drop that edge, whose box lies beyond the link's: off)
    w = fixed_arm([0.0], [1.0], polygons=(Polygon(((2.0, 0.0), (3.0, 0.0), (3.0, 1.0))),),
                  broad_phase=False)
    monkeypatch.setattr(exact_trig, "MAX_PRECISION", 64)
    with pytest.raises(UndecidedSign, match=r"configuration \[0\]"):
        w.forbidden(zero(1))


def test_numpy_trig_is_within_an_ulp() -> None:
    """joint_radii relies on NumPy's cos/sin being within a few ulp (here: ≤ 1)."""
    rng = np.random.default_rng(7)
    x = np.concatenate([rng.uniform(-10, 10, 300), rng.uniform(-1e9, 1e9, 300)])
    worst = 0.0
    with ctx.workprec(200):
        for xi, c, s in zip(x.tolist(), np.cos(x).tolist(), np.sin(x).tolist(), strict=True):
            sa, ca = ab(Fraction(xi)).sin_cos()
            worst = max(worst, abs(float((ca - c).mid())), abs(float((sa - s).mid())))
    assert worst <= 2.0**-53 * 2


# ------------------------------------------------------------------ hand-made touching


def test_link_along_polygon_edge_at_angle_zero() -> None:
    # the link (0,0)-(1,0) lies on the line of the bottom edge
    overlap = Polygon(((0.5, 0.0), (2.0, 0.0), (2.0, 1.0)))
    touch_vertex = Polygon(((1.0, 0.0), (2.0, 0.0), (2.0, 1.0)))
    gap = Polygon(((1.0000001, 0.0), (2.0, 0.0), (2.0, 1.0)))
    for poly, expected in ((overlap, True), (touch_vertex, True), (gap, False)):
        w = fixed_arm([0.0], [1.0], polygons=(poly,), broad_phase=False)
        assert verdict(w, 1) is expected
        assert w.exact_decided == 1  # float could not tell: orientations exactly 0
        # the broad phase gives the same answer (for the gap without the exact path:
        # the edge's box starts beyond the link's)
        w = fixed_arm([0.0], [1.0], polygons=(poly,))
        assert verdict(w, 1) is expected
        assert w.exact_decided == (0 if poly is gap else 1)


def test_link_touches_polygon_vertex_from_above() -> None:
    # a link straight down (angle −π/2 is not rational: use a vertical polygon edge)
    w = fixed_arm([0.0], [1.0], polygons=(Polygon(((1.0, -1.0), (1.0, 1.0), (2.0, 0.0))),))
    assert verdict(w, 1) is True  # the tip (1, 0) lies on the edge x = 1


def test_huge_polygon_keeps_soundness() -> None:
    """Products of coordinates near 2^31 round by thousands: the margin scales."""
    big = 2147483648.0
    for y, expected in ((1e-7, False), (0.0, True)):
        tri = Polygon(((-big, y), (big, y), (0.0, 1.0)))
        w = fixed_arm([0.0], [1.0], polygons=(tri,))
        assert verdict(w, 1) is expected
    # near but certain either way in float, far from it in exact: still exact answers
    tri = Polygon(((-big, 1e-3), (big, 1e-3), (0.0, 1.0)))
    assert verdict(fixed_arm([0.0], [1.0], polygons=(tri,)), 1) is False


def crosses_unit_link(a: tuple[Fraction, Fraction], b: tuple[Fraction, Fraction]) -> bool:
    """Where the line ab crosses y = 0, by hand in rationals: inside [0, 1]?"""
    x0 = a[0] + (0 - a[1]) * (b[0] - a[0]) / (b[1] - a[1])
    return 0 <= x0 <= 1


@pytest.mark.parametrize(("ay", "expected"), [
    (-2147483002.7, True),  # the edge passes exactly through the tip (1, 0)
    (-2147483002.6999998, True),  # crosses y = 0 at x = 1 − 1e-7
    (-2147483002.7000003, False),  # crosses y = 0 at x = 1 + 1.5e-7
])
def test_huge_slanted_edge_near_the_tip(ay: float, expected: bool) -> None:
    """An edge of slope ≈ 1 from near (−2³¹, −2³¹) passes within 1.5e-7 of the tip
    (1, 0) of a link at angle 0.  Its orientation products are near 2⁶², where float64
    rounds by about 10³: the margin must scale with them."""
    a, b, c = (-2147483001.7, ay), (2147483003.3, 2147483002.3), (2147483003.3, -2147483001.7)
    by_hand = crosses_unit_link((exact(a[0]), exact(a[1])), (exact(b[0]), exact(b[1])))
    assert by_hand is expected
    w = fixed_arm([0.0], [1.0], polygons=(Polygon((a, b, c)),))
    assert verdict(w, 1) is expected
    if ay == -2147483002.7:
        assert w.exact_decided == 1


def hand_link3_meets_link1(v: list[Fraction], links: list[Fraction]) -> bool:
    """Link 1 lies on the x axis from 0 to l1 (v1 = 0); does link 3 meet it?

    At 256 bits, by hand: the y of P2 and P3 and, if they straddle y = 0, the x where
    link 3 crosses it (signs are clear by far at this precision in these cases)."""
    assert v[0] == 0
    with ctx.workprec(256):
        t2, t3 = ab(v[1]), ab(v[1] + v[2])
        l1, l2, l3 = (ab(x) for x in links)
        x2, y2 = l1 + l2 * t2.cos(), l2 * t2.sin()
        x3, y3 = x2 + l3 * t3.cos(), y2 + l3 * t3.sin()
        assert not (y2 * y3).contains(0)
        if y2 * y3 > 0:
            return False
        xc = x2 + (x3 - x2) * (-y2) / (y3 - y2)
        assert not xc.contains(0) and not (xc - l1).contains(0)
        return bool(xc > 0 and xc < l1)


@pytest.mark.parametrize("v3", [0.0, 0.1, -0.1])
@pytest.mark.parametrize("v2", [-PI_DOWN, PI_DOWN])
def test_fold_back_at_pi_limit(v2: float, v3: float) -> None:
    """A joint at ±3.141592653589793 folds link 2 back onto link 1, 2.4e-16 off it."""
    links = [1.0, 0.5, 1.0]
    w = PlanarArmWorld(
        Lattice((0.0, -PI_DOWN, -0.1), (1.0, PI_DOWN, 0.1), (2, 3, 3)), tuple(links)
    )
    k = [0, 0 if v2 < 0 else 2, {-0.1: 0, 0.0: 1, 0.1: 2}[v3]]
    expected = hand_link3_meets_link1([exact(0.0), exact(v2), exact(v3)],
                                      [exact(x) for x in links])
    pts = np.array([k], dtype=np.int64)
    assert bool(w.forbidden(pts)[0]) is expected
    assert bool(w.forbidden_exact(pts)[0]) is expected
    assert w.exact_decided == 1  # 1e-16 from touching: only the exact path can say
    # link 3 rising (v3 = −0.1 below, +0.1 above) crosses link 1; flat it misses
    assert expected is ((v2 < 0 and v3 < 0) or (v2 > 0 and v3 > 0))


def test_exactly_collinear_links_all_angles_zero() -> None:
    # links 1 and 3 on the x axis: [0, 1] and [1.5, 2.5], collinear and apart
    w = fixed_arm([0.0, 0.0, 0.0], [1.0, 0.5, 1.0])
    assert verdict(w, 3) is False
    assert w.exact_decided == 1


@pytest.mark.parametrize(("eps", "expected"), [(2.0, True), (0.5, False)])
def test_zigzag_returns_exactly_to_the_line(eps: float, expected: bool) -> None:
    """Absolute angles δ, δ+ε, δ−ε with l2 = l3: P3 = (l1 + 2 l2 cos ε)·e^{iδ} lies
    exactly on link 1's line (the orientation is 0 by Lindemann–Weierstrass, not by
    rounding); on link 1 itself iff cos ε ≤ 0."""
    w = fixed_arm([0.3, eps, -2 * eps], [1.0, 0.5, 0.5])
    g = ExactGeometry()
    j = exact_joints(w._arm, [0, 0, 0])
    assert not g.cross(g.sub(j[1], j[0]), g.sub(j[3], j[0]))  # symbolically zero
    assert verdict(w, 3) is expected
    # touching needs the exact zero; beyond link 1's end, p0 and p1 are clearly on one
    # side of link 3's line, and floats settle it
    assert w.exact_decided == int(expected)


def test_zigzag_tip_exactly_on_a_horizontal_edge() -> None:
    # θ = δ, −δ with equal links: the tip is (2 cos δ, 0) exactly
    edge_top = Polygon(((0.5, 0.0), (3.0, 0.0), (3.0, -1.0), (0.5, -1.0)))
    w = fixed_arm([0.3, -0.6], [1.0, 1.0], polygons=(edge_top,))
    assert verdict(w, 2) is True
    # the same, base lifted by 1e-12: the arm clears the edge
    w = fixed_arm([0.3, -0.6], [1.0, 1.0], base=(0.0, 1e-12), polygons=(edge_top,))
    assert verdict(w, 2) is False


@pytest.mark.parametrize(
    ("circle", "expected"),
    [
        (Circle((1.5, 0.0), 0.5), True),  # touches the tip
        (Circle((1.5, 0.0), 0.4999999999), False),
        (Circle((0.5, 0.3), 0.3), True),  # tangent to the link's middle
        (Circle((0.5, 0.3), 0.2999999999), False),
        (Circle((-0.5, 0.0), 0.5), True),  # through the base
    ],
)
def test_disc_touched_exactly(circle: Circle, expected: bool) -> None:
    assert verdict(fixed_arm([0.0], [1.0], circles=(circle,)), 1) is expected


def test_circle_round_the_base_touched_at_every_angle() -> None:
    """|P1 − base| = l exactly for every rational angle (cos² + sin² = 1 symbolically)."""
    lat = Lattice((-PI_DOWN,), (PI_DOWN,), (41,))
    pts = np.arange(41, dtype=np.int64).reshape(-1, 1)
    on = PlanarArmWorld(lat, (0.7,), base=(0.1, 0.2), circles=(Circle((0.1, 0.2), 0.7),))
    assert on.forbidden(pts).all()
    inside = PlanarArmWorld(lat, (0.7,), base=(0.3, 0.2), circles=(Circle((0.1, 0.2), 0.9),))
    assert inside.forbidden(pts).all()  # the base is in the disc: no exact path needed
    assert inside.exact_decided == 0


def test_tip_exactly_at_the_tolerance() -> None:
    lat = Lattice((-3.0,), (3.0,), (61,))
    pts = np.arange(61, dtype=np.int64).reshape(-1, 1)
    w = PlanarArmWorld(lat, (0.7,), base=(0.1, 0.2))
    assert w.grasps(pts, (0.1, 0.2), 0.7).all()  # every tip exactly at distance 0.7
    assert w.exact_grasps == 61
    assert not w.grasps(pts, (0.1, 0.2), 0.6999999999).any()
    w1 = fixed_arm([0.0], [1.0])
    assert w1.grasps(zero(1), (1.5, 0.0), 0.5)[0]
    assert not w1.grasps(zero(1), (1.5, 0.0), 0.4999999999)[0]


def test_object_targets_include_tips_at_the_tolerance() -> None:
    data = {
        "name": "ring",
        "space": {"lower": [-3.0], "upper": [3.0], "points": [61]},
        "robot": {"kind": "planar-arm", "links": [0.7], "base": [0.1, 0.2]},
        "sensor": {"radius": 0.2},
        "start": {"q": [0.0]},
        "targets": {"object": [0.1, 0.2], "tolerance": 0.7},
    }
    assert len(parse(data).targets) == 61


def test_answer_does_not_depend_on_the_batch() -> None:
    lat = Lattice((-PI_DOWN,) * 3, (PI_DOWN,) * 3, (9, 9, 9))
    w = PlanarArmWorld(lat, (1.0, 0.5, 1.0), circles=(Circle((1.5, 0.0), 0.5),),
                       polygons=(Polygon(((0.0, -2.0), (2.0, -2.0), (1.0, -1.0))),))
    pts = lat.unflat_many(np.arange(lat.size))
    whole = w.forbidden(pts)
    single = np.array([w.forbidden(p[None, :])[0] for p in pts[::7]])
    assert (whole[::7] == single).all()
    assert (whole[::7] == w.forbidden_exact(pts[::7])).all()
    assert w.exact_decided > 0  # the angle-0 rows and the circle through (1.5 ± 0.5, 0)


# ------------------------------------------------------------------ properties

decimal = st.integers(-300, 300).map(lambda i: i / 100)
positive = st.integers(10, 150).map(lambda i: i / 100)


@st.composite
def scenes(draw: st.DrawFn) -> tuple[PlanarArmWorld, np.ndarray]:
    n = draw(st.integers(1, 3))
    pts = draw(st.lists(st.integers(2, 7), min_size=n, max_size=n))
    lower = draw(st.lists(decimal, min_size=n, max_size=n))
    lat = Lattice(tuple(lower), tuple(x + 1.5 for x in lower), tuple(pts))
    links = tuple(draw(st.lists(positive, min_size=n, max_size=n)))
    circles = tuple(
        Circle((draw(decimal), draw(decimal)), draw(positive) / 2)
        for _ in range(draw(st.integers(0, 2)))
    )
    polys = []
    for _ in range(draw(st.integers(0, 2))):
        a, b, c = ((draw(decimal), draw(decimal)) for _ in range(3))
        area2 = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
        if abs(area2) > 1e-6:
            polys.append(Polygon((a, b, c)))
    world = PlanarArmWorld(lat, links, base=(draw(decimal), draw(decimal)),
                           circles=circles, polygons=tuple(polys),
                           self_collision=draw(st.booleans()))
    rows = lat.unflat_many(np.arange(min(lat.size, 40)))
    return world, rows


@settings(max_examples=60, deadline=None)
@given(scenes())
def test_float_certainty_never_contradicts_exact(scene: tuple[PlanarArmWorld, np.ndarray]) -> None:
    world, rows = scene
    tri = float_checks(world.joints(rows), world._radii, world._checks)
    assert tri.true.shape == (len(rows), len(world._checks))
    for r, k in enumerate(rows.tolist()):
        joints = exact_joints(world._arm, k)
        for col, check in enumerate(world._checks):
            if not tri.unsure[r, col]:
                assert bool(tri.true[r, col]) is check(ExactGeometry(), joints), (check, k)


@settings(max_examples=60, deadline=None)
@given(scenes())
def test_world_answer_is_the_exact_one(scene: tuple[PlanarArmWorld, np.ndarray]) -> None:
    world, rows = scene
    assert (world.forbidden(rows) == world.forbidden_exact(rows)).all()


@settings(max_examples=40, deadline=None)
@given(st.floats(-3, 3), st.floats(-3, 3), st.floats(0.2, 2), st.floats(0.2, 2))
def test_far_from_touching_float_decides_and_agrees(a1: float, a2: float, l1: float,
                                                    l2: float) -> None:
    """Generic (random) angles: every check far from its threshold is decided by
    floats, and the decision is the exact one."""
    w = fixed_arm([a1, a2], [l1, l2], circles=(Circle((0.3, 0.4), 0.25),),
                  polygons=(Polygon(((1.0, -1.0), (2.0, -1.0), (1.5, 0.5))),))
    checks = (*w._checks, GraspCheck((exact(0.5), exact(0.5)), exact(0.3) ** 2))
    tri = float_checks(w.joints(zero(2)), w._radii, checks)
    ex = exact_joints(w._arm, [0, 0])
    for col, check in enumerate(checks):
        exact_answer = check(ExactGeometry(), ex)
        if not tri.unsure[0, col]:
            assert bool(tri.true[0, col]) is exact_answer
    # the world's answer is the exact one, and floats settled it unless it is close
    assert bool(w.forbidden(zero(2))[0]) == bool(w.forbidden_exact(zero(2))[0])


def test_float_radii_are_tight_enough_to_decide_generic_scenes() -> None:
    """Soundness alone would be cheap (send everything to exact): the margin is small
    enough that the built-in style scenes are decided by floats almost everywhere."""
    lat = Lattice((-3.0,) * 3, (3.0,) * 3, (21, 21, 21))
    w = PlanarArmWorld(lat, (0.9, 0.7, 0.5), circles=(Circle((0.6, 1.3), 0.25),),
                       polygons=(Polygon(((1.2, -0.9), (1.8, -0.6), (1.4, -0.2))),))
    pts = lat.unflat_many(np.arange(lat.size))
    w.forbidden(pts)
    assert 0 < w.exact_decided < lat.size // 100
    assert w._radii[-1] < 1e-7 and w._radii[-1] > REL


def test_undecided_configuration_stops_the_run_with_one_line(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
        capsys: pytest.CaptureFixture[str]) -> None:
    """With the precision cap below the first precision, a configuration the float pass
    leaves open (three-link-clutter's straight arm at q0) cannot be decided: the command
    says so in one line naming the configuration and exits 3, never a traceback."""
    from graspcert.cli import main

    monkeypatch.setattr(exact_trig, "MAX_PRECISION", 64)
    code = main(["run", "three-link-clutter", "-o", str(tmp_path / "t.jsonl")])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 3
    assert len(err) == 1 and err[0].startswith("graspcert: error: ")
    assert "configuration [" in err[0] and "Traceback" not in err[0]
