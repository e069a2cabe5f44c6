"""The verifier's exact planar-arm ground truth (invariant 11, verifier/world/planar_exact.py).

Hand-made configurations that touch exactly (float64 cannot tell them from a miss
by 1e-16), checked against the model of docs/invariants.md section 11 and against
500-digit evaluations with mpmath; properties: the exact path agrees with the float
path wherever the float path is sure, and the symbolic zero test agrees with
high-precision evaluation.
"""

from __future__ import annotations

import itertools
import random
import warnings
from fractions import Fraction

import mpmath
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from graspcert.verifier import world as vw
from graspcert.verifier.lattice import Lattice, exact
from graspcert.verifier.world import planar
from graspcert.verifier.world import planar_exact as ex
from graspcert.verifier.world.planar import grasp_scan
from graspcert.verifier.world.spec import WorldSpec

PI = 3.141592653589793  # the float nearest pi, as a decimal: not pi


def arm(links: list[float], lower: float = -3.0, upper: float = 3.0, points: int = 61, *,
        circles: tuple[tuple[tuple[float, float], float], ...] = (),
        polygons: tuple[tuple[tuple[float, float], ...], ...] = (), selfc: bool = True,
        obj: tuple[float, float] | None = None, tol: float = 0.0) -> vw.PlanarArmWorld:
    n = len(links)
    lat = Lattice((lower,) * n, (upper,) * n, (points,) * n, "axis")
    spec = WorldSpec("planar-arm", circles=circles, polygons=polygons, links=tuple(links),
                     self_collision=selfc, grasp_object=obj, grasp_tolerance=tol)
    w = vw.build(spec, lat)
    assert isinstance(w, vw.PlanarArmWorld)
    return w


def float_only(w: vw.PlanarArmWorld, rows: np.ndarray, monkeypatch: pytest.MonkeyPatch
               ) -> np.ndarray:
    """The float path's answers alone: the exact path switched off (cap below start)."""
    with monkeypatch.context() as m:
        m.setattr(planar, "PRECISION_CAP", 0)
        fresh = vw.PlanarArmWorld.__new__(vw.PlanarArmWorld)
        fresh.__dict__.update(w.__dict__)
        fresh.undecided, fresh.undecided_count, fresh.exact_decided = [], 0, 0
        return fresh.classify(rows)


def exact_all(w: vw.PlanarArmWorld, row: list[int]) -> int:
    """Every test of the configuration on the exact path (no float shortcut)."""
    return w._exact_verdict(row, w._all_tests())


# ------------------------------------------------------------------ hand-made touching


def test_link_along_a_polygon_edge_at_angle_0_is_forbidden(
        monkeypatch: pytest.MonkeyPatch) -> None:
    """Link 1 along the x axis, a triangle's edge on y = 0: touching is meeting."""
    w = arm([0.5, 0.5], polygons=(((0.1, 0.0), (0.2, 0.0), (0.15, 0.1)),), selfc=False)
    straight = np.array([[30, 30]])  # both joints at 0
    assert float_only(w, straight, monkeypatch).tolist() == [vw.UNSURE]
    assert w.classify(straight).tolist() == [vw.FORBIDDEN]
    assert w.exact_decided == 1 and w.undecided_count == 0
    # the same edge line, but the edge beyond the arm's reach: collinear, apart
    far = arm([0.5, 0.5], polygons=(((1.1, 0.0), (1.2, 0.0), (1.15, 0.1)),), selfc=False)
    assert far.classify(straight).tolist() == [vw.FREE]
    # the edge ending exactly at the tip (1.0, 0): touching
    end = arm([0.5, 0.5], polygons=(((1.0, 0.0), (1.2, 0.0), (1.15, 0.1)),), selfc=False)
    assert end.classify(straight).tolist() == [vw.FORBIDDEN]


def test_disc_touched_exactly() -> None:
    straight = np.array([[30, 30]])  # the arm on the x axis from 0 to (1.8, 0)
    side = arm([1.0, 0.8], circles=(((1.0, 0.5), 0.5),))  # tangent from above
    tip = arm([1.0, 0.8], circles=(((2.3, 0.0), 0.5),))  # the tip on the circle
    miss = arm([1.0, 0.8], circles=(((2.3, 0.0), 0.4999999999),))
    base = arm([1.0, 0.8], circles=(((-0.5, 0.0), 0.5),))  # the base on the circle
    assert side.classify(straight).tolist() == [vw.FORBIDDEN]
    assert tip.classify(straight).tolist() == [vw.FORBIDDEN]
    assert miss.classify(straight).tolist() == [vw.FREE]
    assert base.classify(straight).tolist() == [vw.FORBIDDEN]
    assert miss.exact_decided == 1


