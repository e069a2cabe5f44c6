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
from graspcert.reference.meshes import Mesh
from graspcert.reference.spatial_cylinder import CYLINDER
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
class ObstaclePosedBox:
    """A closed box at any pose in the base frame: its full side lengths ``size``, its
    centre ``position`` and its turn, the unit or non-unit quaternion ``quaternion``
    (w, x, y, z) (docs/spatial.md, "Obstacles at any pose")."""

    size: tuple[float, float, float]
    position: tuple[float, float, float]
    quaternion: tuple[float, float, float, float]


Row = tuple[Fraction, Fraction, Fraction]
Rows = tuple[Row, Row, Row]
_0, _1 = Fraction(0), Fraction(1)
IDENTITY_Q: Rows = ((_1, _0, _0), (_0, _1, _0), (_0, _0, _1))


def quaternion_rows(w: Fraction, x: Fraction, y: Fraction, z: Fraction) -> Rows:
    """The rotation of the quaternion (w, x, y, z) ≠ 0, exactly: the quaternion's
    rotation matrix in its homogeneous form divided by w² + x² + y² + z², which needs no
    square root and is exactly orthogonal with determinant 1 for any rational q."""
    n = w * w + x * x + y * y + z * z
    if n == 0:
        raise ValueError("a quaternion of norm 0 is no rotation")
    ww, xx, yy, zz = w * w, x * x, y * y, z * z
    return (((ww + xx - yy - zz) / n, 2 * (x * y - w * z) / n, 2 * (x * z + w * y) / n),
            (2 * (x * y + w * z) / n, (ww - xx + yy - zz) / n, 2 * (y * z - w * x) / n),
            (2 * (x * z - w * y) / n, 2 * (y * z + w * x) / n, (ww - xx - yy + zz) / n))


@dataclass(frozen=True)
class ObstacleMesh:
    """A closed mesh at any pose in the base frame: the solid it bounds (docs/spatial.md,
    "Meshes: which set a mesh stands for"), its vertices the file's exact decimals times
    the scale, placed at ``position`` and turned by ``quaternion`` (w, x, y, z) exactly
    as a posed box is ("Obstacles at any pose")."""

    uri: str
    mesh: Mesh
    position: tuple[float, float, float]
    quaternion: tuple[float, float, float, float]


@dataclass(frozen=True)
class ObstacleCylinder:
    """A closed solid cylinder at any pose in the base frame (docs/spatial.md, "Cylinder
    obstacles"): ``radius``, full ``length`` along its local z axis, centred at
    ``position`` and turned by ``quaternion`` (w, x, y, z) as a posed box is."""

    radius: float
    length: float
    position: tuple[float, float, float]
    quaternion: tuple[float, float, float, float]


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
    rot_q: Rows = IDENTITY_Q  # an obstacle's turn, rows (a posed box's; else identity)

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


Obstacle = ObstacleBox | ObstaclePosedBox | ObstacleSphere | ObstacleMesh | ObstacleCylinder
KIND_WORDS = {ObstacleBox: "box", ObstaclePosedBox: "box", ObstacleSphere: "sphere",
              ObstacleMesh: "mesh", ObstacleCylinder: "cylinder"}  # for messages


def obstacle_body(ob: Obstacle, j: int) -> Body:
    """The body of ``obstacles[j]``, its centre kept as decimals (``centre_q``), a posed
    box's or a mesh's turn as the exact rotation of its quaternion (``rot_q``); a mesh
    is its solid in its own frame, as an arm's mesh primitive is, the box round that
    frame's origin holding it being its core for the broad phase."""
    z = Fraction(0)
    if isinstance(ob, ObstacleCylinder):  # its own kind, the radius a size, not a growth
        if not (ob.radius > 0 and ob.length >= 0):
            raise ValueError(f"obstacles[{j}]: a cylinder needs a radius > 0 and a length ≥ 0")
        rq, lq = exact(ob.radius), exact(ob.length) / 2
        cq = tuple(exact(v) for v in ob.position)
        w, x, y, zq = (exact(v) for v in ob.quaternion)
        return Body(CYLINDER, (ob.radius, ob.radius, float(lq)), (rq, rq, lq), 0.0, z,
                    obstacle=j, centre_q=(cq[0], cq[1], cq[2]),
                    rot_q=quaternion_rows(w, x, y, zq))
    if isinstance(ob, ObstacleMesh):
        mb = mesh_body(ob.uri, ob.mesh)
        cq = tuple(exact(v) for v in ob.position)
        w, x, y, zq = (exact(v) for v in ob.quaternion)
        return Body(MESH, mb.half, mb.half_q, 0.0, z, obstacle=j, mesh=mb,
                    centre_q=(cq[0], cq[1], cq[2]), rot_q=quaternion_rows(w, x, y, zq))
    if isinstance(ob, ObstaclePosedBox):
        if not all(s >= 0 for s in ob.size):
            raise ValueError(f"obstacles[{j}]: a box needs sizes ≥ 0")
        hq = tuple(exact(s) / 2 for s in ob.size)
        cq = tuple(exact(v) for v in ob.position)
        w, x, y, zq = (exact(v) for v in ob.quaternion)
        return Body(sf.BOX, (float(hq[0]), float(hq[1]), float(hq[2])), (hq[0], hq[1], hq[2]),
                     0.0, z, obstacle=j, centre_q=(cq[0], cq[1], cq[2]),
                     rot_q=quaternion_rows(w, x, y, zq))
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



def obstacle_arrays(bodies: tuple[Body, ...], n_prim: int, m1: float,
                    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The obstacles' float centres (O, 3) and rotations (O, 3, 3), each entry the float
    of the exact one, and the broad phase's boxes (O, 2, 3): round the centre, the
    extent of the turned box (|R|·half) or the sphere's radius, widened by m1 (far
    beyond the rounding of these few floats)."""
    obs = bodies[n_prim:]
    centre = np.array([[float(c) for c in b.centre_q] for b in obs],
                      dtype=np.float64).reshape(-1, 3)
    rot = np.array([[[float(v) for v in row] for row in b.rot_q] for b in obs],
                   dtype=np.float64).reshape(-1, 3, 3)
    half = np.array([b.half for b in obs], dtype=np.float64).reshape(-1, 3)
    radius = np.array([b.radius for b in obs], dtype=np.float64)
    grow = np.einsum("oij,oj->oi", np.abs(rot), half) + radius[:, None] + m1
    return centre, rot, np.stack([centre - grow, centre + grow], axis=1)
