"""Scenario files, the ``urdf`` robot kind: an arm read from a URDF file (and an SRDF)
among boxes and spheres in 3-D (docs/spatial.md, "Scenario keys" and "The header").

Split from :mod:`graspcert.reference.scenario_robots`, which imports it only when a
scenario's robot is of this kind, so that the other kinds' runs do not load the URDF,
mesh and spatial machinery.  :func:`read_urdf_world` is the entry.
"""

from __future__ import annotations

import difflib
import hashlib
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from graspcert.reference.lattice import Lattice
from graspcert.reference.mesh_files import MeshFileError, pack, unpack
from graspcert.reference.meshes import MeshError
from graspcert.reference.scenario_fields import (
    URDF_KEYS,
    ScenarioError,
    Stage,
    number,
    numbers,
    quiet,
    require,
    table,
)
from graspcert.reference.scenario_robots import read_lattice, read_obstacles
from graspcert.reference.scenario_srdf import Srdf, header_srdf, read_srdf
from graspcert.reference.spatial import (
    ObstacleBox,
    ObstacleCylinder,
    ObstacleMesh,
    ObstaclePosedBox,
    ObstacleSphere,
    SpatialArmWorld,
)
from graspcert.reference.urdf import (
    BUILTIN_ARMS,
    BUILTIN_COVER_PAIRS,
    MeshSource,
    URDFError,
    builtin_path,
    files_near,
    loads_urdf,
)
from graspcert.reference.urdf_arm import UrdfArm
from graspcert.reference.uris import UriError, resolve, this_process
from graspcert.traces.files import FileProblem, file_text


@dataclass(frozen=True)
class UrdfRobot:
    """A ``kind = "urdf"`` robot table, read: the arm and the world's other settings."""

    arm: UrdfArm
    spec: dict[str, Any]  # scenario.robot of the trace header, normalised
    tool: tuple[float, float, float]
    self_collision: bool
    allowed_pairs: frozenset[frozenset[str]]
    srdf: Srdf | None = None  # the SRDF read (None without one, or from a header)
    srdf_new: int = 0  # its kept pairs not already allowed by allowed_pairs or covers


def _urdf_source(rb: dict[str, Any], folder: Path | None) -> tuple[str, str, MeshSource]:
    """(the URDF text, how messages name it, where its meshes come from): the header's
    ``urdf_text`` and ``meshes`` if given, else the built-in arm's file, else the file
    relative to the scenario's folder, its meshes found from the file's folder."""
    name = require(rb, "urdf", "robot")
    if not isinstance(name, str) or not name.strip():
        raise ScenarioError(
            f"robot.urdf: expected a built-in arm ({', '.join(BUILTIN_ARMS)}) or a URDF "
            f"file path, got {name!r}")
    if "urdf_text" in rb:
        text = rb["urdf_text"]
        if not isinstance(text, str):
            raise ScenarioError("robot.urdf_text: expected the URDF document as a string")
        try:
            files = unpack(rb.get("meshes", {}))
        except MeshFileError as e:
            raise ScenarioError(str(e)) from None

        def from_header(uri: str) -> bytes:
            if uri not in files:
                raise MeshError(f"{uri!r}: not in the header's robot.meshes")
            return files[uri]

        return text, name, from_header
    if name in BUILTIN_ARMS:
        path = builtin_path(name)
    elif "://" in name:  # package:// or file://, found as ROS tools find them
        try:
            path = resolve(name, folder or Path(), this_process())
        except UriError as e:
            raise ScenarioError(f"robot.urdf: {e}") from None
    else:
        path = (folder or Path()) / name
    try:
        return file_text(path), name, files_near(path.parent)
    except FileProblem as e:
        hint = ""
        if not path.exists() and "/" not in name and not name.endswith(".urdf"):
            near = difflib.get_close_matches(name, list(BUILTIN_ARMS), n=1)
            hint = (f"; not a built-in arm either (built-ins: {', '.join(BUILTIN_ARMS)}"
                    + (f"; did you mean {near[0]!r}?)" if near else ")"))
        raise ScenarioError(f"robot.urdf: {path}: {e}{hint}") from None


