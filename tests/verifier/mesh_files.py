"""Small mesh files written by hand for the verifier's mesh tests: a tetrahedron, a cube
of quads, as binary STL, ASCII STL and OBJ bytes, and the header entry of a file."""

from __future__ import annotations

import base64
import hashlib
import struct
import zlib
from collections.abc import Sequence

Vert = tuple[float, float, float]
Face = tuple[int, ...]

TETRA_V: list[Vert] = [(0.0, 0.0, 0.0), (1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)]
TETRA_F: list[Face] = [(0, 2, 1), (0, 1, 3), (0, 3, 2), (1, 2, 3)]
CUBE_V: list[Vert] = [(x, y, z) for x in (-1.0, 1.0) for y in (-1.0, 1.0) for z in (-1.0, 1.0)]
CUBE_F: list[Face] = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4),
                      (1, 5, 7, 3)]  # quads of the cube [-1, 1]^3


def triangles(faces: Sequence[Face]) -> list[tuple[int, int, int]]:
    """Each polygon as a fan from its first corner."""
    return [(f[0], f[j], f[j + 1]) for f in faces for j in range(1, len(f) - 1)]


def obj(verts: Sequence[Sequence[object]], faces: Sequence[Face], negative: bool = False) -> bytes:
    """An OBJ file (vertices written with str(), so decimals as given); ``negative``:
    faces count back from the last vertex."""
    lines = ["# written by tests/verifier/mesh_files.py"]
    lines += ["v " + " ".join(str(x) for x in v) for v in verts]
    n = len(verts)
    for f in faces:
        idx = [str(k - n) if negative else str(k + 1) for k in f]
        lines.append("f " + " ".join(f"{i}/{i}/{i}" for i in idx))
    return ("\n".join(lines) + "\n").encode()


def ascii_stl(verts: Sequence[Sequence[object]], faces: Sequence[Face]) -> bytes:
    out = ["solid t"]
    for a, b, c in triangles(faces):
        out.append(" facet normal 0 0 0\n  outer loop")
        out += [f"   vertex {' '.join(str(x) for x in verts[k])}" for k in (a, b, c)]
        out.append("  endloop\n endfacet")
    out.append("endsolid t")
    return ("\n".join(out) + "\n").encode()


def binary_stl(verts: Sequence[Vert], faces: Sequence[Face], header: bytes = b"") -> bytes:
    tris = triangles(faces)
    out = [header.ljust(80, b" ")[:80], struct.pack("<I", len(tris))]
    for t in tris:
        out.append(struct.pack("<3f", 0.0, 0.0, 0.0))
        for k in t:
            out.append(struct.pack("<3f", *verts[k]))
        out.append(b"\0\0")
    return b"".join(out)


def entry(data: bytes) -> dict[str, str]:
    """The header's ``meshes`` entry of a file's bytes."""
    return {"sha256": hashlib.sha256(data).hexdigest(),
            "zlib": base64.b64encode(zlib.compress(data)).decode()}
