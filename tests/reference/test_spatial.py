"""The producer's spatial world (reference/spatial.py, docs/spatial.md).

Known answers on hand-made URDFs (exact touching at q = 0 meets, a gap of 1e-12 does
not), the float pass against the exact path, the pair kernels against distances
found by a plain numerical minimisation, and the pruned B_T walk against a full scan.
"""

from __future__ import annotations

import itertools
import math
from fractions import Fraction

import numpy as np
import pytest
from flint import ctx
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from graspcert.reference import spatial_float as sf
from graspcert.reference import spatial_geometry as sg
from graspcert.reference.exact_trig import UndecidedSign
from graspcert.reference.lattice import Lattice
from graspcert.reference.sensor import World
from graspcert.reference.spatial import ObstacleBox, ObstacleSphere, SpatialArmWorld
from graspcert.reference.urdf import UrdfArm, builtin_arm, loads_urdf
from tests.support.urdf_text import joint as _j
from tests.support.urdf_text import link as _l
from tests.support.urdf_text import robot as _doc

# body link pairs of the built-ins' covers that meet at (nearly) every configuration
PANDA_ALWAYS = frozenset(frozenset(p) for p in (
    ("panda_hand", "panda_link7"), ("panda_leftfinger", "panda_rightfinger"),
    ("panda_link0", "panda_link2"), ("panda_link2", "panda_link4"),
    ("panda_link3", "panda_link5"), ("panda_link5", "panda_link7")))
UR5_ALWAYS = frozenset(frozenset(p) for p in (
    ("base_link", "upper_arm_link"), ("forearm_link", "wrist_2_link")))


def _coll(geometry: str, xyz: str = "0 0 0", rpy: str = "0 0 0") -> str:
    return (f'<collision><origin xyz="{xyz}" rpy="{rpy}"/>'
            f"<geometry>{geometry}</geometry></collision>")


def _one_joint(geometry: str, xyz: str = "0.5 0 0", limits: tuple[float, float] = (-1, 1),
               rpy: str = "0 0 0") -> UrdfArm:
    """A base b and one link l turning about z, carrying one collision element."""
    text = _doc(_l("b") + _l("l", _coll(geometry, xyz, rpy))
                + _j("j", "revolute", "b", "l", '<axis xyz="0 0 1"/>', limits))
    return loads_urdf(text, "b", "l")


def _world(arm: UrdfArm, points: int = 3, **kw: object) -> SpatialArmWorld:
    lo = tuple(j.limits[0] if j.limits else -1.0 for j in arm.joints)
    hi = tuple(j.limits[1] if j.limits else 1.0 for j in arm.joints)
    return SpatialArmWorld(Lattice(lo, hi, (points,) * arm.n), arm, **kw)  # type: ignore[arg-type]


Q0 = np.array([[1]])  # the middle of three points on [-1, 1]: q = 0 exactly
QS = np.array([[0], [1], [2]])


# --------------------------------------------------------------------------------------
# known answers


@pytest.mark.parametrize("lower_x, hit", [(0.6, True), (0.600000000001, False),
                                          (0.599999999999, True)])
def test_box_face_on_an_obstacle_face(lower_x: float, hit: bool) -> None:
    """The link's box spans x ∈ [0.4, 0.6] at q = 0: touching a face meets."""
    arm = _one_joint('<box size="0.2 0.2 0.2"/>')
    w = _world(arm, boxes=(ObstacleBox((lower_x, -0.1, -0.1), (0.8, 0.1, 0.1)),))
    assert w.forbidden(QS).tolist() == [False, hit, False]
    assert w.forbidden_exact(QS).tolist() == [False, hit, False]
    if hit and lower_x == 0.6:
        assert w.exact_decided == 1  # float could not tell touching from a gap
        assert w.explain((1,)) == "link 'l' meets obstacles[0] (box)"
    if not hit:
        assert w.explain((1,)) is None


