"""Collision meshes read exactly: STL (binary and ASCII) and Wavefront OBJ (docs/urdf.md,
"Meshes").

A mesh file becomes a :class:`Mesh`: its vertices as exact rationals (a binary STL's
float32 values, an ASCII file's decimals, each times the URDF's ``scale``, also read as
an exact decimal) and its triangles as index triples, with the vertices merged where
they are exactly equal.  Nothing here rounds: whatever needs no motion (closedness,
bounding boxes) is computed on these rationals, in the link's own frame.

A mesh is *closed* when every edge (an unordered pair of vertices) belongs to exactly
two triangles; :func:`open_edges` lists the edges that do not.  Degenerate triangles
(two equal vertices) are dropped, as they bound nothing.

Bad input is a :class:`MeshError`, one line: an empty file, a format not read (the
formats read are named), a truncated binary STL, a number that is not finite or whose
exponent is beyond :data:`MAX_EXPONENT`, a face naming a missing vertex, more than
:data:`MAX_TRIANGLES` triangles.
"""

from __future__ import annotations

import math
import re
import struct
from collections import Counter
from dataclasses import dataclass
from fractions import Fraction
from pathlib import PurePath

MAX_TRIANGLES = 2_000_000  # a stated limit: beyond it a mesh is refused, not read slowly
FORMATS = (".stl", ".obj")  # the suffixes read (case-insensitive)

Vertex = tuple[Fraction, Fraction, Fraction]
Triangle = tuple[int, int, int]


class MeshError(ValueError):
    """A mesh file that cannot be read; the message is one line."""


@dataclass(frozen=True)
class Mesh:
    """Vertices (exact, scaled) and triangles (indices into them, each a real triangle)."""

    vertices: tuple[Vertex, ...]
    triangles: tuple[Triangle, ...]

    def bounds(self) -> tuple[Vertex, Vertex]:
        """The smallest axis-aligned box holding every vertex, exactly."""
        lo = tuple(min(v[k] for v in self.vertices) for k in range(3))
        hi = tuple(max(v[k] for v in self.vertices) for k in range(3))
        return (lo[0], lo[1], lo[2]), (hi[0], hi[1], hi[2])


MAX_EXPONENT = 10_000  # a decimal's written exponent beyond this is refused


def exact_decimal(text: str, what: str) -> Fraction:
    """A decimal as written (``1e-3``, ``-0.25``), exactly; not a number, not finite, or
    with an exponent beyond :data:`MAX_EXPONENT` (``1e-99999``: its Fraction would be
    huge, though its float is 0): :class:`MeshError`."""
    try:
        f = float(text)
    except ValueError:
        raise MeshError(f"{what}: {text!r} is not a number") from None
    if not math.isfinite(f):
        raise MeshError(f"{what}: {text!r} is not finite")
    word = text.strip()
    _, sep, tail = word.lower().partition("e")
    if sep and abs(int(tail)) > MAX_EXPONENT:
        raise MeshError(f"{what}: {text!r} has an exponent beyond {MAX_EXPONENT:,}")
    try:
        return Fraction(word)
    except ValueError:  # float() takes forms Fraction does not ("1_0", "infinity" is caught)
        raise MeshError(f"{what}: {text!r} is not a number") from None


def parse_scale(text: str | None) -> Vertex:
    """A URDF mesh ``scale`` attribute ("sx sy sz"), exactly; None is 1 1 1."""
    if text is None:
        return (Fraction(1), Fraction(1), Fraction(1))
    parts = text.split()
    if len(parts) != 3:
        raise MeshError(f"scale: expected three numbers, got {text!r}")
    sx, sy, sz = (exact_decimal(p, "scale") for p in parts)
    return (sx, sy, sz)


def _binary_stl(data: bytes, where: str) -> list[tuple[Vertex, Vertex, Vertex]]:
    (count,) = struct.unpack_from("<I", data, 80)
    if count > MAX_TRIANGLES:
        raise MeshError(f"{where}: {count:,} triangles, more than the {MAX_TRIANGLES:,} read")
    if len(data) < 84 + 50 * count:
        raise MeshError(f"{where}: a binary STL of {count:,} triangles needs "
                        f"{84 + 50 * count:,} bytes, the file has {len(data):,}")
    out: list[tuple[Vertex, Vertex, Vertex]] = []
    for i in range(count):
        vals = struct.unpack_from("<9f", data, 84 + 50 * i + 12)
        if not all(math.isfinite(v) for v in vals):
            raise MeshError(f"{where}: triangle {i} has a coordinate that is not finite")
        q = [Fraction(v) for v in vals]
        out.append(((q[0], q[1], q[2]), (q[3], q[4], q[5]), (q[6], q[7], q[8])))
    return out


