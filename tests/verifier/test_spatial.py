"""The verifier's ground truth for the urdf world (verifier/world/urdf.py and its
spatial_numbers.py, spatial_pairs.py), on its own.

Known answers on hand-made arms (exact touching at q = 0, near touching 1e-12 apart,
every pair kind, capsule-versus-box corners, adjacency and allowed pairs), the float
kernels against the exact ones on random rational cores, and the grasp walk against a
full scan.
"""

from __future__ import annotations

import itertools
import math
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from graspcert.verifier.lattice import Lattice
from graspcert.verifier.world import common as gw
from graspcert.verifier.world import urdf as sp
from graspcert.verifier.world import urdf_numbers as sn
from graspcert.verifier.world import urdf_pairs as spp
from graspcert.verifier.world.planar_exact import mpi_of
from graspcert.verifier.world.urdf_grasps import grasp_walk
from graspcert.verifier.world.urdf_reader import SpatialArm, parse_urdf
from tests.support.urdf_text import joint, link, robot

ROOT = Path(__file__).resolve().parents[2]
PANDA = ROOT / "reference" / "robots" / "panda.urdf"
UR5 = ROOT / "reference" / "robots" / "ur5.urdf"
Q = Fraction


def col(shape: str, xyz: str = "0 0 0", rpy: str = "0 0 0") -> str:
    return f'<collision><origin xyz="{xyz}" rpy="{rpy}"/><geometry>{shape}</geometry></collision>'


def one_joint_arm(shape: str, xyz: str = "0.5 0 0", rpy: str = "0 0 0",
                  axis: str = "0 0 1", kind: str = "revolute") -> SpatialArm:
    """base --(joint j about ``axis``, at the origin)--> l1 carrying one primitive."""
    text = robot(link("base") + link("l1", col(shape, xyz, rpy))
                 + joint("j", kind, "base", "l1", f'<axis xyz="{axis}"/>', limits=(-1.0, 1.0)))
    return parse_urdf(text, "base", "l1")


def lattice(n: int, points: int = 3, lo: float = -1.0, hi: float = 1.0) -> Lattice:
    return Lattice((lo,) * n, (hi,) * n, (points,) * n, "axis")


def world(arm: SpatialArm, lat: Lattice, boxes=(), spheres=(), self_collision: bool = False,
          allowed=(), tool=(0.0, 0.0, 0.0)) -> sp.SpatialWorld:
    return sp.SpatialWorld(arm, lat, tool=tool, boxes=list(boxes), spheres=list(spheres),
                           self_collision=self_collision,
                           allowed_pairs=[frozenset(p) for p in allowed])


ZERO_ROW = np.array([[1]], dtype=np.int64)  # index 1 of [-1, 0, 1]: q = 0


def verdict(w: sp.SpatialWorld, rows: np.ndarray = ZERO_ROW) -> int:
    return int(w.classify(rows)[0])


def test_constants_are_the_worlds() -> None:
    assert (sp.FREE, sp.FORBIDDEN, sp.UNSURE) == (gw.FREE, gw.FORBIDDEN, gw.UNSURE)
    assert sp.PRECISION_CAP == gw.CAP_BITS


# ------------------------------------------------------------ touching at q = 0


BOX = '<box size="0.2 0.2 0.2"/>'  # at x = 0.5: x in [0.4, 0.6], y, z in [-0.1, 0.1]


def test_box_face_exactly_on_an_obstacle_face_is_forbidden() -> None:
    arm = one_joint_arm(BOX)
    w = world(arm, lattice(1), boxes=[((0.6, -1.0, -1.0), (1.0, 1.0, 1.0))])
    assert verdict(w) == sp.FORBIDDEN
    assert w.exact_decided == 1 and w.undecided_count == 0


def test_box_face_1e_12_from_an_obstacle_face_is_free() -> None:
    arm = one_joint_arm(BOX)
    w = world(arm, lattice(1), boxes=[((0.600000000001, -1.0, -1.0), (1.0, 1.0, 1.0))])
    assert verdict(w) == sp.FREE
    assert w.exact_decided == 1


