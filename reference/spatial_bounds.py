"""How far the spatial world's floats may stray: the error bounds behind its margins.

The float pass of ``reference/spatial.py`` answers a pair only where the answer is
clear by a margin (:func:`graspcert.reference.spatial_float.margins`); the margins come
from the four numbers :func:`error_bounds` proves for the world's numbers
(docs/spatial.md, "Numbers: what is judged, and why the float passes are sound").
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from fractions import Fraction
from typing import NamedTuple

from graspcert.reference import spatial_float as sf
from graspcert.reference.lattice import Lattice, nearest_float
from graspcert.reference.spatial_bodies import TINY, Body, norm3
from graspcert.reference.urdf_arm import UrdfArm


class ErrorBounds(NamedTuple):
    """(S, V, E_R, E_T), the arguments of :func:`graspcert.reference.spatial_float.margins`."""

    scale: float
    joint_size: float
    rot_err: float
    pos_err: float


def _off(x: float, q: Fraction) -> float:
    """An upper bound on |x − q|: how far a float stands from the decimal it computes."""
    if not math.isfinite(x):
        return math.inf
    return nearest_float(abs(Fraction(x) - q)) * (1.0 + 2.0 * sf.U) + TINY


def error_bounds(lattice: Lattice, arm: UrdfArm, bodies: Sequence[Body],
                 tool: tuple[float, float, float]) -> ErrorBounds:
    """(S, V, E_R, E_T) for :func:`graspcert.reference.spatial_float.margins`, for the arm
    on the lattice with the world's ``bodies`` (its primitives first, then the
    obstacles) and its tool point: S bounds every coordinate and radius the geometry
    meets, V is the sum of |joint values| and the number of steps; E_R bounds
    ‖R̃ − R‖_F and E_T bounds |p̃ − p| for every float rotation and origin of a link, a
    primitive, a walk frame or the tool point (docs/spatial.md, "Deciding exactly";
    u = 2⁻⁵³).  Why they are bounds:

    * numbers: a decimal's float is within u·|x| + 2⁻¹⁰⁷⁵ of it; a constant
      rotation (``reference.urdf.rotation_matrix``) and a unit axis are within
      u·|x| + 2⁻⁸⁰ + 2⁻¹⁰⁷⁵ per entry, so 2u in Frobenius norm (0 for no rpy);
    * a chain joint's float value lower + k·step_f is within 8u·(|lower| + |upper|)
      + 2⁻¹⁰⁰⁰ of lower + k·step (lower, step_f and k each rounded by u, the product
      and the sum once each, k·step ≤ upper − lower); a value through a rule
      offset + scale·q (mimic, held) adds |offset_f − offset| + |scale_f − scale|·|q|
      (computed exactly) + |scale|·Δq + the rounding of the two operations;
    * a revolute motion I + sin v·K + (1 − cos v)·K²: NumPy's sin and cos are within
      4 ulps of 1 of the sine and cosine of the float value, and 1-Lipschitz, so off
      by ≤ min(2, Δv) + 8u; with ‖K‖_F = ‖K²‖_F = √2, the axis off by 2u and the
      rounding of K², of the products and sums, the rotation is off by
      ≤ 3·min(2, Δv) + 100u; a prismatic slide v·k is off by ≤ 1.01·Δv + 4u·|v|;
    * a product of two poses in float (4×4, the rotation a 3-term and the
      translation a 4-term dot product per entry) adds ≤ 10u to the rotation's error
      and ≤ 24u·s (s = max(S, 1)) to the translation's, and carries the factors'
      errors additively: e ≤ e₁ + e₂ (to first order: every ‖R̃‖₂ ≤ 1 + 2⁻²⁰ when the
      float pass is on), d ≤ d₁ + d₂ + e₁·|t₂|.  Three products per step (the
      kinematics use two, the B_T walk's frames three) and three more (primitive
      origin, tool point) are counted; Σ e·|t| ≤ E_R·S.
    The totals are multiplied by 1.01 (the second-order terms and the rounding of
    these sums themselves).
    """
    lat = lattice
    u = sf.U
    qmax = [max(abs(lo), abs(hi)) for lo, hi in zip(lat.lower, lat.upper, strict=True)]
    dq = [8.0 * u * (abs(lo) + abs(hi)) + TINY
          for lo, hi in zip(lat.lower, lat.upper, strict=True)]
    reach = rot = pos = 0.0
    for s in arm.steps:
        a = norm3(s.origin[:3, 3])
        reach += a
        pos += u * a + TINY
        if any(s.exact.rpy):
            rot += 2.0 * u
        if s.motion == "none":
            continue
        if s.column >= 0:
            c = s.column
            dv = (_off(s.offset, s.offset_q) + _off(s.scale, s.scale_q) * qmax[c]
                  + abs(s.scale) * dq[c]
                  + 2.0 * u * (abs(s.offset) + 2.0 * abs(s.scale) * (qmax[c] + dq[c])))
            value = abs(s.offset) + abs(s.scale) * qmax[c] + dv
        else:
            dv = _off(s.offset, s.offset_q)
            value = abs(s.offset) + dv
        if s.motion == "rotate":
            rot += 3.0 * min(2.0, dv) + 100.0 * u + 2.0 * u  # the axis too
        else:
            reach += value
            pos += 1.01 * dv + 4.0 * u * value
    products = 3 * len(arm.steps) + 3
    rot += 10.0 * u * products + 2.0 * u  # a primitive's own rpy
    arm_part = max((norm3(o[:3, 3]) + b.bound for o, b in
                    zip(arm.primitive_origins, bodies, strict=False)),
                   default=0.0)
    prim_shift = max((u * norm3(o[:3, 3]) for o in arm.primitive_origins),
                     default=0.0)
    obst = max((norm3([nearest_float(c) for c in b.centre_q]) + b.bound
                for b in bodies if b.obstacle >= 0), default=0.0)
    tool_len = norm3(tool)
    scale = reach + arm_part + obst + tool_len
    pos += prim_shift + u * tool_len + TINY + rot * scale
    pos += 24.0 * u * max(scale, 1.0) * products
    return ErrorBounds(scale, sum(qmax) + len(arm.steps), 1.01 * rot, 1.01 * pos)


def arm_reach(lattice: Lattice, arm: UrdfArm, tool: tuple[float, float, float]) -> float:
    """How far from the base any point of the arm's bodies or its tool point can get,
    over X: at most the lengths of the chain's joint origins, the prismatic joints'
    largest travel, and the farthest reach of a primitive (or the tool point) from its
    link's frame.  Floats, a little over the truth: for warnings only (a scene written
    in the wrong unit), never for a decision."""
    from graspcert.reference.spatial_bodies import arm_body

    qmax = [max(abs(lo), abs(hi)) for lo, hi in zip(lattice.lower, lattice.upper, strict=True)]
    reach = 0.0
    for s in arm.steps:
        reach += norm3(s.origin[:3, 3])
        if s.motion not in ("none", "rotate"):  # a slide
            reach += abs(s.offset) + (abs(s.scale) * qmax[s.column] if s.column >= 0 else 0.0)
    far = max((norm3(o[:3, 3]) + arm_body(arm, p).bound
               for p, o in enumerate(arm.primitive_origins)), default=0.0)
    return 1.01 * (reach + max(far, norm3(tool))) + TINY
