"""The verifier's own mesh reader: a collision mesh from the header's bytes
(docs/spatial.md, "Meshes: which set a mesh stands for"; docs/urdf.md, "Meshes").

Written apart from the producer's reader, to the same rules:

* the header's entry ``{"sha256": hex, "zlib": base64}`` is decoded with the standard
  library (``base64``, ``zlib`` with an inflated size cap of INFLATE_CAP bytes,
  ``hashlib``): the inflated bytes must hash to ``sha256`` (:func:`entry_bytes`);
* the format is the URI's suffix (``.stl``, ``.obj``, case-insensitive); an STL is
  binary when its length is 84 + 50·count, else ASCII when it starts with ``solid``,
  else binary (and refused when too short or truncated); an ASCII STL's facets are
  ``vertex x y z`` lines closed by ``endloop``, three each; an OBJ's ``v x y z`` and
  ``f a/b/c ...`` lines (negative indices count back; each polygon a fan from its
  first corner; ``#`` starts a comment);
* a vertex is the file's value exactly (a binary STL's float32, an ASCII decimal as
  written) times the scale; exactly equal vertices are one (indices in the order first
  met), a triangle with two equal corners is dropped;
* refused: an empty file, no triangle left, more than MAX_TRIANGLES triangles, a value
  that is not finite, a face naming a vertex not defined before it, and an open mesh
  (an edge not in exactly two triangles).

The result, :class:`MeshShape`, also holds what the kernels need once: the float64
vertices, the triangles of exactly zero area (``flat``, with the two corners that end
the segment they are), each shell's reference vertex (the least index of the shell's
vertices; shells are the classes of triangles joined by shared vertices), the
symmetric box about the frame's origin holding every vertex (``half``), and ``reach``,
the largest |x| + |y| + |z| of a vertex (an upper bound of every vertex's length).
Every message is one line; :class:`MeshRefused` carries it.
"""

from __future__ import annotations

import base64
import binascii
import hashlib
import itertools
import math
import re
import struct
import zlib
from collections import Counter
from dataclasses import dataclass
from fractions import Fraction
from pathlib import PurePath
from typing import cast

import numpy as np
import numpy.typing as npt

from graspcert.verifier.world.common import to_float
from graspcert.verifier.world.urdf_mesh_hull import HullRefused, hull_of

MAX_TRIANGLES = 2_000_000
INFLATE_CAP = 2 ** 30  # bytes: a mesh entry inflating beyond this is refused
FORMATS = (".stl", ".obj")
_CHUNK = 1 << 20
_HEX = re.compile(r"[0-9a-f]{64}")
_INDEX = re.compile(r"-?[0-9]+")
_EXPONENT = re.compile(r"[eE]([+-]?[0-9_]+)")
MAX_EXPONENT = 10_000  # a decimal's exponent: beyond, refused (its Fraction would be huge)

Q3 = tuple[Fraction, Fraction, Fraction]
Num = Fraction | float  # a file's number exactly: a decimal, or a float32 widened
N3 = tuple[Num, Num, Num]
Corners = tuple[N3, N3, N3]
Ints = npt.NDArray[np.int64]


class MeshRefused(ValueError):
    """A mesh the verifier does not take; the message is one line."""


@dataclass(frozen=True, eq=False)
class MeshShape:
    """A closed mesh in its collision element's frame (module docstring)."""

    uri: str
    vertices: tuple[Q3, ...]  # exact, scaled, merged; index = order first met
    floats: npt.NDArray[np.float64]  # (V, 3): the nearest float64 of each coordinate
    triangles: Ints  # (T, 3) vertex indices, three distinct each
    flat: npt.NDArray[np.bool_]  # (T,): exactly zero area (three collinear corners)
    ends: Ints  # (T, 2): for a flat triangle, the two corners ending its segment
    refs: tuple[int, ...]  # each shell's reference vertex, in order of index
    half: Q3  # max(|lo_k|, |hi_k|) of the vertices, per axis
    reach: Fraction  # max over vertices of |x| + |y| + |z|


def float_above(x: Fraction) -> float:
    """A float64 at least x, for x >= 0 (inf past the range)."""
    f = to_float(x)
    return f if f == math.inf or Fraction(f) >= x else math.nextafter(f, math.inf)