def _urdf_root(text: str, where: str) -> str:
    """The URDF's root link (the one link no joint has as child), the default base."""
    try:
        root = ET.fromstring(text)
    except ET.ParseError as e:
        raise ScenarioError(f"robot.urdf: {where}: not readable XML ({e})") from None
    links = [lk.get("name", "") for lk in root.iter("link") if lk.get("name")]
    children = {c.get("link") for j in root.iter("joint") for c in j.iter("child")}
    roots = [lk for lk in dict.fromkeys(links) if lk not in children]
    if len(roots) != 1:
        raise ScenarioError(
            f"robot.base: missing, and {where} has {len(roots)} root links "
            f"({', '.join(map(repr, roots[:5]))}); name the base link")
    return roots[0]


def _link_name(key: str, v: object) -> str:
    if not isinstance(v, str) or not v:
        raise ScenarioError(f"{key}: expected a link name, got {v!r}")
    return v


def _urdf_error(e: URDFError) -> ScenarioError:
    """A URDF problem as one line naming the robot key it comes from."""
    msg = " ".join(str(e).split())
    for key in ("base", "tip", "fixed_joints"):
        if msg.startswith(f"{key}:"):
            return ScenarioError(f"robot.{msg}")
    return ScenarioError(f"robot.urdf: {msg}")


def read_urdf_robot(rb: dict[str, Any], folder: Path | None = None) -> UrdfRobot:
    """Read a ``kind = "urdf"`` robot table (its keys checked by the caller).

    Every URDF problem (:class:`URDFError`) becomes one :class:`ScenarioError` line.
    """
    text, where, meshes = _urdf_source(rb, folder)
    sha = hashlib.sha256(text.encode("utf-8")).hexdigest()
    if "urdf_sha256" in rb and rb["urdf_sha256"] != sha:
        raise ScenarioError(
            f"robot.urdf_sha256: {rb['urdf_sha256']!r} is not the SHA-256 of urdf_text ({sha})")
    builtin = BUILTIN_ARMS.get(where)
    base = (_link_name("robot.base", rb["base"]) if "base" in rb
            else builtin[1] if builtin else _urdf_root(text, where))
    if "tip" in rb:
        tip = _link_name("robot.tip", rb["tip"])
    elif builtin:
        tip = builtin[2]
    else:
        raise ScenarioError("robot.tip: missing (required for a URDF file: the link whose "
                            "frame carries the tool point)")
    fj = rb.get("fixed_joints", {})
    if not isinstance(fj, dict):
        raise ScenarioError("robot.fixed_joints: expected a table { joint = value }")
    fixed = {str(k): number(f"robot.fixed_joints.{k}", v) for k, v in sorted(fj.items())}
    try:
        arm = loads_urdf(text, base, tip, fixed, where=where, meshes=meshes)
    except URDFError as e:
        raise _urdf_error(e) from None
    joints = [j.name for j in arm.joints]
    if "joints" in rb and rb["joints"] != joints:
        raise ScenarioError(f"robot.joints: {rb['joints']!r} are not the chain's joints "
                            f"{joints!r}")
    tool = numbers("robot.tool", rb.get("tool", [0.0, 0.0, 0.0]), 3)
    sc = rb.get("self_collision", True)
    if not isinstance(sc, bool):
        raise ScenarioError(f"robot.self_collision: expected true or false, got {sc!r}")
    pairs = _allowed_pairs(rb.get("allowed_pairs", []), arm)
    if builtin:  # the built-in's cover pairs that meet by construction (docs/spatial.md)
        body = set(arm.links)
        cover = {(min(a, b), max(a, b)) for a, b in BUILTIN_COVER_PAIRS[where]
                 if a in body and b in body}
        pairs = sorted(set(pairs) | cover)
    srdf: Srdf | None = None
    srdf_keys: dict[str, str] = {}
    new = 0
    if "srdf_sha256" in rb:  # a header: the pairs are in allowed_pairs already
        name, digest = header_srdf(rb)
        srdf_keys = {"srdf": name, "srdf_sha256": digest}
    elif "srdf" in rb:
        srdf = read_srdf(rb["srdf"], folder, arm, text)
        new = len(set(srdf.pairs) - set(pairs))
        pairs = sorted(set(pairs) | set(srdf.pairs))
        srdf_keys = {"srdf": srdf.path, "srdf_sha256": srdf.sha256}
    spec = {
        "kind": "urdf", "urdf": where, "urdf_text": text, "urdf_sha256": sha,
        "base": base, "tip": tip, "joints": joints, "tool": list(tool),
        "self_collision": sc, "allowed_pairs": [list(p) for p in pairs],
        "fixed_joints": fixed, **srdf_keys,
    }
    if arm.mesh_files:
        spec["meshes"] = pack(arm.mesh_files)
    return UrdfRobot(arm, spec, (tool[0], tool[1], tool[2]), sc,
                     frozenset(frozenset(p) for p in pairs), srdf, new)


