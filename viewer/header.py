"""What the viewer reads from a trace header, and the command line's joint and slice options.

:func:`check_header` is the one test of whether a trace can be drawn at all: a header
of the version this viewer reads, with a lattice, q0 and B_T (and, for a ``urdf`` arm,
an arm the verifier's URDF reader parses).  It is deliberately looser than the
verifier's :func:`graspcert.verifier.records.type_header`, which types no header at all without
``scenario.options`` or ``scenario.sensor``, and finds a problem (so the verifier
rejects the trace) in one with an unknown field or a producer that is not an object.
The viewer draws all of these: the first without its ground truth (:mod:`graspcert.viewer.truth`
types the header with the verifier, and says why there is no truth when that fails),
the second with it.  The rest reads what the picture needs from the header, falling
back to a default where a field is unusable: the memory mode, the sensor ball's size,
the joints' labels.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from graspcert.traces.io import VERSION, Record
from graspcert.viewer.fields import fmt, int_list, short
from graspcert.viewer.slices import parse_slice
from graspcert.viewer.spatial import Scene, SceneError, is_spatial, read_scene, spread_joints


class ViewError(ValueError):
    """A trace the viewer cannot draw at all (no usable header); the message is one line."""


@dataclass(frozen=True)
class HeaderShape:
    """What the viewer needs from a header: the lattice sizes, q0 and B_T (and, for a
    spatial arm, its 3-D scene)."""

    sizes: tuple[int, ...]
    q0: tuple[int, ...]
    targets: list[tuple[int, ...]]
    scene: Scene | None = None


def check_header(h: Record) -> HeaderShape:
    """The header's lattice, q0 and targets; :class:`ViewError` (one line) if unusable.

    A ``urdf`` header must also give a drawable arm (docs/spatial.md, "The header"): a
    URDF text the verifier's reader parses, a chain of one joint per lattice axis, and
    well-formed obstacles and object; otherwise the header cannot be drawn.
    """
    version = h.get("version")
    if type(version) is not int or version != VERSION:
        raise ViewError(f"trace format version {short(version)} is not one this viewer "
                        f"reads (version {VERSION})")
    try:
        sc = h.get("scenario")
        space = sc.get("space") if isinstance(sc, dict) else None
        if not isinstance(space, dict):
            raise ValueError("scenario.space is missing")
        sizes = int_list(space.get("points"), "scenario.space.points")
        if not sizes or any(p < 1 for p in sizes):
            raise ValueError(f"scenario.space.points: {short(list(sizes))} is not a lattice")
        q0 = int_list(h.get("q0"), "q0", len(sizes))
        raw_targets = h.get("targets")
        if not isinstance(raw_targets, list):
            raise ValueError(f"targets: a list of points expected, got {short(raw_targets)}")
        targets = [int_list(t, "targets", len(sizes)) for t in raw_targets]
    except (TypeError, ValueError) as e:
        raise ViewError(f"the header cannot be drawn: {e}") from None
    scene = None
    if is_spatial(h):
        try:
            scene = read_scene(h, sizes)
        except SceneError as e:
            raise ViewError(f"the header cannot be drawn: the urdf arm: {e}") from None
    return HeaderShape(sizes, q0, targets, scene)


# ------------------------------------------------------------------ the joints drawn


def parse_joints(text: str, n: int) -> tuple[int, ...]:
    """``"0,1,2"`` -> (0, 1, 2): two or three distinct joints of an n-joint space."""
    try:
        joints = tuple(int(x) for x in text.split(","))
    except ValueError:
        raise ViewError(f"--joints {text}: expected joint numbers like 0,1,2") from None
    if len(set(joints)) != len(joints):
        raise ViewError(f"--joints {text}: a joint is named twice")
    if not 2 <= len(joints) <= 3 and not (n == 1 and joints == (0,)):
        raise ViewError(f"--joints {text}: give two or three joints")
    bad = [j for j in joints if not 0 <= j < n]
    if bad:
        raise ViewError(f"--joints {text}: joint {bad[0]} does not exist (the space has {n})")
    return joints


def default_joints(n: int, shape: HeaderShape | None = None) -> tuple[int, ...]:
    """All joints up to three; of a bigger space the first three, or for a spatial arm
    the three along which q0 and B_T spread the most
    (:func:`graspcert.viewer.spatial.spread_joints`)."""
    if n > 3 and shape is not None and shape.scene is not None:
        return spread_joints(shape.q0, shape.targets)
    return tuple(range(min(n, 3)))


def drawn_joints(joints: Sequence[int] | None, shape: HeaderShape) -> tuple[int, ...]:
    """The joints of the configuration-space view: ``joints``, or the default."""
    n = len(shape.sizes)
    out = tuple(joints) if joints is not None else default_joints(n, shape)
    if not out or any(not 0 <= j < n for j in out) or len(out) > 3:
        raise ViewError(f"joints {out} cannot be drawn for a space of {n} joints")
    return out


def default_slice(n: int, joints: Sequence[int]) -> tuple[int, int] | None:
    """The slice's joints: none for a space of up to two joints (the full view is the
    slice), else the first two of the projection's joints."""
    if n < 3:
        return None
    return joints[0], joints[1]