def entry_bytes(entry: object, cap: int = INFLATE_CAP) -> bytes:
    """The file bytes of one ``scenario.robot.meshes`` entry, checked against its hash
    (MeshRefused, one line, for anything else)."""
    if type(entry) is not dict or set(entry) != {"sha256", "zlib"}:
        raise MeshRefused("expected an object with exactly sha256 and zlib")
    digest, packed = entry["sha256"], entry["zlib"]
    if type(digest) is not str or not _HEX.fullmatch(digest):
        raise MeshRefused("sha256: expected 64 lowercase hex digits")
    if type(packed) is not str:
        raise MeshRefused("zlib: expected a base64 string")
    try:
        raw = base64.b64decode(packed, validate=True)
    except (binascii.Error, ValueError):
        raise MeshRefused("zlib: not base64") from None
    data = _inflate(raw, cap)
    if hashlib.sha256(data).hexdigest() != digest:
        raise MeshRefused("sha256: not the SHA-256 of the inflated bytes (the mesh was "
                          "changed, or the hash was)")
    return data


def _inflate(raw: bytes, cap: int) -> bytes:
    """zlib-inflate ``raw``, refusing a stream that is broken, incomplete, followed by
    more bytes, or inflates to more than ``cap`` bytes (never holding more than that)."""
    d = zlib.decompressobj()
    parts: list[bytes] = []
    size = 0
    todo = raw
    try:
        while True:
            out = d.decompress(todo, _CHUNK)
            size += len(out)
            if size > cap:
                raise MeshRefused(f"zlib: inflates to more than {cap:,} bytes")
            parts.append(out)
            todo = d.unconsumed_tail
            if d.eof or (not todo and not out):
                break
    except zlib.error as exc:
        raise MeshRefused(f"zlib: does not inflate ({exc})") from None
    if not d.eof:
        raise MeshRefused("zlib: the stream is incomplete")
    if d.unused_data:
        raise MeshRefused("zlib: bytes after the end of the stream")
    return b"".join(parts)


def _decimal(text: str, where: str) -> Fraction:
    """A decimal of an ASCII mesh as written, exactly; refused unless a finite number."""
    try:
        f = float(text)
    except ValueError:
        raise MeshRefused(f"{where}: {text!r} is not a number") from None
    if not math.isfinite(f):
        raise MeshRefused(f"{where}: {text!r} is not finite")
    exp = _EXPONENT.search(text)
    if exp and abs(int(exp.group(1))) > MAX_EXPONENT:  # 1e-999999999: a huge denominator
        raise MeshRefused(f"{where}: {text!r} has an exponent beyond {MAX_EXPONENT}")
    try:
        return Fraction(text)
    except ValueError:
        raise MeshRefused(f"{where}: {text!r} is not a number") from None


def _binary(data: bytes, where: str) -> list[Corners]:
    """80 header bytes, a little-endian count, then per triangle 50 bytes: a normal and
    three corners as float32s (the normal is not read) and a 2-byte attribute."""
    if len(data) < 84:
        raise MeshRefused(f"{where}: too short for a binary STL ({len(data)} bytes)")
    count = int.from_bytes(data[80:84], "little")
    if count > MAX_TRIANGLES:
        raise MeshRefused(f"{where}: {count:,} triangles, more than the {MAX_TRIANGLES:,} "
                          "read")
    end = 84 + 50 * count
    if len(data) < end:
        raise MeshRefused(f"{where}: a binary STL of {count:,} triangles needs {end:,} "
                          f"bytes, the file has {len(data):,}")
    out: list[Corners] = []
    for i, rec in enumerate(struct.iter_unpack("<12fH", data[84:end])):
        c = rec[3:12]
        if not all(math.isfinite(x) for x in c):
            raise MeshRefused(f"{where}: triangle {i} has a coordinate that is not finite")
        out.append((c[0:3], c[3:6], c[6:9]))  # float32s widened to floats: exact
    return out


def _ascii_stl(text: str, where: str) -> list[Corners]:
    """The words ``vertex x y z``, three to each facet closed by ``endloop``; the
    other words (solid, facet normal, outer loop, endfacet, endsolid) are not read."""
    words = text.split()
    out: list[Corners] = []
    open_facet: list[N3] = []
    i = 0
    while i < len(words):
        w = words[i].lower()
        if w == "vertex":
            nums = words[i + 1:i + 4]
            if len(nums) != 3 or any(x.lower() in ("vertex", "endloop") for x in nums):
                raise MeshRefused(f"{where}: facet {len(out)}: expected 'vertex x y z'")
            x, y, z = (_decimal(t, f"{where}: facet {len(out)}") for t in nums)
            open_facet.append((x, y, z))
            i += 4
            continue
        if w == "endloop":
            if len(open_facet) != 3:
                raise MeshRefused(f"{where}: facet {len(out)} has {len(open_facet)} "
                                  "vertices (an STL facet has 3)")
            out.append((open_facet[0], open_facet[1], open_facet[2]))
            open_facet = []
            if len(out) > MAX_TRIANGLES:
                raise MeshRefused(f"{where}: more than the {MAX_TRIANGLES:,} triangles read")
        i += 1
    return out


