"""The verifier's own worlds (invariant 11, ground truth): each judges lattice
configurations exactly, with its own geometry, from the world a header states.

    spec            the header's world, typed (WorldSpec)
    common          verdicts, the World protocol, the float passes' common numbers
    cspace          closed boxes and balls in joint units
    planar          a planar arm among discs and polygons: float pass and grasp scan
    planar_exact    its exact signs (intervals, a symbolic zero test) and predicates
    urdf            a spatial arm from URDF among boxes and spheres: float pass, exact poses
    urdf_grasps     B_T of an object by the pruned prefix walk
    urdf_pairs      the urdf pair kernels, exact and float64
    urdf_numbers    the urdf exact path's numbers (intervals), accurate float constants
    urdf_trig       the urdf exact path's symbolic system (cosines, sines, roots)
    urdf_bound      the urdf float pass's error bound
    urdf_reader     the verifier's own URDF reader and forward kinematics
    search          the full-knowledge search, the last resort of "cannot be grasped"
"""

from __future__ import annotations

from graspcert.verifier.lattice import Lattice
from graspcert.verifier.world.common import FORBIDDEN, FREE, UNSURE, World
from graspcert.verifier.world.cspace import CSpaceWorld
from graspcert.verifier.world.planar import PlanarArmWorld
from graspcert.verifier.world.spec import WorldSpec
from graspcert.verifier.world.urdf import SpatialWorld

__all__ = ["FORBIDDEN", "FREE", "UNSURE", "CSpaceWorld", "PlanarArmWorld", "SpatialWorld",
           "World", "WorldSpec", "build"]


def build(spec: WorldSpec, lattice: Lattice) -> World:
    """The world a header describes."""
    if spec.kind == "cspace":
        return CSpaceWorld(spec, lattice)
    if spec.kind == "urdf":
        assert spec.arm is not None
        return SpatialWorld(spec.arm, lattice, tool=_xyz(spec.tool),
                            boxes=[(_xyz(lo), _xyz(hi)) for lo, hi in spec.boxes],
                            spheres=[(_xyz(c), r) for c, r in spec.balls],
                            posed=list(spec.posed), meshes=list(spec.meshes),
                            cylinders=list(spec.cylinders),
                            self_collision=spec.self_collision,
                            allowed_pairs=spec.allowed_pairs)
    return PlanarArmWorld(spec, lattice)


def _xyz(v: tuple[float, ...]) -> tuple[float, float, float]:
    x, y, z = v
    return (x, y, z)