MP = tuple[mpmath.mpf, mpmath.mpf]


def _mp_sign(v: mpmath.mpf) -> int:
    """The sign of a 500-digit value; below 1e-400 it is an exact zero of the model."""
    return 0 if abs(v) < mpmath.mpf(10) ** -400 else (1 if v > 0 else -1)


def _mp_orient(a: MP, b: MP, c: MP) -> int:
    return _mp_sign((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]))


def _mp_on(a: MP, b: MP, c: MP) -> bool:
    return _mp_sign((c[0] - a[0]) * (c[0] - b[0]) + (c[1] - a[1]) * (c[1] - b[1])) <= 0


def _mp_meet(p: list[MP], i: int, j: int) -> bool:
    """Closed links i and j (0-based) share a point, at 500 digits."""
    a, b, c, d = p[i], p[i + 1], p[j], p[j + 1]
    o1, o2, o3, o4 = (_mp_orient(a, b, c), _mp_orient(a, b, d), _mp_orient(c, d, a),
                      _mp_orient(c, d, b))
    if o1 * o2 < 0 and o3 * o4 < 0:
        return True
    return ((o1 == 0 and _mp_on(a, b, c)) or (o2 == 0 and _mp_on(a, b, d))
            or (o3 == 0 and _mp_on(c, d, a)) or (o4 == 0 and _mp_on(c, d, b)))


def test_fold_at_minus_pi_matches_500_digits() -> None:
    """Joint limits of exactly +-3.141592653589793 (the float next to pi, 1.2e-16 below
    it): a joint at -3.14... folds a link back almost along the previous one, off by
    1e-16, so float64 cannot tell which side it lies on.  The verdict of every
    configuration of a 3-link arm with self-collision (5 values per joint, both ends
    included) equals a 500-digit evaluation of the same model."""
    links = [1.0, 0.5, 1.0]
    w = arm(links, -PI, PI, 5)
    rows = np.array(list(itertools.product(range(5), repeat=3)), dtype=np.int64)
    got = w.classify(rows).tolist()
    assert vw.UNSURE not in got
    with mpmath.workdps(500):
        lo = mpmath.mpf(Fraction(repr(-PI)).numerator) / Fraction(repr(-PI)).denominator
        step = -lo / 2  # 5 points from -PI to PI
        for r, verdict in zip(rows.tolist(), got, strict=True):
            theta = mpmath.mpf(0)
            p = [(mpmath.mpf(0), mpmath.mpf(0))]
            for k, ln in zip(r, links, strict=True):
                theta += lo + k * step
                x, y = p[-1]
                p.append((x + mpmath.mpf(repr(ln)) * mpmath.cos(theta),
                          y + mpmath.mpf(repr(ln)) * mpmath.sin(theta)))
            want = vw.FORBIDDEN if _mp_meet(p, 0, 2) else vw.FREE
            assert verdict == want, r
    assert w.exact_decided > 0  # the folds went to the exact path
    assert got.count(vw.FORBIDDEN) > 0 and got.count(vw.FREE) > 0


def test_exactly_collinear_links_and_zig_zag() -> None:
    """Exact zeros: all angles 0 (every link on the x axis), and symmetric zig-zags
    (links 2 and 3 of equal length at theta+d and theta-d), whose P_3 lies exactly on
    link 1's line: beyond its end (free) or on it (forbidden)."""
    straight = arm([1.0, 0.5, 0.5, 1.0])
    assert straight.classify(np.array([[30, 30, 30, 30]])).tolist() == [vw.FREE]
    # joints -5..5 in steps of 0.5 (index 10 is 0); 3 links 1, l, l
    w = arm([1.0, 0.5, 0.5], -5.0, 5.0, 21)
    idx = {Fraction(v, 2): v + 10 for v in range(-10, 11)}
    cases = {
        (0, Fraction(1, 2)): vw.FREE,  # P_3 = (1 + cos 0.5, 0): beyond link 1
        (0, Fraction(5, 2)): vw.FORBIDDEN,  # P_3 = (1 + cos 2.5, 0) = (0.199.., 0)
        (Fraction(1, 2), Fraction(5, 2)): vw.FORBIDDEN,  # the same, turned by 0.5
        (Fraction(-3, 2), Fraction(5, 2)): vw.FORBIDDEN,
        (Fraction(1, 2), Fraction(3, 2)): vw.FREE,  # 1 + cos 1.5 > 1
    }
    for (a, d), want in cases.items():
        row = [idx[a], idx[d], idx[-2 * d]]
        assert w.classify(np.array([row])).tolist() == [want], (a, d)
        assert exact_all(w, row) == want
    assert w.undecided_count == 0