def _ascii_stl(text: str, where: str) -> list[tuple[Vertex, Vertex, Vertex]]:
    out: list[tuple[Vertex, Vertex, Vertex]] = []
    corners: list[Vertex] = []
    for n, line in enumerate(text.splitlines(), 1):
        words = line.split()
        if not words:
            continue
        if words[0].lower() == "vertex":
            if len(words) != 4:
                raise MeshError(f"{where}: line {n}: expected 'vertex x y z'")
            x, y, z = (exact_decimal(w, f"{where}: line {n}") for w in words[1:])
            corners.append((x, y, z))
        elif words[0].lower() == "endloop":
            if len(corners) != 3:
                raise MeshError(f"{where}: line {n}: a facet with {len(corners)} vertices "
                                "(an STL facet has 3)")
            out.append((corners[0], corners[1], corners[2]))
            corners = []
            if len(out) > MAX_TRIANGLES:
                raise MeshError(f"{where}: more than the {MAX_TRIANGLES:,} triangles read")
    return out


def _obj(text: str, where: str) -> list[tuple[Vertex, Vertex, Vertex]]:
    verts: list[Vertex] = []
    out: list[tuple[Vertex, Vertex, Vertex]] = []
    for n, line in enumerate(text.splitlines(), 1):
        words = line.split("#", 1)[0].split()
        if not words:
            continue
        if words[0] == "v":
            if len(words) < 4:
                raise MeshError(f"{where}: line {n}: expected 'v x y z'")
            x, y, z = (exact_decimal(w, f"{where}: line {n}") for w in words[1:4])
            verts.append((x, y, z))
        elif words[0] == "f":
            idx: list[int] = []
            for w in words[1:]:
                head = w.split("/", 1)[0]
                if not re.fullmatch(r"-?[0-9]+", head):
                    raise MeshError(f"{where}: line {n}: {w!r} is not a vertex index")
                k = int(head)
                k = k - 1 if k > 0 else len(verts) + k  # OBJ counts from 1; negative: back
                if not 0 <= k < len(verts):
                    raise MeshError(f"{where}: line {n}: face names vertex {head}, and "
                                    f"{len(verts)} are defined before it")
                idx.append(k)
            if len(idx) < 3:
                raise MeshError(f"{where}: line {n}: a face needs at least 3 vertices")
            for j in range(1, len(idx) - 1):  # a polygon fan-triangulated from its first
                out.append((verts[idx[0]], verts[idx[j]], verts[idx[j + 1]]))
            if len(out) > MAX_TRIANGLES:
                raise MeshError(f"{where}: more than the {MAX_TRIANGLES:,} triangles read")
    return out


def read_mesh(data: bytes, name: str, scale: Vertex | None = None) -> Mesh:
    """The mesh of a file's bytes, each vertex times ``scale`` (None: 1 1 1); ``name``
    (its URI or path) picks the format by suffix and names it in messages."""
    suffix = PurePath(name.split("?", 1)[0]).suffix.lower()
    if suffix not in FORMATS:
        raise MeshError(f"{name}: a {suffix or 'suffix-less'} mesh is not read (read: "
                        f"{', '.join(f[1:].upper() for f in FORMATS)})")
    if not data.strip():
        raise MeshError(f"{name}: the file is empty")
    if suffix == ".stl":
        is_binary = (len(data) >= 84 and
                     len(data) == 84 + 50 * struct.unpack_from("<I", data, 80)[0])
        if is_binary or data.lstrip()[:5].lower() != b"solid":
            if len(data) < 84:
                raise MeshError(f"{name}: too short for a binary STL ({len(data)} bytes)")
            tris = _binary_stl(data, name)
        else:
            tris = _ascii_stl(_text(data, name), name)
    else:
        tris = _obj(_text(data, name), name)
    return _indexed(tris, scale or parse_scale(None), name)


def _text(data: bytes, name: str) -> str:
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError:
        raise MeshError(f"{name}: not UTF-8 text (an ASCII mesh was expected)") from None


def _indexed(tris: list[tuple[Vertex, Vertex, Vertex]], scale: Vertex, name: str) -> Mesh:
    index: dict[Vertex, int] = {}
    triangles: list[Triangle] = []
    for tri in tris:
        ids = []
        for v in tri:
            sv = (v[0] * scale[0], v[1] * scale[1], v[2] * scale[2])
            ids.append(index.setdefault(sv, len(index)))
        if len(set(ids)) == 3:  # a degenerate triangle bounds nothing
            triangles.append((ids[0], ids[1], ids[2]))
    if not triangles:
        raise MeshError(f"{name}: no triangle with three distinct vertices")
    return Mesh(tuple(index), tuple(triangles))


def open_edges(mesh: Mesh) -> list[tuple[int, int]]:
    """The edges not in exactly two triangles (sorted): none for a closed mesh."""
    count: Counter[tuple[int, int]] = Counter()
    for a, b, c in mesh.triangles:
        for u, v in ((a, b), (b, c), (c, a)):
            count[(min(u, v), max(u, v))] += 1
    return sorted(e for e, n in count.items() if n != 2)
