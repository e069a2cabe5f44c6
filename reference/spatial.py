"""The producer's spatial world: a URDF arm among boxes and spheres (docs/spatial.md).

Ground truth for the ``urdf`` world kind.  Which configurations are forbidden, and
which grasp, is decided exactly for the model of docs/spatial.md ("Which sets meet",
"Deciding exactly"):

0. with ``broad_phase`` (the default), per group of BROAD_ROWS consecutive rows, the
   (primitive, obstacle) pairs whose boxes, widened by m1, are apart are left out
   (:meth:`SpatialArmWorld._nearby`; docs/spatial.md "Broad phase: many obstacles");
1. a float64 pass, vectorised over configurations and primitive pairs, with a
   bounding-sphere prefilter; it answers a pair only where the answer is clear by a
   margin proven to bound its rounding error for the numbers given
   (:meth:`SpatialArmWorld._bounds`, :func:`reference.spatial_geometry.margins`), never
   on an inf or a NaN; for a world whose bounds are not finite, or whose scale is
   beyond 2²⁰⁰, the float pass is off and every test goes to step 2;
2. the pairs it leaves open, per configuration, in python-flint ``arb`` balls: the
   poses rebuilt from the decimals (joint value ``lower + k·step`` as a Fraction,
   cosines and sines in arb, axes normalised in arb), from 128 bits doubling up to
   16384;
3. what is still open, exactly: the two cores are rebuilt in
   :class:`reference.spatial_exact.ExpRoot` (cosines, sines and reciprocal roots as
   symbols, in a form unique for the number), and when every number describing them
   is rational the test is decided in Fractions;
4. else :class:`reference.exact_trig.UndecidedSign`, naming the configuration.

Every pair is judged in the frame of a *root* link: the base for a pair with an
obstacle, the two links' lowest common ancestor for a self-collision pair (distances
do not change under the rigid motion to the base, and only the joints between the
root and the two links enter, so more cores are rational there).

Pairs whose two bodies cannot move relative to each other (two links joined only by
fixed or held joints, or a link fixed to the base against an obstacle) have the same
answer at every configuration; they are decided once, when the world is built, in
the same root frame (their relative pose is often rational there, as for the Panda's
two fingers).  If such a pair meets, every configuration is forbidden.

B_T (:meth:`SpatialArmWorld.grasp_targets`) is found by the pruned prefix walk of
docs/spatial.md ("B_T without a full scan").
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass
from fractions import Fraction

import numpy as np
import numpy.typing as npt
from flint import ctx

from graspcert.reference import spatial_geometry as sg
from graspcert.reference.exact_trig import MAX_PRECISION, START_PRECISION, UndecidedSign
from graspcert.reference.lattice import IntArray, Lattice, Point, exact, nearest_float
from graspcert.reference.spatial_exact import ExactField, rational
from graspcert.reference.urdf import ExactOrigin, LinkStep, UrdfArm, step_motions

BoolArray = npt.NDArray[np.bool_]
FloatArray = npt.NDArray[np.float64]

BLOCK = 1 << 12  # configurations judged together by the float pass
BROAD_ROWS = 256  # consecutive rows that share one broad-phase query (as reference.world)
WALK_CHUNK = 1 << 15  # prefixes expanded together by the B_T walk
_TINY = 2.0 ** -1000  # an absolute floor on the error bounds: covers every underflow


def _norm(v: object) -> float:
    """|v| of three floats, within an ulp, without overflowing on the way (math.hypot
    scales; an infinite length is inf, never an error)."""
    x, y, z = (float(c) for c in np.asarray(v, dtype=np.float64).reshape(3))
    return math.hypot(x, y, z)


def _off(x: float, q: Fraction) -> float:
    """An upper bound on |x − q|: how far a float stands from the decimal it computes."""
    if not math.isfinite(x):
        return math.inf
    return nearest_float(abs(Fraction(x) - q)) * (1.0 + 2.0 * sg.U) + _TINY


@dataclass(frozen=True)
class ObstacleBox:
    """A closed axis-aligned box ``[lower, upper]`` in the base frame."""

    lower: tuple[float, float, float]
    upper: tuple[float, float, float]


@dataclass(frozen=True)
class ObstacleSphere:
    """A closed ball in the base frame."""

    center: tuple[float, float, float]
    radius: float


@dataclass(frozen=True)
class _Body:
    """A core and its radius: an arm primitive (``prim`` ≥ 0) or an obstacle."""

    kind: int
    half: tuple[float, float, float]
    half_q: tuple[Fraction, Fraction, Fraction]
    radius: float
    radius_q: Fraction
    prim: int = -1
    obstacle: int = -1
    centre_q: tuple[Fraction, Fraction, Fraction] = (Fraction(0),) * 3  # obstacles

    @property
    def bound(self) -> float:
        """The radius of a ball round the core's centre holding the whole primitive."""
        return _norm(self.half) + self.radius


@dataclass(frozen=True)
class _Test:
    """One pair to judge: bodies ``a`` and ``b`` with kind(a) ≤ kind(b), in the frame
    of link ``root`` (module docstring)."""

    a: int
    b: int
    phrase: str
    root: int = 0


