"""The producer's spatial world: a URDF arm among boxes, spheres, meshes (docs/spatial.md).

Ground truth for the ``urdf`` world kind.  Which configurations are forbidden, and
which grasp, is decided exactly for the model of docs/spatial.md ("Which sets meet",
"Deciding exactly"):

0. with ``broad_phase`` (the default), per group of BROAD_ROWS consecutive rows, the
   (primitive, obstacle) pairs whose boxes, widened by m1, are apart are left out
   (:meth:`SpatialArmWorld._nearby`; docs/spatial.md "Broad phase: many obstacles");
1. a float64 pass, vectorised, with a bounding-sphere prefilter; it answers a pair
   only where the answer is clear by a margin proven to bound its rounding error
   (:func:`graspcert.reference.spatial_bounds.error_bounds`, ``spatial_float.margins``),
   never on an inf or a NaN (a cylinder by the sets round it and in it:
   ``spatial_cylinder.float_cylinder``); with bounds not finite, or a scale beyond
   2²⁰⁰, it is off and every test goes to step 2;
2. the pairs it leaves open, per configuration, in python-flint ``arb`` balls, the
   poses rebuilt from the decimals (``lower + k·step`` as a Fraction), 128 to 16384 bits;
3. what is still open, exactly: the two cores are rebuilt in
   :class:`graspcert.reference.spatial_exact.ExpRoot` (cosines, sines and reciprocal roots as
   symbols, in a form unique for the number), and when every number describing them
   is rational the test is decided in Fractions;
4. else :class:`graspcert.reference.exact_trig.UndecidedSign`, naming the configuration.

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

Beside this module: ``spatial_bodies`` (obstacles, bodies, pairs), ``spatial_bounds``,
``spatial_poses``, ``spatial_grasp`` (B_T) and the kernels (``spatial_float``;
``spatial_geometry``, ``spatial_mesh_exact``, ``spatial_cylinder`` rigorously).
"""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import numpy.typing as npt
from flint import ctx

from graspcert.reference import spatial_float as sf
from graspcert.reference import spatial_geometry as sg
from graspcert.reference.exact_trig import MAX_PRECISION, START_PRECISION, UndecidedSign
from graspcert.reference.lattice import IntArray, Lattice, Point, exact
from graspcert.reference.spatial_bodies import (
    KIND_WORDS,
    Meeting,
    ObstacleBox,
    ObstacleCylinder,
    ObstacleMesh,
    ObstaclePosedBox,
    ObstacleSphere,
    PairTest,
    arm_body,
    obstacle_arrays,
    obstacle_body,
)
from graspcert.reference.spatial_bounds import error_bounds
from graspcert.reference.spatial_cylinder import CYLINDER, float_cylinder
from graspcert.reference.spatial_exact import ExactField
from graspcert.reference.spatial_grasp import Nearest, grasp_targets, grasps_from
from graspcert.reference.spatial_mesh import MESH, mesh_core, mesh_mesh
from graspcert.reference.spatial_mesh_exact import MeshCore, exact_pair, rational_pose
from graspcert.reference.spatial_poses import Poses, compose
from graspcert.reference.urdf_arm import UrdfArm

__all__ = ["BLOCK", "BROAD_ROWS", "Meeting", "ObstacleBox", "ObstacleCylinder", "ObstacleMesh",
           "ObstaclePosedBox", "ObstacleSphere", "SpatialArmWorld"]

BoolArray = npt.NDArray[np.bool_]
FloatArray = npt.NDArray[np.float64]

BLOCK = 1 << 12  # configurations judged together by the float pass
BROAD_ROWS = 256  # consecutive rows that share one broad-phase query (as reference.world)