@pytest.mark.parametrize("cx, hit", [(0.7, True), (0.700000000001, False)])
def test_sphere_touches_sphere(cx: float, hit: bool) -> None:
    arm = _one_joint('<sphere radius="0.1"/>')
    w = _world(arm, spheres=(ObstacleSphere((cx, 0.0, 0.0), 0.1),))
    assert w.forbidden(Q0).tolist() == [hit]


@pytest.mark.parametrize("lower_x, hit", [(0.55, True), (0.550000000001, False)])
def test_capsule_touches_box(lower_x: float, hit: bool) -> None:
    """A cylinder is judged as its capsule: radius 0.05 round x = 0.5."""
    arm = _one_joint('<cylinder radius="0.05" length="0.2"/>')
    w = _world(arm, boxes=(ObstacleBox((lower_x, -1.0, -1.0), (2.0, 1.0, 1.0)),))
    assert w.forbidden(Q0).tolist() == [hit]


def test_capsule_cap_counts() -> None:
    """The capsule's round cap reaches 0.05 beyond the cylinder's flat end (z = 0.1)."""
    arm = _one_joint('<cylinder radius="0.05" length="0.2"/>')
    inside = _world(arm, spheres=(ObstacleSphere((0.5, 0.0, 0.2), 0.05),))
    outside = _world(arm, spheres=(ObstacleSphere((0.5, 0.0, 0.2000000001), 0.05),))
    assert inside.forbidden(Q0).tolist() == [True]
    assert outside.forbidden(Q0).tolist() == [False]


def test_rotated_box_edge_against_a_box() -> None:
    """A cube of side 0.2 turned 45° about x: its edge reaches 0.1·√2 from its centre."""
    arm = _one_joint('<box size="0.2 0.2 0.2"/>', rpy="0.7853981633974483 0 0")
    reach = 0.1 * math.sqrt(2.0)
    near = _world(arm, boxes=(ObstacleBox((0.3, -0.05, reach - 1e-6), (0.7, 0.05, 1.0)),))
    far = _world(arm, boxes=(ObstacleBox((0.3, -0.05, reach + 1e-6), (0.7, 0.05, 1.0)),))
    assert near.forbidden(Q0).tolist() == [True]
    assert far.forbidden(Q0).tolist() == [False]


def test_touching_at_an_angle_cannot_be_decided() -> None:
    """A sphere 1 m out on the turning link always touches a ball round the axis: at
    q = 0 the poses are rational and it is forbidden; at q = 1 rad, cos² + sin² = 1
    is beyond any precision and the world says so, naming the configuration."""
    arm = _one_joint('<sphere radius="0.5"/>', xyz="1 0 0")
    w = _world(arm, spheres=(ObstacleSphere((0.0, 0.0, 0.0), 0.5),))
    assert w.forbidden(Q0).tolist() == [True]
    with pytest.raises(UndecidedSign, match=r"configuration \[2\]"):
        w.forbidden(np.array([[2]]))


def test_self_collision_pairs_and_rigid_pairs() -> None:
    """Adjacent links are never tested; two links fixed to the base whose boxes share a
    face meet at every configuration (decided once, in rationals)."""
    box = '<box size="0.1 0.1 0.1"/>'
    text = _doc(_l("b") + _l("f1", _coll(box, "0 0.05 0")) + _l("f2", _coll(box, "0 -0.05 0"))
                + _l("l", _coll('<sphere radius="0.05"/>'))
                + _j("jf1", "fixed", "b", "f1") + _j("jf2", "fixed", "b", "f2")
                + _j("j", "revolute", "b", "l", '<origin xyz="1 0 0"/><axis xyz="0 0 1"/>'))
    arm = loads_urdf(text, "b", "l")
    w = _world(arm)
    assert w.self_pairs == (("f1", "f2"), ("f1", "l"), ("f2", "l"))  # b is adjacent to all
    assert w.forbidden(QS).all()
    assert w.explain((0,)) == "links 'f1' and 'f2' meet (at every configuration)"
    w2 = _world(arm, allowed_pairs=frozenset({frozenset({"f1", "f2"})}))
    assert w2.self_pairs == (("f1", "l"), ("f2", "l"))
    assert not w2.forbidden(QS).any()
    with pytest.raises(ValueError, match="'nope'"):
        _world(arm, allowed_pairs=frozenset({frozenset({"f1", "nope"})}))


