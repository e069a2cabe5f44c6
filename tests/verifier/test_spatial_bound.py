"""The verifier's float pass for the urdf world is sound for the numbers it is given
(verifier/world/urdf_bound.py, docs/spatial.md "Numbers").

* the facts the bound rests on: numpy's sine and cosine within LIBM at any argument,
  constants (rotations of an rpy, unit axes) within CONSTANT_ERROR of the exact ones
  whatever the size of the decimals;
* the bound bounds: on random two-joint arms whose numbers span 1e-300 to 1e300
  (subnormals, many digits, squares that overflow, angles of 1e10 and 1e300), every
  float core point and the tool point lie within the bound of the exact point,
  computed by the verifier's own interval poses at 2048 bits;
* where no bound can be given the float pass is off, and the world still answers
  (exactly), never raising.
"""

from __future__ import annotations

import math
from fractions import Fraction

import mpmath
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from graspcert.verifier.lattice import Lattice
from graspcert.verifier.world import urdf as sp
from graspcert.verifier.world import urdf_bound as sb
from graspcert.verifier.world import urdf_numbers as sn
from graspcert.verifier.world.common import joint_values
from graspcert.verifier.world.urdf_grasps import grasp_walk
from graspcert.verifier.world.urdf_reader import parse_urdf
from tests.support.urdf_text import joint, link, robot


def test_numpy_sine_and_cosine_are_within_libm_at_any_argument() -> None:
    rng = np.random.default_rng(18)
    mpmath.mp.prec = 1200
    xs = np.concatenate([rng.uniform(-10, 10, 200)]
                        + [rng.uniform(1, 10, 40) * 10.0 ** e for e in (5, 10, 20, 50, 100,
                                                                       200, 300, 307)])
    cos, sin = np.cos(xs), np.sin(xs)
    worst = 0.0
    for x, c, s in zip(xs.tolist(), cos.tolist(), sin.tolist(), strict=True):
        m = mpmath.mpf(x)
        worst = max(worst, abs(float(mpmath.cos(m) - c)), abs(float(mpmath.sin(m) - s)))
    assert worst <= sb.LIBM


@pytest.mark.parametrize("rpy", [("0", "0", "10000000000.3"), ("1e300", "0.1", "-2.5"),
                                 ("5e-324", "3e-162", "1e-300"),
                                 ("0.1000000000000000055511151231257827", "1", "1e154")])
def test_a_constant_rotation_is_within_the_constant_error(rpy: tuple[str, str, str]) -> None:
    angles = tuple(Fraction(repr(float(a))) for a in rpy)
    got = sn.accurate_floats(
        lambda prec: [x for row in sn.rpy_matrix(angles, prec) for x in row],
        sn.angle_bits(angles))
    mpmath.mp.prec = 2400
    r, p, y = (mpmath.mpf(a.numerator) / a.denominator for a in angles)
    cr, sr, cp, sp_, cy, sy = (mpmath.cos(r), mpmath.sin(r), mpmath.cos(p), mpmath.sin(p),
                               mpmath.cos(y), mpmath.sin(y))
    want = [cy * cp, cy * sp_ * sr - sy * cr, cy * sp_ * cr + sy * sr,
            sy * cp, sy * sp_ * sr + cy * cr, sy * sp_ * cr - cy * sr,
            -sp_, cp * sr, cp * cr]
    assert max(abs(float(w - g)) for w, g in zip(want, got, strict=True)) <= sn.CONSTANT_ERROR


@pytest.mark.parametrize("axis", ["0 1e154 1e154", "0 3e-162 3e-162", "0 1e200 0",
                                  "5e-324 5e-324 0", "1e308 -1e308 1e308", "3 4 12"])
def test_a_unit_axis_is_within_the_constant_error(axis: str) -> None:
    raw = tuple(Fraction(repr(float(a))) for a in axis.split())
    got = sn.accurate_floats(lambda prec: sn.unit_axis(raw, prec), 64)
    mpmath.mp.prec = 4000
    comps = [mpmath.mpf(a.numerator) / a.denominator for a in raw]
    length = mpmath.sqrt(sum(c * c for c in comps))
    assert max(abs(float(c / length - g)) for c, g in zip(comps, got, strict=True)) \
        <= sn.CONSTANT_ERROR


# ------------------------------------------------------------ the bound bounds

# lengths (xyz, sizes) up to 1e40, so that the scale stays below the cap (the float
# pass on); angles (rpy) and axis components across the whole float range: their size
# never enters the bound, as constants are computed from the decimals
LENGTHS = st.sampled_from([0.0, 0.0, 5e-324, 3e-162, 1e-300, 1e-9, 0.3, 0.3, 1.0, 2.5, 2.5,
                           1e3, 1e10, 1e40])
