"""Placing a scene: where the robot's tool point and links are at a configuration.

``graspcert fk SCENE [--q v1,v2,…]`` prints :func:`forward` 's answer: for a ``urdf``
arm the tool point and every body link's origin, for a planar arm its joint positions
and tip, in the frame the scenario's obstacles and object are written in (the arm's
base frame; the workspace).  Only the scenario's ``[space]``, ``[robot]`` and
``[[obstacles]]`` are read (:func:`scene`), so a scenario whose start is forbidden, or
whose B_T is empty, can still be placed.  The numbers are the producer's float64
kinematics, for placing things by eye; the run decides every configuration exactly.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from graspcert import scenarios
from graspcert.reference.lattice import Lattice
from graspcert.reference.scenario import ScenarioError
from graspcert.reference.scenario_fields import numbers, require, table
from graspcert.reference.scenario_robots import read_world
from graspcert.reference.sensor import World
from graspcert.reference.spatial import SpatialArmWorld
from graspcert.reference.world import PlanarArmWorld
from graspcert.traces.files import FileProblem, file_text

__all__ = ["Scene", "forward", "joint_names", "joint_values", "lines", "scene"]


@dataclass(frozen=True)
class Scene:
    """A scenario's lattice and world, read without its start, sensor or targets."""

    label: str  # how messages name the scenario
    data: dict[str, Any]
    lattice: Lattice
    world: World


def scene(arg: str) -> Scene:
    """The scenario file ``arg`` (or a built-in by name), read as far as its world."""
    p = Path(arg)
    if not p.exists() and arg in scenarios.names():
        p = scenarios.path(arg)
    elif not p.exists():
        raise ScenarioError(f"{arg}: no such file or built-in scenario "
                            f"(built-ins: {', '.join(scenarios.names())})")
    try:
        data = tomllib.loads(file_text(p))
    except FileProblem as e:
        raise ScenarioError(f"{p}: {e}") from None
    except (tomllib.TOMLDecodeError, RecursionError, ValueError) as e:
        raise ScenarioError(f"{p}: not valid TOML ({' '.join(str(e).split())[:100]})") from None
    try:
        lattice, world, _, _, _ = read_world(data, p.parent)
    except ScenarioError as e:
        raise ScenarioError(f"{p}: {e}") from None
    return Scene(arg, data, lattice, world)


def joint_names(sc: Scene) -> list[str]:
    if isinstance(sc.world, SpatialArmWorld):
        return [j.name for j in sc.world.arm.joints]
    return [f"joint {i}" for i in range(sc.lattice.dim)]


def joint_values(sc: Scene, given: str | None) -> tuple[list[float], str]:
    """The configuration to place: ``--q`` (comma-separated values) or the scenario's
    ``start.q``, each inside X (the joint limits of ``[space]``); and where it came from."""
    names = joint_names(sc)
    lat = sc.lattice
    if given is None:
        st = table(sc.data, "start", {"q"})
        key = "start.q"
        q = list(numbers(key, require(st, "q", "start"), lat.dim))
    else:
        key = "--q"
        parts = [t.strip() for t in given.split(",")]
        if len(parts) != lat.dim:
            raise ScenarioError(f"--q: expected {lat.dim} values, one per joint "
                                f"({', '.join(names)}), got {len(parts)}")
        q = []
        for i, t in enumerate(parts):
            try:
                v = float(t)
            except ValueError:
                raise ScenarioError(f"--q[{i}]: {t!r} is not a number") from None
            if not math.isfinite(v):
                raise ScenarioError(f"--q[{i}]: {t!r} is not a finite number")
            q.append(v)
    for i, (v, lo, hi) in enumerate(zip(q, lat.lower, lat.upper, strict=True)):
        if not lo <= v <= hi:
            raise ScenarioError(f"{key}[{i}]: {v:g} is outside the limits [{lo:g}, {hi:g}] "
                                f"of {names[i]!r} (space.lower, space.upper)")
    return q, ("the start" if given is None else "--q")


def _xyz(v: Any) -> list[float]:
    return [float(c) for c in np.asarray(v, dtype=np.float64).reshape(-1)]


def forward(sc: Scene, q: list[float]) -> dict[str, Any]:
    """Where the robot is at joint values ``q``: for a urdf arm the tool point and every
    body link's origin (base frame), for a planar arm every joint and the tip."""
    w = sc.world
    qa = np.array([q], dtype=np.float64)
    if isinstance(w, SpatialArmWorld):
        arm = w.arm
        poses = arm.link_poses(qa)[0]
        tip = poses[arm.links.index(arm.tip)]
        tool = tip[:3, :3] @ np.array(w.tool) + tip[:3, 3]
        return {"robot": "urdf", "q": q, "joints": [j.name for j in arm.joints],
                "base": arm.base, "tip": arm.tip, "tool": list(w.tool),
                "tool_point": _xyz(tool),
                "links": [{"link": name, "origin": _xyz(poses[i][:3, 3])}
                          for i, name in enumerate(arm.links)]}
    if isinstance(w, PlanarArmWorld):
        from graspcert.reference.world import forward_kinematics
        pos = forward_kinematics(qa, w.links, w.base)[0]
        return {"robot": "planar-arm", "q": q, "joint_positions": [_xyz(p) for p in pos[:-1]],
                "tip": _xyz(pos[-1])}
    raise ScenarioError("robot.kind: a cspace robot has no workspace to place: its "
                        "obstacles are joint values already")


def lines(sc: Scene, fk: dict[str, Any], source: str) -> list[str]:
    """``graspcert fk`` 's text: one line per point, in the scenario's frame."""

    def one(c: float) -> str:
        t = f"{c:.6f}"
        return t[1:] if t == "-0.000000" else t  # a rounding of zero prints as zero

    def f(v: list[float]) -> str:
        return "[" + ", ".join(one(c) for c in v) + "]"

    qs = ", ".join(f"{c:g}" for c in fk["q"])
    if fk["robot"] == "urdf":
        out = [f"{sc.label}: the urdf arm from {fk['base']!r} to {fk['tip']!r} at q = [{qs}] "
               f"({source}), base frame, metres",
               f"  tool point  {f(fk['tool_point'])}  (tool {fk['tool']} in {fk['tip']!r})"]
        width = max(len(d["link"]) for d in fk["links"]) + 2
        out += [f"  link {d['link']!r:<{width}} {f(d['origin'])}" for d in fk["links"]]
        return out
    out = [f"{sc.label}: the planar arm at q = [{qs}] ({source}), workspace"]
    out += [f"  joint {i}  {f(p)}" for i, p in enumerate(fk["joint_positions"])]
    out.append(f"  tip      {f(fk['tip'])}")
    return out