class _Pairs:
    """Tests as the float pass wants them: body indices ``ta``, ``tb``, radius sums,
    prefilter reaches, kind codes (8·kind(a) + kind(b)); for the broad phase, the
    arm primitive and obstacle of each test with an obstacle (those come first, as
    :meth:`SpatialArmWorld._make_tests` makes them: ``obstacle_tests`` of them)."""

    def __init__(self, world: SpatialArmWorld,
                 tests: tuple[PairTest, ...] | list[PairTest]) -> None:
        self.tests = tuple(tests)
        bodies = world._bodies
        self.ta = np.array([t.a for t in tests], dtype=np.int64)
        self.tb = np.array([t.b for t in tests], dtype=np.int64)
        self.rsum = world._radius[self.ta] + world._radius[self.tb]
        self.reach = world._bound[self.ta] + world._bound[self.tb] + world.m1
        self.code = 8 * world._kind[self.ta] + world._kind[self.tb]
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

    * ``judged``, ``exact_decided``: configurations :meth:`forbidden` was asked
      about, and sent to the exact path; ``exact_grasps``: those :meth:`grasps` (or
      the B_T walk) sent there; ``exact_checks``: pair or grasp tests evaluated there
      (at each precision); ``mesh_entries``, ``mesh_open``: (configuration, pair with
      a mesh) entries the float pass judged, and left open.
    """

    def __init__(self, lattice: Lattice, arm: UrdfArm, *,
                 tool: tuple[float, float, float] = (0.0, 0.0, 0.0),
                 boxes: tuple[ObstacleBox | ObstaclePosedBox, ...] = (),
                 spheres: tuple[ObstacleSphere, ...] = (), meshes: tuple[ObstacleMesh, ...] = (),
                 cylinders: tuple[ObstacleCylinder, ...] = (),
                 self_collision: bool = True,
                 allowed_pairs: frozenset[frozenset[str]] = frozenset(),
                 broad_phase: bool = True, numbers: tuple[int, ...] = ()) -> None:
        if lattice.dim != arm.n:
            raise ValueError(f"the lattice has {lattice.dim} axes, the arm {arm.n} joints")
        self.lattice, self.arm = lattice, arm
        self.tool = (float(tool[0]), float(tool[1]), float(tool[2]))
        self.boxes, self.spheres = tuple(boxes), tuple(spheres)
        self.meshes, self.cylinders = tuple(meshes), tuple(cylinders)
        self.self_collision = self_collision
        self.broad_phase = broad_phase
        self.allowed_pairs = frozenset(allowed_pairs)
        for pair in self.allowed_pairs:
            for name in pair:
                if name not in arm.links:
                    raise ValueError(f"allowed_pairs: {name!r} is not a link of the arm's body")
        self.exact_decided = self.exact_grasps = self.exact_checks = self.judged = 0
        self.mesh_entries = self.mesh_open = 0

        self._steps = arm.steps
        self._lower_q = tuple(exact(v) for v in lattice.lower)
        obstacles = [*self.boxes, *self.spheres, *self.meshes, *self.cylinders]
        self._obstacle_kinds = [KIND_WORDS[type(ob)] for ob in obstacles]
        self.obstacle_numbers = numbers or tuple(range(len(obstacles)))  # as the scenario has
        bodies = [arm_body(arm, p) for p in range(len(arm.primitives))]
        bodies += [obstacle_body(ob, j) for j, ob in enumerate(obstacles)]
        self._bodies = tuple(bodies)
        self._group = self._rigid_groups()
        self.self_pairs = self._make_self_pairs()
        self.error_bounds = error_bounds(lattice, arm, self._bodies, self.tool)
        self.m1, self.m2, self.m2p = sf.margins(*self.error_bounds)

        self._prepare_arrays()
        tests = self._make_tests()
        rigid = [self._rigid(t) for t in tests]
        self._tests = tuple(t for t, r in zip(tests, rigid, strict=True) if not r)
        self._moving = _Pairs(self, self._tests)
        self._rigid_tests = [t for t, r in zip(tests, rigid, strict=True) if r]
        self._always = self._first_rigid_meeting(self._rigid_tests)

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

    def _make_tests(self) -> list[PairTest]:
        arm = self.arm
        tests: list[PairTest] = []
        n_prim = len(arm.primitives)

        def add(i: int, j: int, phrase: str, root: int | None = None) -> None:
            a, b = (i, j) if self._bodies[i].kind <= self._bodies[j].kind else (j, i)
            if root is None:
                root = self._lowest_common(self._link_of(a), self._link_of(b))
            tests.append(PairTest(a, b, phrase, root))

        for p in range(n_prim):
            link = arm.primitives[p].link
            for j, kind in enumerate(self._obstacle_kinds):  # root: the base, link 0
                add(p, n_prim + j, f"link {link!r} meets obstacles[{self.obstacle_numbers[j]}] "
                    f"({kind})", 0)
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

    def _rigid(self, t: PairTest) -> bool:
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

    def _prepare_arrays(self) -> None:
        bodies = self._bodies
        self._n_prim = len(self.arm.primitives)
        self._half = np.array([b.half for b in bodies], dtype=np.float64).reshape(-1, 3)
        self._radius = np.array([b.radius for b in bodies], dtype=np.float64)
        self._bound = np.array([b.bound for b in bodies], dtype=np.float64)
        self._kind = np.array([b.kind for b in bodies], dtype=np.int64)
        self._obs_centre, self._obs_rot, self._obs_box = obstacle_arrays(
            bodies, self._n_prim, self.m1)  # centres, turns, the broad phase's boxes

    # --- exact machinery --------------------------------------------------------------

    def exact_values(self, k: Point) -> list[Fraction]:
        """The joint values of the lattice point ``k``, exactly: lower + k·step."""
        return [lo + int(i) * s for lo, i, s in zip(self._lower_q, k, self.lattice.steps,
                                                      strict=True)]

    def _core(self, poses: Poses, body: int) -> sg.Core | MeshCore:
        f = poses.f
        b = self._bodies[body]
        if b.prim < 0:  # an obstacle: its centre and its turn, as given (rows)
            turn = tuple((f.num(r[0]), f.num(r[1]), f.num(r[2])) for r in b.rot_q)
            rot = (turn[0], turn[1], turn[2])
            centre = (f.num(b.centre_q[0]), f.num(b.centre_q[1]), f.num(b.centre_q[2]))
        else:
            link = poses.pose(self.arm.primitive_links[b.prim])
            rot, centre = compose(link, poses.origin(self.arm.primitive_exact_origins[b.prim]))
        if b.mesh is not None:
            return MeshCore(b.mesh, centre, rot)
        return sg.Core(b.kind, centre, rot, (f.num(b.half_q[0]), f.num(b.half_q[1]),
                                             f.num(b.half_q[2])))

    def _judge(self, poses: Poses, t: PairTest) -> sg.Tri:
        f = poses.f
        assert isinstance(f, sg.Field)
        self.exact_checks += 1
        r = f.num(self._bodies[t.a].radius_q) + f.num(self._bodies[t.b].radius_q)
        return exact_pair(f, self._core(poses, t.a), self._core(poses, t.b), r)

    def _judge_rational(self, poses: Poses, t: PairTest) -> bool:
        """Step 3: the cores rebuilt exactly; decided in Fractions when every number
        describing them is rational, else :class:`NotRational`."""
        self.exact_checks += 1
        f = sg.Field(True)
        a = rational_pose(self._core(poses, t.a))
        b = rational_pose(self._core(poses, t.b))
        r = self._bodies[t.a].radius_q + self._bodies[t.b].radius_q
        got = exact_pair(f, a, b, r)
        if got is None:  # a parity whose every ray meets an edge exactly
            raise sg.NotRational("a mesh's parity")
        return got

    def _exact_any(self, values: list[Fraction], tests: list[PairTest],
                   where: str) -> PairTest | None:
        """The first of ``tests`` that meets (None if none does), decided exactly, each
        in the frame of its root link."""
        todo = list(tests)
        prec = START_PRECISION
        while todo and prec <= MAX_PRECISION:
            with ctx.workprec(prec):
                field = sg.Field(False)
                poses: dict[int, Poses] = {}
                keep = []
                for t in todo:
                    if t.root not in poses:
                        poses[t.root] = Poses(field, self._steps, values, t.root)
                    v = self._judge(poses[t.root], t)
                    if v is True:
                        return t
                    if v is None:
                        keep.append(t)
                todo = keep
            prec *= 2
        exact: dict[int, Poses] = {}
        for t in todo:
            if t.root not in exact:
                exact[t.root] = Poses(ExactField(), self._steps, values, t.root)
            try:
                v = self._judge_rational(exact[t.root], t)
            except sg.NotRational:
                raise UndecidedSign(
                    f"urdf arm: {where} cannot be decided ({t.phrase}? {MAX_PRECISION} "
                    "bits do not tell, and the cores are not rational)") from None
            if v:
                return t
        return None

    def _first_rigid_meeting(self, tests: list[PairTest]) -> str | None:
        met = self._rigid_meetings(tests, first=True)
        return met[0].phrase if met else None

    def _rigid_meetings(self, tests: list[PairTest], first: bool = False) -> list[PairTest]:
        """The rigid ``tests`` that meet (only the first with ``first``), in test order.

        Their answer is the same at every configuration (exactly), so the float pass
        at one lattice point (index 0) gives it where it is sure: its margins hold at
        every point.  Only the pairs it leaves open go to the exact path (with many
        obstacles most base-fixed pairs are plainly apart).  Without ``broad_phase``
        every one goes to the exact path, as before."""
        if not tests:
            return []
        if self.broad_phase:
            pairs = _Pairs(self, tests)
            row = np.zeros((1, self.lattice.dim), dtype=np.int64)
            _, hits, unsure = self._float_pass(row, pairs, np.arange(len(tests)), every=True)
        else:
            hits = np.zeros((1, len(tests)), dtype=bool)
            unsure = ~hits
        zero = [Fraction(0)] * self.arm.n  # unused: no chain joint moves inside a group
        out = []
        for i, t in enumerate(tests):
            if hits[0, i] or (unsure[0, i] and self._exact_any(
                    zero, [t], "every configuration") is not None):
                out.append(t)
                if first:
                    break
        return out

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
        rot[:, np_:] = self._obs_rot[obs][None]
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
            if code % 8 == CYLINDER:  # by the sets round it and in it (spatial_cylinder)
                meet, apart = float_cylinder(
                    code // 8, centre[rows, ca[tid]], rot[rows, ca[tid]], self._half[a],
                    centre[rows, cb[tid]], rot[rows, cb[tid]], self._half[b],
                    self._radius[a], self.m1, self.m2, self.m2p)
            elif code % 8 == MESH:
                meet, apart = self._float_mesh(code // 8, rows, tid, a, b, centre, rot, ca, cb)
            else:
                meet, apart = sf.float_meet(
                    code // 8, code % 8, centre[rows, ca[tid]], rot[rows, ca[tid]],
                    self._half[a], centre[rows, cb[tid]], rot[rows, cb[tid]], self._half[b],
                    rsum[tid], self.m1, self.m2p if code // 8 == sf.POINT else self.m2)
            meets[rows[meet]] = True
            hits[rows[meet], tid[meet]] = True
            open_ = ~meet & ~apart
            unsure[rows[open_], tid[open_]] = True
        if not every:
            unsure[meets] = False
        return meets, hits, unsure

    def _float_mesh(self, kind_a: int, rows: IntArray, tid: IntArray, a: IntArray, b: IntArray,
                    centre: FloatArray, rot: FloatArray, ca: IntArray, cb: IntArray
                    ) -> tuple[BoolArray, BoolArray]:
        """The float pass of entries whose second body is a mesh, pair by pair."""
        meet = np.zeros(len(rows), dtype=bool)
        apart = np.zeros(len(rows), dtype=bool)
        for t in np.unique(tid).tolist():
            at = np.flatnonzero(tid == t)
            ia, ib = int(a[at[0]]), int(b[at[0]])
            r, c_a, c_b = rows[at], ca[t], cb[t]
            mb, other = self._bodies[ib].mesh, self._bodies[ia].mesh
            assert mb is not None and (other is not None or kind_a != MESH)
            if other is not None:
                m, ap = mesh_mesh(other, rot[r, c_a], centre[r, c_a], mb, rot[r, c_b],
                                  centre[r, c_b], self.m1)
            else:
                m, ap = mesh_core(mb, rot[r, c_b], centre[r, c_b], kind_a, centre[r, c_a],
                                  rot[r, c_a], self._half[ia], float(self._radius[ia]), self.m1)
            meet[at], apart[at] = m, ap
        self.mesh_entries += len(rows)
        self.mesh_open += int((~meet & ~apart).sum())
        return meet, apart

    # --- the World protocol and the rest of the API ------------------------------------

    def forbidden(self, pts: IntArray) -> BoolArray:
        """Exact: for index rows inside X, True where the configuration is forbidden.
        With ``broad_phase`` each group of BROAD_ROWS consecutive rows is judged only
        on the tests :meth:`_nearby` keeps (the others are apart, exactly)."""
        pts = np.asarray(pts, dtype=np.int64).reshape(-1, self.lattice.dim)
        self.judged += len(pts)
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
                hit = self._exact_any(self.exact_values(k), todo, f"configuration {list(k)}")
                out[start + row] = hit is not None
        return out

    def forbidden_exact(self, pts: IntArray) -> BoolArray:
        """:meth:`forbidden` by the exact path alone on every pair (slow: for tests;
        counts nothing)."""
        pts = np.asarray(pts, dtype=np.int64).reshape(-1, self.lattice.dim)
        saved = self.exact_checks
        out = np.array([self._always is not None or self._exact_any(
            self.exact_values(tuple(k)), list(self._tests), f"configuration {k}") is not None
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
        values = self.exact_values(k)
        for j, i in enumerate(ids.tolist()):  # the first pair that meets, in test order
            t: PairTest = self._tests[int(i)]
            if hits[0, j] or (unsure[0, j] and self._exact_any(
                    values, [t], f"configuration {list(k)}") is not None):
                return t.phrase
        return None

    def meetings(self, pt: Point) -> list[Meeting]:
        """Every pair that meets at ``pt``, one per phrase, in test order: first those
        that meet at every configuration, then the others (empty if ``pt`` is free)."""
        out: dict[str, Meeting] = {}

        def note(t: PairTest, always: bool) -> None:
            phrase = t.phrase + (" (at every configuration)" if always else "")
            a, b = self._bodies[t.a], self._bodies[t.b]
            links = None
            if a.prim >= 0 and b.prim >= 0:
                la, lb = self.arm.primitives[a.prim].link, self.arm.primitives[b.prim].link
                links = (min(la, lb), max(la, lb))
            out.setdefault(t.phrase, Meeting(phrase, links))

        for t in self._rigid_meetings(self._rigid_tests):
            note(t, True)
        k = tuple(int(v) for v in pt)
        row = np.array([k], dtype=np.int64)
        poses = self._poses(row)
        ids = self._nearby(poses)
        _, hits, unsure = self._float_pass(row, self._moving, ids, every=True, poses=poses)
        values = self.exact_values(k)
        for j, i in enumerate(ids.tolist()):
            u: PairTest = self._tests[int(i)]
            if u.phrase in out:
                continue
            if hits[0, j] or (unsure[0, j] and self._exact_any(
                    values, [u], f"configuration {list(k)}") is not None):
                note(u, False)
        return list(out.values())

    def tool_points(self, pts: IntArray) -> FloatArray:
        """The tool point in the base frame, (m, 3), float64 (for display)."""
        pts = np.asarray(pts, dtype=np.int64).reshape(-1, self.lattice.dim)
        with np.errstate(over="ignore", invalid="ignore"):
            tip = self.arm.tip_poses(self.lattice.values(pts))
            out: FloatArray = tip[:, :3, :3] @ np.array(self.tool) + tip[:, :3, 3]
        return out

    def grasps(self, pts: IntArray, obj: tuple[float, float, float],
               tolerance: float) -> BoolArray:
        """Exact: the tool point lies within ``tolerance`` of ``obj`` (closed;
        ``reference/spatial_grasp.py``)."""
        pts = np.asarray(pts, dtype=np.int64).reshape(-1, self.lattice.dim)
        return grasps_from(self, pts, self.tool_points(pts), obj, tolerance)

    def grasp_targets(self, obj: tuple[float, float, float], tolerance: float,
                      near: Nearest | None = None) -> list[Point]:
        """Every lattice point that grasps ``obj``, in lexicographic order, by the pruned
        walk of the joint prefixes (:func:`graspcert.reference.spatial_grasp.grasp_targets`;
        ``near`` is told how near the tool point came)."""
        return grasp_targets(self, obj, tolerance, near)