def _obj_index(word: str, defined: int, where: str) -> int:
    """A face corner ``i``, ``i/t``, ``i/t/n`` or ``i//n``: its vertex, counted from 1,
    or from the end when negative; only vertices defined before the face count."""
    head = word.partition("/")[0]
    if not _INDEX.fullmatch(head):
        raise MeshRefused(f"{where}: {word!r} is not a vertex index")
    k = int(head)
    at = defined + k if k < 0 else k - 1
    if k == 0 or not 0 <= at < defined:
        raise MeshRefused(f"{where}: face names vertex {head}, and {defined} are defined "
                          "before it")
    return at


def _obj(text: str, where: str) -> list[Corners]:
    """``v x y z [w]`` lines and ``f`` lines of three or more corners, each polygon
    split into the fan of triangles from its first corner; the rest is not read."""
    verts: list[N3] = []
    out: list[Corners] = []
    for n, line in enumerate(text.splitlines(), 1):
        tag, *args = line.partition("#")[0].split() or [""]
        at = f"{where}: line {n}"
        if tag == "v":
            if len(args) < 3:
                raise MeshRefused(f"{at}: expected 'v x y z'")
            x, y, z = (_decimal(t, at) for t in args[:3])
            verts.append((x, y, z))
        elif tag == "f":
            ring = [verts[_obj_index(w, len(verts), at)] for w in args]
            if len(ring) < 3:
                raise MeshRefused(f"{at}: a face needs at least 3 vertices")
            out.extend((ring[0], b, c) for b, c in itertools.pairwise(ring[1:]))
            if len(out) > MAX_TRIANGLES:
                raise MeshRefused(f"{where}: more than the {MAX_TRIANGLES:,} triangles read")
    return out


def _text(data: bytes, where: str) -> str:
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError:
        raise MeshRefused(f"{where}: not UTF-8 text (an ASCII mesh was expected)") from None


def corners_of(data: bytes, uri: str) -> list[Corners]:
    """The triangles of a file as read, before scaling and merging."""
    where = f"mesh {uri!r}"
    suffix = PurePath(uri.split("?", 1)[0]).suffix.lower()
    if suffix not in FORMATS:
        raise MeshRefused(f"{where}: a {suffix or 'suffix-less'} mesh is not read (read: "
                          f"{', '.join(f[1:].upper() for f in FORMATS)})")
    if not data.strip():
        raise MeshRefused(f"{where}: the file is empty")
    if suffix == ".obj":
        return _obj(_text(data, where), where)
    binary = len(data) >= 84 and len(data) == 84 + 50 * struct.unpack_from("<I", data, 80)[0]
    if binary or data.lstrip()[:5].lower() != b"solid":
        return _binary(data, where)
    return _ascii_stl(_text(data, where), where)


def _sub(a: Q3, b: Q3) -> Q3:
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def _flat(a: Q3, b: Q3, c: Q3) -> bool:
    u, v = _sub(b, a), _sub(c, a)
    return (u[1] * v[2] == u[2] * v[1] and u[2] * v[0] == u[0] * v[2]
            and u[0] * v[1] == u[1] * v[0])


def _surely_not_flat(raw: npt.NDArray[np.float64], tri: Ints) -> npt.NDArray[np.bool_]:
    """Triangles whose corners are surely not collinear, by float64 on the corners as
    read (collinearity does not change under a scale with no zero; the rest are decided
    exactly).  Each number is within an ulp of its float; where every coordinate is 0 or
    of magnitude in [1e-100, 1e100], nothing under- or overflows, and a cross product
    component is within 16 ulp of M = the sum of its two products' magnitude bounds, so
    one beyond 1e-12 M is not zero."""
    a, b, c = raw[tri[:, 0]], raw[tri[:, 1]], raw[tri[:, 2]]
    mag = np.abs(np.stack([a, b, c], axis=1))
    fine = ((mag == 0) | ((mag >= 1e-100) & (mag <= 1e100))).all(axis=(1, 2))
    u, v = b - a, c - a
    su, sv = np.abs(a) + np.abs(b), np.abs(a) + np.abs(c)  # bounds on |u|, |v|
    out = np.zeros(len(tri), dtype=bool)
    for i, j in ((1, 2), (2, 0), (0, 1)):
        cross = u[:, i] * v[:, j] - u[:, j] * v[:, i]
        m = su[:, i] * sv[:, j] + su[:, j] * sv[:, i]
        out |= np.abs(cross) > 1e-12 * m
    sure: npt.NDArray[np.bool_] = out & fine
    return sure


