"""Small URDF documents for tests: a robot, its links and its joints, as text (the scene
generator's own, ``graspcert.campaigns.chains``, which builds random chains with them)."""

from __future__ import annotations

from graspcert.campaigns.chains import urdf_joint as joint
from graspcert.campaigns.chains import urdf_link as link
from graspcert.campaigns.chains import urdf_robot as robot

__all__ = ["joint", "link", "robot"]