def test_self_collision_of_a_folding_chain() -> None:
    """Three links along x; folding the second joint by π brings link 3 back onto
    link 1 (non-adjacent); the first and second never meet (adjacent)."""
    cyl = '<cylinder radius="0.05" length="0.8"/>'
    along = "0 1.5707963267948966 0"  # the cylinder's z onto x
    text = _doc(_l("b") + _l("l1", _coll(cyl, "0.5 0 0", along))
                + _l("l2", _coll(cyl, "0.5 0 0", along)) + _l("l3", _coll(cyl, "0.5 0 0", along))
                + _j("j1", "revolute", "b", "l1", '<axis xyz="0 0 1"/>', (-3.2, 3.2))
                + _j("j2", "revolute", "l1", "l2", '<origin xyz="1 0 0"/><axis xyz="0 0 1"/>',
                     (-3.2, 3.2))
                + _j("j3", "revolute", "l2", "l3", '<origin xyz="1 0 0"/><axis xyz="0 0 1"/>',
                     (-3.2, 3.2)))
    arm = loads_urdf(text, "b", "l3")
    lat = Lattice((-3.2,) * 3, (3.2,) * 3, (33,) * 3)  # step 0.2: index 16 is 0
    w = SpatialArmWorld(lat, arm)
    assert w.self_pairs == (("l1", "l3"),)
    straight = np.array([[16, 16, 16]])
    assert w.forbidden(straight).tolist() == [False]
    folded = np.array([[16, 31, 31]])  # 3 rad at joints 2 and 3: l3 comes back over l1
    assert w.forbidden(folded).tolist() == [True]
    assert w.explain((16, 31, 31)) == "links 'l1' and 'l3' meet"
    assert SpatialArmWorld(lat, arm, self_collision=False).forbidden(folded).tolist() == [False]


