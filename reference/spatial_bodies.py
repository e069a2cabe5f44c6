"""What the producer's spatial world judges: obstacles, bodies and the pairs between them.

Every collision primitive of the arm and every obstacle is a :class:`Body`, a core (a
point, a segment or a box, docs/spatial.md "Which sets meet") grown by a radius, its
sizes kept both as floats and as the decimals they stand for.  A :class:`PairTest` is
one pair of bodies to judge, in the frame of its root link
(``reference/spatial.py``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from graspcert.reference import spatial_float as sf
from graspcert.reference.lattice import exact
from graspcert.reference.spatial_mesh import MESH, MeshBody, mesh_body
from graspcert.reference.urdf_arm import UrdfArm

TINY = 2.0 ** -1000  # an absolute floor on the error bounds: covers every underflow


def norm3(v: object) -> float:
    """|v| of three floats, within an ulp, without overflowing on the way (math.hypot
    scales; an infinite length is inf, never an error)."""
    x, y, z = (float(c) for c in np.asarray(v, dtype=np.float64).reshape(3))
    return math.hypot(x, y, z)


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
class Body:
    """A core and its radius: an arm primitive (``prim`` ≥ 0) or an obstacle."""

    kind: int
    half: tuple[float, float, float]
    half_q: tuple[Fraction, Fraction, Fraction]
    radius: float
    radius_q: Fraction
    prim: int = -1
    obstacle: int = -1
    centre_q: tuple[Fraction, Fraction, Fraction] = (Fraction(0),) * 3  # obstacles
    mesh: MeshBody | None = None  # a mesh primitive (kind MESH; half: its box round 0)

    @property
    def bound(self) -> float:
        """The radius of a ball round the core's centre holding the whole primitive."""
        return norm3(self.half) + self.radius


@dataclass(frozen=True)
class PairTest:
    """One pair to judge: bodies ``a`` and ``b`` with kind(a) ≤ kind(b), in the frame
    of link ``root`` (the module docstring of ``reference/spatial.py``)."""

    a: int
    b: int
    phrase: str
    root: int = 0


@dataclass(frozen=True)
class Meeting:
    """A pair that meets at some configuration: its phrase, and for two links of the
    arm their names (sorted; None for a link and an obstacle)."""

    phrase: str
    links: tuple[str, str] | None = None


def arm_body(arm: UrdfArm, p: int) -> Body:
    """The body of the arm's primitive ``p``: a sphere is a point, a cylinder its axis
    segment (judged as its capsule), a box itself, a mesh its solid (with the box
    round the frame's origin that holds it as the core the broad phase sees)."""
    prim = arm.primitives[p]
    z = Fraction(0)
    if prim.shape == "mesh":
        assert prim.mesh is not None
        mb = mesh_body(prim.uri, prim.mesh)
        return Body(MESH, mb.half, mb.half_q, 0.0, z, prim=p, mesh=mb)
    q = tuple(exact(v) for v in prim.size)
    if prim.shape == "sphere":
        return Body(sf.POINT, (0.0, 0.0, 0.0), (z, z, z), prim.size[0], q[0], prim=p)
    if prim.shape == "cylinder":
        return Body(sf.SEGMENT, (0.0, 0.0, prim.size[1] / 2), (z, z, q[1] / 2),
                     prim.size[0], q[0], prim=p)
    h = (prim.size[0] / 2, prim.size[1] / 2, prim.size[2] / 2)
    return Body(sf.BOX, h, (q[0] / 2, q[1] / 2, q[2] / 2), 0.0, z, prim=p)


def obstacle_body(ob: ObstacleBox | ObstacleSphere, j: int) -> Body:
    """The body of ``obstacles[j]``, its centre kept as decimals (``centre_q``)."""
    z = Fraction(0)
    if isinstance(ob, ObstacleSphere):
        c = tuple(exact(v) for v in ob.center)
        if not ob.radius >= 0:
            raise ValueError(f"obstacles[{j}]: a sphere needs a radius ≥ 0")
        return Body(sf.POINT, (0.0, 0.0, 0.0), (z, z, z), float(ob.radius),
                     exact(ob.radius), obstacle=j, centre_q=(c[0], c[1], c[2]))
    lo = [exact(v) for v in ob.lower]
    hi = [exact(v) for v in ob.upper]
    if any(a > b for a, b in zip(lo, hi, strict=True)):
        raise ValueError(f"obstacles[{j}]: a box needs lower ≤ upper")
    hq = tuple((b - a) / 2 for a, b in zip(lo, hi, strict=True))
    cq = tuple((a + b) / 2 for a, b in zip(lo, hi, strict=True))
    return Body(sf.BOX, (float(hq[0]), float(hq[1]), float(hq[2])), (hq[0], hq[1], hq[2]),
                 0.0, z, obstacle=j, centre_q=(cq[0], cq[1], cq[2]))