def test_tip_exactly_at_the_tolerance_is_a_grasp() -> None:
    """The tip of the straight arm is (1.8, 0); an object at (2.0, 0) with tolerance 0.2
    is grasped (|tip - obj| <= tol, an exact zero of |tip - obj|^2 - tol^2); with
    0.1999999999 it is not; and the scan of the object's grasps agrees."""
    w = arm([1.0, 0.8], obj=(2.0, 0.0), tol=0.2)
    rows = np.array([[30, 30], [30, 31], [31, 30]])
    assert w.grasp_verdicts(rows, (2.0, 0.0), 0.2).tolist() == [1, 0, 0]
    assert w.grasp_verdicts(rows, (2.0, 0.0), 0.1999999999).tolist() == [0, 0, 0]
    assert w.grasp_verdicts(rows, (1.6, 0.0), 0.2).tolist()[0] == 1  # at the far side
    scan = grasp_scan(w, w.lattice, (2.0, 0.0), 0.2)
    assert scan is not None
    sure, maybe = scan
    code = 30 * 61 + 30
    assert code in sure.tolist() and sure.tolist() == maybe.tolist()
    assert w.undecided_count == 0 and w.exact_decided >= 2


def test_undecided_are_counted_and_named(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(planar, "PRECISION_CAP", 0)
    w = arm([0.5, 0.5], polygons=(((0.1, 0.0), (0.2, 0.0), (0.15, 0.1)),), selfc=False)
    assert w.classify(np.array([[30, 30], [30, 30]])).tolist() == [vw.UNSURE] * 2
    assert w.undecided_count == 2 and w.undecided[0] == (30, 30)
    assert "2 undecided, first [30, 30]" in w.describe()
    assert w.grasp_verdicts(np.array([[30, 30]]), (1.0, 0.5), 0.5).tolist() == [2]


def test_describe_is_one_line() -> None:
    w = arm([1.0, 0.8], circles=(((1.0, 0.5), 0.5),))
    w.classify(np.array([[30, 30], [0, 0]]))
    text = w.describe()
    assert "\n" not in text and text.startswith("planar-arm geometry decided exactly")
    assert "(1 configurations; 0 undecided)" in text


# ------------------------------------------------------------------ properties


@st.composite
def scenes(draw: st.DrawFn) -> tuple[vw.PlanarArmWorld, np.ndarray]:
    n = draw(st.integers(2, 4))
    links = draw(st.lists(st.sampled_from([0.3, 0.5, 0.7, 1.0]), min_size=n, max_size=n))
    coord = st.sampled_from([-1.0, -0.5, -0.3, 0.0, 0.2, 0.5, 0.9, 1.2, 1.5])
    circles = tuple(((draw(coord), draw(coord)), draw(st.sampled_from([0.1, 0.2, 0.3])))
                    for _ in range(draw(st.integers(0, 2))))
    polys = []
    for _ in range(draw(st.integers(0, 2))):
        x, y = draw(coord), draw(coord)
        s = draw(st.sampled_from([0.2, 0.4]))
        polys.append(((x, y), (x + s, y), (x + s / 2, y + s)))
    points = draw(st.sampled_from([5, 7, 13]))
    lim = draw(st.sampled_from([3.0, PI]))
    w = arm(links, -lim, lim, points, circles=circles, polygons=tuple(polys),
            selfc=draw(st.booleans()))
    rnd = random.Random(draw(st.integers(0, 2**32)))
    rows = np.array([[rnd.randrange(points) for _ in range(n)] for _ in range(40)]
                    + [[points // 2] * n, [0] * n, [points - 1] * n], dtype=np.int64)
    return w, rows


@settings(max_examples=25, deadline=None)
@given(scene=scenes())
def test_exact_agrees_with_float_where_the_float_is_sure(
        scene: tuple[vw.PlanarArmWorld, np.ndarray]) -> None:
    w, rows = scene
    with pytest.MonkeyPatch.context() as mp:
        fast = float_only(w, rows, mp)
    got = w.classify(rows)
    assert vw.UNSURE not in got.tolist()
    sure = fast != vw.UNSURE
    assert (got[sure] == fast[sure]).all()
    for r in range(len(rows)):  # and every test exactly, with no float shortcut
        assert exact_all(w, rows[r].tolist()) == got[r], rows[r].tolist()


def test_float_margin_scales_with_a_far_vertex(monkeypatch: pytest.MonkeyPatch) -> None:
    """A thin slab reaching to x = 2147483648: the per-edge margin (~2 there) and the
    lever of a long edge keep the float path's sure answers right."""
    far = 2147483648.0
    slab = ((-0.5, 0.5), (far, 0.5), (far, 0.6), (-0.5, 0.6))
    w = arm([1.0, 0.8], -PI, PI, 41, polygons=(slab,), selfc=False)
    assert 2.0 < float(w.edge_margin.max()) < 2.3
    rows = np.array(list(itertools.product(range(0, 41, 2), repeat=2)), dtype=np.int64)
    fast = float_only(w, rows, monkeypatch)
    got = w.classify(rows)
    sure = fast != vw.UNSURE
    assert (got[sure] == fast[sure]).all() and vw.UNSURE not in got.tolist()
    for r in rows[::7].tolist():
        assert exact_all(w, r) == got[rows.tolist().index(r)]


def test_non_finite_geometry_is_decided_exactly(monkeypatch: pytest.MonkeyPatch) -> None:
    """Float geometry overflows here (the arm reaches 2e308); the exact path decides it:
    the straight arm runs through the circle's centre.  Without the exact path (cap
    below the first precision) the answer is UNSURE, never FREE."""
    lat = Lattice((0.0, 0.0), (1.0, 1.0), (2, 2), "axis")
    spec = WorldSpec("planar-arm", circles=(((1.5e308, 0.0), 1e306),), links=(1e308, 1e308))
    off = WorldSpec("planar-arm", circles=(((1.5e308, 2e306), 1e306),), links=(1e308, 1e308))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert vw.build(spec, lat).classify(np.array([[0, 0]])).tolist() == [vw.FORBIDDEN]
        assert vw.build(off, lat).classify(np.array([[0, 0]])).tolist() == [vw.FREE]
        monkeypatch.setattr(planar, "PRECISION_CAP", 0)
        w = vw.build(spec, lat)
        assert w.classify(np.array([[0, 0]], dtype=np.int64)).tolist() == [vw.UNSURE]
        assert isinstance(w, vw.PlanarArmWorld) and w.undecided == [(0, 0)]


def _mp_value(p: ex.TrigPoly) -> mpmath.mpf:
    total = mpmath.mpf(0)
    for beta, (a, b) in p.terms.items():
        bb = mpmath.mpf(beta.numerator) / beta.denominator
        total += (mpmath.mpf(a.numerator) / a.denominator) * mpmath.cos(bb)
        total += (mpmath.mpf(b.numerator) / b.denominator) * mpmath.sin(bb)
    return total


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**32))
def test_symbolic_zero_test_agrees_with_high_precision(seed: int) -> None:
    """Random products of sines and cosines of rational angles: the expansion's value
    equals the direct 100-digit evaluation; an expression minus a regrouped copy of
    itself is exactly zero; and is_zero holds only where the value is 0."""
    rnd = random.Random(seed)
    angles = [Fraction(rnd.randint(-40, 40), rnd.choice([1, 2, 3, 10])) for _ in range(3)]

    def leaf(a: Fraction) -> tuple[ex.TrigPoly, mpmath.mpf]:
        f = rnd.choice(["cos", "sin"])
        am = mpmath.mpf(a.numerator) / a.denominator
        return ((ex.TrigPoly.cos(a), mpmath.cos(am)) if f == "cos"
                else (ex.TrigPoly.sin(a), mpmath.sin(am)))

    with mpmath.workdps(100):
        sym: ex.Scalar = ex.TrigPoly.const(Fraction(rnd.randint(-3, 3), 2))
        num = mpmath.mpf(sym.terms[Fraction(0)][0]) if sym.terms else mpmath.mpf(0)  # type: ignore[attr-defined]
        for _ in range(rnd.randint(1, 4)):
            term_s: ex.Scalar = ex.TrigPoly.const(rnd.randint(1, 3))
            term_n = mpmath.mpf(term_s.terms[Fraction(0)][0])  # type: ignore[attr-defined]
            for _ in range(rnd.randint(1, 3)):
                s, v = leaf(rnd.choice(angles))
                term_s, term_n = term_s * s, term_n * v
            if rnd.random() < 0.5:
                sym, num = sym + term_s, num + term_n
            else:
                sym, num = sym - term_s, num - term_n
        assert isinstance(sym, ex.TrigPoly)
        assert abs(_mp_value(sym) - num) < mpmath.mpf(10) ** -90
        assert sym.is_zero() == (abs(num) < mpmath.mpf(10) ** -90)
        a, b = angles[0], angles[1]
        ident = (ex.TrigPoly.sin(a + b) - ex.TrigPoly.sin(a) * ex.TrigPoly.cos(b)
                 - ex.TrigPoly.cos(a) * ex.TrigPoly.sin(b))
        assert isinstance(ident, ex.TrigPoly) and ident.is_zero()
        sq = ex.TrigPoly.cos(a) * ex.TrigPoly.cos(a) + ex.TrigPoly.sin(a) * ex.TrigPoly.sin(a) - 1
        assert isinstance(sq, ex.TrigPoly) and sq.is_zero()


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**32))
def test_interval_sign_agrees_with_500_digits(seed: int) -> None:
    """sign() of a random orientation of three joints of a random arm, tiny and exact
    zeros included, against 500 digits (exact zeros: the symbolic test)."""
    rnd = random.Random(seed)
    n = 3
    thetas = [Fraction(rnd.randint(-60, 60), rnd.choice([1, 10, 100])) for _ in range(n)]
    if rnd.random() < 0.3:
        thetas[2] = thetas[0]  # parallel links: orientations may vanish exactly
    links = [Fraction(rnd.randint(1, 20), 10) for _ in range(n)]
    base = (Fraction(rnd.randint(-9, 9), 10), Fraction(0))
    armx = ex.ExactArm(thetas, links, base, ex.IntervalCache(8))
    i, j, k = rnd.sample(range(n + 1), 3)

    def orient(p: list[ex.XY]) -> ex.Scalar:
        (ax, ay), (bx, by), (cx, cy) = p[i], p[j], p[k]
        return (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)

    got = ex.sign(orient, armx)  # type: ignore[arg-type]
    with mpmath.workdps(500):
        pts = [(mpmath.mpf(base[0].numerator) / base[0].denominator, mpmath.mpf(0))]
        for th, ln in zip(thetas, links, strict=True):
            t = mpmath.mpf(th.numerator) / th.denominator
            ll = mpmath.mpf(ln.numerator) / ln.denominator
            pts.append((pts[-1][0] + ll * mpmath.cos(t), pts[-1][1] + ll * mpmath.sin(t)))
        (ax, ay), (bx, by), (cx, cy) = pts[i], pts[j], pts[k]
        v = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)
        want = 0 if abs(v) < mpmath.mpf(10) ** -450 else (1 if v > 0 else -1)
    assert got == want


def test_huge_angles_need_more_bits() -> None:
    """An angle of 1e60 radians: 128 bits cannot place it modulo 2 pi, the doubling can."""
    th = Fraction(10**60) + Fraction(1, 7)
    armx = ex.ExactArm([th], [Fraction(1)], (Fraction(0), Fraction(0)), ex.IntervalCache())

    def y(p: list[ex.XY]) -> ex.Scalar:
        return p[1][1]

    got = ex.sign(y, armx)  # type: ignore[arg-type]
    with mpmath.workdps(200):
        want = 1 if mpmath.sin(mpmath.mpf(10**60) + mpmath.mpf(1) / 7) > 0 else -1
    assert got == want
    with pytest.raises(ex.Undecided):
        ex.sign(y, armx, cap=128)
    assert exact(0.1) == Fraction(1, 10)
