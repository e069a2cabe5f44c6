"""The spatial world's grasp test and B_T by the pruned prefix walk (docs/spatial.md).

A configuration grasps iff its tool point lies within ``tolerance`` of the object,
closed ("Which sets meet").  It is decided as the pairs are (``reference/spatial.py``):
float64 first, where the answer is clear by the margin m2p of the world's error
bounds with the object and the tolerance in the scale; then arb balls from 128 bits
doubling to 16384; then Fractions when the tool point is rational; else
:class:`graspcert.reference.exact_trig.UndecidedSign`.

B_T of an object target (:func:`grasp_targets`) is found without a full scan ("B_T
without a full scan"): after joints 1…k are fixed the tool point lies in a ball
(F·c, ρ) fixed to joint k+1's frame F (:func:`walk_plan`, computed once from the tip
back), so a prefix whose ball is farther than tolerance from the object (by the
margin m1) is dropped with everything below it.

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


@dataclass
class WalkPlan:
    """The constants of the B_T walk (docs/spatial.md, "B_T without a full scan").

    ``chain``: the chain joints' links; ``fixed``: the fixed transforms G_0 … G_n
    between them (G_k from joint k−1's moved frame to joint k's frame; G_n on to the
    tip); ``motions``: per chain joint k its motions M_k(v) at the lattice values
    (p_k, 4, 4); ``ahead``: per chain joint k < n−1 the points M_k(v)·G_{k+1}·c_{k+1}
    (p_k, 3), i.e. the centre c_{k+1} of the next joint's ball seen from joint k's
    frame; ``centre``, ``radius``: the ball (c_k, ρ_k) of joint k, in joint k's frame
    before its motion, holding the tool point for every value of joints k … n−1."""

    chain: list[int]
    fixed: list[FloatArray]
    motions: list[FloatArray]
    ahead: list[FloatArray]
    centre: list[FloatArray]
    radius: list[float]


def walk_plan(world: SpatialArmWorld, m1: float) -> WalkPlan:
    """The walk's constants, the balls computed from the tip back with the length
    margin ``m1`` (docs/spatial.md, "B_T without a full scan").

    From the tip back: x_n = G_n·t (the tool point t in the last joint's moved
    frame); for joint k the points Y_k(v) = M_k(v)·x_{k+1} over the joint's lattice
    values, c_k their mean (so |c_k| ≤ max |Y_k(v)| ≤ S: a point of the arm), and

        ρ_k = (max_v |Y_k(v) − c_k| + ρ_{k+1})·(1 + 2⁻³⁰) + m1 + TINY   (ρ_n = 0),

    then x_k = G_k·c_k.  Why the tool point lies within ρ_k of F_k·c_k, F_k joint k's
    exact frame and c_k the float vector taken as exact: the tool point is
    F_k·M_k(v)·G_{k+1}·τ with τ within ρ_{k+1} of c_{k+1} (induction; M and G are
    exact rigid motions, so distances are kept), hence within ρ_{k+1} of
    F_k·Y_k(v)_exact, and |Y_k(v)_exact − c_k| ≤ |Y_k(v) − c_k| + |Y_k(v) − Y_k(v)_exact|.
    The last term is the error of a float point of the arm evaluated through the
    float motions and fixed transforms from joint k to joint k+1: its rotations'
    and origins' shares of E_R and E_T (``spatial_bounds.error_bounds``; over all the
    joints these shares add up to at most E_R·S + E_T ≤ L), and the rounding of two
    products on numbers ≤ 2s (≤ 48u·s).  Each ρ_k gets a whole m1 ≥ 16·L + 2¹⁶·u·s
    (``spatial_float.margins``), which covers its joint's share many times over.
    The rounding of the distances and sums (a few u relative) is inside the factor
    1 + 2⁻³⁰, underflow inside TINY.  A value that is inf or NaN makes ρ_k NaN, and a
    NaN bound drops nothing."""
    steps = world.arm.steps
    path: list[int] = []
    at = world.arm.links.index(world.arm.tip)
    while at > 0:
        path.append(at)
        at = steps[at].parent
    path.reverse()
    chain = [li for li in path if steps[li].column >= 0 and steps[li].motion != "none"]
    fixed: list[FloatArray] = []
    g = np.eye(4)
    for li in path:
        g = g @ steps[li].origin
        if li in chain:
            fixed.append(g)
            g = np.eye(4)
    fixed.append(g)
    lat = world.lattice
    n = len(chain)
    with np.errstate(over="ignore", invalid="ignore"):  # inf, NaN: a NaN ball, kept
        motions = [step_motions(steps[li], lat.lower[k] + np.arange(
            lat.points[k], dtype=np.float64) * lat.steps_f[k]) for k, li in enumerate(chain)]
        ahead: list[FloatArray] = [np.zeros((0, 3))] * n
        centre: list[FloatArray] = [np.zeros(3)] * n
        radius = [0.0] * (n + 1)
        x = fixed[n][:3, :3] @ np.array(world.tool, dtype=np.float64) + fixed[n][:3, 3]
        for k in range(n - 1, -1, -1):
            m = motions[k]
            y = m[:, :3, :3] @ x + m[:, :3, 3]
            c = np.mean(y, axis=0)
            far = float(np.max(np.sqrt(np.einsum("ni,ni->n", y - c, y - c))))
            radius[k] = (far + radius[k + 1]) * (1.0 + 2.0 ** -30) + m1 + TINY
            ahead[k], centre[k] = y, c
            x = fixed[k][:3, :3] @ c + fixed[k][:3, 3]
    return WalkPlan(chain, fixed, motions, ahead, centre, radius)


@dataclass
class Nearest:
    """How near the tool point came to the object in a B_T walk (float64, for a
    message): ``examined`` full configurations were judged, the nearest at ``distance``;
    ``bound`` is a lower bound on the distance at the configurations pruned unseen
    (inf when none was); ``tested``: the (prefix, value) candidates the walk measured
    against the object before the last joint (a count for benchmarks)."""

    examined: int = 0
    distance: float = math.inf
    bound: float = math.inf
    tested: int = 0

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
    "B_T without a full scan"): after joints 1…k are fixed, joint k+1's frame F is
    fixed and the tool point lies in the ball (F·c, ρ) of :func:`walk_plan`; a prefix
    is dropped only when |F·c − obj| > ρ + tolerance + m1.  The float point F·c is
    formed as the parent joint's float frame applied to the float M(v)·G·c (the table
    ``ahead``): a point of the arm (|c| ≤ S) carried through float rotations and
    origins whose errors add up to at most those of a walk frame (E_R, E_T), so
    within L + a few u·s of the exact one (``spatial_float.margins``), and the
    distance's rounding is a few u·s more (the object is in the scale), all under
    m1.  The full
    points left are judged by :func:`grasps_from` (exactly), from tip poses formed as
    before the balls (the same float products).  ``near``, if given, is told how
    near the tool point came (:class:`Nearest`)."""
    near = Nearest() if near is None else near
    m1 = grasp_margins(world, obj, tolerance)[0]
    plan = walk_plan(world, m1)
    objv = np.array(obj, dtype=np.float64)
    tol = float(tolerance)
    found: list[Point] = []
    with np.errstate(over="ignore", invalid="ignore"):  # inf, NaN: kept, judged exactly
        empty = np.zeros((1, 0), dtype=np.int64)
        if plan.chain:
            root = plan.fixed[0][:3, :3] @ plan.centre[0] + plan.fixed[0][:3, 3]
            gap0 = float(np.sqrt(np.sum((root - objv) ** 2)))
            if gap0 > plan.radius[0] + tol + m1:
                near.bound = min(near.bound, gap0 - plan.radius[0])
                return found
            walked = _walk(0, empty, plan.fixed[0][None], plan, objv, tol, m1, near)
        else:  # no chain joint: the one configuration
            walked = iter([(empty, plan.fixed[0][None])])
        for rows, frames in walked:
            tool = frames[:, :3, :3] @ np.array(world.tool) + frames[:, :3, 3]
            if len(rows):
                gap = np.sqrt(np.einsum("ni,ni->n", tool - objv, tool - objv))
                near.examined += len(rows)
                near.distance = min(near.distance, float(np.nanmin(gap, initial=math.inf)))
            ok = grasps_from(world, rows, tool, obj, tolerance)
            found.extend(map(tuple, rows[ok].tolist()))
    return found