def test_box_edge_on_edge_and_corner_on_corner_touch() -> None:
    arm = one_joint_arm(BOX)
    edge = world(arm, lattice(1), boxes=[((0.6, 0.1, -1.0), (1.0, 1.0, 1.0))])
    corner = world(arm, lattice(1), boxes=[((0.6, 0.1, 0.1), (1.0, 1.0, 1.0))])
    apart = world(arm, lattice(1), boxes=[((0.6, 0.1, 0.100000000001), (1.0, 1.0, 1.0))])
    assert verdict(edge) == sp.FORBIDDEN
    assert verdict(corner) == sp.FORBIDDEN
    assert verdict(apart) == sp.FREE


def test_turned_box_against_a_box_by_separating_axes() -> None:
    # the arm box turned by q about z: at q = 0.5 its corner reaches
    # 0.5 cos(0.5) ... ; judged against the float geometry far from the boundary
    arm = one_joint_arm(BOX, xyz="0 0 0")
    lat = Lattice((0.0,), (0.8,), (5,), "axis")  # q = 0, 0.2, ..., 0.8
    reach = 0.1 * math.sqrt(2)  # the corner at 45 degrees
    w = world(arm, lat, boxes=[((0.12, -1.0, -1.0), (1.0, 1.0, 1.0))])
    got = w.classify(np.arange(5)[:, None])
    q = np.arange(5) * 0.2
    corner = reach * np.cos(np.pi / 4 - q)  # the largest x of the turned square
    assert got.tolist() == [int(c >= 0.12) for c in corner]


def test_sphere_and_capsule_touching_and_near() -> None:
    sph = one_joint_arm('<sphere radius="0.1"/>')
    assert verdict(world(sph, lattice(1), spheres=[((0.8, 0.0, 0.0), 0.2)])) == sp.FORBIDDEN
    assert verdict(world(sph, lattice(1), spheres=[((0.800000000001, 0.0, 0.0), 0.2)])) \
        == sp.FREE
    assert verdict(world(sph, lattice(1), boxes=[((0.6, -1, -1), (1, 1, 1))])) == sp.FORBIDDEN
    assert verdict(world(sph, lattice(1), boxes=[((0.600000000001, -1, -1), (1, 1, 1))])) \
        == sp.FREE
    # a capsule along z (radius 0.1, core z in [-0.2, 0.2]) at x = 0.5
    cap = one_joint_arm('<cylinder radius="0.1" length="0.4"/>')
    top = [((0.5, 0.0, 0.35), 0.05)]  # 0.15 above the core's end: touches
    assert verdict(world(cap, lattice(1), spheres=top)) == sp.FORBIDDEN
    assert verdict(world(cap, lattice(1), spheres=[((0.5, 0.0, 0.350000000001), 0.05)])) \
        == sp.FREE
    side = [((0.8, 0.0, 0.1), 0.2)]  # beside the core: 0.3 from it
    assert verdict(world(cap, lattice(1), spheres=side)) == sp.FORBIDDEN
    assert verdict(world(cap, lattice(1), spheres=[((0.8000000000001, 0.0, 0.1), 0.2)])) \
        == sp.FREE


def test_capsule_against_box_corner_cases() -> None:
    cap = one_joint_arm('<cylinder radius="0.1" length="0.4"/>')  # core x=0.5, z in +-0.2
    lat = lattice(1)
    # a face parallel to the core, exactly r away
    assert verdict(world(cap, lat, boxes=[((0.6, -1, -1), (1, 1, 1))])) == sp.FORBIDDEN
    assert verdict(world(cap, lat, boxes=[((0.6000000000001, -1, -1), (1, 1, 1))])) == sp.FREE
    # a box edge parallel to the core (the box's corner column at (0.6, 0.1))
    d = 0.1 / math.sqrt(2)  # 45 degrees: the edge is |(0.1, 0.1)| = 0.1414 away: apart
    assert verdict(world(cap, lat, boxes=[((0.6, 0.1, -1), (1, 1, 1))])) == sp.FREE
    assert verdict(world(cap, lat, boxes=[((0.5 + d * 0.999, 0.0 + d * 0.999, -1),
                                           (1, 1, 1))])) == sp.FORBIDDEN
    # the box's corner diagonally above the core's end: (0.06, 0.0, 0.08) from it
    assert verdict(world(cap, lat, boxes=[((0.56, -1, 0.28), (1, 1, 1))])) == sp.FORBIDDEN
    assert verdict(world(cap, lat, boxes=[((0.56, -1, 0.2800000000001), (1, 1, 1))])) \
        == sp.FREE
    # the core passes through a thin slab with both ends outside it
    assert verdict(world(cap, lat, boxes=[((0.0, -1, -0.01), (1, 1, 0.01))])) == sp.FORBIDDEN
    # the core wholly inside a box
    assert verdict(world(cap, lat, boxes=[((0.0, -1, -1), (1, 1, 1))])) == sp.FORBIDDEN


