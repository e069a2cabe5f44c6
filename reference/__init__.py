"""The reference implementation of the paper's Algorithm (the untrusted producer).

Modules, in the order a reader meets them: :mod:`graspcert.reference.lattice` (the box X),
:mod:`graspcert.reference.world` (ground truth of the ``cspace`` and ``planar-arm`` kinds; the
planar arm's exact geometry in :mod:`graspcert.reference.arm_geometry` and
:mod:`graspcert.reference.exact_trig`), :mod:`graspcert.reference.sensor` (SS),
:mod:`graspcert.reference.planner` (PI: :mod:`graspcert.reference.planner_contract`,
:mod:`graspcert.reference.planner_astar`, :mod:`graspcert.reference.planner_adaptive`,
:mod:`graspcert.reference.planner_bits`),
:mod:`graspcert.reference.scenario` (input files: :mod:`graspcert.reference.scenario_fields`,
:mod:`graspcert.reference.scenario_robots`, :mod:`graspcert.reference.scenario_targets`) and
:mod:`graspcert.reference.algorithm` (the Algorithm, Algorithm 1, Procedure1, Procedure2).

The ``urdf`` robot kind, a spatial arm read from URDF among boxes and spheres (docs/urdf.md,
docs/spatial.md), loaded only when a scenario has such a robot: its scenario keys are read
by :mod:`graspcert.reference.scenario_urdf`; :mod:`graspcert.reference.urdf` reads the file
into the arm of
:mod:`graspcert.reference.urdf_arm` (the files a description names by URI are found by
:mod:`graspcert.reference.uris`, mesh files read exactly by :mod:`graspcert.reference.meshes`);
:mod:`graspcert.reference.spatial` is its world, with what it judges
(:mod:`graspcert.reference.spatial_bodies`), its error bounds
(:mod:`graspcert.reference.spatial_bounds`), the geometry kernels in float64
(:mod:`graspcert.reference.spatial_float`) and rigorously
(:mod:`graspcert.reference.spatial_geometry`), the exact path's numbers and poses
(:mod:`graspcert.reference.spatial_exact`, :mod:`graspcert.reference.spatial_poses`), and the grasp
test with the B_T walk (:mod:`graspcert.reference.spatial_grasp`).
"""

__version__ = "0.1.0"