def check_slice(text: str, n: int) -> tuple[int, int]:
    """``--slice I,J``: two distinct joints of a space of at least three (ViewError)."""
    if n < 3:
        raise ViewError(f"--slice {text}: the space has {n} joints, so configuration space "
                        "is drawn whole (a slice needs at least 3)")
    try:
        return parse_slice(text, n)
    except ValueError as e:
        raise ViewError(str(e)) from None


def slice_pair(pair: Sequence[int] | None, n: int,
               joints: Sequence[int]) -> tuple[int, int] | None:
    """The slice's two joints: ``pair``, or the default; None for a space of one or two."""
    pair = tuple(pair) if pair is not None else default_slice(n, joints)
    if pair is None:
        return None
    if n < 3 or len(pair) != 2 or len(set(pair)) != 2 or any(not 0 <= j < n for j in pair):
        raise ViewError(f"slice joints {tuple(pair)} cannot be drawn for a space of "
                        f"{n} joints")
    return pair[0], pair[1]


# ------------------------------------------------------------------ what the picture reads


def _table(raw: Any) -> dict[str, Any]:
    return raw if isinstance(raw, dict) else {}


def _num_text(x: float) -> str:
    return f"{x:.3g}".replace("-", "\u2212")


def joint_labels(h: Record, n: int, scene: Scene | None) -> list[str]:
    """One axis label per joint: its number and, where the header says, its name, the
    range a1..a2 of the box X (inequality (1)) and the unit."""
    sc = _table(h.get("scenario"))
    robot, space = _table(sc.get("robot")), _table(sc.get("space"))
    kind = robot.get("kind")
    out = []
    for j in range(n):
        label = f"joint {j}"
        unit = " rad" if kind == "planar-arm" else ""
        if scene is not None and j < len(scene.arm.joints):
            joint = scene.arm.joints[j]
            label += f" {joint.name}"
            unit = " m" if joint.kind == "prismatic" else " rad"
        try:
            lo, hi = float(space["lower"][j]), float(space["upper"][j])
            if math.isfinite(lo) and math.isfinite(hi):
                label += f": {_num_text(lo)} \u2026 {_num_text(hi)}{unit}"
        except (KeyError, TypeError, ValueError, IndexError, OverflowError):
            pass
        out.append(label)
    return out


def memory_mode(h: Record) -> str:
    """``scenario.options.memory`` ("persistent" or "per-call"), "persistent" if unusable."""
    opts = h["scenario"].get("options", {})
    return opts.get("memory", "persistent") if isinstance(opts, dict) else "persistent"


def ball_radii(h: Record, n: int) -> list[float]:
    """The sensor ball's half size along each joint, in lattice steps: the sensor radius
    over the lattice step, else the stencil's extent plus 1/2, else 1."""
    sc = h["scenario"]
    bad = (KeyError, TypeError, ValueError, ZeroDivisionError, OverflowError)

    def usable(xs: Sequence[float]) -> bool:
        return len(xs) == n and all(math.isfinite(x) and 0 < x < 1e9 for x in xs)

    per_joint: list[float] = []
    try:
        r = float(sc["sensor"]["radius"])
        sp = sc["space"]
        steps = [(float(u) - float(lo)) / (int(p) - 1)
                 for lo, u, p in zip(sp["lower"], sp["upper"], sp["points"], strict=True)]
        per_joint = [r / s for s in steps]
    except bad:
        pass
    if not usable(per_joint):
        try:
            st = np.asarray(h.get("stencil"), dtype=np.float64).reshape(-1, n)
            per_joint = [float(x) for x in np.max(np.abs(st), axis=0) + 0.5]
        except bad:
            per_joint = []
    if not usable(per_joint):
        per_joint = [1.0] * n
    return per_joint


def header_line(h: Record, shape: HeaderShape) -> str:
    """The event log's line for the header: scenario, producer, lattice, q0, |B_T|."""
    name = h["scenario"].get("name", "?")
    name = name if isinstance(name, str) else short(name)
    prod = h.get("producer")
    prod = prod if isinstance(prod, dict) else {}
    by = " ".join(str(prod.get(k, "")) for k in ("name", "version")).strip() or "?"
    return (f"header: scenario {name[:80]!r} by {by[:80]}; "
            f"{len(shape.sizes)} joints, lattice {'x'.join(map(str, shape.sizes))}; "
            f"q0 {fmt(shape.q0)}; "
            f"B_T has {len(shape.targets)} targets (preliminary condition 1)")
