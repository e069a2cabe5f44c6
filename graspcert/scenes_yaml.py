"""A ``moveit_msgs/PlanningScene`` written as YAML, read as a scenario's obstacles and start.

The message's world holds collision objects: each an ``id``, a ``header.frame_id``, an
object ``pose`` (newer messages; the identity when absent), ``primitives`` with their
``primitive_poses`` (relative to the object's pose) and ``meshes`` with ``mesh_poses``.
:func:`read_planning_scene` keeps boxes (type 1), spheres (type 2), cylinders (type 3,
dimensions height then radius) and meshes (as OBJ files,
:meth:`graspcert.scenes.Scene.add_mesh`), as :mod:`graspcert.scenes` does for the
``.scene`` text format; cones (4), attached objects and an octomap are listed as not
imported.  A frame other than the arm's base is resolved through the
message's ``fixed_frame_transforms`` (each a ``TransformStamped``: parent
``header.frame_id``, ``child_frame_id``, ``transform``), or refused naming the frame.
The robot state's joint positions, when they name the arm's chain joints, become the
start. docs/scenes.md gives the rules.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

from graspcert.scenes import Quat, Scene, SceneError, Vec, compose, posed_box, posed_cylinder

PRIMITIVES = {1: "box", 2: "sphere", 3: "cylinder", 4: "cone"}
ADD = 0  # CollisionObject.operation


def read_planning_scene(data: Any, base: str) -> Scene:
    """The boxes and spheres of a PlanningScene mapping, in the frame ``base``."""
    if not isinstance(data, Mapping):
        raise SceneError("not a PlanningScene: expected a mapping with a 'world'")
    unknown = [k for k in data if k not in PLANNING_SCENE_KEYS]
    if unknown or "world" not in data:
        raise SceneError(f"not a PlanningScene: {'no world' if not unknown else unknown[0]!r}"
                         f"{' key' if unknown else ''} (expected the fields of "
                         "moveit_msgs/PlanningScene)")
    scene = Scene(str(data.get("name") or "planning scene"))
    frames = scene.frames = _frames(data.get("fixed_frame_transforms") or [], base)
    world = as_map(data["world"], "world")
    for i, ob in enumerate(as_list(world.get("collision_objects") or [],
                                 "world.collision_objects")):
        _object(as_map(ob, f"world.collision_objects[{i}]"), i, scene, frames, base)
    octomap = world.get("octomap")
    inner = octomap.get("octomap") if isinstance(octomap, Mapping) else None
    if isinstance(inner, Mapping) and inner.get("data"):
        scene.skipped.append("the octomap")
    state = data.get("robot_state") or {}
    attached = as_list(as_map(state, "robot_state").get("attached_collision_objects") or [],
                       "robot_state.attached_collision_objects")
    for i, a in enumerate(attached):
        body = a.get("object") if isinstance(a, Mapping) else None
        ident = body.get("id", i) if isinstance(body, Mapping) else i
        scene.skipped.append(f"attached object {ident!r}")
    js = as_map(state.get("joint_state") or {}, "robot_state.joint_state")
    names = as_list(js.get("name") or [], "robot_state.joint_state.name")
    values = as_list(js.get("position") or [], "robot_state.joint_state.position")
    if len(names) != len(values):
        raise SceneError(f"robot_state.joint_state: {len(names)} names and {len(values)} "
                         "positions")
    scene.joints = {str(n): as_number(v, f"robot_state.joint_state.position[{k}]")
                    for k, (n, v) in enumerate(zip(names, values, strict=True))}
    return scene


PLANNING_SCENE_KEYS = {"name", "robot_model_name", "fixed_frame_transforms", "robot_state",
                       "allowed_collision_matrix", "link_padding", "link_scale",
                       "object_colors", "world", "is_diff"}


def _object(ob: Mapping[str, Any], i: int, scene: Scene, frames: Mapping[str, Any],
            base: str) -> None:
    name = str(ob.get("id") or f"object {i}")
    where = f"world.collision_objects[{i}] ({name!r})"
    if ob.get("operation", ADD) != ADD:
        raise SceneError(f"{where}: operation {ob.get('operation')!r}: only ADD (0) objects "
                         "make a world (a diff is not a scene)")
    frame = str(as_map(ob.get("header") or {}, f"{where}.header").get("frame_id") or "")
    outer = frames.get(frame.lstrip("/") or base)
    if outer is None:
        known = ", ".join(sorted(frames)) or "none"
        raise SceneError(f"{where}: frame {frame!r} is not the arm's base {base!r} and no "
                         f"fixed_frame_transforms lead to it (frames known: {known})")
    if "pose" in ob:
        outer = compose(outer, as_pose(ob["pose"], f"{where}.pose"))
    prims = as_list(ob.get("primitives") or [], f"{where}.primitives")
    poses = as_list(ob.get("primitive_poses") or [], f"{where}.primitive_poses")
    if len(prims) != len(poses):
        raise SceneError(f"{where}: {len(prims)} primitives and {len(poses)} primitive_poses")
    for k, (p, pose) in enumerate(zip(prims, poses, strict=True)):
        pk = f"{where}.primitives[{k}]"
        p = as_map(p, pk)
        code = p.get("type")
        kind = PRIMITIVES.get(code) if isinstance(code, int) else None
        if kind is None:
            raise SceneError(f"{pk}.type: {p.get('type')!r} is not a SolidPrimitive type "
                             "(1 box, 2 sphere, 3 cylinder, 4 cone)")
        dims = [as_number(d, f"{pk}.dimensions") for d in as_list(p.get("dimensions") or [],
                                                            f"{pk}.dimensions")]
        if kind == "cone":
            scene.skipped.append(f"{kind} of {name!r}")
            continue
        need = {"box": 3, "sphere": 1, "cylinder": 2}[kind]
        if len(dims) != need:
            raise SceneError(f"{pk}.dimensions: a {kind} has {need}, got {len(dims)}")
        at, quat = compose(outer, as_pose(pose, f"{where}.primitive_poses[{k}]"))
        if kind == "cylinder":  # SolidPrimitive: [CYLINDER_HEIGHT, CYLINDER_RADIUS]
            if not dims[1] > 0 or dims[0] < 0:
                raise SceneError(f"{pk}.dimensions: a cylinder's height must be >= 0 and "
                                 "its radius > 0")
            scene.obstacles.append(posed_cylinder(dims[1], dims[0], at, quat))
        elif kind == "sphere":
            if not dims[0] > 0:
                raise SceneError(f"{pk}.dimensions: the radius must be > 0")
            scene.obstacles.append({"sphere": {"center": list(at), "radius": dims[0]}})
        else:
            if any(d < 0 for d in dims):
                raise SceneError(f"{pk}.dimensions: a size is negative")
            scene.obstacles.append(posed_box(dims, at, quat))
    meshes = as_list(ob.get("meshes") or [], f"{where}.meshes")
    mesh_poses = as_list(ob.get("mesh_poses") or [], f"{where}.mesh_poses")
    if len(meshes) != len(mesh_poses):
        raise SceneError(f"{where}: {len(meshes)} meshes and {len(mesh_poses)} mesh_poses")
    for k, (m, pose) in enumerate(zip(meshes, mesh_poses, strict=True)):
        mk = f"{where}.meshes[{k}]"
        m = as_map(m, mk)
        verts = [tuple(repr(as_number(as_map(v, f"{mk}.vertices").get(c), f"{mk}.vertices"))
                       for c in "xyz") for v in as_list(m.get("vertices") or [], f"{mk}.vertices")]
        tris = []
        for t in as_list(m.get("triangles") or [], f"{mk}.triangles"):
            ids = as_list(as_map(t, f"{mk}.triangles").get("vertex_indices"),
                          f"{mk}.triangles.vertex_indices")
            if any(isinstance(i, bool) or not isinstance(i, int) for i in ids):
                raise SceneError(f"{mk}.triangles: vertex_indices must be whole numbers")
            tris.append(tuple(ids))
        at, quat = compose(outer, as_pose(pose, f"{where}.mesh_poses[{k}]"))
        scene.add_mesh(name, verts, tris, at, quat, mk)


def _frames(raw: Any, base: str) -> dict[str, tuple[Vec, Quat]]:
    """Each frame that fixed transforms lead to from ``base``, either way along each
    transform (a parent of the base, such as ``world``, through the inverse), and its
    pose in the base frame."""
    edges: dict[str, list[tuple[str, tuple[Vec, Quat]]]] = {}
    for k, t in enumerate(as_list(raw, "fixed_frame_transforms")):
        key = f"fixed_frame_transforms[{k}]"
        t = as_map(t, key)
        parent = str(as_map(t.get("header") or {}, f"{key}.header").get("frame_id") or "")
        child = str(t.get("child_frame_id") or "")
        if not child:
            raise SceneError(f"{key}: no child_frame_id")
        tf = as_map(t.get("transform"), f"{key}.transform")
        pose = as_pose({"position": tf.get("translation"), "orientation": tf.get("rotation")},
                       f"{key}.transform")
        a, b = parent.lstrip("/"), child.lstrip("/")
        edges.setdefault(a, []).append((b, pose))  # b's pose in a
        edges.setdefault(b, []).append((a, _inverse(pose)))  # a's pose in b
    out: dict[str, tuple[Vec, Quat]] = {base: ((0.0, 0.0, 0.0), (1.0, 0.0, 0.0, 0.0))}
    todo = [base]
    while todo:  # breadth first from the base: each frame once
        at = todo.pop(0)
        for other, pose in edges.get(at, []):
            if other not in out:
                out[other] = compose(out[at], pose)
                todo.append(other)
    return out


def _inverse(pose: tuple[Vec, Quat]) -> tuple[Vec, Quat]:
    """The inverse pose, in float64: the conjugate turn, the position turned back."""
    (tx, ty, tz), (w, x, y, z) = pose
    back = (w, -x, -y, -z)
    (px, py, pz), _ = compose(((0.0, 0.0, 0.0), back), ((-tx, -ty, -tz), (1.0, 0.0, 0.0, 0.0)))
    return (px, py, pz), back


def as_pose(raw: Any, where: str) -> tuple[Vec, Quat]:
    pose = as_map(raw, where)
    p = as_map(pose.get("position") or {}, f"{where}.position")
    o = as_map(pose.get("orientation") or {"w": 1.0}, f"{where}.orientation")
    at = tuple(as_number(p.get(c, 0.0), f"{where}.position.{c}") for c in "xyz")
    w, x, y, z = (as_number(o.get(c, 0.0), f"{where}.orientation.{c}") for c in "wxyz")
    if w == x == y == z == 0:
        raise SceneError(f"{where}.orientation: a quaternion of norm 0 is no rotation")
    return (at[0], at[1], at[2]), (w, x, y, z)


def as_map(v: Any, where: str) -> Mapping[str, Any]:
    if not isinstance(v, Mapping):
        raise SceneError(f"{where}: expected a mapping, got {type(v).__name__}")
    return v


def as_list(v: Any, where: str) -> Sequence[Any]:
    if not isinstance(v, list):
        raise SceneError(f"{where}: expected a list, got {type(v).__name__}")
    return v


def as_number(v: Any, where: str) -> float:
    try:
        ok = not isinstance(v, bool) and isinstance(v, int | float) and math.isfinite(v)
    except OverflowError:  # an integer beyond any float
        ok = False
    if not ok:
        raise SceneError(f"{where}: {str(v)[:40]!r} is not a finite number")
    return float(v)