def _walk(k: int, prefixes: IntArray, frames: FloatArray, plan: WalkPlan, obj: FloatArray,
          tol: float, m1: float, near: Nearest) -> Iterator[tuple[IntArray, FloatArray]]:
    """Yield (full index rows, tip poses) in lexicographic order; ``frames`` are joint
    k's frames (before its motion) at the kept ``prefixes`` of joints 0 … k−1.  Each
    value v of joint k is kept when |F·Y_k(v) − obj| ≤ ρ_{k+1} + tol + m1 (NaN kept),
    and only the kept children's frames are formed."""
    n = len(plan.chain)
    mk = plan.motions[k]
    p = len(mk)
    step = max(1, WALK_CHUNK // p)
    values = np.arange(p, dtype=np.int64)
    for start in range(0, len(prefixes), step):
        pre, fr = prefixes[start:start + step], frames[start:start + step]
        if k == n - 1:
            rows = np.concatenate([np.repeat(pre, p, axis=0),
                                   np.tile(values, len(pre))[:, None]], axis=1)
            poses = (fr[:, None] @ mk[None]).reshape(-1, 4, 4)
            yield rows, poses @ plan.fixed[n]
            continue
        w = plan.ahead[k][None] @ fr[:, :3, :3].transpose(0, 2, 1) + (fr[:, None, :3, 3] - obj)
        d2 = np.sum(w * w, axis=2)
        bound = plan.radius[k + 1] + tol + m1
        keep = ~(d2 > bound * bound)
        near.tested += d2.size
        if not keep.all():
            near.bound = min(near.bound, float(np.min(np.sqrt(d2[~keep]))) - plan.radius[k + 1])
        i, v = np.nonzero(keep)  # row-major: lexicographic order
        if len(i) == 0:
            continue
        rows = np.concatenate([pre[i], v[:, None]], axis=1)
        yield from _walk(k + 1, rows, (fr[i] @ mk[v]) @ plan.fixed[k + 1], plan, obj, tol,
                         m1, near)
