"""The 3-D workspace of a ``urdf`` world, posed with the verifier's own kinematics.

A trace of a spatial arm (docs/spatial.md, "The header") carries everything needed to draw the arm:
the URDF text, the chain's ``base`` and ``tip``, the ``tool`` point, the held ``fixed_joints``, the
lattice (joint value ``lower + k·step``), the obstacles (``box`` and ``sphere``) and the object with
its tolerance.  :func:`read_scene` reads those from a header with
:func:`graspcert.verifier.world.urdf_reader.parse_urdf`, and :class:`Scene` poses the collision
primitives (:meth:`SpatialArm.body_frames`) and the tool point (:meth:`SpatialArm.tip_frame`) for a
batch of lattice points.

This is drawing only, in float64: nothing here judges a configuration (that is the
verifier's job, exactly).  A URDF cylinder is drawn as the capsule it is judged as
(docs/spatial.md, "Which sets meet"); a collision mesh as its triangles, read from
the header's bytes by the verifier's reader (its floats, posed by the same frames).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from fractions import Fraction
from typing import Any

import numpy as np
import numpy.typing as npt

from graspcert.verifier.world.urdf_mesh_read import MeshRefused, entry_bytes, read_mesh
from graspcert.verifier.world.urdf_reader import SpatialArm, UrdfRefused, parse_urdf

Floats = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]
Vec3 = tuple[float, float, float]

KIND = "urdf"


class SceneError(ValueError):
    """A ``urdf`` header whose arm or workspace cannot be drawn; the message is one line."""


def _num(x: Any, what: str) -> float:
    """A finite JSON number (not a bool)."""
    if type(x) not in (int, float):
        raise SceneError(f"{what}: a number expected, got {x!r:.40}")
    v = float(x)
    if not math.isfinite(v):
        raise SceneError(f"{what}: {x!r} is not finite")
    return v


def _nums(raw: Any, what: str, n: int) -> tuple[float, ...]:
    if not isinstance(raw, list) or len(raw) != n:
        raise SceneError(f"{what}: a list of {n} numbers expected, got {raw!r:.60}")
    return tuple(_num(x, f"{what}[{i}]") for i, x in enumerate(raw))


def _vec3(raw: Any, what: str) -> Vec3:
    x, y, z = _nums(raw, what, 3)
    return (x, y, z)


def _str(raw: Any, what: str) -> str:
    if not isinstance(raw, str) or not raw:
        raise SceneError(f"{what}: a name expected, got {raw!r:.40}")
    return raw


def quaternions(rot: Floats) -> Floats:
    """Rotation matrices (..., 3, 3) -> unit quaternions (..., 4) as x, y, z, w (Rerun's order).

    Shepperd's method: the largest of |w|, |x|, |y|, |z| from the diagonal, the other
    three from the off-diagonal sums and differences divided by it (so no component
    is the square root of a tiny, rounded number); w >= 0."""
    m = np.asarray(rot, dtype=np.float64)
    shape = m.shape[:-2]
    m = m.reshape(-1, 3, 3)
    d0, d1, d2 = m[:, 0, 0], m[:, 1, 1], m[:, 2, 2]
    a01, a10 = m[:, 0, 1], m[:, 1, 0]
    a02, a20 = m[:, 0, 2], m[:, 2, 0]
    a12, a21 = m[:, 1, 2], m[:, 2, 1]
    big = np.stack([1 + d0 + d1 + d2, 1 + d0 - d1 - d2, 1 - d0 + d1 - d2, 1 - d0 - d1 + d2], 1)
    pick = np.argmax(big, axis=1)
    s = 2 * np.sqrt(np.maximum(big[np.arange(len(m)), pick], 1e-300))  # 4 |that component|
    cand = np.stack([
        np.stack([(a21 - a12) / s, (a02 - a20) / s, (a10 - a01) / s, s / 4], 1),  # w largest
        np.stack([s / 4, (a01 + a10) / s, (a02 + a20) / s, (a21 - a12) / s], 1),  # x
        np.stack([(a01 + a10) / s, s / 4, (a12 + a21) / s, (a02 - a20) / s], 1),  # y
        np.stack([(a02 + a20) / s, (a12 + a21) / s, s / 4, (a10 - a01) / s], 1),  # z
    ], 1)
    q = cand[np.arange(len(m)), pick]
    q *= np.where(q[:, 3:] < 0, -1.0, 1.0)
    out: Floats = (q / np.linalg.norm(q, axis=1, keepdims=True)).reshape(*shape, 4)
    return out


@dataclass(frozen=True)
class Primitives:
    """The collision primitives of M poses, each kind flattened pose by pose.

    Capsules (URDF cylinders): ``caps_start`` is the centre of the first end cap (Rerun's
    capsule runs from its origin along +z for ``caps_length``), ``caps_quat`` the
    rotation (x, y, z, w).  Spheres: centre and radius.  Boxes: centre, half sizes,
    rotation.  ``per`` is how many of each kind one pose holds.
    """

    poses: int
    caps_start: Floats
    caps_quat: Floats
    caps_length: Floats
    caps_radius: Floats
    sph_center: Floats
    sph_radius: Floats
    box_center: Floats
    box_half: Floats
    box_quat: Floats
    mesh_vertices: Floats  # (M·V, 3): every mesh's vertices, pose by pose (V per pose)

    @property
    def per(self) -> dict[str, int]:
        m = max(self.poses, 1)
        return {"capsules": len(self.caps_start) // m, "spheres": len(self.sph_center) // m,
                "boxes": len(self.box_center) // m, "meshes": len(self.mesh_vertices) // m}


@dataclass(frozen=True)
class Scene:
    """What the 3-D workspace shows: the arm, the lattice's joint values, the obstacles
    and the object, all in the base frame (metres)."""

    arm: SpatialArm
    lower: Floats  # (n,)
    step: Floats  # (n,)
    tool: Floats  # (3,), in the tip frame
    boxes: tuple[tuple[Vec3, Vec3], ...]  # (lower, upper)
    spheres: tuple[tuple[Vec3, float], ...]  # (centre, radius)
    object: Vec3 | None
    tolerance: float
    # boxes at any pose: centre, half sizes, the unit quaternion x, y, z, w (Rerun's order)
    posed: tuple[tuple[Vec3, Vec3, tuple[float, float, float, float]], ...] = ()
    # meshes at their pose: the vertices in the base frame (V, 3), the triangles (T, 3)
    meshes: tuple[tuple[Floats, npt.NDArray[np.int64]], ...] = ()
    # cylinders at any pose: centre, (radius, length), the unit quaternion x, y, z, w
    cylinders: tuple[Posed, ...] = ()

    @property
    def n(self) -> int:
        return len(self.arm.joints)

    def values(self, pts: npt.ArrayLike) -> Floats:
        """Joint values ``lower + k·step`` of lattice points (M, n) (docs/spatial.md)."""
        k = np.asarray(pts, dtype=np.float64).reshape(-1, self.n)
        out: Floats = self.lower + k * self.step
        return out

    def tool_points(self, pts: npt.ArrayLike) -> Floats:
        """The tool point in the base frame for each lattice point, (M, 3)."""
        rot, pos = self.arm.tip_frame(self.values(pts))
        out: Floats = pos + rot @ self.tool
        return out

    def primitives(self, pts: npt.ArrayLike) -> Primitives:
        """The arm's collision primitives posed at each lattice point."""
        q = self.values(pts)
        m = len(q)
        rot, pos = self.arm.body_frames(q)  # (M, P, 3, 3), (M, P, 3)
        shapes = [b.shape for b in self.arm.bodies]
        sizes = [b.size for b in self.arm.bodies]

        def pick(shape: str) -> list[int]:
            return [i for i, s in enumerate(shapes) if s == shape]

        cyl, sph, box, mesh = pick("cylinder"), pick("sphere"), pick("box"), pick("mesh")
        verts = [rot[:, i] @ self.arm.bodies[i].mesh.floats.T + pos[:, i, :, None]  # type: ignore[union-attr]
                 for i in mesh]  # (M, 3, V_i) each
        mesh_v = (np.concatenate([v.transpose(0, 2, 1) for v in verts], axis=1).reshape(-1, 3)
                  if verts else np.zeros((0, 3)))
        c_rot = rot[:, cyl].reshape(-1, 3, 3)
        c_len = np.tile([sizes[i][1] for i in cyl], m).astype(np.float64)
        c_start = pos[:, cyl].reshape(-1, 3) - c_rot[:, :, 2] * (c_len[:, None] / 2)
        b_rot = rot[:, box].reshape(-1, 3, 3)
        return Primitives(
            poses=m,
            caps_start=c_start,
            caps_quat=quaternions(c_rot).reshape(-1, 4),
            caps_length=c_len,
            caps_radius=np.tile([sizes[i][0] for i in cyl], m).astype(np.float64),
            sph_center=pos[:, sph].reshape(-1, 3),
            sph_radius=np.tile([sizes[i][0] for i in sph], m).astype(np.float64),
            box_center=pos[:, box].reshape(-1, 3),
            box_half=np.tile(np.array([sizes[i] for i in box], dtype=np.float64).reshape(-1, 3),
                             (m, 1)) / 2,
            box_quat=quaternions(b_rot).reshape(-1, 4),
            mesh_vertices=mesh_v,
        )

    def mesh_triangles(self) -> npt.NDArray[np.int64]:
        """The triangles of every mesh body, as indices into one pose's
        ``mesh_vertices`` (the bodies' vertices one after another)."""
        out, at = [], 0
        for b in self.arm.bodies:
            if b.mesh is not None:
                out.append(np.asarray(b.mesh.triangles, dtype=np.int64) + at)
                at += len(b.mesh.floats)
        return np.concatenate(out) if out else np.zeros((0, 3), dtype=np.int64)

    def bounds(self, q0: Sequence[int]) -> tuple[Floats, Floats]:
        """A box round the obstacles, the object, the arm at q0 and its base (for the camera)."""
        pts: list[Floats] = [np.zeros((1, 3))]
        for lo, hi in self.boxes:
            pts.append(np.array([lo, hi]))
        for c, r in self.spheres:
            pts.append(np.array([c]) + np.array([[-r] * 3, [r] * 3]))
        for c, h, _ in self.posed:  # the ball round a turned box
            r = float(np.linalg.norm(h))
            pts.append(np.array([c]) + np.array([[-r] * 3, [r] * 3]))
        pts += [v for v, _ in self.meshes]
        for c, (r, length, _), _ in self.cylinders:  # the ball round a cylinder
            ball = float(np.hypot(r, length / 2))
            pts.append(np.array([c]) + np.array([[-ball] * 3, [ball] * 3]))
        if self.object is not None:
            pts.append(np.array([self.object]))
        _, body = self.arm.body_frames(self.values([q0]))
        pts.append(body.reshape(-1, 3))
        pts.append(self.tool_points([q0]))
        allp = np.concatenate(pts)
        return allp.min(axis=0), allp.max(axis=0)


Posed = tuple[Vec3, Vec3, tuple[float, float, float, float]]
Placed = tuple[Floats, npt.NDArray[np.int64]]


def _obstacles(raw: Any) -> tuple[tuple[tuple[Vec3, Vec3], ...], tuple[tuple[Vec3, float], ...],
                                  tuple[Posed, ...], tuple[Placed, ...], tuple[Posed, ...]]:
    if raw is None:
        return (), (), (), (), ()
    if not isinstance(raw, list):
        raise SceneError(f"scenario.obstacles: a list expected, got {raw!r:.40}")
    boxes: list[tuple[Vec3, Vec3]] = []
    spheres: list[tuple[Vec3, float]] = []
    posed: list[Posed] = []
    meshes: list[Placed] = []
    cylinders: list[Posed] = []
    for i, ob in enumerate(raw):
        key = f"scenario.obstacles[{i}]"
        if not isinstance(ob, dict) or len(ob) != 1:
            raise SceneError(f"{key}: one of {{box}} or {{sphere}} expected, got {ob!r:.60}")
        (shape, body), = ob.items()
        if not isinstance(body, dict):
            raise SceneError(f"{key}.{shape}: an object expected")
        if shape == "mesh":
            meshes.append(_mesh(body, f"{key}.mesh"))
        elif shape == "cylinder":
            r = _num(body.get("radius"), f"{key}.cylinder.radius")
            length = _num(body.get("length"), f"{key}.cylinder.length")
            c, _, q = _posed({"size": [0.0, 0.0, 0.0], "pose": body.get("pose")},
                             f"{key}.cylinder")
            cylinders.append((c, (r, length, 0.0), q))
        elif shape == "box" and "pose" in body:
            posed.append(_posed(body, f"{key}.box"))
        elif shape == "box":
            lo, hi = _vec3(body.get("lower"), f"{key}.box.lower"), \
                _vec3(body.get("upper"), f"{key}.box.upper")
            if any(a > b for a, b in zip(lo, hi, strict=True)):
                raise SceneError(f"{key}.box: lower is above upper")
            boxes.append((lo, hi))
        elif shape == "sphere":
            r = _num(body.get("radius"), f"{key}.sphere.radius")
            if r < 0:
                raise SceneError(f"{key}.sphere.radius: {r} is below 0")
            spheres.append((_vec3(body.get("center"), f"{key}.sphere.center"), r))
        else:
            raise SceneError(f"{key}: {shape!r:.30} is not an obstacle of a urdf world "
                             "(box, sphere, mesh or cylinder)")
    return tuple(boxes), tuple(spheres), tuple(posed), tuple(meshes), tuple(cylinders)


def _mesh(body: dict[str, Any], key: str) -> Placed:
    """A mesh obstacle, as drawn: its vertices placed in the base frame by its pose (the
    unit quaternion's rotation, in float64), its triangles; read from the header's bytes
    by the verifier's reader."""
    c, _, (x, y, z, w) = _posed({"size": [0.0, 0.0, 0.0], "pose": body.get("pose")}, key)
    scale = _vec3(body.get("scale"), f"{key}.scale")
    uri = _str(body.get("file"), f"{key}.file")
    try:
        data = entry_bytes({k: body.get(k) for k in ("sha256", "zlib")})
        shape = read_mesh(data, uri, (Fraction(repr(scale[0])), Fraction(repr(scale[1])),
                                      Fraction(repr(scale[2]))), body.get("hull") is True)
    except MeshRefused as e:
        raise SceneError(f"{key}: {e}") from None
    rot = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                    [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                    [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
    return shape.floats @ rot.T + np.array(c), np.asarray(shape.triangles, dtype=np.int64)


def _posed(body: dict[str, Any], key: str) -> Posed:
    """A box at any pose, as drawn: centre, half sizes, the unit quaternion (x, y, z, w)."""
    size = _vec3(body.get("size"), f"{key}.size")
    pose = body.get("pose")
    if not isinstance(pose, dict) or not isinstance(pose.get("quaternion"), dict):
        raise SceneError(f"{key}.pose: {{position, quaternion {{w, x, y, z}}}} expected")
    q = pose["quaternion"]
    w, x, y, z = (_num(q.get(c), f"{key}.pose.quaternion.{c}") for c in "wxyz")
    norm = math.hypot(w, x, y, z)
    if not norm > 0:
        raise SceneError(f"{key}.pose.quaternion: norm 0, no rotation")
    half = (size[0] / 2, size[1] / 2, size[2] / 2)
    return (_vec3(pose.get("position"), f"{key}.pose.position"), half,
            (x / norm, y / norm, z / norm, w / norm))


def read_scene(header: Mapping[str, Any], sizes: Sequence[int]) -> Scene:
    """The 3-D scene of a ``urdf`` header (docs/spatial.md); :class:`SceneError` (one line)
    when the URDF does not parse with the verifier's reader, its chain does not have
    one joint per lattice axis, or a field is malformed."""
    sc = header.get("scenario")
    robot = sc.get("robot") if isinstance(sc, dict) else None
    if not isinstance(sc, dict) or not isinstance(robot, dict):
        raise SceneError("scenario.robot is missing")
    text = robot.get("urdf_text")
    if not isinstance(text, str):
        raise SceneError(f"scenario.robot.urdf_text: the URDF text expected, got {text!r:.40}")
    base = _str(robot.get("base"), "scenario.robot.base")
    tip = _str(robot.get("tip"), "scenario.robot.tip")
    held_raw = robot.get("fixed_joints", {})
    if not isinstance(held_raw, dict):
        raise SceneError("scenario.robot.fixed_joints: an object expected")
    held = {str(k): _num(v, f"scenario.robot.fixed_joints.{k}") for k, v in held_raw.items()}
    tool = _vec3(robot.get("tool", [0.0, 0.0, 0.0]), "scenario.robot.tool")
    raw = robot.get("meshes", {})
    if not isinstance(raw, dict):
        raise SceneError("scenario.robot.meshes: an object expected")
    try:
        meshes = {str(uri): entry_bytes(entry) for uri, entry in raw.items()}
    except MeshRefused as e:
        raise SceneError(f"scenario.robot.meshes: {e}") from None
    try:
        arm = parse_urdf(text, base, tip, held, meshes)
    except (UrdfRefused, ValueError, TypeError) as e:
        raise SceneError(f"scenario.robot.urdf_text: {' '.join(str(e).split())[:160]}") from None
    names = [j.name for j in arm.joints]
    n = len(sizes)
    if len(names) != n:
        raise SceneError(f"scenario.robot: the chain from {base!r} to {tip!r} has {len(names)} "
                         f"joints, the lattice {n}")
    listed = robot.get("joints")
    if listed is not None and listed != names:
        raise SceneError(f"scenario.robot.joints: {listed!r:.80} is not the chain's joints "
                         f"{names!r:.80}")
    space = sc.get("space")
    space = space if isinstance(space, dict) else {}
    lower = np.array(_nums(space.get("lower"), "scenario.space.lower", n))
    upper = np.array(_nums(space.get("upper"), "scenario.space.upper", n))
    pts = np.array(sizes, dtype=np.float64)
    step = np.where(pts > 1, (upper - lower) / np.maximum(pts - 1, 1), 0.0)
    boxes, spheres, posed, placed, cylinders = _obstacles(sc.get("obstacles"))
    tg = sc.get("targets")
    obj: Vec3 | None = None
    tol = 0.0
    if isinstance(tg, dict) and "object" in tg:
        obj = _vec3(tg.get("object"), "scenario.targets.object")
        tol = _num(tg.get("tolerance", 0.0), "scenario.targets.tolerance")
        if tol < 0:
            raise SceneError(f"scenario.targets.tolerance: {tol} is below 0")
    return Scene(arm, lower, step, np.array(tool), boxes, spheres, obj, tol, posed, placed,
                 cylinders)


def is_spatial(header: Mapping[str, Any]) -> bool:
    """Whether a header's robot is a ``urdf`` arm."""
    sc = header.get("scenario")
    robot = sc.get("robot") if isinstance(sc, dict) else None
    return isinstance(robot, dict) and robot.get("kind") == KIND


def spread_joints(q0: Sequence[int], targets: Sequence[Sequence[int]],
                  k: int = 3) -> tuple[int, ...]:
    """The ``k`` joints along which q0 and the targets spread the most (in lattice steps),
    in joint order; ties go to the lower joint.  The default projection of a spatial
    arm's configuration space: the joints the run must move most."""
    pts = np.asarray([q0, *targets], dtype=np.int64)
    spread = pts.max(axis=0) - pts.min(axis=0)
    order = sorted(range(len(q0)), key=lambda j: (-int(spread[j]), j))
    return tuple(sorted(order[:k]))
