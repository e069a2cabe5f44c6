"""The spatial world's grasp test and B_T by the pruned prefix walk (docs/spatial.md).

A configuration grasps iff its tool point lies within ``tolerance`` of the object,
closed ("Which sets meet").  It is decided as the pairs are (``reference/spatial.py``):
float64 first, where the answer is clear by the margin m2p of the world's error
bounds with the object and the tolerance in the scale; then arb balls from 128 bits
doubling to 16384; then Fractions when the tool point is rational; else
:class:`graspcert.reference.exact_trig.UndecidedSign`.

B_T of an object target (:func:`grasp_targets`) is found without a full scan ("B_T
without a full scan"): after joints 1…k are fixed the tool point lies within a
reach R_k of joint k+1's frame origin, so a prefix farther than R_k + tolerance (by
the margin m1) is dropped with everything below it.

Each function takes the world (:class:`graspcert.reference.spatial.SpatialArmWorld`), whose
counters ``exact_grasps`` and ``exact_checks`` it advances.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass
from fractions import Fraction
from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt
from flint import ctx

from graspcert.reference import spatial_float as sf
from graspcert.reference import spatial_geometry as sg
from graspcert.reference.exact_trig import MAX_PRECISION, START_PRECISION, UndecidedSign
from graspcert.reference.lattice import IntArray, Point, exact
from graspcert.reference.spatial_bodies import TINY, norm3
from graspcert.reference.spatial_exact import ExactField, rational
from graspcert.reference.spatial_poses import Poses
from graspcert.reference.urdf_arm import step_motions

if TYPE_CHECKING:
    from graspcert.reference.spatial import SpatialArmWorld

BoolArray = npt.NDArray[np.bool_]
FloatArray = npt.NDArray[np.float64]

WALK_CHUNK = 1 << 15  # prefixes expanded together by the B_T walk


def grasp_margins(world: SpatialArmWorld, obj: tuple[float, float, float],
                  tolerance: float) -> tuple[float, float, float]:
    """The margins of the grasp test and the B_T walk: those of the world
    (``world.error_bounds``) with the object and the tolerance in the scale."""
    b = world.error_bounds
    scale = b.scale + norm3(obj) + abs(float(tolerance))
    return sf.margins(scale, b.joint_size, b.rot_err, b.pos_err)


def _grasp_float(world: SpatialArmWorld, tool: FloatArray, obj: tuple[float, float, float],
                 tolerance: float) -> tuple[BoolArray, BoolArray]:
    """(surely grasps, unsure) from float tool points."""
    m2 = grasp_margins(world, obj, tolerance)[2]  # a point against a point
    with np.errstate(over="ignore", invalid="ignore"):  # NaN or inf: unsure
        w = tool - np.array(obj, dtype=np.float64)
        d2 = np.einsum("ni,ni->n", w, w)
        tol = float(tolerance)
        t2 = tol * tol
        sure = d2 <= t2 - m2
        return sure, ~sure & ~(d2 > t2 + m2)


def _grasp_exact(world: SpatialArmWorld, k: Point, obj: tuple[float, float, float],
                 tolerance: float) -> bool:
    world.exact_grasps += 1
    values = world.exact_values(k)
    tip = world.arm.links.index(world.arm.tip)
    tool_q = [exact(v) for v in world.tool]
    obj_q = [exact(v) for v in obj]
    tol_q = exact(tolerance)
    prec = START_PRECISION
    while prec <= MAX_PRECISION:
        with ctx.workprec(prec):
            v = _grasp_in(world, sg.Field(False), values, tip, tool_q, obj_q, tol_q)
        if v is not None:
            return v
        prec *= 2
    try:
        return bool(_grasp_in(world, ExactField(), values, tip, tool_q, obj_q, tol_q))
    except sg.NotRational:
        raise UndecidedSign(f"urdf arm: whether configuration {list(k)} grasps cannot be "
                            f"decided ({MAX_PRECISION} bits do not tell, and the tool "
                            "point is not rational)") from None


def _grasp_in(world: SpatialArmWorld, f: sg.Field | ExactField, values: list[Fraction],
              tip: int, tool_q: list[Fraction], obj_q: list[Fraction],
              tol_q: Fraction) -> sg.Tri:
    """|tool point − obj| ≤ tol in balls, or (ExactField) in Fractions when the
    tool point is rational."""
    world.exact_checks += 1
    poses = Poses(f, world.arm.steps, values)
    rot, t = poses.pose(tip)
    tool = sg.vadd(sg.mvec(rot, (f.num(tool_q[0]), f.num(tool_q[1]), f.num(tool_q[2]))), t)
    if isinstance(f, ExactField):
        tool = (rational(tool[0]), rational(tool[1]), rational(tool[2]))
    w = sg.vsub(tool, (f.num(obj_q[0]), f.num(obj_q[1]), f.num(obj_q[2])))
    tol = f.num(tol_q)
    return sg.le(sg.vdot(w, w), tol * tol)


def grasps_from(world: SpatialArmWorld, pts: IntArray, tool: FloatArray,
                obj: tuple[float, float, float], tolerance: float) -> BoolArray:
    """Exact: for index rows ``pts`` whose float tool points are ``tool``, the tool
    point lies within ``tolerance`` of ``obj`` (the float test, and the exact path
    where it is unsure)."""
    sure, unsure = _grasp_float(world, tool, obj, tolerance)
    out = sure.copy()
    for row in np.flatnonzero(unsure).tolist():
        out[row] = _grasp_exact(world, tuple(int(v) for v in pts[row]), obj, tolerance)
    return out


# --------------------------------------------------------------------------------------
# B_T by the pruned prefix walk (docs/spatial.md)


def _walk_plan(world: SpatialArmWorld) -> tuple[list[int], list[FloatArray], list[float]]:
    """The chain joints' links, the fixed transforms G_0 … G_n between them (G_k
    from joint k−1's moved frame to joint k's frame; G_n on to the tip), and the
    reach R_k from joint k's frame origin to the tool point."""
    steps = world.arm.steps
    path: list[int] = []
    at = world.arm.links.index(world.arm.tip)
    while at > 0:
        path.append(at)
        at = steps[at].parent
    path.reverse()
    chain = [li for li in path if steps[li].column >= 0 and steps[li].motion != "none"]
    fixed: list[FloatArray] = []
    lengths: list[float] = []  # translation lengths inside each G_k
    g = np.eye(4)
    length = 0.0
    for li in path:
        g = g @ steps[li].origin
        length += norm3(steps[li].origin[:3, 3])
        if li in chain:
            fixed.append(g)
            lengths.append(length)
            g, length = np.eye(4), 0.0
    fixed.append(g)
    lengths.append(length)
    lat = world.lattice
    slide = [max(abs(lo), abs(hi)) if steps[li].motion == "slide" else 0.0
             for li, lo, hi in zip(chain, lat.lower, lat.upper, strict=True)]
    tool = norm3(world.tool)
    # an upper bound on the exact reach: the float lengths are within an ulp or two
    # of the decimals' (and the sums round by (steps + 2)·u at most)
    reach = [(sum(slide[k:]) + sum(lengths[k + 1:]) + tool) * (1.0 + 2.0 ** -30) + TINY
             for k in range(len(chain))]
    return chain, fixed, reach


