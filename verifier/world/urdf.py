"""Ground truth for the ``urdf`` world: a spatial serial arm among boxes, spheres, meshes.

The verifier's own judgement of docs/spatial.md ("Which sets meet", "Deciding
exactly"), written apart from the producer: the arm comes from
:mod:`graspcert.verifier.world.urdf_reader`; the exact numbers are
:mod:`graspcert.verifier.world.urdf_numbers`, the pair kernels (exact and float64)
:mod:`graspcert.verifier.world.urdf_pairs`, B_T of an object
:mod:`graspcert.verifier.world.urdf_grasps`. Here: the world (its primitives, pairs and float
margins), the exact poses, the decision sequence below and the grasp tests.

**The sets.**  Every collision primitive is a *core* grown by a radius: a point (URDF
sphere, obstacle sphere), a segment (a URDF cylinder, judged as its capsule: the
segment from z = -length/2 to +length/2 of its frame), or a box (a URDF box in its
frame; an obstacle box axis-aligned, or at a pose turned by its quaternion's exact
rational rotation), r = 0 for boxes; a mesh (an arm's, or an obstacle's at its pose) is its
solid.  Two meet iff their cores' distance is <= r1 + r2; touching meets.  A configuration is
FORBIDDEN iff an arm primitive meets an obstacle, or (self-collision) primitives of two
links meet that are distinct, not joined by one joint, and not an allowed pair.

**Deciding exactly** (docs/spatial.md, invariant 11):

0. the broad phase (:meth:`SpatialWorld._near_pairs`, docs/spatial.md "Broad phase:
   many obstacles"): per group of BROAD_ROWS consecutive rows, the (primitive,
   obstacle) pairs whose widened boxes are apart are dropped, being apart exactly;
1. float64, vectorised, behind a bounding sphere prefilter: a pair is settled only
   beyond the margin (:mod:`graspcert.verifier.world.urdf_bound`, the float error of every
   core point) plus the rounding of the distance itself, else it stays open;
2. the open pairs of a configuration in intervals (``mpmath.libmp.libmpi``) from the
   exact decimals (a joint value ``lower + k * step`` as a Fraction); 128 bits, then
3. the cores rebuilt exactly (:class:`graspcert.verifier.world.urdf_trig.TrigSum`: cosines,
   sines, reciprocal axis lengths kept symbolically, an expansion unique for the number)
   and, if every number describing them is rational, judged in Fractions (the solver's x^
   the exact minimiser); otherwise the interval precision doubles up to PRECISION_CAP;
4. anything still open is UNSURE (counted; the first KEEP_UNDECIDED kept).

Each pair is judged in the frame of a root link
(:class:`graspcert.verifier.world.urdf_poses.ExactPoses`): the base against an obstacle,
the lowest common ancestor of the two links for a self pair.  Mesh primitives are
:mod:`graspcert.verifier.world.urdf_mesh`'s (a float plan per row and pair, then its open
triangles and rays exactly); a cylinder obstacle's, step 1 by the box and capsule round it
and a box in it (``urdf_pairs.f_cylinder``), then :mod:`graspcert.verifier.world.urdf_cylinder`.
The rational step comes after one interval pass: it spares an exact touch every precision.
"""

from __future__ import annotations

import math
from collections.abc import Collection, Iterator, Sequence

import numpy as np
import numpy.typing as npt

