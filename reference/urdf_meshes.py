"""A URDF's collision meshes for the producer's loader (docs/urdf.md, "Meshes"): where
their bytes come from, a ``<mesh>`` element's filename and scale, and the closed mesh
read from the bytes (``reference/meshes.py``), refused unless closed."""

from __future__ import annotations

from collections.abc import Callable
from fractions import Fraction
from pathlib import Path
from typing import Any

import numpy as np

from graspcert.reference.meshes import Mesh, MeshError, open_edges, read_mesh
from graspcert.reference.uris import UriError, resolve, this_process

MeshSource = Callable[[str], bytes]  # a mesh URI's file bytes


def _dec(x: float) -> Fraction:
    """The decimal a URDF number stands for: its float's shortest round-trip form."""
    return Fraction(repr(float(x)))


def files_near(folder: Path) -> MeshSource:
    """The mesh source of a URDF in ``folder``: each URI found as ROS tools find it
    (``reference.uris``), its bytes read."""
    places = this_process()

    def fetch(uri: str) -> bytes:
        try:
            path = resolve(uri, folder, places)
        except UriError as e:
            raise MeshError(str(e)) from None
        try:
            return path.read_bytes()
        except OSError as exc:
            raise MeshError(f"{uri}: {path}: cannot read ({exc.strerror or exc})") from None

    return fetch


def mesh_element(g: Any) -> tuple[str, tuple[float, float, float]]:
    """A ``<mesh>`` element's filename and scale (three finite non-zero numbers, or one
    for all three); :class:`MeshError` otherwise."""
    uri = str(g.mesh.filename or "")
    if not uri:
        raise MeshError("a <mesh> collision element without a filename")
    raw = g.mesh.scale if g.mesh.scale is not None else (1.0, 1.0, 1.0)
    with np.errstate(all="ignore"):
        vals = np.asarray(raw, dtype=np.float64).reshape(-1)
    if vals.size == 1:
        vals = np.repeat(vals, 3)
    if vals.size != 3 or not np.isfinite(vals).all():
        raise MeshError(f"mesh {uri!r}: scale: expected three finite numbers")
    if np.any(vals == 0):
        raise MeshError(f"mesh {uri!r}: a scale of 0 leaves no solid")
    return uri, (float(vals[0]), float(vals[1]), float(vals[2]))


def closed_mesh(uri: str, data: bytes, scale: tuple[float, float, float]) -> Mesh:
    """The mesh of ``data`` scaled exactly (each scale number a URDF decimal), refused
    unless closed (docs/spatial.md, "Meshes: which set a mesh stands for")."""
    mesh = read_mesh(data, uri, (_dec(scale[0]), _dec(scale[1]), _dec(scale[2])))
    bad = open_edges(mesh)
    if bad:
        raise MeshError(f"mesh {uri!r} is open: {len(bad):,} edges not in exactly two "
                        "triangles (only closed meshes bound a solid)")
    return mesh
