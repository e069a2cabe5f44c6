"""The reference implementation of the paper's Algorithm (the untrusted producer).

Modules, in the order a reader meets them: :mod:`reference.lattice` (the box X),
:mod:`reference.world` (ground truth), :mod:`reference.sensor` (SS),
:mod:`reference.planner` (PI), :mod:`reference.scenario` (input files) and
:mod:`reference.algorithm` (the Algorithm, Algorithm 1, Procedure1, Procedure2).
"""

__version__ = "0.1.0"
