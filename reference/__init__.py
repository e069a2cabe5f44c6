"""The reference implementation of the paper's Algorithm (the untrusted producer).

Modules, in the order a reader meets them: :mod:`reference.lattice` (the box X),
:mod:`reference.world` (ground truth of the ``cspace`` and ``planar-arm`` kinds; the
planar arm's exact geometry in :mod:`reference.arm_geometry` and
:mod:`reference.exact_trig`), :mod:`reference.sensor` (SS), :mod:`reference.planner`
(PI: :mod:`reference.planner_contract`, :mod:`reference.planner_astar`,
:mod:`reference.planner_adaptive`), :mod:`reference.scenario` (input files:
:mod:`reference.scenario_fields`, :mod:`reference.scenario_robots`,
:mod:`reference.scenario_targets`) and :mod:`reference.algorithm` (the Algorithm,
Algorithm 1, Procedure1, Procedure2).

The ``urdf`` robot kind, a spatial arm read from URDF among boxes and spheres
(docs/urdf.md, docs/spatial.md): :mod:`reference.urdf` reads the file into the arm of
:mod:`reference.urdf_arm`; :mod:`reference.spatial` is its world, with what it judges
(:mod:`reference.spatial_bodies`), its error bounds (:mod:`reference.spatial_bounds`),
the geometry kernels in float64 (:mod:`reference.spatial_float`) and rigorously
(:mod:`reference.spatial_geometry`), the exact path's numbers and poses
(:mod:`reference.spatial_exact`, :mod:`reference.spatial_poses`), and the grasp test
with the B_T walk (:mod:`reference.spatial_grasp`).
"""

__version__ = "0.1.0"
