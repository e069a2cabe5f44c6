"""A spatial arm as the producer holds it: joints, body, link steps and batch kinematics.

What ``reference/urdf.py`` builds from a URDF file (docs/urdf.md, "The chain rules"
and "The conventions"): the chain joints of X in chain order, the collision
primitives of the body, and for each body link the step that places it on its
parent, parent · origin · motion(value), with the value an affine function of one
chain coordinate or a constant.  The float fields drive the batch kinematics in
NumPy; the decimals beside them let ``reference/spatial_poses.py`` rebuild the same
poses rigorously or exactly.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Literal

import numpy as np
import numpy.typing as npt

from graspcert.reference.meshes import Mesh

FloatArray = npt.NDArray[np.float64]
Shape = Literal["sphere", "box", "cylinder", "mesh"]


@dataclass(frozen=True)
class ChainJoint:
    """One joint of the configuration space X, in chain order."""

    name: str
    kind: str  # "revolute", "continuous" or "prismatic"
    axis: tuple[float, float, float]  # unit vector in the joint's frame
    limits: tuple[float, float] | None  # (lower, upper); None for continuous


@dataclass(frozen=True)
class Primitive:
    """One collision primitive of the arm's body.

    ``size``: sphere (radius,), box (x, y, z) full side lengths, cylinder (radius,
    length), mesh its ``scale``; a mesh's ``uri`` is the filename as written and
    ``mesh`` the closed mesh read from it, scaled (docs/spatial.md, "Meshes").
    ``after``: how many chain joints lie between ``base`` and its link, so
    0 is a primitive fixed to the base and k one that moves with joints 1 … k.
    """

    link: str
    index: int  # the place of its <collision> element within the link
    shape: Shape
    size: tuple[float, ...]  # a mesh: its scale (sx, sy, sz)
    after: int
    uri: str = ""  # a mesh: the filename as written
    mesh: Mesh | None = field(default=None, repr=False, compare=False)  # read, scaled, closed


Exact3 = tuple[Fraction, Fraction, Fraction]
_ZERO3: Exact3 = (Fraction(0), Fraction(0), Fraction(0))


@dataclass(frozen=True)
class ExactOrigin:
    """An ``<origin>`` as the decimals written: translation ``xyz``, then ``rpy``."""

    xyz: Exact3 = _ZERO3
    rpy: Exact3 = _ZERO3


@dataclass(frozen=True)
class LinkStep:
    """How one body link is placed: parent's pose · origin · motion(value).

    The float fields drive the batch kinematics; ``exact`` (the origin's decimals),
    ``axis_raw`` (the ``<axis>`` decimals, not normalised), ``scale_q`` and
    ``offset_q`` (the value rule's decimals) let a caller rebuild the same pose in
    rigorous or exact arithmetic (``reference/spatial_poses.py``).
    """

    parent: int  # index of the parent link's step, -1 for the base itself
    origin: FloatArray  # (4, 4)
    motion: str  # "none", "rotate" or "slide"
    axis: FloatArray  # (3,) unit
    column: int  # the chain joint whose q drives the value, or -1 (a constant)
    scale: float  # value = offset + scale * q[:, column]
    offset: float
    exact: ExactOrigin = ExactOrigin()
    axis_raw: Exact3 = _ZERO3
    scale_q: Fraction = Fraction(0)
    offset_q: Fraction = Fraction(0)



@dataclass(frozen=True)
class UrdfArm:
    """An arm read from URDF: its joints, its body and its forward kinematics.

    Configurations are arrays of shape (N, n), n = len(joints), in the joints' order
    (a single configuration of shape (n,) is taken as N = 1).  Poses are 4×4
    homogeneous matrices in the frame of ``base``.
    """

    robot: str
    base: str
    tip: str
    joints: tuple[ChainJoint, ...]
    links: tuple[str, ...]  # the links of the body, parents before children
    primitives: tuple[Primitive, ...]
    held: Mapping[str, float]  # off-chain actuated joints below base held at a constant
    _steps: tuple[LinkStep, ...] = field(repr=False)
    _prim_link: tuple[int, ...] = field(repr=False)
    _prim_origin: FloatArray = field(repr=False)  # (P, 4, 4)
    _prim_exact: tuple[ExactOrigin, ...] = field(default=(), repr=False)
    mesh_files: Mapping[str, bytes] = field(default_factory=dict, repr=False)  # uri: bytes

    @property
    def n(self) -> int:
        return len(self.joints)

    @property
    def steps(self) -> tuple[LinkStep, ...]:
        """How each body link (in ``links`` order) is placed on its parent."""
        return self._steps

    @property
    def parents(self) -> tuple[int, ...]:
        """Each body link's parent link (index into ``links``), -1 for ``base``: one
        joint joins a link to its parent, so these are the adjacent pairs."""
        return tuple(s.parent for s in self._steps)

    @property
    def primitive_links(self) -> tuple[int, ...]:
        """Each primitive's link, as an index into ``links``."""
        return self._prim_link

    @property
    def primitive_origins(self) -> FloatArray:
        """Each primitive's ``<origin>`` in its link's frame, (P, 4, 4), float64."""
        return self._prim_origin

    @property
    def primitive_exact_origins(self) -> tuple[ExactOrigin, ...]:
        """Each primitive's ``<origin>`` as the decimals written."""
        return self._prim_exact

    def _batch(self, q: npt.ArrayLike) -> FloatArray:
        a = np.asarray(q, dtype=np.float64)
        if a.ndim == 1:
            a = a[None, :]
        if a.ndim != 2 or a.shape[1] != self.n:
            raise ValueError(f"expected configurations of shape (N, {self.n}), got {a.shape}")
        return a

    def link_poses(self, q: npt.ArrayLike) -> FloatArray:
        """Every body link's pose, shape (N, len(links), 4, 4)."""
        return np.stack(self._poses(self._batch(q)), axis=1)

    def _poses(self, qb: FloatArray) -> list[FloatArray]:
        count = qb.shape[0]
        poses: list[FloatArray] = []
        for s in self._steps:
            if s.column < 0:
                local: FloatArray = s.origin @ _motion(s, np.full(1, s.offset))[0]
                poses.append(np.broadcast_to(local, (count, 4, 4)) if s.parent < 0
                             else poses[s.parent] @ local)
            else:
                moved = _motion(s, s.offset + s.scale * qb[:, s.column])
                poses.append((poses[s.parent] @ s.origin) @ moved if s.parent >= 0
                             else s.origin @ moved)
        return poses

    def primitive_poses(self, q: npt.ArrayLike) -> FloatArray:
        """Every collision primitive's pose, shape (N, len(primitives), 4, 4)."""
        qb = self._batch(q)
        poses = self._poses(qb)
        out = np.empty((qb.shape[0], len(self.primitives), 4, 4))
        for i, (link, origin) in enumerate(zip(self._prim_link, self._prim_origin,
                                               strict=True)):
            out[:, i] = poses[link] @ origin
        return out

    def tip_poses(self, q: npt.ArrayLike) -> FloatArray:
        """The pose of ``tip``, shape (N, 4, 4)."""
        return np.array(self._poses(self._batch(q))[self.links.index(self.tip)])


def _motion(s: LinkStep, values: FloatArray) -> FloatArray:
    """The joint motion for each value: (len(values), 4, 4)."""
    m = np.zeros((values.shape[0], 4, 4))
    m[:, 3, 3] = 1.0
    if s.motion == "rotate":
        x, y, z = s.axis
        k = np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])
        k2 = k @ k
        c, sn = np.cos(values), np.sin(values)
        m[:, :3, :3] = np.eye(3) + sn[:, None, None] * k + (1.0 - c)[:, None, None] * k2
    else:
        m[:, :3, :3] = np.eye(3)
        if s.motion == "slide":
            m[:, :3, 3] = values[:, None] * s.axis
    return m



def step_motions(step: LinkStep, values: FloatArray) -> FloatArray:
    """The joint motion of ``step`` at each of ``values`` (its joint's value, not a
    chain coordinate): shape (len(values), 4, 4), float64."""
    return _motion(step, np.asarray(values, dtype=np.float64).reshape(-1))