def _shell_refs(count: int, tris: list[tuple[int, int, int]]) -> tuple[int, ...]:
    """The least vertex index of each class of triangles joined by shared vertices."""
    parent = list(range(count))

    def find(x: int) -> int:
        while parent[x] != x:
            parent[x] = parent[parent[x]]
            x = parent[x]
        return x

    for a, b, c in tris:
        for u in (b, c):
            ra, ru = find(a), find(u)
            if ra != ru:
                parent[max(ra, ru)] = min(ra, ru)  # the root is the class's least index
    return tuple(sorted({find(a) for a, _, _ in tris}))


def read_mesh(data: bytes, uri: str, scale: Q3, hull: bool = False) -> MeshShape:
    """The closed mesh of a file's bytes, each vertex times ``scale``; with ``hull``, the
    convex hull of its vertices instead (:mod:`graspcert.verifier.world.urdf_mesh_hull`),
    the file then need not be closed.

    With no zero in ``scale``, scaling is one to one: corners are merged as read (a
    float32 and its Fraction are equal and hash alike) and only the distinct ones are
    scaled, in the order first met, as merging the scaled corners would give."""
    where = f"mesh {uri!r}"
    one_to_one = all(x != 0 for x in scale)
    index: dict[N3, int] = {}
    tris: list[tuple[int, int, int]] = []

    def scaled(v: N3) -> Q3:
        return (Fraction(v[0]) * scale[0], Fraction(v[1]) * scale[1],
                Fraction(v[2]) * scale[2])

    for corners in corners_of(data, uri):
        ids = [index.setdefault(v if one_to_one else scaled(v), len(index))
               for v in corners]
        if len(set(ids)) == 3:
            tris.append((ids[0], ids[1], ids[2]))
    if not tris:
        raise MeshRefused(f"{where}: no triangle with three distinct vertices")
    if hull:
        every = [scaled(v) if one_to_one else cast(Q3, v) for v in index]
        try:
            kept, hull_tris = hull_of(every, where)
        except HullRefused as e:
            raise MeshRefused(str(e)) from None
        index = {cast(N3, every[k]): j for j, k in enumerate(kept)}  # scaled already
        tris, one_to_one = hull_tris, False
    edges: Counter[tuple[int, int]] = Counter()
    for a, b, c in tris:
        for u, v in ((a, b), (b, c), (c, a)):
            edges[(min(u, v), max(u, v))] += 1
    bad = sum(1 for n in edges.values() if n != 2)
    if bad:
        raise MeshRefused(f"{where} is open: {bad} edges not in exactly two triangles")
    verts: tuple[Q3, ...] = tuple(scaled(v) if one_to_one else cast(Q3, v) for v in index)
    tri = np.array(tris, dtype=np.int64).reshape(-1, 3)
    sure = _surely_not_flat(np.array(list(index), dtype=np.float64), tri) if one_to_one \
        else np.zeros(len(tris), dtype=bool)
    flat = [not s and _flat(verts[a], verts[b], verts[c])
            for (a, b, c), s in zip(tris, sure.tolist(), strict=True)]
    ends: list[tuple[int, int]] = []
    for (a, b, c), f in zip(tris, flat, strict=True):
        if not f:
            ends.append((a, b))
            continue
        pairs = ((a, b), (b, c), (a, c))
        ends.append(max(pairs, key=lambda e: sum(x * x for x in _sub(verts[e[0]],
                                                                      verts[e[1]]))))
    half = tuple(max(abs(v[k]) for v in verts) for k in range(3))
    return MeshShape(
        uri=uri, vertices=verts,
        floats=np.array([[to_float(x) for x in v] for v in verts], dtype=np.float64),
        triangles=tri,
        flat=np.array(flat, dtype=bool), ends=np.array(ends, dtype=np.int64).reshape(-1, 2),
        refs=_shell_refs(len(verts), tris), half=(half[0], half[1], half[2]),
        reach=max(abs(v[0]) + abs(v[1]) + abs(v[2]) for v in verts))