@dataclass
class Nearest:
    """How near the tool point came to the object in a B_T walk (float64, for a
    message): ``examined`` full configurations were judged, the nearest at ``distance``;
    ``bound`` is a lower bound on the distance at the configurations pruned unseen
    (inf when none was)."""

    examined: int = 0
    distance: float = math.inf
    bound: float = math.inf

    def phrase(self) -> str:
        """What a refusal of an empty B_T says about how far off the object is."""
        if self.examined:
            return (f"the nearest the tool point comes to the object is "
                    f"{self.distance:.4g} m, over the {self.examined:,} configurations "
                    "the walk examined")
        return (f"the tool point stays at least {self.bound:.4g} m from the object at every "
                "configuration (each joint prefix was dropped as out of reach)")


def grasp_targets(world: SpatialArmWorld, obj: tuple[float, float, float],
                  tolerance: float, near: Nearest | None = None) -> list[Point]:
    """Every lattice point that grasps ``obj``, in lexicographic order, found by
    walking joint prefixes and dropping those that cannot reach (docs/spatial.md,
    "B_T without a full scan"): after joints 1…k are fixed, the origin of joint
    k+1's frame is fixed and the tool point lies within R_k of it; a prefix is
    dropped only when it is farther than R_k + tolerance by more than the float
    margin.  The full points left are judged by :func:`grasps_from` (exactly).  ``near``,
    if given, is told how near the tool point came (:class:`Nearest`)."""
    near = Nearest() if near is None else near
    chain, fixed, reach = _walk_plan(world)
    lat = world.lattice
    objv = np.array(obj, dtype=np.float64)
    m1 = grasp_margins(world, obj, tolerance)[0]
    tol = float(tolerance)
    found: list[Point] = []
    prefixes = np.zeros((1, 0), dtype=np.int64)
    poses = np.eye(4)[None]
    with np.errstate(over="ignore", invalid="ignore"):  # inf, NaN: kept, judged exactly
        motions = [step_motions(world.arm.steps[li], lat.lower[k] + np.arange(
            lat.points[k], dtype=np.float64) * lat.steps_f[k])
            for k, li in enumerate(chain)]
        for rows, frames in _walk(0, prefixes, poses, chain, fixed, reach, motions, objv, tol,
                                  m1, near):
            tool = frames[:, :3, :3] @ np.array(world.tool) + frames[:, :3, 3]
            if len(rows):
                gap = np.sqrt(np.einsum("ni,ni->n", tool - objv, tool - objv))
                near.examined += len(rows)
                near.distance = min(near.distance, float(np.nanmin(gap, initial=math.inf)))
            ok = grasps_from(world, rows, tool, obj, tolerance)
            found.extend(tuple(int(v) for v in r) for r in rows[ok])
    return found