# ------------------------------------------------------------ the exact kernels


def q3(v: tuple[float, float, float]) -> list[Fraction]:
    return [Q(repr(x)) for x in v]


def seg_core(a: list[Fraction], d: list[Fraction], r: Fraction) -> spp.Core:
    return spp.SEGMENT, (a, d), r


def test_segment_segment_known_answers() -> None:
    r = Q(1, 2)
    x = seg_core([Q(-1), Q(0), Q(0)], [Q(2), Q(0), Q(0)], Q(0))
    crossing_above = seg_core([Q(0), Q(-1), Q(1)], [Q(0), Q(2), Q(0)], r)
    assert spp.exact_test(x, crossing_above) == 0  # 1 apart, radii 1/2
    touching = seg_core([Q(0), Q(-1), Q(1)], [Q(0), Q(2), Q(0)], Q(1))
    assert spp.exact_test(x, touching) == 1
    parallel = seg_core([Q(3), Q(1), Q(0)], [Q(1), Q(0), Q(0)], Q(1))  # from x=3: end gap
    assert spp.exact_test(x, parallel) == 0  # |(3,1,0)-(1,0,0)| = sqrt 5 > 1
    parallel_close = seg_core([Q(-3), Q(1), Q(0)], [Q(6), Q(0), Q(0)], Q(1))
    assert spp.exact_test(x, parallel_close) == 1  # overlapping, 1 apart, radius 1


def test_interval_kernels_enclose_the_rational_answer() -> None:
    # the same cores as 128-bit intervals: the interval bounds hold the exact distance
    a1, d1 = [Q(1, 3), Q(0), Q(0)], [Q(1), Q(2, 7), Q(0)]
    a2, d2 = [Q(0), Q(1), Q(1, 5)], [Q(0), Q(1), Q(3)]
    exact_lo, exact_hi = spp.e_ss(a1, d1, a2, d2)
    assert exact_lo == exact_hi

    def iv(v: list[Fraction]) -> list[sn.Num]:
        return [sn.IV(mpi_of(x, 128), 128) * Q(1) for x in v]

    lo, hi = spp.e_ss(iv(a1), iv(d1), iv(a2), iv(d2))
    assert sn.sgn(lo - exact_lo) in (-1, 0, None)
    assert sn.sgn(hi - exact_hi) in (1, 0, None)
    assert sn.sgn(lo - (exact_lo - Q(1, 10**30))) == 1
    assert sn.sgn(hi - (exact_hi + Q(1, 10**30))) == -1


coord = st.integers(-40, 40).map(lambda k: Q(k, 16))
vec = st.tuples(coord, coord, coord)
half = st.integers(1, 20).map(lambda k: Q(k, 16))