from graspcert.verifier.lattice import Lattice, Point, distinct, exact
from graspcert.verifier.world.common import (
    BROAD_ROWS,
    CAP_BITS,
    FORBIDDEN,
    FREE,
    KEEP_UNDECIDED,
    START_BITS,
    TOLERANCE,
    UNSURE,
    Floats,
    IntRows,
    Verdicts,
    joint_values,
)
from graspcert.verifier.world.urdf_bound import SCALE_CAP, float_bound
from graspcert.verifier.world.urdf_cylinder import CYLINDER
from graspcert.verifier.world.urdf_mesh import (
    MESH,
    FloatMesh,
    Plan,
    batch_status,
    exact_decide,
    float_plan,
    full_plan,
    mesh_cylinder,
    place,
)
from graspcert.verifier.world.urdf_mesh_exact import ExactMesh
from graspcert.verifier.world.urdf_mesh_local import MeshIndex, meshes_apart
from graspcert.verifier.world.urdf_mesh_read import MeshShape
from graspcert.verifier.world.urdf_numbers import (
    angle_bits,
    dot,
    sgn,
    sub,
)
from graspcert.verifier.world.urdf_pairs import (
    BOX,
    POINT,
    SEGMENT,
    Core,
    exact_test,
    f_bb,
    f_cylinder,
    f_pb,
    f_ps,
    f_sb,
    f_ss,
    fdot,
    obstacle_cores,
)
from graspcert.verifier.world.urdf_poses import ExactPoses
from graspcert.verifier.world.urdf_reader import SpatialArm
from graspcert.verifier.world.urdf_trig import NotRational

ROUNDING = 1e-11  # float64 pass: bound on the rounding of a distance, relative to scale
PRECISION_CAP = CAP_BITS  # interval bits before a test is undecided
CHUNK = 4096  # configurations per float batch

_ExactPoses = ExactPoses  # the exact poses (verifier.world.urdf_poses), as tests name them
SHAPES = {"sphere": POINT, "cylinder": SEGMENT, "box": BOX, "mesh": MESH}

Mask = npt.NDArray[np.bool_]
Vec3 = tuple[float, float, float]


# =============================================================== the world


Box3 = tuple[Vec3, Vec3]
Sphere3 = tuple[Vec3, float]
Posed3 = tuple[tuple[float, ...], tuple[float, ...], tuple[float, ...]]  # size, at, wxyz
Meshed3 = tuple[MeshShape, tuple[float, ...], tuple[float, ...]]  # shape, at, wxyz