def _arm_body(arm: UrdfArm, p: int) -> _Body:
    prim = arm.primitives[p]
    z = Fraction(0)
    q = tuple(exact(v) for v in prim.size)
    if prim.shape == "sphere":
        return _Body(sg.POINT, (0.0, 0.0, 0.0), (z, z, z), prim.size[0], q[0], prim=p)
    if prim.shape == "cylinder":
        return _Body(sg.SEGMENT, (0.0, 0.0, prim.size[1] / 2), (z, z, q[1] / 2),
                     prim.size[0], q[0], prim=p)
    h = (prim.size[0] / 2, prim.size[1] / 2, prim.size[2] / 2)
    return _Body(sg.BOX, h, (q[0] / 2, q[1] / 2, q[2] / 2), 0.0, z, prim=p)


def _obstacle_body(ob: ObstacleBox | ObstacleSphere, j: int) -> _Body:
    z = Fraction(0)
    if isinstance(ob, ObstacleSphere):
        c = tuple(exact(v) for v in ob.center)
        if not ob.radius >= 0:
            raise ValueError(f"obstacles[{j}]: a sphere needs a radius ≥ 0")
        return _Body(sg.POINT, (0.0, 0.0, 0.0), (z, z, z), float(ob.radius),
                     exact(ob.radius), obstacle=j, centre_q=(c[0], c[1], c[2]))
    lo = [exact(v) for v in ob.lower]
    hi = [exact(v) for v in ob.upper]
    if any(a > b for a, b in zip(lo, hi, strict=True)):
        raise ValueError(f"obstacles[{j}]: a box needs lower ≤ upper")
    hq = tuple((b - a) / 2 for a, b in zip(lo, hi, strict=True))
    cq = tuple((a + b) / 2 for a, b in zip(lo, hi, strict=True))
    return _Body(sg.BOX, (float(hq[0]), float(hq[1]), float(hq[2])), (hq[0], hq[1], hq[2]),
                 0.0, z, obstacle=j, centre_q=(cq[0], cq[1], cq[2]))


class _Poses:
    """Link poses of one configuration in a :class:`reference.spatial_geometry.Field`
    (arb) or a :class:`reference.spatial_exact.ExactField`, computed on demand from
    the decimals; ``root`` is the link taken as the frame (``_Test.root``).  A joint
    whose value is exactly 0 (and a fixed joint) is the identity."""

    def __init__(self, f: sg.Field | ExactField, steps: tuple[LinkStep, ...],
                 values: list[Fraction], root: int = 0) -> None:
        self.f, self.steps, self.values, self.root = f, steps, values, root
        self.memo: dict[int, tuple[sg.Mat, sg.Vec]] = {}

    def identity(self) -> tuple[sg.Mat, sg.Vec]:
        o, z = self.f.one, self.f.zero
        return ((o, z, z), (z, o, z), (z, z, o)), (z, z, z)

    def origin(self, ex: ExactOrigin) -> tuple[sg.Mat, sg.Vec]:
        f = self.f
        t = (f.num(ex.xyz[0]), f.num(ex.xyz[1]), f.num(ex.xyz[2]))
        r, _ = self.identity()
        o, z = f.one, f.zero
        if any(ex.rpy):
            cr, sr = f.cos_sin(ex.rpy[0])
            cp, sp = f.cos_sin(ex.rpy[1])
            cy, sy = f.cos_sin(ex.rpy[2])
            rx = ((o, z, z), (z, cr, -sr), (z, sr, cr))
            ry = ((cp, z, sp), (z, o, z), (-sp, z, cp))
            rz = ((cy, -sy, z), (sy, cy, z), (z, z, o))
            r = sg.mmul(rz, sg.mmul(ry, rx))
        return r, t

    def motion(self, s: LinkStep) -> tuple[sg.Mat, sg.Vec]:
        f = self.f
        ident = self.identity()
        value = s.offset_q + (s.scale_q * self.values[s.column] if s.column >= 0 else 0)
        if s.motion == "none" or value == 0:
            return ident
        a = tuple(f.num(v) for v in s.axis_raw)
        inv = f.inv_sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2])
        x, y, z = (a[0] * inv, a[1] * inv, a[2] * inv)
        if s.motion == "slide":
            v = f.num(value)
            return ident[0], (v * x, v * y, v * z)
        c, sn = f.cos_sin(value)
        zero = f.zero
        k = ((zero, -z, y), (z, zero, -x), (-y, x, zero))
        k2 = sg.mmul(k, k)
        one_c = f.one - c
        r = tuple(tuple(ident[0][i][j] + sn * k[i][j] + one_c * k2[i][j] for j in range(3))
                  for i in range(3))
        return r, ident[1]  # type: ignore[return-value]

    def pose(self, li: int) -> tuple[sg.Mat, sg.Vec]:
        got = self.memo.get(li)
        if got is not None:
            return got
        s = self.steps[li]
        if li == self.root or s.parent < 0:
            out = self.identity()
        else:
            out = _compose(_compose(self.pose(s.parent), self.origin(s.exact)), self.motion(s))
        self.memo[li] = out
        return out


def _compose(a: tuple[sg.Mat, sg.Vec], b: tuple[sg.Mat, sg.Vec]) -> tuple[sg.Mat, sg.Vec]:
    return sg.mmul(a[0], b[0]), sg.vadd(sg.mvec(a[0], b[1]), a[1])