ANGLES = st.sampled_from([0.0, 5e-324, 3e-162, 1e-300, 0.3, 1.0, 2.5, 1e3, 10000000000.3,
                          1e154, 1e300])
DIGITS = st.sampled_from([1.0, 1.0000000000000002, 0.1000000000000000055511151231257827, 1.7])


def _signed(magnitudes: st.SearchStrategy[float]) -> st.SearchStrategy[float]:
    return st.tuples(magnitudes, st.sampled_from([1.0, -1.0]), DIGITS).map(
        lambda t: t[0] * t[1] * t[2])


def _triple(magnitudes: st.SearchStrategy[float]) -> st.SearchStrategy[str]:
    one = _signed(magnitudes)
    return st.tuples(one, one, one).map(lambda t: " ".join(repr(x) for x in t))


XYZ = _triple(LENGTHS)
RPY = _triple(ANGLES)
AXIS = _triple(ANGLES).filter(lambda a: any(float(x) != 0.0 for x in a.split()))
LIMIT = st.sampled_from([1.0, 3.0, 3.0, 1e5, 1e10])


def _chain(xyz1: str, rpy1: str, axis1: str, xyz2: str, rpy2: str, axis2: str,
           body_xyz: str, body_rpy: str, size: str) -> str:
    box = f'<box size="{size} {size} {size}"/>'
    sphere = f'<sphere radius="{size}"/>'
    cyl = f'<cylinder radius="{size}" length="{size}"/>'
    body = "".join(f'<collision><origin xyz="{body_xyz}" rpy="{body_rpy}"/>'
                   f"<geometry>{g}</geometry></collision>" for g in (box, sphere, cyl))
    return robot(link("base") + link("l1", body) + link("l2", body)
                 + joint("j1", "revolute", "base", "l1",
                         f'<origin xyz="{xyz1}" rpy="{rpy1}"/><axis xyz="{axis1}"/>',
                         limits=(-1.0, 1.0))
                 + joint("j2", "revolute", "l1", "l2",
                         f'<origin xyz="{xyz2}" rpy="{rpy2}"/><axis xyz="{axis2}"/>',
                         limits=(-1.0, 1.0)))


def _core_points(world: sp.SpatialWorld, c: int, data: object) -> list[list[object]]:
    """Points of an arm core (float or exact): a centre; a segment's two ends; a box's
    eight corners."""
    kind = int(world.kind[c])
    if kind == sp.POINT:
        return [list(data)]  # type: ignore[call-overload]
    if kind == sp.SEGMENT:
        a, d = data  # type: ignore[misc]
        return [list(a), [x + y for x, y in zip(a, d, strict=True)]]
    centre, rot, half = data  # type: ignore[misc]
    out = []
    for signs in ((1, 1, 1), (1, 1, -1), (1, -1, 1), (1, -1, -1),
                  (-1, 1, 1), (-1, 1, -1), (-1, -1, 1), (-1, -1, -1)):
        out.append([centre[i] + sum(rot[i][k] * signs[k] * half[k] for k in range(3))
                    for i in range(3)])
    return out


