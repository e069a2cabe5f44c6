"""The exact poses of the ``urdf`` world's exact path (docs/spatial.md, "Deciding
exactly"): the cores of one configuration rebuilt from the exact decimals, in one
number system (intervals of some precision, or the symbolic system whose cores must be
rational), in the frame of a root link.  Used by :mod:`graspcert.verifier.world.urdf`.
"""

from __future__ import annotations

from collections.abc import Sequence
from fractions import Fraction
from typing import Protocol

import numpy as np
import numpy.typing as npt

from graspcert.verifier.lattice import Lattice
from graspcert.verifier.world.urdf_mesh import MESH
from graspcert.verifier.world.urdf_mesh_exact import ExactMesh
from graspcert.verifier.world.urdf_numbers import (
    M3,
    V3,
    ZERO,
    Num,
    add,
    col,
    eye,
    mat_mul,
    mat_vec,
    rpy_matrix,
    scale,
    sub,
    turn_matrix,
    unit_axis,
)
from graspcert.verifier.world.urdf_pairs import BOX, POINT, SEGMENT, Core
from graspcert.verifier.world.urdf_reader import SpatialArm
from graspcert.verifier.world.urdf_trig import TrigSum


class PosesWorld(Protocol):
    """What the poses read of the world (:class:`graspcert.verifier.world.urdf.SpatialWorld`)."""

    arm: SpatialArm
    lattice: Lattice
    kind: npt.NDArray[np.int64]
    q_obstacles: list[Core]
    tip_index: int


class ExactPoses:
    """The exact poses of one configuration, built on demand (one system: intervals of
    ``prec`` bits, or, when ``prec`` is None, exact
    :class:`graspcert.verifier.world.urdf_trig.TrigSum` numbers; then the cores handed out are in
    Fractions, or NotRational is raised). A joint whose value is exactly 0 is the identity.

    Poses are taken in the frame of a ``root`` link, an ancestor of the links
    concerned: the base for a test against an obstacle, the two links' lowest common
    ancestor for a self-collision test.  Distances do not change under the rigid
    motion from that frame to the base, so the answer is the same; only the angles
    between the root and the two links enter, so more tests are rational, and the
    intervals are tighter."""

    def __init__(self, world: PosesWorld, row: Sequence[int], prec: int | None) -> None:
        self.world = world
        self.prec = prec
        lat = world.lattice
        self.q = [lat.value(i, k) for i, k in enumerate(row)]
        self._frames: dict[tuple[int, int], tuple[M3, V3]] = {}

    def link(self, i: int, root: int = 0) -> tuple[M3, V3]:
        got = self._frames.get((i, root))
        if got is not None:
            return got
        ex = self.world.arm.exact_links[i]
        if i == root:
            got = (eye(), [ZERO, ZERO, ZERO])
        else:
            pr, pp = self.link(ex.parent, root)
            own = rpy_matrix(ex.rpy, self.prec)
            off: V3 = list(ex.xyz)
            value = ex.bias + (ex.gain * self.q[ex.source] if ex.source >= 0 else 0)
            if ex.moves == "turn" and value != 0:
                own = mat_mul(own, turn_matrix(unit_axis(ex.axis, self.prec), value, self.prec))
            elif ex.moves == "slide" and value != 0:
                off = add(off, mat_vec(own, scale(value, unit_axis(ex.axis, self.prec))))
            got = (mat_mul(pr, own), add(pp, mat_vec(pr, off)))
        self._frames[(i, root)] = got
        return got

    def body(self, k: int, root: int) -> tuple[M3, V3]:
        eb = self.world.arm.exact_bodies[k]
        r, p = self.link(eb.at, root)
        return mat_mul(r, rpy_matrix(eb.rpy, self.prec)), add(p, mat_vec(r, list(eb.xyz)))

    def core(self, c: int, root: int) -> Core:
        w = self.world
        if c >= len(w.arm.bodies):
            return w.q_obstacles[c - len(w.arm.bodies)]
        r, p = self.body(c, root)
        kind = w.kind[c]
        size = w.arm.exact_bodies[c].size
        q = self._rational
        shape = w.arm.exact_bodies[c].mesh
        if shape is not None:
            return MESH, ExactMesh(shape, [q(row) for row in r], q(p)), ZERO
        if kind == POINT:
            return POINT, q(p), size[0]
        if kind == SEGMENT:
            hl = size[1] / 2
            axis = col(r, 2)
            return SEGMENT, (q(sub(p, scale(hl, axis))), q(scale(2 * hl, axis))), size[0]
        return BOX, (q(p), [q(row) for row in r], [s / 2 for s in size]), ZERO

    def _rational(self, v: Sequence[Num]) -> V3:
        """In the exact system, the numbers as Fractions (NotRational unless every one
        is rational): a test is decided exactly only on rational cores."""
        if self.prec is not None:
            return list(v)
        return [x.value() if isinstance(x, TrigSum) else x for x in v]

    def tool(self, tool: Sequence[Fraction]) -> V3:
        r, p = self.link(self.world.tip_index)
        return self._rational(add(p, mat_vec(r, list(tool))))