def _rational_core(c: sg.Core) -> sg.Core:
    """An exactly built core in Fractions, or :class:`NotRational`.  What must be
    rational is what describes the set: a point's centre; a segment's two ends (its
    frame's other axes are not part of it and are dropped: a zero axis never
    separates); a box's centre and three axes.  Half sizes are decimals already."""
    def vec(v: sg.Vec) -> sg.Vec:
        return (rational(v[0]), rational(v[1]), rational(v[2]))

    zero = Fraction(0)
    half = vec(c.half)
    if c.kind == sg.POINT:
        ident = ((Fraction(1), zero, zero), (zero, Fraction(1), zero), (zero, zero, Fraction(1)))
        return sg.Core(c.kind, vec(c.centre), ident, half)
    if c.kind == sg.SEGMENT:
        z = sg.column(c.axes, 2)
        centre, reach = vec(c.centre), vec(sg.vscale(c.half[2], z))
        h = half[2]
        unit = sg.vscale(1 / h, reach) if h else (zero, zero, zero)
        return sg.Core(c.kind, centre, ((zero, zero, unit[0]), (zero, zero, unit[1]),
                                        (zero, zero, unit[2])), half)
    axes = c.axes
    return sg.Core(c.kind, vec(c.centre), (vec(axes[0]), vec(axes[1]), vec(axes[2])), half)


class _Pairs:
    """Tests as the float pass wants them: body indices ``ta``, ``tb``, radius sums,
    prefilter reaches, kind codes (3·kind(a) + kind(b)); for the broad phase, the
    arm primitive and obstacle of each test with an obstacle (those come first, as
    :meth:`SpatialArmWorld._make_tests` makes them: ``obstacle_tests`` of them)."""

    def __init__(self, world: SpatialArmWorld, tests: tuple[_Test, ...] | list[_Test]) -> None:
        self.tests = tuple(tests)
        bodies = world._bodies
        self.ta = np.array([t.a for t in tests], dtype=np.int64)
        self.tb = np.array([t.b for t in tests], dtype=np.int64)
        self.rsum = world._radius[self.ta] + world._radius[self.tb]
        self.reach = world._bound[self.ta] + world._bound[self.tb] + world.m1
        self.code = 3 * world._kind[self.ta] + world._kind[self.tb]
        obs = [max(bodies[t.a].obstacle, bodies[t.b].obstacle) for t in tests]
        self.obstacle_tests = sum(1 for o in obs if o >= 0)
        assert all(o >= 0 for o in obs[:self.obstacle_tests])
        self.obs = np.array(obs, dtype=np.int64)
        self.prim = np.array([bodies[t.a].prim if bodies[t.a].prim >= 0 and o >= 0
                              else bodies[t.b].prim for t, o in zip(tests, obs, strict=True)],
                             dtype=np.int64)


