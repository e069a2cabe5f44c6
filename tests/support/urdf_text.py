"""Small URDF documents for tests: a robot, its links and its joints, as text."""

from __future__ import annotations


def robot(body: str, name: str = "r") -> str:
    """A URDF document holding ``body``."""
    return f'<?xml version="1.0"?><robot name="{name}">{body}</robot>'


def link(name: str, inner: str = "") -> str:
    return f'<link name="{name}">{inner}</link>'


def joint(name: str, kind: str, parent: str, child: str, inner: str = "",
          limits: tuple[float, float] = (-1.0, 1.0)) -> str:
    """A joint; revolute and prismatic ones get ``<limit>`` from ``limits``."""
    lim = (f'<limit lower="{limits[0]:g}" upper="{limits[1]:g}"/>'
           if kind in ("revolute", "prismatic") else "")
    return (f'<joint name="{name}" type="{kind}"><parent link="{parent}"/>'
            f'<child link="{child}"/>{inner}{lim}</joint>')