def _walk(k: int, prefixes: IntArray, poses: FloatArray, chain: list[int],
          fixed: list[FloatArray], reach: list[float], motions: list[FloatArray],
          obj: FloatArray, tol: float, m1: float,
          near: Nearest) -> Iterator[tuple[IntArray, FloatArray]]:
    """Yield (full index rows, tip poses) in lexicographic order."""
    n = len(chain)
    frames = poses @ fixed[k]
    if k == n:
        yield prefixes, frames
        return
    w = frames[:, :3, 3] - obj
    # dropped only when farther than R_k + tol by the length margin m1: the frame
    # origin is within m1/16 of the exact one; NaN or inf keeps the prefix
    bound = reach[k] + tol + m1
    with np.errstate(over="ignore", invalid="ignore"):
        d2 = np.einsum("ni,ni->n", w, w)
        keep = ~(d2 > bound * bound)
        if not keep.all():
            near.bound = min(near.bound, float(np.min(np.sqrt(d2[~keep]))) - reach[k])
    prefixes, frames = prefixes[keep], frames[keep]
    p = len(motions[k])
    step = max(1, WALK_CHUNK // p)
    for start in range(0, len(prefixes), step):
        pre, fr = prefixes[start:start + step], frames[start:start + step]
        moved = (fr[:, None] @ motions[k][None]).reshape(-1, 4, 4)
        rows = np.concatenate([np.repeat(pre, p, axis=0),
                               np.tile(np.arange(p, dtype=np.int64), len(pre))[:, None]],
                              axis=1)
        yield from _walk(k + 1, rows, moved, chain, fixed, reach, motions, obj, tol, m1, near)
