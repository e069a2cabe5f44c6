"""The exact oracle's cylinder obstacles (tests only; shares no code with either side).

A cylinder obstacle of :class:`tests.support.exact_oracle.Scene3` is (radius, length,
position, quaternion w x y z), decimals as written: the solid {ρ ≤ r, |z| ≤ h} of its
frame, h = length / 2.  A ball of centre p and radius R meets it iff the distance from
p to the solid, √(max(ρ − r, 0)² + max(|z| − h, 0)²) with p in the cylinder's frame, is
at most R: the textbook distance, with a square root, in intervals.
"""

from __future__ import annotations

from fractions import Fraction
from typing import Any

from tests.support.exact_oracle import V3, Iv, Tri, dec, mat_t_vec, quaternion_pose


def ball_vs_cylinder(p: V3, radius: Fraction, cyl: Any) -> Tri:
    r, length, at, quat = cyl
    rot, t = quaternion_pose(at, quat, p[0].prec)
    x, y, z = mat_t_vec(rot, [a - b for a, b in zip(p, t, strict=True)])
    rho = (x.sq() + y.sq()).sqrt()
    out = (rho - dec(r)).pos().sq() + (z.absv() - dec(length) / 2).pos().sq()
    return (out - Iv.of(radius * radius, p[0].prec)).le0()