class SpatialWorld:
    """A spatial arm (docs/spatial.md) among boxes (axis-aligned or posed), spheres, meshes, decided
    exactly (module docstring).  Counters as :class:`graspcert.verifier.world.PlanarArmWorld`:
    ``exact_decided`` (configurations and grasp tests the exact path settled),
    ``undecided_count`` and ``undecided`` (the first KEEP_UNDECIDED rows left UNSURE);
    they count evaluations and live on the instance."""

    def __init__(self, arm: SpatialArm, lattice: Lattice, *, tool: Vec3,
                 boxes: Sequence[Box3], spheres: Sequence[Sphere3], self_collision: bool,
                 allowed_pairs: Collection[frozenset[str]], broad_phase: bool = True,
                 posed: Sequence[Posed3] = (), meshes: Sequence[Meshed3] = (),
                 cylinders: Sequence[Posed3] = ()) -> None:
        self.arm = arm
        self.broad_phase = broad_phase
        self.lattice = lattice
        self.tool = np.array(tool, dtype=np.float64)
        self.q_tool = [exact(x) for x in tool]
        self.tip_index = arm.links.index(arm.tip)
        self.exact_decided = 0
        self.undecided_count = 0
        self.undecided: list[Point] = []
        n_arm = len(arm.bodies)
        kinds, radii, halves = [], [], []
        for b in arm.bodies:
            kind = SHAPES[b.shape]
            kinds.append(kind)
            if kind == POINT:
                radii.append(b.size[0])
                halves.append((0.0, 0.0, 0.0))
            elif kind == SEGMENT:
                radii.append(b.size[0])
                halves.append((0.0, 0.0, b.size[1] / 2))
            else:
                radii.append(0.0)
                halves.append((b.size[0] / 2, b.size[1] / 2, b.size[2] / 2))
        # the obstacles (boxes, posed boxes, spheres, meshes): float and exact cores, turns
        obs = obstacle_cores(boxes, posed, spheres, meshes, cylinders)  # (r, length), at, q
        kinds += obs.kinds
        radii += obs.radii
        halves += obs.halves
        self.q_obstacles: list[Core] = [(MESH, ExactMesh(d[0], d[2], d[1]), r) if k == MESH
                                        else (k, d, r) for k, d, r in obs.exact]
        self.obs_rot = obs.turns
        self.n_arm = n_arm
        self.kind = np.array(kinds, dtype=np.int64)
        self.radius = np.array(radii, dtype=np.float64)
        self.half = np.array(halves, dtype=np.float64).reshape(-1, 3)
        self.obs_centre = obs.centres
        ext = np.where(self.kind == SEGMENT, self.half[:, 2],
                       np.where(self.kind >= BOX, np.linalg.norm(self.half, axis=1), 0.0))
        self.rho = self.radius + ext  # bounding sphere radius about the core's centre
        # the pairs tested: every arm primitive with every obstacle, and the self pairs
        pairs: list[tuple[int, int]] = [(i, n_arm + o) for i in range(n_arm)
                                        for o in range(len(obs.kinds))]
        allowed = {frozenset(p) for p in allowed_pairs}
        self.self_pairs = 0
        if self_collision:
            for i in range(n_arm):
                for j in range(i + 1, n_arm):
                    la, lb = arm.bodies[i].link, arm.bodies[j].link
                    key = frozenset((la, lb))
                    if la != lb and key not in arm.adjacent and key not in allowed:
                        pairs.append((i, j))
                        self.self_pairs += 1
        pairs = [(i, j) if self.kind[i] <= self.kind[j] else (j, i) for i, j in pairs]
        self.pi = np.array([p[0] for p in pairs], dtype=np.int64)
        self.pj = np.array([p[1] for p in pairs], dtype=np.int64)
        self.prho = self.rho[self.pi] + self.rho[self.pj]
        self.root = np.array([self._common(i, j) for i, j in pairs], dtype=np.int64)
        self.psum = self.radius[self.pi] + self.radius[self.pj]
        ids: dict[float, int] = {}  # a number per radius (a NaN one each), to group cores
        self.rid = np.array([ids.setdefault(r, len(ids)) for r in self.radius.tolist()],
                            dtype=np.int64)
        self.code = 8 * self.kind[self.pi] + self.kind[self.pj]  # the pair's two kinds
        # a mesh primitive's or obstacle's shape, else None
        self.meshes = [b.mesh for b in arm.bodies] + [d[0] if k == MESH else None
                                                      for k, d, _ in obs.exact]
        self.index = [None if m is None else MeshIndex.of(m) for m in self.meshes]
        # the float pass's error bound (verifier.world.urdf_bound); off when none is given
        bound = float_bound(arm, lattice, self.q_tool,
                            [([exact(x) for x in lo], [exact(x) for x in hi]) for lo, hi in boxes],
                            [([exact(x) for x in c], exact(r)) for c, r in spheres], obs.placed)
        self.scale, self.float_ok = bound.scale, bound.usable
        # the first interval precision: enough for the integer part of the largest angle
        # (an rpy of 1e300 needs a thousand bits before its cosine is known at all), so
        # that the symbolic system, slow with many such angles, is seldom reached
        angles = [a for ex in arm.exact_links for a in ex.rpy]
        angles += [a for eb in arm.exact_bodies for a in eb.rpy]
        angles += [abs(ex.bias) + abs(ex.gain) * max(abs(lattice.value(ex.source, 0)),
                                                     abs(lattice.value(ex.source,
                                                                       lattice.points[ex.source]
                                                                       - 1)))
                   for ex in arm.exact_links if ex.moves == "turn" and ex.source >= 0]
        self.start_bits = min(max(START_BITS, angle_bits(angles)), PRECISION_CAP)
        self.margin = TOLERANCE * bound.scale + bound.error
        # the broad phase (:meth:`_near_pairs`): pair i * n_obstacles + o is arm
        # primitive i against obstacle o; each obstacle's box, widened by the slack
        self.n_obstacles = len(obs.kinds)
        self.slack = 4 * self.margin + ROUNDING * self.scale
        reach = (np.einsum("oij,oj->oi", np.abs(self.obs_rot), self.half[n_arm:])
                 + self.radius[n_arm:, None])  # a turned box's extent along the base axes
        self.obs_lo = self.obs_centre - reach - self.slack
        self.obs_hi = self.obs_centre + reach + self.slack

    def _common(self, i: int, j: int) -> int:
        """The frame a pair is judged in exactly: the lowest common ancestor of two arm
        primitives' links; the base (0) when one is an obstacle."""
        if j >= self.n_arm or i >= self.n_arm:
            return 0
        links = self.arm.exact_links
        up: list[int] = []
        a = self.arm.exact_bodies[i].at
        while a >= 0:
            up.append(a)
            a = links[a].parent
        b = self.arm.exact_bodies[j].at
        while b not in up:
            b = links[b].parent
        return b

    # ------------------------------------------------------------ float margins

    def grasp_margin(self, obj: Vec3, tol: float) -> float:
        """The margin of a float grasp test: both points' errors (the tool's, within
        the margin; the object's, an ulp of it), the gap's rounding and 1e-9 of the
        object's magnitudes.  inf (the float test off) when the float pass is off or
        the object's numbers could overflow a square."""
        size = sum(abs(x) for x in obj) + abs(tol)
        if not self.float_ok or not size <= SCALE_CAP:
            return math.inf
        return 4 * self.margin + TOLERANCE * size + ROUNDING * (self.scale + size)

    # ------------------------------------------------------------ classify

    def _cores(self, vals: Floats, obstacles: IntRows | None = None,
               arm: tuple[Floats, Floats] | None = None) -> tuple[Floats, Floats]:
        """Centres (N, C, 3) and frames (N, C, 3, 3) of the arm's cores, then of the
        given obstacles (all by default); ``arm``: the arm's ``body_frames`` if known."""
        count = vals.shape[0]
        rot, pos = self.arm.body_frames(vals) if arm is None else arm
        cen = self.obs_centre if obstacles is None else self.obs_centre[obstacles]
        m = len(cen)
        c = np.concatenate([pos, np.broadcast_to(cen, (count, m, 3))], axis=1)
        turn = self.obs_rot if obstacles is None else self.obs_rot[obstacles]
        r = np.concatenate([rot, np.broadcast_to(turn, (count, m, 3, 3))], axis=1)
        return c, r

    def _gather(self, cen: Floats, rot: Floats, ns: IntRows, at: IntRows, i: IntRows,
                kind: int) -> tuple[Floats, ...]:
        """The float cores of entries (rows ``ns``, columns ``at`` of ``cen`` and
        ``rot``, of cores ``i``): (p,), (a, d) or (c, r, h)."""
        if kind == POINT:
            return (cen[ns, at],)
        if kind == SEGMENT:
            z = rot[ns, at][:, :, 2] * self.half[i, 2:3]
            return cen[ns, at] - z, 2.0 * z
        return cen[ns, at], rot[ns, at], self.half[i]

    def _float_side(self, cen: Floats, rot: Floats, n: int, at: int,
                    i: int) -> FloatMesh | tuple[int, tuple[Floats, ...], float]:
        """Core i (column ``at`` of row ``n``) in float64: a placed mesh, or a core."""
        shape = self.meshes[i]
        if shape is not None:
            return place(shape, rot[n, at], cen[n, at])
        kind = int(self.kind[i])
        one = np.array([n], dtype=np.int64)
        got = self._gather(cen, rot, one, np.array([at]), np.array([i]), kind)
        return kind, tuple(x[0] if x.ndim > 1 else x for x in got), float(self.radius[i])

    def _mesh_status(self, cen: Floats, rot: Floats, ns: IntRows, at_i: IntRows, at_j: int,
                     i: IntRows, j: int, slack: float) -> npt.NDArray[np.int8]:
        """The float pass's verdicts at entries (rows ``ns``, columns ``at_i`` of cores
        ``i``, of one kind and radius, or one mesh) against the mesh core j."""
        shape, one, ki = self.meshes[j], self.index[j], int(self.kind[i[0]])
        assert shape is not None and one is not None
        if ki == MESH:  # apart by the meshes' boxes (urdf_mesh_local), else by row
            two, a, b = self.index[i[0]], int(at_i[0]), int(i[0])
            assert two is not None
            out = np.zeros(len(ns), dtype=np.int8)
            apart = meshes_apart(one, rot[ns, at_j], cen[ns, at_j], two, rot[ns, a],
                                 cen[ns, a], self.scale, 2 * slack)
            for k in np.flatnonzero(~apart).tolist():
                out[k] = self._mesh_plan(cen, rot, int(ns[k]), a, at_j, b, j, slack).status
            return out
        data = self._gather(cen, rot, ns, at_i, i, ki)
        return batch_status(shape, rot[ns, at_j], cen[ns, at_j], ki, data,
                            float(self.radius[i[0]]), slack, self.scale, one)

    def _mesh_plan(self, cen: Floats, rot: Floats, n: int, at_i: int, at_j: int, i: int,
                   j: int, slack: float) -> Plan:
        """The float pass of a pair whose second core j is a mesh (urdf_mesh)."""
        m = self._float_side(cen, rot, n, at_j, j)
        assert isinstance(m, FloatMesh)
        return float_plan(m, self._float_side(cen, rot, n, at_i, i), slack)

    def _near_pairs(self, rot: Floats, pos: Floats) -> IntRows | None:
        """The broad phase, for the float frames of some rows' arm cores (``rot``
        (N, A, 3, 3), ``pos`` (N, A, 3)): the pairs that may meet at one of them, in
        order (None: all).  Every self pair is kept; an arm core and an obstacle are
        kept unless their boxes, each widened by ``slack``, are apart along an axis.
        Why a dropped pair is apart at every row, exactly.  Every point of an exact
        core, c + R·h' with |h'| <= h componentwise, lies within E (the margin)
        of the float point c~ + R~·h', which lies in [c~ - |R~|·h, c~ + |R~|·h]; the
        exact primitive (core grown by r) so lies in that box grown by r + E.  The
        box is computed in float64 from numbers below 4 S: each bound is off by a few
        ulps of 4 S, less than ROUNDING * S; the exact obstacle lies in its float box,
        c~ ± (|R~|·h + r), within E (fact 8 of verifier.world.urdf_bound for an
        axis-aligned box or a sphere, fact 9 for a posed box, a mesh or a cylinder, whose
        half sizes (r, r, h) hold it).  ``slack`` = 4 E + ROUNDING * S covers each side
        with room (E >= 1e-9 S, thousands of times these roundings), so boxes apart
        in float64 hold exact sets that are apart: the pair's exact test says apart,
        and a verdict, FREE or FORBIDDEN, is the one without the broad phase.  Any
        non-finite number in the rows' frames keeps every pair; a comparison with a
        NaN (an obstacle's) is False, which keeps the pair."""
        if not self.broad_phase or self.n_obstacles == 0 or len(pos) == 0:
            return None
        with np.errstate(all="ignore"):
            if not (np.isfinite(rot).all() and np.isfinite(pos).all()):
                return None
            n = self.n_arm
            ext = np.einsum("kaij,aj->kai", np.abs(rot), self.half[:n])  # |R~|·h
            grow = (self.radius[:n] + self.slack)[:, None]
            lo = (pos - ext).min(axis=0) - grow  # (A, 3)
            hi = (pos + ext).max(axis=0) + grow
            apart = ((self.obs_lo[None, :, :] > hi[:, None, :])
                     | (self.obs_hi[None, :, :] < lo[:, None, :])).any(axis=2)  # (A, O)
        own = np.arange(n * self.n_obstacles, len(self.pi), dtype=np.int64)
        out: IntRows = np.concatenate([np.flatnonzero(~apart.ravel()), own])
        return out

    def _status(self, vals: Floats, full: bool = False, pairs: IntRows | None = None,
                arm: tuple[Floats, Floats] | None = None) -> npt.NDArray[np.int8]:
        """Per configuration and pair: 1 meets, 0 apart, -1 open (the float pass), for
        every pair or, given ``pairs``, for those (columns in their order).

        Kinds are taken cheapest first; once a pair of a configuration meets, its
        later pairs are left at 0 (the verdict is FORBIDDEN whatever they are), unless
        ``full``."""
        count = vals.shape[0]
        every = pairs is None
        sel = np.arange(len(self.pi), dtype=np.int64) if pairs is None else pairs
        q = len(sel)
        status = np.zeros((count, q), dtype=np.int8)
        if q == 0:
            return status
        pi, pj = self.pi[sel], self.pj[sel]
        if every:
            cen, rot = self._cores(vals, arm=arm)
            ci, cj = pi, pj
        else:  # the cores of the obstacles these pairs use, after the arm's
            used = distinct(np.concatenate([pi, pj]))
            used = used[used >= self.n_arm] - self.n_arm
            cen, rot = self._cores(vals, used, arm)
            col = np.arange(self.n_arm + self.n_obstacles, dtype=np.int64)
            col[self.n_arm + used] = self.n_arm + np.arange(len(used), dtype=np.int64)
            ci, cj = col[pi], col[pj]
        codes = self.code[sel]
        big = 4 * self.margin
        slack1 = big + ROUNDING * self.scale
        slack2 = ROUNDING * self.scale ** 2
        with np.errstate(all="ignore"):
            v = cen[:, ci] - cen[:, cj]
            dist = np.sqrt(fdot(v, v))  # as np.linalg.norm forms it
            near = ~(dist > (self.prho[sel])[None, :] + slack1)  # NaN: near
            done = np.zeros(count, dtype=bool)  # a pair already meets
            for code in distinct(codes).tolist():
                ka, kb = divmod(int(code), 8)
                qs = np.flatnonzero(codes == code)
                ns, ks = np.nonzero(near[:, qs] & ~done[:, None])
                if len(ns) == 0:
                    continue
                qq = qs[ks]
                if kb == CYLINDER:  # by the sets round it and in it (urdf_pairs.f_cylinder)
                    got = f_cylinder(ka, self._gather(cen, rot, ns, ci[qq], pi[qq], ka),
                                     cen[ns, cj[qq]], rot[ns, cj[qq]], self.half[pj[qq]],
                                     self.psum[sel[qq]], big, slack1, slack2)
                    status[ns, qq] = got
                    done[ns[got == 1]] = not full
                    continue
                if kb == MESH:  # urdf_mesh: per mesh and radius, rows and cores at once
                    got = np.zeros(len(ns), dtype=np.int8)
                    key = qq if ka == MESH else pj[qq] * len(self.radius) + self.rid[pi[qq]]
                    order = np.argsort(key, kind="stable")  # each group's entries in order
                    cuts = np.flatnonzero(np.diff(key[order])) + 1
                    for at in np.split(order, cuts):
                        got[at] = self._mesh_status(cen, rot, ns[at], ci[qq[at]],
                                                    int(cj[qq[at[0]]]), pi[qq[at]],
                                                    int(pj[qq[at[0]]]), slack1)
                    status[ns, qq] = got
                    done[ns[got == 1]] = not full
                    continue
                a = self._gather(cen, rot, ns, ci[qq], pi[qq], ka)
                b = self._gather(cen, rot, ns, cj[qq], pj[qq], kb)
                if (ka, kb) == (BOX, BOX):
                    got = f_bb(a[0], a[1], a[2], b[0], b[1], b[2], slack1)
                    status[ns, qq] = got
                    done[ns[got == 1]] = not full
                    continue
                if (ka, kb) == (POINT, POINT):
                    v = a[0] - b[0]
                    lo = hi = fdot(v, v)
                elif (ka, kb) == (POINT, SEGMENT):
                    lo, hi = f_ps(a[0], *b)
                elif (ka, kb) == (POINT, BOX):
                    lo, hi = f_pb(a[0], *b)
                elif (ka, kb) == (SEGMENT, SEGMENT):
                    lo, hi = f_ss(*a, *b)
                else:
                    lo, hi = f_sb(*a, *b)
                rs = self.psum[sel[qq]]
                inner = rs - big
                meet = (inner > 0) & (hi <= inner * inner - slack2)
                apart = lo > (rs + big) ** 2 + slack2
                status[ns, qq] = np.where(meet, 1, np.where(apart, 0, -1))
                done[ns[meet]] = not full
        return status

    def classify(self, rows: IntRows) -> Verdicts:
        """FREE, FORBIDDEN or UNSURE per index row (docs/spatial.md rules 1 and 2).
        With the broad phase, each BROAD_ROWS consecutive rows are judged on the pairs
        :meth:`_near_pairs` keeps; the pairs dropped are apart there, exactly."""
        out = np.zeros(len(rows), dtype=np.int8)
        if not self.float_ok:  # no bound on the float pass: every test exactly
            every = list(range(len(self.pi)))
            for r, row in enumerate(rows.tolist()):
                out[r] = self._exact_verdict(row, every)
            return out
        step = BROAD_ROWS if self.broad_phase and self.n_obstacles else CHUNK
        for start in range(0, len(rows), step):
            part = rows[start:start + step]
            vals = joint_values(self.lattice, part)
            with np.errstate(all="ignore"):
                arm = self.arm.body_frames(vals)
            pairs = self._near_pairs(*arm)
            status = self._status(vals, pairs=pairs, arm=arm)
            meet = (status == 1).any(axis=1)
            out[start:start + len(part)] = np.where(meet, FORBIDDEN, FREE)
            for r in np.flatnonzero(~meet & (status == -1).any(axis=1)).tolist():
                cols = np.flatnonzero(status[r] == -1)
                tests = (cols if pairs is None else pairs[cols]).tolist()
                out[start + r] = self._exact_verdict(part[r].tolist(), tests)
        return out

    # ------------------------------------------------------------ the exact path

    def _keep(self, row: Sequence[int]) -> None:
        self.undecided_count += 1
        if len(self.undecided) < KEEP_UNDECIDED:
            self.undecided.append(tuple(row))

    def _systems(self, row: Sequence[int]) -> Iterator[ExactPoses]:
        """The exact systems in the order tried: intervals of 128 bits (more when an
        angle is large: :attr:`start_bits`), Fractions, then intervals of doubling
        precision up to the cap."""
        yield ExactPoses(self, row, self.start_bits)
        yield ExactPoses(self, row, None)
        prec = 2 * self.start_bits
        while prec <= PRECISION_CAP:
            yield ExactPoses(self, row, prec)
            prec *= 2

    def _plans(self, row: Sequence[int], tests: list[int]) -> dict[int, Plan]:
        """The float plans of the mesh pairs among ``tests`` at this row (urdf_mesh):
        every triangle open when the float pass is off."""
        out: dict[int, Plan] = {}
        mesh = [q for q in tests if self.kind[self.pj[q]] == MESH]
        if not mesh:
            return out
        if not self.float_ok:
            for q in mesh:
                shape = self.meshes[self.pj[q]]
                assert shape is not None
                other = self.meshes[self.pi[q]] if self.kind[self.pi[q]] == MESH else None
                out[q] = full_plan(shape, other)
            return out
        slack = 4 * self.margin + ROUNDING * self.scale
        with np.errstate(all="ignore"):
            cen, rot = self._cores(joint_values(self.lattice, np.array([row], dtype=np.int64)))
            for q in mesh:
                i, j = int(self.pi[q]), int(self.pj[q])
                out[q] = self._mesh_plan(cen, rot, 0, i, j, i, j, slack)
        return out

    def _decide(self, row: Sequence[int], tests: list[int]) -> int | None:
        """1 if one of the pair tests meets, 0 if none does, None if one is open."""
        plans = self._plans(row, tests)
        if any(p.status == 1 for p in plans.values()):
            return 1
        left = [q for q in tests if q not in plans or plans[q].status == -1]
        for poses in self._systems(row):
            still = []
            for q in left:
                try:
                    root = int(self.root[q])
                    a = poses.core(int(self.pi[q]), root)
                    b = poses.core(int(self.pj[q]), root)
                    if q in plans:
                        v = exact_decide(plans[q], b[1], a[1] if a[0] == MESH else a,
                                         root == 0)
                    else:
                        v = mesh_cylinder(a[1], b) if a[0] == MESH else exact_test(a, b)
                except NotRational:
                    v = None
                if v == 1:
                    return 1
                if v is None:
                    still.append(q)
            left = still
            if not left:
                return 0
        return None

    def _exact_verdict(self, row: list[int], tests: list[int]) -> int:
        v = self._decide(row, tests)
        if v is None:
            self._keep(row)
            return UNSURE
        self.exact_decided += 1
        return FORBIDDEN if v == 1 else FREE

    # ------------------------------------------------------------ grasps

    def tool_points(self, rows: IntRows) -> Floats:
        """The tool point (float64) of each row, in the base frame."""
        rot, pos = self.arm.tip_frame(joint_values(self.lattice, rows))
        out: Floats = pos + rot @ self.tool
        return out

    def tip_gaps(self, rows: IntRows, obj: Vec3) -> Floats:
        """|tool point - obj| in float64, for messages (within the grasp margin)."""
        if len(rows) == 0:
            return np.zeros(0)
        with np.errstate(all="ignore"):
            out: Floats = np.linalg.norm(self.tool_points(rows) - np.array(obj), axis=1)
        return out

    def grasp_verdicts(self, rows: IntRows, obj: Vec3, tol: float) -> Verdicts:
        """Per row: 1 if |tool point - obj| <= tol exactly, 0 if not, 2 undecided."""
        out = np.zeros(len(rows), dtype=np.int8)
        if len(rows) == 0:
            return out
        gaps = self.tip_gaps(rows, obj)
        m = self.grasp_margin(obj, tol)
        out[gaps <= tol - m] = 1
        for r in np.flatnonzero(~(gaps <= tol - m) & ~(gaps > tol + m)).tolist():
            out[r] = self._exact_grasp(rows[r].tolist(), obj, tol)
        return out

    def _exact_grasp(self, row: list[int], obj: Vec3, tol: float) -> int:
        target = [exact(x) for x in obj]
        t2 = exact(tol) ** 2
        for poses in self._systems(row):
            try:
                v = sub(poses.tool(self.q_tool), target)
            except NotRational:
                continue  # the tool point is not rational: more bits
            s = sgn(dot(v, v) - t2)
            if s is not None:
                self.exact_decided += 1
                return 1 if s <= 0 else 0
        self._keep(row)
        return 2

    def describe(self) -> str:
        """One line for the verifier's note."""
        line = (f"urdf arm {self.arm.robot!r}: {self.n_arm} primitives, "
                f"{len(self.obs_centre)} obstacles, {self.self_pairs} self-collision "
                f"pairs; exact path decided {self.exact_decided}, undecided "
                f"{self.undecided_count}")
        if self.undecided:
            line += " (first " + ", ".join(str(p) for p in self.undecided) + ")"
        return line