@settings(max_examples=80, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(XYZ, RPY, AXIS, XYZ, RPY, AXIS, XYZ, RPY,
       st.sampled_from(["1e-300", "0.05", "1.5", "1e10", "1e40"]), LIMIT)
def test_every_float_core_point_is_within_the_bound(xyz1: str, rpy1: str, axis1: str,
                                                    xyz2: str, rpy2: str, axis2: str,
                                                    bxyz: str, brpy: str, size: str,
                                                    limit: float) -> None:
    arm = parse_urdf(_chain(xyz1, rpy1, axis1, xyz2, rpy2, axis2, bxyz, brpy, size),
                     "base", "l2")
    lat = Lattice((-limit, -limit), (limit, limit), (3, 3), "axis")
    w = sp.SpatialWorld(arm, lat, tool=(0.1, -2.5e-7, 1e3), boxes=[], spheres=[],
                        self_collision=False, allowed_pairs=[])
    bound = w.margin - sp.TOLERANCE * w.scale
    if not w.float_ok:  # joint values of 1e10 rad: a cosine within 1e-5, too coarse a pass
        assert limit > 1e6
        return
    rows = np.array([[i, j] for i in range(3) for j in range(3)], dtype=np.int64)
    with np.errstate(all="ignore"):
        rot, pos = arm.body_frames(joint_values(lat, rows))
        tools = w.tool_points(rows)
    for r, row in enumerate(rows.tolist()):
        poses = sp._ExactPoses(w, row, 2048)
        for c in range(w.n_arm):
            cen = pos[r, c]
            if w.kind[c] == sp.POINT:
                fdata: object = cen
            elif w.kind[c] == sp.SEGMENT:
                z = rot[r, c][:, 2] * w.half[c, 2]
                fdata = (cen - z, 2.0 * z)
            else:
                fdata = (cen, rot[r, c].tolist(), w.half[c].tolist())
            _, edata, _ = poses.core(c, 0)
            for fp, ep in zip(_core_points(w, c, fdata), _core_points(w, c, edata), strict=True):
                gap = max(abs(float(sn.mid(e)) - float(f)) for e, f in zip(ep, fp, strict=True))
                assert gap <= bound, (row, c, gap, bound)
        exact_tool = poses.tool(w.q_tool)
        gap = max(abs(float(sn.mid(e)) - float(f)) for e, f in zip(exact_tool, tools[r],
                                                                    strict=True))
        assert gap <= bound, (row, "tool", gap, bound)


# ------------------------------------------------------------ no bound: exact, no crash


def _one_link(xyz: str, size: str, axis: str = "0 0 1") -> str:
    return robot(link("base") + link("l1", f'<collision><origin xyz="{xyz}"/><geometry>'
                                          f'<sphere radius="{size}"/></geometry></collision>')
                 + joint("j", "revolute", "base", "l1", f'<axis xyz="{axis}"/>',
                         limits=(-1.0, 1.0)))


def test_a_scale_beyond_the_cap_turns_the_float_pass_off_and_stays_exact() -> None:
    arm = parse_urdf(_one_link("1e250 0 0", "1e249"), "base", "l1")
    lat = Lattice((-1.0,), (1.0,), (3,), "axis")
    # a sphere of radius 1e249 at (1e250 cos q, 1e250 sin q, 0) against a box whose face
    # is x = 1e250 cos(1) - 1e249 + 1: at q = +-1 it reaches the face; at q = 0 far in
    face = 1e250 * math.cos(1.0) + 1e249 * 0.5
    w = sp.SpatialWorld(arm, lat, tool=(0.0, 0.0, 0.0),
                        boxes=[((face, -1e251, -1.0), (2e250, 1e251, 1.0))], spheres=[],
                        self_collision=False, allowed_pairs=[])
    assert not w.float_ok and w.scale > sb.SCALE_CAP
    got = w.classify(np.array([[0], [1], [2]], dtype=np.int64)).tolist()
    assert got == [sp.FORBIDDEN, sp.FORBIDDEN, sp.FORBIDDEN]
    w2 = sp.SpatialWorld(arm, lat, tool=(0.0, 0.0, 0.0),
                         boxes=[((3e250, -1.0, -1.0), (4e250, 1.0, 1.0))], spheres=[],
                         self_collision=False, allowed_pairs=[])
    assert w2.classify(np.array([[0], [1], [2]], dtype=np.int64)).tolist() == [sp.FREE] * 3


def test_a_joint_range_beyond_float64_steps_is_judged_without_raising() -> None:
    arm = parse_urdf(_one_link("0.5 0 0", "0.05"), "base", "l1")
    lat = Lattice((-1e308,), (1e308,), (2,), "axis")  # a step of 2e308: beyond float64
    w = sp.SpatialWorld(arm, lat, tool=(0.0, 0.0, 0.0), boxes=[], spheres=[],
                        self_collision=False, allowed_pairs=[])
    assert not w.float_ok
    assert w.classify(np.array([[0], [1]], dtype=np.int64)).tolist() == [sp.FREE, sp.FREE]
    codes, maybe = grasp_walk(w, lat, (0.5 * math.cos(1e308), 0.0, 0.0), 10.0)
    assert codes.tolist() == maybe.tolist() == [0, 1]  # |tool| = 0, within 10 of both


def test_the_crash_of_issue_18_case_4_is_gone() -> None:
    arm = parse_urdf(_one_link("0.5 0 0", "0.05", axis="0 1e200 0"), "base", "l1")
    assert arm.joints[0].axis == (0.0, 1.0, 0.0)
    lat = Lattice((0.0,), (3.0,), (7,), "axis")
    w = sp.SpatialWorld(arm, lat, tool=(0.0, 0.0, 0.0),
                        boxes=[((-1.0, -1.0, -1.0), (1.0, 1.0, -0.3))], spheres=[],
                        self_collision=False, allowed_pairs=[])
    assert w.float_ok
    # a turn about y takes (0.5, 0, 0) to z = -0.5 sin v: the floor z <= -0.3, grown by
    # 0.05, is met from sin v >= 0.5 on, so at v = 1, 1.5, 2, 2.5
    got = w.classify(np.arange(7, dtype=np.int64)[:, None]).tolist()
    assert got == [0, 0, 1, 1, 1, 1, 0]