def _allowed_pairs(raw: object, arm: UrdfArm) -> list[tuple[str, str]]:
    """``allowed_pairs`` as sorted ``(a, b)`` with ``a < b``, no repeats; each name a link
    of the arm's body."""
    if not isinstance(raw, list):
        raise ScenarioError("robot.allowed_pairs: expected a list of [link, link] pairs")
    body = set(arm.links)
    out: set[tuple[str, str]] = set()
    for i, pair in enumerate(raw):
        key = f"robot.allowed_pairs[{i}]"
        if not isinstance(pair, list) or len(pair) != 2:
            raise ScenarioError(f"{key}: expected two link names, got {pair!r}")
        a, b = (_link_name(f"{key}[{k}]", v) for k, v in enumerate(pair))
        for k, v in enumerate((a, b)):
            if v not in body:
                raise ScenarioError(f"{key}[{k}]: {v!r} is not a link of the arm's body "
                                    f"(links: {', '.join(arm.links)})")
        if a == b:
            raise ScenarioError(f"{key}: pairs the link {a!r} with itself")
        out.add((min(a, b), max(a, b)))
    return sorted(out)


def read_urdf_world(
    data: dict[str, Any], folder: Path | None, on_stage: Stage = quiet
) -> tuple[Lattice, SpatialArmWorld, dict[str, Any], list[dict[str, Any]], UrdfRobot]:
    """The lattice, world, header robot, obstacles and robot of a ``kind = "urdf"``
    scenario."""
    rb = table(data, "robot", URDF_KEYS)
    robot = read_urdf_robot(rb, folder)
    lattice = read_lattice(data, robot.arm.joints)
    shapes, norm = read_obstacles(data, "urdf", 3, on_stage, folder)
    on_stage(f"building the world: {len(shapes):,} obstacles")
    order = [(ObstacleBox, ObstaclePosedBox), (ObstacleSphere,), (ObstacleMesh,),
             (ObstacleCylinder,)]
    kept = [[i for i, s in enumerate(shapes) if isinstance(s, kinds)] for kinds in order]
    world = SpatialArmWorld(
        lattice, robot.arm, tool=robot.tool,
        boxes=tuple(shapes[i] for i in kept[0]), spheres=tuple(shapes[i] for i in kept[1]),
        meshes=tuple(shapes[i] for i in kept[2]), cylinders=tuple(shapes[i] for i in kept[3]),
        # each one's index among the scenario's obstacles, for the messages that name it
        numbers=tuple(kept[0] + kept[1] + kept[2] + kept[3]),
        self_collision=robot.self_collision, allowed_pairs=robot.allowed_pairs)
    return lattice, world, robot.spec, norm, robot
