"""Hand-written traces of spatial (``urdf``) arms, for the viewer's tests and screenshots.

A header as docs/spatial.md gives it (the URDF text itself, base, tip, tool, ...) and a
run written event by event as docs/trace-format.md describes: select, algorithm1,
sense, procedure1, plan, moves, then ``blocked`` at chosen path points (each a
path-changing point: sense again, plan again), and ``end`` grasped.  No producer is
involved and nothing is judged: the geometry need not be true, only well-formed, so
the viewer can be checked against what the trace says.
"""

from __future__ import annotations

import hashlib
import itertools
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from graspcert.traces.io import write_all
from tests.support import ROOT

Point = tuple[int, ...]
Record = dict[str, Any]

PANDA = ROOT / "reference" / "robots" / "panda.urdf"
XACRO_ARM = ROOT / "tests" / "data" / "xacro_arm.urdf"
PANDA_JOINTS = [f"panda_joint{i}" for i in range(1, 8)]
PANDA_LIMITS = [(-2.8973, 2.8973), (-1.7628, 1.7628), (-2.8973, 2.8973), (-3.0718, -0.0698),
                (-2.8973, 2.8973), (-0.0175, 3.7525), (-2.8973, 2.8973)]
XACRO_JOINTS = ["arm_joint_1", "arm_joint_2", "arm_joint_3", "arm_joint_4"]


def header(*, text: str, base: str, tip: str, joints: Sequence[str],
           limits: Sequence[tuple[float, float]], points: Sequence[int], q0: Sequence[int],
           targets: Sequence[Sequence[int]], tool: Sequence[float] = (0.0, 0.0, 0.0),
           fixed_joints: dict[str, float] | None = None, name: str = "synthetic-urdf",
           obstacles: list[dict[str, Any]] | None = None,
           obj: Sequence[float] = (0.5, 0.0, 0.5), tolerance: float = 0.05) -> Record:
    """A ``urdf`` trace header (docs/spatial.md, "The header")."""
    radius = 0.8
    steps = [(hi - lo) / (p - 1) for (lo, hi), p in zip(limits, points, strict=True)]
    stencil = [list(d) for d in itertools.product((-1, 0, 1), repeat=len(points))
               if sum((x * s) ** 2 for x, s in zip(d, steps, strict=True)) <= radius**2]
    return {
        "type": "header", "format": "graspcert-trace", "version": 1,
        "producer": {"name": "tests.viewer.spatial_traces", "version": "0"},
        "scenario": {
            "name": name,
            "space": {"lower": [lo for lo, _ in limits], "upper": [hi for _, hi in limits],
                      "points": list(points), "adjacency": "axis"},
            "robot": {"kind": "urdf", "urdf": name + ".urdf", "urdf_text": text,
                      "urdf_sha256": hashlib.sha256(text.encode()).hexdigest(),
                      "base": base, "tip": tip, "joints": list(joints), "tool": list(tool),
                      "self_collision": True, "allowed_pairs": [],
                      "fixed_joints": dict(fixed_joints or {})},
            "obstacles": obstacles if obstacles is not None else [
                {"box": {"lower": [0.45, -0.3, 0.0], "upper": [0.7, 0.3, 0.3]}},
                {"sphere": {"center": [0.3, 0.35, 0.6], "radius": 0.08}},
            ],
            "sensor": {"radius": radius},
            "start": {"q": [0.0] * len(joints)},
            "targets": {"object": list(obj), "tolerance": tolerance},
            "options": {"memory": "persistent", "target_order": "first"},
        },
        "stencil": stencil,
        "q0": list(q0),
        "targets": [list(t) for t in targets],
    }


def axis_path(a: Point, b: Point, order: Sequence[int]) -> list[Point]:
    """a to b one lattice step at a time, the joints in ``order`` (axis adjacency)."""
    path, cur = [a], list(a)
    for j in order:
        while cur[j] != b[j]:
            cur[j] += 1 if b[j] > cur[j] else -1
            path.append(tuple(cur))
    return path


def run(h: Record, stops: Sequence[int]) -> list[Record]:
    """Header, then a run to the first target blocked at each of ``stops`` (path indices,
    counted on each new plan): at a stop the next path point is reported forbidden, the
    robot senses it there and plans again with the joints in the reverse order."""
    q0, target = tuple(h["q0"]), tuple(h["targets"][0])
    n, n_bt = len(q0), len(h["targets"])
    out: list[Record] = [h]

    def add(kind: str, **fields: Any) -> None:
        out.append({"seq": len(out), "type": kind, **fields})

    add("select", target=list(target), index=0, n_bt=n_bt)
    add("algorithm1", call=1, **{"from": list(q0)}, target=list(target))
    known: set[Point] = set()
    at, order, moves, plans = q0, list(range(n)), 0, 0
    forbidden: list[Point] = []
    for stop in [*stops, None]:
        known.update(forbidden)
        add("sense", at=list(at), forbidden=[list(p) for p in forbidden])
        add("procedure1", removed=[], n_bt=n_bt)
        path = axis_path(at, target, order)
        plans += 1
        add("plan", **{"from": list(at)}, to=list(target), result="path",
            path=[list(p) for p in path])
        end = len(path) - 1 if stop is None else min(stop, len(path) - 2)
        if end > 0:
            add("moves", points=[list(p) for p in path[1:end + 1]])
            moves += end
        if stop is None:
            break
        at = path[end]
        add("blocked", at=list(at), next=list(path[end + 1]))
        forbidden = [path[end + 1]]
        order = order[::-1]
    add("end", claim="grasped", grasp=list(target),
        totals={"moves": moves, "path_changes": len(stops), "sensor_calls": len(stops) + 1,
                "plans": plans, "algorithm1_calls": 1, "known_forbidden": len(known),
                "targets_left": n_bt})
    return out


def panda_records(stops: Sequence[int] = (3, 5), **kw: Any) -> list[Record]:
    """The built-in Panda on a 9^7 lattice: q0 near the middle, the target differing
    most in joints 1, 3 and 5 (so those are the default projection)."""
    q0 = (4, 4, 4, 4, 4, 4, 4)
    target = (5, 1, 4, 7, 3, 7, 4)
    h = header(text=PANDA.read_text(), base="panda_link0", tip="panda_hand_tcp",
               joints=PANDA_JOINTS, limits=PANDA_LIMITS, points=[9] * 7, q0=q0,
               targets=[target, (5, 2, 4, 6, 3, 7, 4)], tool=(0.0, 0.0, 0.01), **kw)
    return run(h, stops)


def xacro_records() -> list[Record]:
    """The tests' xacro arm (4 joints, two continuous) from its world link, the gripper's
    first finger held open (its mimic follows)."""
    limits = [(-3.0, 3.0), (-1.9, 1.9), (-2.2, 2.2), (-3.0, 3.0)]
    h = header(text=XACRO_ARM.read_text(), base="world", tip="arm_tool0",
               joints=XACRO_JOINTS, limits=limits, points=[7, 7, 7, 7], q0=(3, 3, 3, 3),
               targets=[(5, 2, 1, 3)], fixed_joints={"gripper_finger_left_joint": 0.02},
               name="synthetic-xacro", obj=(0.7, -0.2, 0.9))
    return run(h, (2,))


def write(records: list[Record], path: Path) -> Path:
    write_all(path, records)
    return path
