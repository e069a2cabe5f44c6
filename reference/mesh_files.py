"""Mesh files in a trace header: each collision mesh's bytes, compressed, with their
SHA-256, keyed by the URI as the URDF writes it (docs/spatial.md, "Meshes: which set
a mesh stands for", "The header").  The verifier reads the same entries with its own
code; these are the producer's, used to write a header and to read one back (a
scenario parsed from a trace needs no mesh on disk)."""

from __future__ import annotations

import base64
import binascii
import hashlib
import zlib
from collections.abc import Mapping
from typing import Any

MAX_INFLATED = 1 << 30  # bytes a mesh entry may inflate to


class MeshFileError(ValueError):
    """A header's ``meshes`` entry that is not a mesh file's bytes; one line."""


def pack(files: Mapping[str, bytes]) -> dict[str, dict[str, str]]:
    """The header's ``meshes`` object for the files, sorted by URI."""
    return {uri: {"sha256": hashlib.sha256(data).hexdigest(),
                  "zlib": base64.b64encode(zlib.compress(data, 9)).decode("ascii")}
            for uri, data in sorted(files.items())}


def unpack(raw: object, where: str = "robot.meshes") -> dict[str, bytes]:
    """The bytes of each entry of a header's ``meshes``, each checked against its hash."""
    if not isinstance(raw, dict):
        raise MeshFileError(f"{where}: expected an object {{uri: {{sha256, zlib}}}}")
    out: dict[str, bytes] = {}
    for uri, entry in raw.items():
        key = f"{where}[{uri!r}]"
        if not isinstance(entry, dict) or set(entry) != {"sha256", "zlib"}:
            raise MeshFileError(f"{key}: expected exactly the keys sha256 and zlib")
        sha, packed = entry["sha256"], entry["zlib"]
        if not isinstance(sha, str) or not isinstance(packed, str):
            raise MeshFileError(f"{key}: sha256 and zlib must be strings")
        out[uri] = _inflate(packed, key)
        if hashlib.sha256(out[uri]).hexdigest() != sha:
            raise MeshFileError(f"{key}: the bytes do not hash to its sha256 (the mesh or "
                                "the hash was changed)")
    return out


def _inflate(packed: str, key: str) -> bytes:
    try:
        data = base64.b64decode(packed.encode("ascii"), validate=True)
    except (binascii.Error, UnicodeEncodeError):
        raise MeshFileError(f"{key}: zlib is not base64") from None
    d = zlib.decompressobj()
    try:
        out = d.decompress(data, MAX_INFLATED)
    except zlib.error as e:
        raise MeshFileError(f"{key}: zlib does not inflate ({e})") from None
    if d.unconsumed_tail or not d.eof:
        if d.unconsumed_tail:
            raise MeshFileError(f"{key}: inflates to more than {MAX_INFLATED:,} bytes")
        raise MeshFileError(f"{key}: zlib data is truncated")
    return out


def entries(spec: Mapping[str, Any]) -> int:
    """How many mesh files a header robot table carries."""
    m = spec.get("meshes")
    return len(m) if isinstance(m, dict) else 0
