"""Mesh obstacles of a ``urdf`` scenario (docs/spatial.md, "Mesh obstacles").

    [[obstacles]]
    mesh = { file = "rock.stl", scale = [1, 1, 1],
             pose = { position = [x, y, z], quaternion = { w = 1, x = 0, y = 0, z = 0 } } }

``file`` is found as a URDF's mesh is (relative to the scenario's folder, or a
``package://`` or ``file://`` URI, ``reference/uris.py``); ``scale`` (default 1) and
``pose`` (default: at the origin, unturned) are optional.  The mesh must be closed: it
stands for the solid it bounds, as an arm's mesh does; with ``hull = true`` it stands
for the convex hull of its vertices instead (``reference/mesh_hull.py``), and need not
be closed.  In a trace header the entry
also carries the file's bytes, compressed, with their SHA-256 (the keys ``sha256`` and
``zlib`` of ``robot.meshes``), so a scenario read back from a trace needs no file.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from graspcert.reference.lattice import exact
from graspcert.reference.mesh_files import MeshFileError, pack, unpack
from graspcert.reference.mesh_hull import convex_hull
from graspcert.reference.meshes import MeshError, read_mesh
from graspcert.reference.scenario_fields import ScenarioError, no_unknown, numbers, require
from graspcert.reference.spatial_bodies import ObstacleMesh
from graspcert.reference.urdf_meshes import closed_mesh, files_near

MESH_KEYS = {"file", "scale", "pose", "hull", "sha256", "zlib"}
IDENTITY = {"position": [0.0, 0.0, 0.0], "quaternion": {"w": 1.0, "x": 0.0, "y": 0.0, "z": 0.0}}


def read_mesh_obstacle(body: dict[str, Any], k: str, folder: Path | None,
                       read_pose: Any) -> tuple[ObstacleMesh, dict[str, Any]]:
    """The obstacle of a ``mesh = {…}`` table and its header form (``read_pose``: the
    scenario's pose reader, ``{position, quaternion}`` → (position, w x y z))."""
    no_unknown(body, MESH_KEYS, k)
    uri = require(body, "file", k)
    if not isinstance(uri, str) or not uri:
        raise ScenarioError(f"{k}.file: expected the mesh file's name (an STL or OBJ)")
    scale = numbers(f"{k}.scale", body.get("scale", [1.0, 1.0, 1.0]), 3)
    for i, s in enumerate(scale):
        if s == 0:
            raise ScenarioError(f"{k}.scale[{i}]: a scale of 0 leaves no solid")
    pos, quat = read_pose(body.get("pose", IDENTITY), f"{k}.pose")
    hull = body.get("hull", False)
    if not isinstance(hull, bool):
        raise ScenarioError(f"{k}.hull: expected true or false")
    try:
        if "sha256" in body or "zlib" in body:  # a header: the bytes are here
            data = unpack({uri: {key: body.get(key) for key in ("sha256", "zlib")}}, k)[uri]
        else:
            data = files_near(folder if folder is not None else Path.cwd())(uri)
        if hull:  # the convex hull of its vertices: the file need not be closed
            sq = (exact(scale[0]), exact(scale[1]), exact(scale[2]))
            mesh = convex_hull(read_mesh(data, uri, sq), uri)
        else:
            mesh = closed_mesh(uri, data, (scale[0], scale[1], scale[2]))
    except (MeshError, MeshFileError) as e:
        raise ScenarioError(f"{k}: {e}") from None
    norm = {"mesh": {"file": uri, "scale": list(scale), "pose": {
        "position": list(pos), "quaternion": dict(zip("wxyz", quat, strict=True))},
        **({"hull": True} if hull else {}), **pack({uri: data})[uri]}}
    return ObstacleMesh(uri, mesh, pos, quat), norm