class SpatialArmWorld:
    """Forbidden = an arm primitive meets an obstacle, or (with ``self_collision``)
    primitives of two non-adjacent body links, not in ``allowed_pairs``, meet.

    Exact for the model of docs/spatial.md; the counters (cumulative) are

    * ``exact_decided``: configurations :meth:`forbidden` sent to the exact path;
    * ``exact_grasps``: configurations :meth:`grasps` (or the B_T walk) sent there;
    * ``exact_checks``: single pair or grasp tests evaluated there (at each
      precision tried).
    """

    def __init__(self, lattice: Lattice, arm: UrdfArm, *,
                 tool: tuple[float, float, float] = (0.0, 0.0, 0.0),
                 boxes: tuple[ObstacleBox, ...] = (),
                 spheres: tuple[ObstacleSphere, ...] = (),
                 self_collision: bool = True,
                 allowed_pairs: frozenset[frozenset[str]] = frozenset(),
                 broad_phase: bool = True) -> None:
        if lattice.dim != arm.n:
            raise ValueError(f"the lattice has {lattice.dim} axes, the arm {arm.n} joints")
        self.lattice, self.arm = lattice, arm
        self.tool = (float(tool[0]), float(tool[1]), float(tool[2]))
        self.boxes, self.spheres = tuple(boxes), tuple(spheres)
        self.self_collision = self_collision
        self.broad_phase = broad_phase
        self.allowed_pairs = frozenset(allowed_pairs)
        for pair in self.allowed_pairs:
            for name in pair:
                if name not in arm.links:
                    raise ValueError(f"allowed_pairs: {name!r} is not a link of the arm's body")
        self.exact_decided = 0
        self.exact_grasps = 0
        self.exact_checks = 0

        self._steps = arm.steps
        self._tool_q = tuple(exact(v) for v in self.tool)
        self._lower_q = tuple(exact(v) for v in lattice.lower)
        obstacles: list[ObstacleBox | ObstacleSphere] = [*self.boxes, *self.spheres]
        self._obstacle_kinds = ["box"] * len(self.boxes) + ["sphere"] * len(self.spheres)
        bodies = [_arm_body(arm, p) for p in range(len(arm.primitives))]
        bodies += [_obstacle_body(ob, j) for j, ob in enumerate(obstacles)]
        self._bodies = tuple(bodies)
        self._group = self._rigid_groups()
        self.self_pairs = self._make_self_pairs()
        self._scale, self._joint_size, self._rot_err, self._pos_err = self._bounds()
        self.m1, self.m2, self.m2p = sg.margins(self._scale, self._joint_size,
                                                self._rot_err, self._pos_err)

        self._prepare_arrays()
        tests = self._make_tests()
        rigid = [self._rigid(t) for t in tests]
        self._tests = tuple(t for t, r in zip(tests, rigid, strict=True) if not r)
        self._moving = _Pairs(self, self._tests)
        self._always = self._first_rigid_meeting([t for t, r in zip(tests, rigid, strict=True)
                                                  if r])

    # --- set-up -----------------------------------------------------------------------

    def _rigid_groups(self) -> tuple[int, ...]:
        """For each body link, the nearest link at or above it that a chain joint moves
        (0, the base, for links fixed to it): same group = no relative motion."""
        out: list[int] = []
        for li, s in enumerate(self._steps):
            out.append(li if s.column >= 0 or s.parent < 0 else out[s.parent])
        return tuple(out)

    def _make_self_pairs(self) -> tuple[tuple[str, str], ...]:
        if not self.self_collision:
            return ()
        arm = self.arm
        with_prims = sorted({arm.links[li] for li in arm.primitive_links},
                            key=arm.links.index)
        adjacent = {frozenset((arm.links[i], arm.links[p]))
                    for i, p in enumerate(arm.parents) if p >= 0}
        pairs = []
        for i, a in enumerate(with_prims):
            for b in with_prims[i + 1:]:
                key = frozenset((a, b))
                if key in adjacent or key in self.allowed_pairs:
                    continue
                pairs.append((min(a, b), max(a, b)))
        return tuple(sorted(pairs))

    def _make_tests(self) -> list[_Test]:
        arm = self.arm
        tests: list[_Test] = []
        n_prim = len(arm.primitives)

        def add(i: int, j: int, phrase: str, root: int | None = None) -> None:
            a, b = (i, j) if self._bodies[i].kind <= self._bodies[j].kind else (j, i)
            if root is None:
                root = self._lowest_common(self._link_of(a), self._link_of(b))
            tests.append(_Test(a, b, phrase, root))

        for p in range(n_prim):
            link = arm.primitives[p].link
            for j, kind in enumerate(self._obstacle_kinds):  # root: the base, link 0
                add(p, n_prim + j, f"link {link!r} meets obstacles[{j}] ({kind})", 0)
        for a, b in self.self_pairs:
            for p in range(n_prim):
                if arm.primitives[p].link != a:
                    continue
                for q in range(n_prim):
                    if arm.primitives[q].link == b:
                        add(p, q, f"links {a!r} and {b!r} meet")
        return tests

    def _link_of(self, body: int) -> int:
        prim = self._bodies[body].prim
        return self.arm.primitive_links[prim] if prim >= 0 else 0

    def _rigid(self, t: _Test) -> bool:
        """The pair's two bodies never move relative to each other."""
        return self._group[self._link_of(t.a)] == self._group[self._link_of(t.b)]

    def _lowest_common(self, la: int, lb: int) -> int:
        """The lowest common ancestor of two body links (an obstacle counts as the base,
        link 0): the frame a pair is judged in, so that its relative pose is built only
        from the steps between the root and the two links."""
        above = set()
        at = la
        while at >= 0:
            above.add(at)
            at = self._steps[at].parent
        at = lb
        while at not in above:
            at = self._steps[at].parent
        return at

    def _bounds(self) -> tuple[float, float, float, float]:
        """(S, V, E_R, E_T) for :func:`reference.spatial_geometry.margins`: S bounds
        every coordinate and radius the geometry meets, V is the sum of |joint values|
        and the number of steps; E_R bounds ‖R̃ − R‖_F and E_T bounds |p̃ − p| for every
        float rotation and origin of a link, a primitive, a walk frame or the tool point
        (docs/spatial.md, "Deciding exactly"; u = 2⁻⁵³).  Why they are bounds:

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
        lat = self.lattice
        u = sg.U
        qmax = [max(abs(lo), abs(hi)) for lo, hi in zip(lat.lower, lat.upper, strict=True)]
        dq = [8.0 * u * (abs(lo) + abs(hi)) + _TINY
              for lo, hi in zip(lat.lower, lat.upper, strict=True)]
        reach = rot = pos = 0.0
        for s in self._steps:
            a = _norm(s.origin[:3, 3])
            reach += a
            pos += u * a + _TINY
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
        products = 3 * len(self._steps) + 3
        rot += 10.0 * u * products + 2.0 * u  # a primitive's own rpy
        arm_part = max((_norm(o[:3, 3]) + b.bound for o, b in
                        zip(self.arm.primitive_origins, self._bodies, strict=False)),
                       default=0.0)
        prim_shift = max((u * _norm(o[:3, 3]) for o in self.arm.primitive_origins),
                         default=0.0)
        obst = max((_norm([nearest_float(c) for c in b.centre_q]) + b.bound
                    for b in self._bodies if b.obstacle >= 0), default=0.0)
        tool = _norm(self.tool)
        scale = reach + arm_part + obst + tool
        pos += prim_shift + u * tool + _TINY + rot * scale
        pos += 24.0 * u * max(scale, 1.0) * products
        return scale, sum(qmax) + len(self._steps), 1.01 * rot, 1.01 * pos

    def _prepare_arrays(self) -> None:
        bodies = self._bodies
        self._n_prim = len(self.arm.primitives)
        self._half = np.array([b.half for b in bodies], dtype=np.float64).reshape(-1, 3)
        self._radius = np.array([b.radius for b in bodies], dtype=np.float64)
        self._bound = np.array([b.bound for b in bodies], dtype=np.float64)
        self._kind = np.array([b.kind for b in bodies], dtype=np.int64)
        obs = [b for b in bodies if b.obstacle >= 0]
        self._obs_centre = np.array([[float(c) for c in b.centre_q] for b in obs],
                                    dtype=np.float64).reshape(-1, 3)
        # the broad phase's obstacle boxes (O, 2, 3): the box itself, or the sphere's
        # centre ± radius, widened by m1 (far beyond the rounding of these few floats)
        ext = self._half[self._n_prim:] + self._radius[self._n_prim:, None]
        grow = ext + self.m1
        self._obs_box = np.stack([self._obs_centre - grow, self._obs_centre + grow], axis=1)

    # --- exact machinery --------------------------------------------------------------

    def _values(self, k: Point) -> list[Fraction]:
        return [lo + int(i) * s for lo, i, s in zip(self._lower_q, k, self.lattice.steps,
                                                      strict=True)]

    def _core(self, poses: _Poses, body: int) -> sg.Core:
        f = poses.f
        b = self._bodies[body]
        half = (f.num(b.half_q[0]), f.num(b.half_q[1]), f.num(b.half_q[2]))
        if b.prim < 0:
            ident, _ = poses.identity()
            c = (f.num(b.centre_q[0]), f.num(b.centre_q[1]), f.num(b.centre_q[2]))
            return sg.Core(b.kind, c, ident, half)
        link = poses.pose(self.arm.primitive_links[b.prim])
        rot, centre = _compose(link, poses.origin(self.arm.primitive_exact_origins[b.prim]))
        return sg.Core(b.kind, centre, rot, half)

    def _judge(self, poses: _Poses, t: _Test) -> sg.Tri:
        f = poses.f
        assert isinstance(f, sg.Field)
        self.exact_checks += 1
        r = f.num(self._bodies[t.a].radius_q) + f.num(self._bodies[t.b].radius_q)
        return sg.exact_meet(f, self._core(poses, t.a), self._core(poses, t.b), r * r)

    def _judge_rational(self, poses: _Poses, t: _Test) -> bool:
        """Step 3: the cores rebuilt exactly; decided in Fractions when every number
        describing them is rational, else :class:`NotRational`."""
        self.exact_checks += 1
        f = sg.Field(True)
        a = _rational_core(self._core(poses, t.a))
        b = _rational_core(self._core(poses, t.b))
        r = self._bodies[t.a].radius_q + self._bodies[t.b].radius_q
        return bool(sg.exact_meet(f, a, b, r * r))

    def _exact_any(self, values: list[Fraction], tests: list[_Test],
                   where: str) -> _Test | None:
        """The first of ``tests`` that meets (None if none does), decided exactly, each
        in the frame of its root link."""
        todo = list(tests)
        prec = START_PRECISION
        while todo and prec <= MAX_PRECISION:
            with ctx.workprec(prec):
                field = sg.Field(False)
                poses: dict[int, _Poses] = {}
                keep = []
                for t in todo:
                    if t.root not in poses:
                        poses[t.root] = _Poses(field, self._steps, values, t.root)
                    v = self._judge(poses[t.root], t)
                    if v is True:
                        return t
                    if v is None:
                        keep.append(t)
                todo = keep
            prec *= 2
        exact: dict[int, _Poses] = {}
        for t in todo:
            if t.root not in exact:
                exact[t.root] = _Poses(ExactField(), self._steps, values, t.root)
            try:
                v = self._judge_rational(exact[t.root], t)
            except sg.NotRational:
                raise UndecidedSign(
                    f"urdf arm: {where} cannot be decided ({t.phrase}? {MAX_PRECISION} "
                    "bits do not tell, and the cores are not rational)") from None
            if v:
                return t
        return None

    def _first_rigid_meeting(self, tests: list[_Test]) -> str | None:
        """The phrase of the first of the rigid ``tests`` that meets, or None.

        Their answer is the same at every configuration (exactly), so the float pass
        at one lattice point (index 0) gives it where it is sure: its margins hold at
        every point.  Only the pairs it leaves open go to the exact path (with many
        obstacles most base-fixed pairs are plainly apart).  Without ``broad_phase``
        every one goes to the exact path, as before."""
        if not tests:
            return None
        if self.broad_phase:
            pairs = _Pairs(self, tests)
            row = np.zeros((1, self.lattice.dim), dtype=np.int64)
            _, hits, unsure = self._float_pass(row, pairs, np.arange(len(tests)), every=True)
        else:
            hits = np.zeros((1, len(tests)), dtype=bool)
            unsure = ~hits
        zero = [Fraction(0)] * self.arm.n  # unused: no chain joint moves inside a group
        for i, t in enumerate(tests):
            if hits[0, i] or (unsure[0, i] and self._exact_any(
                    zero, [t], "every configuration") is not None):
                return t.phrase
        return None

    # --- float pass -------------------------------------------------------------------

    def _poses(self, pts: IntArray) -> FloatArray:
        """The arm primitives' float poses (N, P, 4, 4); inf or NaN, quietly, where a
        value overflows (the float pass leaves such a row to the exact path)."""
        with np.errstate(over="ignore", invalid="ignore"):
            out: FloatArray = self.arm.primitive_poses(self.lattice.values(pts))
        return out

    def _frames(self, poses: FloatArray, bodies: IntArray
                ) -> tuple[FloatArray, FloatArray, IntArray]:
        """Centres (N, C, 3) and rotations (N, C, 3, 3), float64, of the arm's
        primitives and of the obstacles among ``bodies``, and ``where``: each body's
        column (−1 for an obstacle left out), so that the obstacles the broad phase
        dropped cost nothing."""
        n, np_ = poses.shape[0], self._n_prim
        obs = np.unique(bodies[bodies >= np_]) - np_
        where = np.full(len(self._bodies), -1, dtype=np.int64)
        where[:np_] = np.arange(np_)
        where[np_ + obs] = np_ + np.arange(len(obs))
        centre = np.empty((n, np_ + len(obs), 3))
        rot = np.empty((n, np_ + len(obs), 3, 3))
        centre[:, :np_] = poses[:, :, :3, 3]
        rot[:, :np_] = poses[:, :, :3, :3]
        centre[:, np_:] = self._obs_centre[obs][None]
        rot[:, np_:] = np.eye(3)
        return centre, rot, where

    def _nearby(self, poses: FloatArray) -> IntArray:
        """The broad phase: the indices of the moving tests that can meet at some of
        the rows whose poses are given: every self-collision test, and the tests of an
        arm primitive with an obstacle whose boxes are not apart.

        The primitive's box holds its float core over the rows (the centre ± |R|·half
        sizes), grown by its radius and m1; the obstacle's by m1 (``_obs_box``).  m1
        bounds how far a float core point lies from the exact one (``margins``: poses
        are off by far less), so the exact primitive and the exact obstacle lie in
        their boxes; boxes apart along an axis mean the pair is apart at every row,
        exactly, and the float and exact passes would say so.  A non-finite pose keeps
        every test."""
        pairs = self._moving
        every = np.arange(len(pairs.tests))
        if not self.broad_phase or poses.shape[0] == 0 or not pairs.obstacle_tests:
            return every
        np_ = self._n_prim
        with np.errstate(invalid="ignore", over="ignore"):
            centre = poses[:, :, :3, 3]
            ext = np.einsum("npij,pj->npi", np.abs(poses[:, :, :3, :3]), self._half[:np_])
            grow = (self._radius[:np_] + self.m1)[:, None]
            lo = (centre - ext).min(axis=0) - grow  # (P, 3)
            hi = (centre + ext).max(axis=0) + grow
        if not (np.isfinite(lo).all() and np.isfinite(hi).all()):
            return every
        k = pairs.obstacle_tests
        prim, ob = pairs.prim[:k], pairs.obs[:k]
        box = self._obs_box[ob]
        apart = ((box[:, 0] > hi[prim]) | (box[:, 1] < lo[prim])).any(axis=1)
        out: IntArray = np.concatenate([np.flatnonzero(~apart), every[k:]])
        return out

    def _float_pass(self, pts: IntArray, pairs: _Pairs, ids: IntArray, every: bool = False,
                    poses: FloatArray | None = None
                    ) -> tuple[BoolArray, BoolArray, BoolArray]:
        """For a block of rows and the tests ``pairs.tests[ids]``: (surely forbidden
        (N,), surely meeting (N, K), unsure (N, K)).  Without ``every`` a row stops at
        its first meeting test (its later tests stay False, a forbidden row has no
        unsure test); with it every test of every row is judged."""
        n, k = len(pts), len(ids)
        meets = np.zeros(n, dtype=bool)
        hits = np.zeros((n, k), dtype=bool)
        unsure = np.zeros((n, k), dtype=bool)
        if k == 0 or n == 0:
            return meets, hits, unsure
        if poses is None:
            poses = self._poses(pts)
        ta, tb = pairs.ta[ids], pairs.tb[ids]
        centre, rot, where = self._frames(poses, np.concatenate([ta, tb]))
        ca, cb = where[ta], where[tb]
        diff = centre[:, ca] - centre[:, cb]
        with np.errstate(over="ignore", invalid="ignore"):  # NaN or inf: near, judged
            reach = pairs.reach[ids][None, :]
            near = ~(np.einsum("nti,nti->nt", diff, diff) > reach * reach)
        rsum, codes = pairs.rsum[ids], pairs.code[ids]
        for code in np.unique(codes).tolist():  # the cheap kinds first
            sel = np.flatnonzero(codes == code)
            rows, cols = np.nonzero(near[:, sel] if every else near[:, sel] & ~meets[:, None])
            if len(rows) == 0:
                continue
            tid = sel[cols]
            a, b = ta[tid], tb[tid]
            meet, apart = sg.float_meet(
                code // 3, code % 3, centre[rows, ca[tid]], rot[rows, ca[tid]], self._half[a],
                centre[rows, cb[tid]], rot[rows, cb[tid]], self._half[b], rsum[tid],
                self.m1, self.m2p if code // 3 == sg.POINT else self.m2)
            meets[rows[meet]] = True
            hits[rows[meet], tid[meet]] = True
            open_ = ~meet & ~apart
            unsure[rows[open_], tid[open_]] = True
        if not every:
            unsure[meets] = False
        return meets, hits, unsure

    # --- the World protocol and the rest of the API ------------------------------------

    def forbidden(self, pts: IntArray) -> BoolArray:
        """Exact: for index rows inside X, True where the configuration is forbidden.
        With ``broad_phase`` each group of BROAD_ROWS consecutive rows is judged only
        on the tests :meth:`_nearby` keeps (the others are apart, exactly)."""
        pts = np.asarray(pts, dtype=np.int64).reshape(-1, self.lattice.dim)
        if self._always is not None:
            return np.ones(len(pts), dtype=bool)
        out = np.zeros(len(pts), dtype=bool)
        step = BROAD_ROWS if self.broad_phase and self._moving.obstacle_tests else BLOCK
        for start in range(0, len(pts), step):
            block = pts[start:start + step]
            poses = self._poses(block)
            ids = self._nearby(poses)
            meets, _, unsure = self._float_pass(block, self._moving, ids, poses=poses)
            out[start:start + len(block)] = meets
            for row in np.flatnonzero(~meets & unsure.any(axis=1)).tolist():
                self.exact_decided += 1
                k = tuple(int(v) for v in block[row])
                todo = [self._tests[i] for i in ids[np.flatnonzero(unsure[row])].tolist()]
                hit = self._exact_any(self._values(k), todo, f"configuration {list(k)}")
                out[start + row] = hit is not None
        return out

    def forbidden_exact(self, pts: IntArray) -> BoolArray:
        """:meth:`forbidden` by the exact path alone on every pair (slow: for tests;
        counts nothing)."""
        pts = np.asarray(pts, dtype=np.int64).reshape(-1, self.lattice.dim)
        saved = self.exact_checks
        out = np.array([self._always is not None or self._exact_any(
            self._values(tuple(k)), list(self._tests), f"configuration {k}") is not None
            for k in pts.tolist()], dtype=bool).reshape(len(pts))
        self.exact_checks = saved
        return out

    def explain(self, pt: Point) -> str | None:
        """What makes ``pt`` forbidden, in one phrase, or None if it is free."""
        if self._always is not None:
            return f"{self._always} (at every configuration)"
        k = tuple(int(v) for v in pt)
        row = np.array([k], dtype=np.int64)
        poses = self._poses(row)
        ids = self._nearby(poses)  # the tests left out do not meet
        _, hits, unsure = self._float_pass(row, self._moving, ids, every=True, poses=poses)
        values = self._values(k)
        for j, i in enumerate(ids.tolist()):  # the first pair that meets, in test order
            t: _Test = self._tests[int(i)]
            if hits[0, j] or (unsure[0, j] and self._exact_any(
                    values, [t], f"configuration {list(k)}") is not None):
                return t.phrase
        return None

    def tool_points(self, pts: IntArray) -> FloatArray:
        """The tool point in the base frame, (m, 3), float64 (for display)."""
        pts = np.asarray(pts, dtype=np.int64).reshape(-1, self.lattice.dim)
        with np.errstate(over="ignore", invalid="ignore"):
            tip = self.arm.tip_poses(self.lattice.values(pts))
            out: FloatArray = tip[:, :3, :3] @ np.array(self.tool) + tip[:, :3, 3]
        return out

    def _grasp_margins(self, obj: tuple[float, float, float],
                       tolerance: float) -> tuple[float, float, float]:
        """The margins of the grasp test and the B_T walk: those of the world
        (:meth:`_bounds`) with the object and the tolerance in the scale."""
        scale = self._scale + _norm(obj) + abs(float(tolerance))
        return sg.margins(scale, self._joint_size, self._rot_err, self._pos_err)

    def _grasp_float(self, tool: FloatArray, obj: tuple[float, float, float],
                     tolerance: float) -> tuple[BoolArray, BoolArray]:
        """(surely grasps, unsure) from float tool points."""
        m2 = self._grasp_margins(obj, tolerance)[2]  # a point against a point
        with np.errstate(over="ignore", invalid="ignore"):  # NaN or inf: unsure
            w = tool - np.array(obj, dtype=np.float64)
            d2 = np.einsum("ni,ni->n", w, w)
            tol = float(tolerance)
            t2 = tol * tol
            sure = d2 <= t2 - m2
            return sure, ~sure & ~(d2 > t2 + m2)

    def _grasp_exact(self, k: Point, obj: tuple[float, float, float], tolerance: float) -> bool:
        self.exact_grasps += 1
        values = self._values(k)
        tip = self.arm.links.index(self.arm.tip)
        obj_q = [exact(v) for v in obj]
        tol_q = exact(tolerance)
        prec = START_PRECISION
        while prec <= MAX_PRECISION:
            with ctx.workprec(prec):
                v = self._grasp_in(sg.Field(False), values, tip, obj_q, tol_q)
            if v is not None:
                return v
            prec *= 2
        try:
            return bool(self._grasp_in(ExactField(), values, tip, obj_q, tol_q))
        except sg.NotRational:
            raise UndecidedSign(f"urdf arm: whether configuration {list(k)} grasps cannot be "
                                f"decided ({MAX_PRECISION} bits do not tell, and the tool "
                                "point is not rational)") from None

    def _grasp_in(self, f: sg.Field | ExactField, values: list[Fraction], tip: int,
                  obj_q: list[Fraction], tol_q: Fraction) -> sg.Tri:
        """|tool point − obj| ≤ tol in balls, or (ExactField) in Fractions when the
        tool point is rational."""
        self.exact_checks += 1
        poses = _Poses(f, self._steps, values)
        rot, t = poses.pose(tip)
        tool = sg.vadd(sg.mvec(rot, (f.num(self._tool_q[0]), f.num(self._tool_q[1]),
                                     f.num(self._tool_q[2]))), t)
        if isinstance(f, ExactField):
            tool = (rational(tool[0]), rational(tool[1]), rational(tool[2]))
        w = sg.vsub(tool, (f.num(obj_q[0]), f.num(obj_q[1]), f.num(obj_q[2])))
        tol = f.num(tol_q)
        return sg.le(sg.vdot(w, w), tol * tol)

    def grasps(self, pts: IntArray, obj: tuple[float, float, float],
               tolerance: float) -> BoolArray:
        """Exact: the tool point lies within ``tolerance`` of ``obj`` (closed)."""
        pts = np.asarray(pts, dtype=np.int64).reshape(-1, self.lattice.dim)
        return self._grasps_from(pts, self.tool_points(pts), obj, tolerance)

    def _grasps_from(self, pts: IntArray, tool: FloatArray, obj: tuple[float, float, float],
                     tolerance: float) -> BoolArray:
        sure, unsure = self._grasp_float(tool, obj, tolerance)
        out = sure.copy()
        for row in np.flatnonzero(unsure).tolist():
            out[row] = self._grasp_exact(tuple(int(v) for v in pts[row]), obj, tolerance)
        return out

    # --- B_T by the pruned prefix walk (docs/spatial.md) --------------------------------

    def _walk_plan(self) -> tuple[list[int], list[FloatArray], list[float]]:
        """The chain joints' links, the fixed transforms G_0 … G_n between them (G_k
        from joint k−1's moved frame to joint k's frame; G_n on to the tip), and the
        reach R_k from joint k's frame origin to the tool point."""
        steps = self._steps
        path: list[int] = []
        at = self.arm.links.index(self.arm.tip)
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
            length += _norm(steps[li].origin[:3, 3])
            if li in chain:
                fixed.append(g)
                lengths.append(length)
                g, length = np.eye(4), 0.0
        fixed.append(g)
        lengths.append(length)
        lat = self.lattice
        slide = [max(abs(lo), abs(hi)) if steps[li].motion == "slide" else 0.0
                 for li, lo, hi in zip(chain, lat.lower, lat.upper, strict=True)]
        tool = _norm(self.tool)
        # an upper bound on the exact reach: the float lengths are within an ulp or two
        # of the decimals' (and the sums round by (steps + 2)·u at most)
        reach = [(sum(slide[k:]) + sum(lengths[k + 1:]) + tool) * (1.0 + 2.0 ** -30) + _TINY
                 for k in range(len(chain))]
        return chain, fixed, reach

    def grasp_targets(self, obj: tuple[float, float, float], tolerance: float) -> list[Point]:
        """Every lattice point that grasps ``obj``, in lexicographic order, found by
        walking joint prefixes and dropping those that cannot reach (docs/spatial.md,
        "B_T without a full scan"): after joints 1…k are fixed, the origin of joint
        k+1's frame is fixed and the tool point lies within R_k of it; a prefix is
        dropped only when it is farther than R_k + tolerance by more than the float
        margin.  The full points left are judged by :meth:`grasps` (exactly)."""
        chain, fixed, reach = self._walk_plan()
        lat = self.lattice
        objv = np.array(obj, dtype=np.float64)
        m1 = self._grasp_margins(obj, tolerance)[0]
        tol = float(tolerance)
        found: list[Point] = []
        prefixes = np.zeros((1, 0), dtype=np.int64)
        poses = np.eye(4)[None]
        with np.errstate(over="ignore", invalid="ignore"):  # inf, NaN: kept, judged exactly
            motions = [step_motions(self._steps[li], lat.lower[k] + np.arange(
                lat.points[k], dtype=np.float64) * lat.steps_f[k])
                for k, li in enumerate(chain)]
            for rows, frames in self._walk(0, prefixes, poses, chain, fixed, reach, motions,
                                           objv, tol, m1):
                tool = frames[:, :3, :3] @ np.array(self.tool) + frames[:, :3, 3]
                ok = self._grasps_from(rows, tool, obj, tolerance)
                found.extend(tuple(int(v) for v in r) for r in rows[ok])
        return found

    def _walk(self, k: int, prefixes: IntArray, poses: FloatArray, chain: list[int],
              fixed: list[FloatArray], reach: list[float], motions: list[FloatArray],
              obj: FloatArray, tol: float, m1: float) -> Iterator[tuple[IntArray, FloatArray]]:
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
            keep = ~(np.einsum("ni,ni->n", w, w) > bound * bound)
        prefixes, frames = prefixes[keep], frames[keep]
        p = len(motions[k])
        step = max(1, WALK_CHUNK // p)
        for start in range(0, len(prefixes), step):
            pre, fr = prefixes[start:start + step], frames[start:start + step]
            moved = (fr[:, None] @ motions[k][None]).reshape(-1, 4, 4)
            rows = np.concatenate([np.repeat(pre, p, axis=0),
                                   np.tile(np.arange(p, dtype=np.int64), len(pre))[:, None]],
                                  axis=1)
            yield from self._walk(k + 1, rows, moved, chain, fixed, reach, motions,
                                  obj, tol, m1)
