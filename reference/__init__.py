"""The reference implementation of the paper's Algorithm (the untrusted producer).

Modules, in the order a reader meets them: :mod:`reference.lattice` (the box X),
:mod:`reference.world` (ground truth; the planar arm's exact geometry in
:mod:`reference.arm_geometry` and :mod:`reference.exact_trig`), :mod:`reference.sensor`
(SS), :mod:`reference.planner` (PI), :mod:`reference.scenario` (input files) and
:mod:`reference.algorithm` (the Algorithm, Algorithm 1, Procedure1, Procedure2).
:mod:`reference.urdf` reads spatial arms from URDF (kinematics only, not yet a robot
kind of scenarios; docs/urdf.md).
"""

__version__ = "0.1.0"