def rotation(k: int) -> list[list[Fraction]]:
    """One of a few rational rotations (Pythagorean: 3-4-5 about z, then about x)."""
    c, s = [(Q(1), Q(0)), (Q(3, 5), Q(4, 5)), (Q(-5, 13), Q(12, 13)), (Q(0), Q(1))][k % 4]
    rz = [[c, -s, Q(0)], [s, c, Q(0)], [Q(0), Q(0), Q(1)]]
    c2, s2 = [(Q(1), Q(0)), (Q(8, 17), Q(15, 17))][k // 4 % 2]
    rx = [[Q(1), Q(0), Q(0)], [Q(0), c2, -s2], [Q(0), s2, c2]]
    return sn.mat_mul(rz, rx)


def as_float(v):  # nested lists of Fractions -> arrays
    return np.array(v, dtype=np.float64)[None]


@settings(max_examples=150, deadline=None)
@given(kinds=st.tuples(st.sampled_from([0, 1, 2]), st.sampled_from([0, 1, 2])),
       c1=vec, c2=vec, v1=vec, v2=vec, h1=st.tuples(half, half, half),
       h2=st.tuples(half, half, half), k1=st.integers(0, 7), k2=st.integers(0, 7))
def test_float_bounds_hold_the_exact_distance(kinds, c1, c2, v1, v2, h1, h2, k1, k2) -> None:
    """On rational cores: the exact kernels' bounds coincide (the solvers are exact),
    and the float kernels' bounds hold the exact squared distance."""
    def make(kind, c, v, h, k):
        if kind == spp.POINT:
            return (list(c),)
        if kind == spp.SEGMENT:
            return list(c), list(v)
        return list(c), rotation(k), list(h)

    ka, kb = sorted(kinds)
    a = make(ka, c1, v1, h1, k1)
    b = make(kb, c2, v2, h2, k2)
    if (ka == spp.SEGMENT and not any(a[1])) or (kb == spp.SEGMENT and not any(b[1])):
        return
    fa = [as_float(x) for x in a]
    fb = [as_float(x) for x in b]
    if (ka, kb) == (spp.BOX, spp.BOX):
        truth = spp.e_bb(*a, *b)
        assert truth in (0, 1)
        got = int(spp.f_bb(*fa, *fb, 1e-9)[0])
        assert got in (-1, truth)
        return
    if (ka, kb) == (spp.POINT, spp.POINT):
        v = sn.sub(a[0], b[0])
        lo = hi = sn.dot(v, v)
        flo = fhi = float(lo)
    else:
        exact_k, float_k = {
            (0, 1): (spp.e_ps, spp.f_ps), (0, 2): (spp.e_pb, spp.f_pb),
            (1, 1): (spp.e_ss, spp.f_ss), (1, 2): (spp.e_sb, spp.f_sb)}[(ka, kb)]
        lo, hi = exact_k(*a, *b)
        flo_a, fhi_a = float_k(*fa, *fb)
        flo, fhi = float(flo_a[0]), float(fhi_a[0])
    assert lo == hi  # exact minimiser on rational data
    slack = 1e-9
    assert flo <= float(lo) + slack
    assert fhi >= float(lo) - slack


def test_a_zero_cross_axis_never_separates() -> None:
    # two axis-aligned boxes with all edges parallel, overlapping: every cross axis is 0
    eye = sn.eye()
    a = ([Q(0), Q(0), Q(0)], eye, [Q(1), Q(1), Q(1)])
    b = ([Q(2), Q(0), Q(0)], eye, [Q(1), Q(1), Q(1)])  # touching faces at x = 1
    c = ([Q(2) + Q(1, 10**12), Q(0), Q(0)], eye, [Q(1), Q(1), Q(1)])
    assert spp.e_bb(*a, *b) == 1
    assert spp.e_bb(*a, *c) == 0


# ------------------------------------------------------------ the interval path


def test_irrational_pose_near_touch_is_decided_by_intervals() -> None:
    # a sphere r 0.1 on l1 at (0.5, 0, 0), turned by q about z; an obstacle sphere at
    # (1, 0, 0) whose radius makes the gap 1e-12 at q = 0.3 (irrational pose)
    arm = one_joint_arm('<sphere radius="0.1"/>')
    lat = Lattice((0.3,), (0.5,), (2,), "axis")
    dist = math.dist((0.5 * math.cos(0.3), 0.5 * math.sin(0.3), 0.0), (1.0, 0.0, 0.0))
    gap = float(np.float64(dist - 0.1))
    for shift, want in ((-1e-12, sp.FREE), (1e-12, sp.FORBIDDEN)):
        w = world(arm, lat, spheres=[((1.0, 0.0, 0.0), gap + shift)])
        assert verdict(w, np.array([[0]])) == want
        assert w.exact_decided == 1


def test_exact_touch_at_an_irrational_pose_is_unsure() -> None:
    # the sphere's centre circles the z axis at radius 0.5: a sphere of radius 0.4 at
    # the origin touches it at every angle; at q = 0.3 no rational pose shows it
    arm = one_joint_arm('<sphere radius="0.1"/>')
    lat = Lattice((0.3,), (0.5,), (2,), "axis")
    w = world(arm, lat, spheres=[((0.0, 0.0, 0.0), 0.4)])
    assert verdict(w, np.array([[0]])) == sp.UNSURE
    assert w.undecided_count == 1 and w.undecided == [(0,)]
    assert "undecided 1" in w.describe()
    # at q = 0 it is rational and decided
    w0 = world(arm, lattice(1), spheres=[((0.0, 0.0, 0.0), 0.4)])
    assert verdict(w0) == sp.FORBIDDEN and w0.undecided_count == 0


def test_a_sliding_joint_with_an_irrational_axis_length() -> None:
    # slide along (1, 1, 0)/sqrt 2 by q: the sphere at distance q from the origin
    arm = one_joint_arm('<sphere radius="0.1"/>', xyz="0 0 0", axis="1 1 0",
                        kind="prismatic")
    lat = Lattice((0.0,), (1.0,), (3,), "axis")  # q = 0, 0.5, 1
    c = 0.7 / math.sqrt(2)  # an obstacle sphere on the axis, 0.7 out
    w = world(arm, lat, spheres=[((c, c, 0.0), 0.15)])
    got = w.classify(np.array([[0], [1], [2]]))
    assert got.tolist() == [sp.FREE, sp.FORBIDDEN, sp.FREE]  # 0.7, 0.2, 0.3 vs 0.25
    # an axis of rational length (0 3 4)/5: exact touching at q = 0.5 is rational
    arm5 = one_joint_arm('<sphere radius="0.1"/>', xyz="0 0 0", axis="0 3 4",
                         kind="prismatic")
    w5 = world(arm5, lat, spheres=[((0.0, 0.6, 0.8), 0.4)])  # 0.5 from (0, 0.3, 0.4)
    assert w5.classify(np.array([[1]])).tolist() == [sp.FORBIDDEN]
    assert w5.exact_decided == 1 and w5.undecided_count == 0
    w6 = world(arm5, lat, spheres=[((0.0, 0.6, 0.8), 0.399999999999)])
    assert w6.classify(np.array([[1]])).tolist() == [sp.FREE]


# ------------------------------------------------------------ self-collision


def three_links() -> SpatialArm:
    """l0 -(j1)- l1 -(j2)- l2, each with a sphere at its origin, 0.1 apart along x;
    l3 hangs off l2 by a fixed joint, 0.1 further."""
    s = col('<sphere radius="0.08"/>')
    z = '<axis xyz="0 0 1"/>'
    text = robot(link("l0", s) + link("l1", s) + link("l2", s) + link("l3", s)
                 + joint("j1", "revolute", "l0", "l1", '<origin xyz="0.1 0 0"/>' + z)
                 + joint("j2", "revolute", "l1", "l2", '<origin xyz="0.1 0 0"/>' + z)
                 + joint("f", "fixed", "l2", "l3", '<origin xyz="0.1 0 0"/>'))
    return parse_urdf(text, "l0", "l3")


def test_adjacent_links_are_not_tested_and_allowed_pairs_are_skipped() -> None:
    arm = three_links()
    assert arm.adjacent == {frozenset(p) for p in (("l0", "l1"), ("l1", "l2"), ("l2", "l3"))}
    lat = lattice(2)
    row = np.array([[1, 1]])
    # l0-l2 are 0.2 apart with radii 0.08 + 0.08: free; l1-l3 likewise
    assert int(world(arm, lat, self_collision=True).classify(row)[0]) == sp.FREE
    # bend j2 by +-1 rad: l3 swings back towards l1 (0.1 + 0.1 e^{i}: |.| = 0.175) free
    bent = np.array([[1, 0]])
    assert int(world(arm, lat, self_collision=True).classify(bent)[0]) == sp.FREE
    # grow the spheres: adjacent pairs overlap but are not tested; l0-l2 meet
    big = col('<sphere radius="0.11"/>')
    text = robot(link("l0", big) + link("l1", big) + link("l2", big) + link("l3")
                 + joint("j1", "revolute", "l0", "l1", '<origin xyz="0.1 0 0"/>')
                 + joint("j2", "revolute", "l1", "l2", '<origin xyz="0.1 0 0"/>')
                 + joint("f", "fixed", "l2", "l3", '<origin xyz="0.1 0 0"/>'))
    arm2 = parse_urdf(text, "l0", "l3")
    w = world(arm2, lat, self_collision=True)
    assert w.self_pairs == 1
    assert int(w.classify(row)[0]) == sp.FORBIDDEN
    assert int(world(arm2, lat, self_collision=True, allowed=[("l2", "l0")]).classify(row)[0]) \
        == sp.FREE
    assert int(world(arm2, lat, self_collision=False).classify(row)[0]) == sp.FREE


def test_touching_links_decided_in_their_common_frame() -> None:
    # two children of one link, turned by an irrational angle, touching exactly in
    # their parent's frame: rational there, so decided (as the Panda's fingers)
    box_l = col('<box size="0.02 0.02 0.02"/>', xyz="0 0.01 0")
    box_r = col('<box size="0.02 0.02 0.02"/>', xyz="0 -0.01 0")
    text = robot(link("b") + link("h") + link("fl", box_l) + link("fr", box_r)
                 + joint("j", "revolute", "b", "h", '<axis xyz="0 0 1"/>')
                 + joint("a", "fixed", "h", "fl") + joint("c", "fixed", "h", "fr"))
    arm = parse_urdf(text, "b", "fl")
    lat = Lattice((0.3,), (0.5,), (2,), "axis")
    w = world(arm, lat, self_collision=True)
    assert verdict(w, np.array([[0]])) == sp.FORBIDDEN
    assert w.undecided_count == 0


def test_builtin_covers_meet_by_construction() -> None:
    """The pairs of the built-in covers that meet at q = 0 whatever the rest (reported
    to the scenario authors: they need allowed_pairs)."""
    arm = parse_urdf(PANDA.read_text(), "panda_link0", "panda_hand_tcp")
    lat = Lattice(tuple(j.limits[0] for j in arm.joints), tuple(j.limits[1] for j in arm.joints),
                  (3,) * 7, "axis")
    w = world(arm, lat, self_collision=True)
    row = np.array([[1, 1, 1, 1, 1, 0, 1]])  # q4 -1.57..., q6 -0.0175: inside the limits
    status = w._status(gw.joint_values(lat, row), full=True)[0]
    meets = {frozenset((arm.bodies[w.pi[q]].link, arm.bodies[w.pj[q]].link))
             for q in np.flatnonzero(status == 1)}
    assert frozenset(("panda_link7", "panda_hand")) in meets
    assert frozenset(("panda_link0", "panda_link2")) in meets


# ------------------------------------------------------------ grasps


def chain_arm() -> SpatialArm:
    """A 3-joint arm with a turned origin, a fixed link and a prismatic joint."""
    s = col('<sphere radius="0.02"/>')
    text = robot(
        link("b") + link("a", s) + link("c", s) + link("d", s) + link("e") + link("t")
        + joint("j1", "revolute", "b", "a", '<origin xyz="0 0 0.3"/><axis xyz="0 0 1"/>')
        + joint("j2", "revolute", "a", "c", '<origin xyz="0 0 0" rpy="1.5707963 0 0"/>'
                '<axis xyz="0 0 1"/>')
        + joint("f", "fixed", "c", "d", '<origin xyz="0.3 0 0" rpy="0 0.4 0"/>')
        + joint("j3", "prismatic", "d", "e", '<axis xyz="1 0 2"/>', limits=(0.0, 0.2))
        + joint("g", "fixed", "e", "t", '<origin xyz="0.05 0.01 0"/>'))
    return parse_urdf(text, "b", "t")


def scan(w: sp.SpatialWorld, lat: Lattice, obj, tol) -> tuple[np.ndarray, np.ndarray]:
    rows = np.array(list(itertools.product(*(range(p) for p in lat.points))), dtype=np.int64)
    v = w.grasp_verdicts(rows, obj, tol)
    codes = np.arange(len(rows), dtype=np.int64)
    return codes[v == 1], codes[v >= 1]


def test_grasp_walk_equals_a_full_scan() -> None:
    arm = chain_arm()
    lat = Lattice((-1.0, -1.0, 0.0), (1.0, 1.0, 0.2), (21, 23, 5), "axis")
    w = world(arm, lat, tool=(0.0, 0.02, 0.01))
    for obj, tol in (((0.3, 0.1, 0.5), 0.05), ((0.0, 0.0, 0.0), 0.3), ((0.2, -0.2, 0.4), 0.1)):
        sure, maybe = grasp_walk(w, lat, obj, tol)
        want_sure, want_maybe = scan(w, lat, obj, tol)
        assert sure.tolist() == want_sure.tolist()
        assert maybe.tolist() == want_maybe.tolist()
    assert len(sure) > 0


def test_grasp_walk_on_the_panda_equals_a_full_scan() -> None:
    arm = parse_urdf(PANDA.read_text(), "panda_link0", "panda_hand_tcp")
    lat = Lattice(tuple(j.limits[0] for j in arm.joints), tuple(j.limits[1] for j in arm.joints),
                  (4, 4, 4, 4, 4, 4, 3), "axis")
    w = world(arm, lat, tool=(0.0, 0.0, 0.01))
    obj, tol = (0.3, 0.1, 0.5), 0.15
    sure, maybe = grasp_walk(w, lat, obj, tol)
    want_sure, want_maybe = scan(w, lat, obj, tol)
    assert sure.tolist() == want_sure.tolist() and len(sure) > 0
    assert maybe.tolist() == want_maybe.tolist()


def test_grasp_exactly_at_the_tolerance() -> None:
    arm = one_joint_arm('<sphere radius="0.1"/>')  # l1 at the origin: tool at (0.1, 0, 0)
    w = world(arm, lattice(1), tool=(0.1, 0.0, 0.0))
    rows = ZERO_ROW
    assert w.grasp_verdicts(rows, (0.4, 0.0, 0.0), 0.3).tolist() == [1]
    assert w.grasp_verdicts(rows, (0.400000000001, 0.0, 0.0), 0.3).tolist() == [0]
    assert w.exact_decided == 2
    np.testing.assert_allclose(w.tip_gaps(rows, (0.4, 0.0, 0.0)), [0.3])
    sure, maybe = grasp_walk(w, lattice(1), (0.4, 0.0, 0.0), 0.3)
    assert sure.tolist() == [1] and maybe.tolist() == [1]


# ------------------------------------------------------------ the parser's exact data


def test_exact_decimals_and_path() -> None:
    arm = chain_arm()
    names = [arm.links[i] for i in arm.path]
    assert names == ["b", "a", "c", "d", "e", "t"]
    j2 = arm.exact_links[arm.links.index("c")]
    assert j2.rpy == (Q("1.5707963"), Q(0), Q(0))
    assert arm.exact_links[arm.links.index("e")].axis == (Q(1), Q(0), Q(2))
    assert arm.exact_bodies[0].size == (Q("0.02"),)


def test_panda_classify_agrees_with_a_slow_rereading() -> None:
    """The vectorised pass against the exact path on every pair, on a few Panda
    configurations among obstacles: the same verdicts."""
    arm = parse_urdf(PANDA.read_text(), "panda_link0", "panda_hand_tcp")
    lat = Lattice(tuple(j.limits[0] for j in arm.joints), tuple(j.limits[1] for j in arm.joints),
                  (16,) * 7, "axis")
    allowed = [("panda_link0", "panda_link2"), ("panda_link2", "panda_link4"),
               ("panda_link3", "panda_link5"), ("panda_link5", "panda_link7"),
               ("panda_hand", "panda_link7"), ("panda_leftfinger", "panda_rightfinger")]
    w = world(arm, lat, boxes=[((0.3, -0.2, 0.0), (0.5, 0.2, 0.4))],
              spheres=[((0.4, 0.3, 0.5), 0.08)], self_collision=True, allowed=allowed)
    rows = np.random.default_rng(5).integers(0, 16, (12, 7))
    fast = w.classify(rows)
    every = list(range(len(w.pi)))
    slow = [w._exact_verdict(r.tolist(), every) for r in rows]
    assert fast.tolist() == slow
    assert sp.FREE in slow and sp.FORBIDDEN in slow


@pytest.mark.parametrize("path,base,tip", [(UR5, "base_link", "tool0")])
def test_ur5_classifies(path: Path, base: str, tip: str) -> None:
    arm = parse_urdf(path.read_text(), base, tip)
    lat = Lattice((-3.0,) * 6, (3.0,) * 6, (5,) * 6, "axis")
    w = world(arm, lat, boxes=[((0.3, -0.2, 0.0), (0.5, 0.2, 0.4))], self_collision=True,
              allowed=[("base_link", "upper_arm_link"), ("forearm_link", "wrist_2_link")])
    rows = np.random.default_rng(2).integers(0, 5, (10, 6))
    every = list(range(len(w.pi)))
    slow = [w._exact_verdict(r.tolist(), every) for r in rows]
    assert w.classify(rows).tolist() == slow
    assert sp.FREE in slow