def test_world_protocol_and_tool_points() -> None:
    arm = builtin_arm("panda")
    w = _world(arm, allowed_pairs=PANDA_ALWAYS)
    world: World = w  # the sensor's protocol (checked by mypy)
    lat = w.lattice
    k = tuple((p - 1) // 2 for p in lat.points)
    assert world.forbidden(np.array([k])).shape == (1,)
    tool = w.tool_points(np.array([k]))
    assert tool.shape == (1, 3)
    np.testing.assert_allclose(tool[0], arm.tip_poses(lat.values(np.array([k])))[0, :3, 3])


def test_builtin_arms_touching_pairs_are_reported_always() -> None:
    """Without allowed pairs the Panda's hand sits in its last link's cover: every
    configuration is forbidden; with them, some are free."""
    arm = builtin_arm("panda")
    assert _world(arm)._always is not None
    w = _world(arm, points=5, allowed_pairs=PANDA_ALWAYS, self_collision=True)
    assert w._always is None
    pts = np.array(list(itertools.product(range(5), repeat=arm.n))[::997])
    assert not w.forbidden(pts).all()


# --------------------------------------------------------------------------------------
# the float pass agrees with the exact path


OBSTACLES = dict(boxes=(ObstacleBox((0.3, -0.2, 0.0), (0.5, 0.2, 0.4)),
                        ObstacleBox((-0.6, -0.6, -0.05), (0.6, 0.6, 0.0))),
                 spheres=(ObstacleSphere((0.4, 0.3, 0.5), 0.08),))


@settings(max_examples=8, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.sampled_from(["ur5", "panda"]), st.integers(0, 2**32 - 1))
def test_float_pass_agrees_with_exact_path(name: str, seed: int) -> None:
    arm = builtin_arm(name)
    allowed = PANDA_ALWAYS if name == "panda" else UR5_ALWAYS
    w = _world(arm, points=9, allowed_pairs=allowed, **OBSTACLES)  # type: ignore[arg-type]
    pts = np.random.default_rng(seed).integers(0, 9, size=(25, arm.n))
    got = w.forbidden(pts)
    assert got.tolist() == w.forbidden_exact(pts).tolist()
    assert [w.explain(tuple(p)) is not None for p in pts[:6].tolist()] == got[:6].tolist()


# --------------------------------------------------------------------------------------
# the pair kernels against a plain numerical minimisation


def _rot(angles: tuple[float, float, float]) -> np.ndarray:
    a, b, c = angles
    rx = np.array([[1, 0, 0], [0, math.cos(a), -math.sin(a)], [0, math.sin(a), math.cos(a)]])
    ry = np.array([[math.cos(b), 0, math.sin(b)], [0, 1, 0], [-math.sin(b), 0, math.cos(b)]])
    rz = np.array([[math.cos(c), -math.sin(c), 0], [math.sin(c), math.cos(c), 0], [0, 0, 1]])
    return rz @ ry @ rx


def _golden(fn: object, lo: float = 0.0, hi: float = 1.0) -> float:
    """Least value of a convex function on [lo, hi]."""
    g = (math.sqrt(5) - 1) / 2
    f = fn  # type: ignore[assignment]
    a, b = lo, hi
    for _ in range(120):
        c, d = b - g * (b - a), a + g * (b - a)
        if f(c) <= f(d):  # type: ignore[operator]
            b = d
        else:
            a = c
    return float(min(f(a), f(b), f(lo), f(hi)))  # type: ignore[operator]


def _reference_d(kind_a: int, kind_b: int, ca: np.ndarray, ra: np.ndarray, ha: np.ndarray,
                 cb: np.ndarray, rb: np.ndarray, hb: np.ndarray) -> float:
    """Distance between the cores by nested convex minimisation (point-to-core
    distances are closed forms; a segment is minimised over)."""
    def to_b(p: np.ndarray) -> float:
        if kind_b == sf.POINT:
            return float(np.linalg.norm(p - cb))
        if kind_b == sf.SEGMENT:
            a, d = cb - rb[:, 2] * hb[2], 2 * rb[:, 2] * hb[2]
            t = min(max(float(np.dot(p - a, d) / np.dot(d, d)), 0.0), 1.0)
            return float(np.linalg.norm(p - a - t * d))
        s = rb.T @ (p - cb)
        return float(np.linalg.norm(np.maximum(np.abs(s) - hb, 0.0)))

    if kind_a == sf.POINT:
        return to_b(ca)
    a, d = ca - ra[:, 2] * ha[2], 2 * ra[:, 2] * ha[2]
    return _golden(lambda t: to_b(a + t * d))


_vec = st.tuples(*[st.floats(-1, 1)] * 3)
_size = st.tuples(*[st.floats(0.01, 0.6)] * 3)


@settings(max_examples=300, deadline=None)
@given(st.sampled_from([(0, 0), (0, 1), (0, 2), (1, 1), (1, 2)]), _vec, _vec, _size, _vec,
       _vec, _size, st.sampled_from([-1e-4, 1e-4]))
def test_kernels_against_minimisation(kinds: tuple[int, int], ca: tuple[float, ...],
                                      aa: tuple[float, ...], sa: tuple[float, ...],
                                      cb: tuple[float, ...], ab: tuple[float, ...],
                                      sb: tuple[float, ...], nudge: float) -> None:
    """With the radius sum set to the reference distance ± 1e-4, float (where sure) and
    exact (arb) must say apart / meet."""
    ka, kb = kinds
    ha = np.array(sa) * (0 if ka == sf.POINT else 1) * ([0, 0, 1] if ka == sf.SEGMENT else 1)
    hb = np.array(sb) * (0 if kb == sf.POINT else 1) * ([0, 0, 1] if kb == sf.SEGMENT else 1)
    ra, rb = _rot(aa), _rot(ab)
    d = _reference_d(ka, kb, np.array(ca), ra, ha, np.array(cb), rb, hb)
    rsum = d + nudge
    if rsum < 0:
        return
    meet, apart = sf.float_meet(ka, kb, np.array([ca]), ra[None], ha[None], np.array([cb]),
                                rb[None], hb[None], np.array([rsum]), 1e-9, 1e-9)
    want = nudge > 0
    assert not (meet[0] and apart[0])
    if meet[0] or apart[0]:
        assert bool(meet[0]) == want
    f = sg.Field(False)
    with ctx.workprec(128):
        a = _exact_core(f, ka, ca, ra, ha)
        b = _exact_core(f, kb, cb, rb, hb)
        r = f.num(Fraction(rsum))
        got = sg.exact_meet(f, a, b, r * r)
    assert got is want


def _exact_core(f: sg.Field, kind: int, c: tuple[float, ...], rot: np.ndarray,
                h: np.ndarray) -> sg.Core:
    def n(x: float) -> object:
        return f.num(Fraction(float(x)))
    axes = tuple(tuple(n(rot[i, j]) for j in range(3)) for i in range(3))
    return sg.Core(kind, (n(c[0]), n(c[1]), n(c[2])), axes,  # type: ignore[arg-type]
                   (n(h[0]), n(h[1]), n(h[2])))


@settings(max_examples=200, deadline=None)
@given(_vec, _vec, _size, _vec, _vec, _size)
def test_box_box_against_a_linear_program(ca: tuple[float, ...], aa: tuple[float, ...],
                                          sa: tuple[float, ...], cb: tuple[float, ...],
                                          ab: tuple[float, ...], sb: tuple[float, ...]) -> None:
    """Two boxes meet iff some point is in both: the largest common slack of the 12
    face inequalities, by linear programming, against SAT and witnesses."""
    from scipy.optimize import linprog

    ra, rb = _rot(aa), _rot(ab)
    ha, hb = np.array(sa), np.array(sb)
    rows, rhs = [], []
    for c, r, h in ((np.array(ca), ra, ha), (np.array(cb), rb, hb)):
        for i in range(3):
            for sgn in (1, -1):  # sgn·e_i·(z − c) + s ≤ h_i
                rows.append([*(sgn * r[:, i]), 1.0])
                rhs.append(h[i] + sgn * float(r[:, i] @ c))
    res = linprog([0, 0, 0, -1], A_ub=rows, b_ub=rhs, bounds=[(None, None)] * 3 + [(None, 1)])
    slack = -res.fun
    if abs(slack) < 1e-6:
        return  # too close to touching for the reference to tell
    meet, apart = sf.float_box_box(np.array([ca]), ra[None], ha[None], np.array([cb]),
                                   rb[None], hb[None], 1e-9)
    assert not (meet[0] and apart[0])
    if meet[0] or apart[0]:
        assert bool(meet[0]) == (slack > 0)
    f = sg.Field(False)
    with ctx.workprec(128):
        got = sg.exact_meet(f, _exact_core(f, sf.BOX, ca, ra, ha),
                            _exact_core(f, sf.BOX, cb, rb, hb), f.zero)
    assert got is (slack > 0)


def test_parallel_segments_are_decided() -> None:
    """Exactly parallel capsules (den = 0) are settled by the ends alone, touching
    included, in rationals and in balls."""
    for rational in (True, False):
        f = sg.Field(rational)
        with ctx.workprec(128):
            one, z, half = f.one, f.zero, f.num(Fraction(1, 2))
            ident = ((one, z, z), (z, one, z), (z, z, one))
            a = sg.Core(sf.SEGMENT, (z, z, z), ident, (z, z, one))
            b = sg.Core(sf.SEGMENT, (half, z, one), ident, (z, z, one))
            assert sg.exact_meet(f, a, b, f.num(Fraction(1, 4))) is True
            assert sg.exact_meet(f, a, b, f.num(Fraction(1, 5))) is False


# --------------------------------------------------------------------------------------
# B_T: the pruned walk equals a full scan


def _scan(w: SpatialArmWorld, obj: tuple[float, float, float], tol: float) -> list[tuple[int, ...]]:
    pts = np.array(list(itertools.product(*[range(p) for p in w.lattice.points])))
    return [tuple(int(v) for v in r) for r in pts[w.grasps(pts, obj, tol)]]


def _chain3() -> UrdfArm:
    """Revolute, prismatic, revolute, with fixed joints and a tool offset on the way."""
    text = _doc(_l("b") + _l("l1") + _l("m") + _l("l2") + _l("l3") + _l("t")
                + _j("j1", "revolute", "b", "l1", '<origin xyz="0 0 0.3"/><axis xyz="0 0 1"/>',
                     (-3.0, 3.0))
                + _j("jm", "fixed", "l1", "m", '<origin xyz="0.1 0 0" rpy="0 0.3 0"/>')
                + _j("j2", "prismatic", "m", "l2", '<axis xyz="1 0 0"/>', (0.0, 0.4))
                + _j("j3", "revolute", "l2", "l3", '<origin xyz="0.2 0 0" rpy="1.2 0 0"/>'
                     '<axis xyz="0 1 1"/>', (-2.0, 2.0))
                + _j("jt", "fixed", "l3", "t", '<origin xyz="0 0.15 0.05"/>'))
    return loads_urdf(text, "b", "t")


@settings(max_examples=15, deadline=None)
@given(st.tuples(st.floats(-0.8, 0.8), st.floats(-0.8, 0.8), st.floats(-0.2, 0.8)),
       st.floats(0.01, 0.4))
def test_walk_equals_full_scan_on_a_small_chain(obj: tuple[float, float, float],
                                                tol: float) -> None:
    arm = _chain3()
    lat = Lattice((-3.0, 0.0, -2.0), (3.0, 0.4, 2.0), (9, 5, 7))
    w = SpatialArmWorld(lat, arm, tool=(0.02, 0.0, 0.01))
    assert w.grasp_targets(obj, tol) == _scan(w, obj, tol)


@settings(max_examples=4, deadline=None)
@given(st.tuples(st.floats(-0.8, 0.8), st.floats(-0.8, 0.8), st.floats(-0.5, 0.8)),
       st.floats(0.02, 0.2))
def test_walk_equals_full_scan_on_the_ur5(obj: tuple[float, float, float], tol: float) -> None:
    arm = builtin_arm("ur5")
    lat = Lattice((-6.283185307179586,) * 6, (6.283185307179586,) * 6, (6,) * 6)
    w = SpatialArmWorld(lat, arm, self_collision=False)
    assert w.grasp_targets(obj, tol) == _scan(w, obj, tol)


def test_walk_finds_a_known_grasp_exactly_on_the_tolerance() -> None:
    """The object 0.1 beyond the tool point at q = 0 with tolerance 0.1: touching the
    tolerance ball counts (rational poses at q = 0, decided exactly)."""
    text = _doc(_l("b") + _l("l") + _j("j", "revolute", "b", "l", '<axis xyz="0 0 1"/>'))
    w = _world(loads_urdf(text, "b", "l"), tool=(0.5, 0.0, 0.0))
    assert w.grasp_targets((0.6, 0.0, 0.0), 0.1) == [(1,)]
    assert w.grasp_targets((0.600000000001, 0.0, 0.0), 0.1) == []
    assert w.exact_grasps >= 1
