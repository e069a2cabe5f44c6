"""Mutations of a meshed arm's trace: the header carries every collision mesh's bytes
and SHA-256 (docs/spatial.md, "Meshes: which set a mesh stands for"), and the verifier
reads them itself, so a changed, moved or missing mesh is REJECTED by the right check.

The honest trace is a fresh run of ``ur5-vendor-wall`` (example-robot-data's UR5 with
its meshes and SRDF, the ``robots`` extra): its readings report forbidden points
where the arm's meshes meet the wall.  The same trace, copied alone to another folder
(away from any mesh file) and checked from there, is ACCEPTED, and so is a fresh run
of ``panda-vendor-shelf``.
"""

from __future__ import annotations

import base64
import copy
import hashlib
import importlib.metadata
import json
import re
import shutil
import struct
import subprocess
import sys
import zlib
from pathlib import Path

import pytest

from graspcert.reference.spatial import SpatialArmWorld
from tests.support import subprocess_env
from tests.support.traces import Record, builtin, checks, explain, produce, verify

try:
    importlib.metadata.distribution("example-robot-data")
except importlib.metadata.PackageNotFoundError:  # pragma: no cover - the test extra has it
    pytest.skip("the robots extra (example-robot-data) is not installed", allow_module_level=True)

SCENE = "ur5-vendor-wall"


@pytest.fixture(scope="module")
def honest(tmp_path_factory: pytest.TempPathFactory) -> tuple[list[Record], Path]:
    path = tmp_path_factory.mktemp("honest") / f"{SCENE}.jsonl"
    records = produce(builtin(SCENE), path)
    assert verify(records).accepted
    return records, path


def _meshes(records: list[Record]) -> dict[str, dict[str, str]]:
    out: dict[str, dict[str, str]] = records[0]["scenario"]["robot"]["meshes"]
    return out


def _bytes(entry: dict[str, str]) -> bytes:
    return zlib.decompress(base64.b64decode(entry["zlib"]))


def _put(entry: dict[str, str], data: bytes, rehash: bool) -> None:
    entry["zlib"] = base64.b64encode(zlib.compress(data)).decode("ascii")
    if rehash:
        entry["sha256"] = hashlib.sha256(data).hexdigest()


def _reported_link(records: list[Record]) -> str:
    """The link whose mesh makes the first reported forbidden point forbidden (the
    producer's explanation, used only to pick the mesh that matters)."""
    world = builtin(SCENE).world
    assert isinstance(world, SpatialArmWorld)
    for r in records:
        if r["type"] == "sense":
            for p in r["forbidden"]:
                m = re.search(r"link '([^']+)' meets obstacles", world.explain(tuple(p)) or "")
                if m:
                    return m.group(1)
    raise AssertionError("no reported point is explained by a link meeting the wall")


def _uri_of(records: list[Record], link: str) -> str:
    text = records[0]["scenario"]["robot"]["urdf_text"]
    block = re.search(rf'<link name="{re.escape(link)}">.*?</link>', text, re.S)
    assert block is not None
    coll = re.search(r"<collision>.*?<mesh filename=\"([^\"]+)\"", block.group(0), re.S)
    assert coll is not None
    return coll.group(1)


def _scaled_stl(data: bytes, k: float) -> bytes:
    """A binary STL with every vertex moved to k times itself (normals kept)."""
    (count,) = struct.unpack_from("<I", data, 80)
    assert len(data) == 84 + 50 * count, "a binary STL"
    out = bytearray(data)
    for i in range(count):
        at = 84 + 50 * i + 12
        vals = struct.unpack_from("<9f", data, at)
        struct.pack_into("<9f", out, at, *(v * k for v in vals))
    return bytes(out)


def test_a_mesh_byte_changed_with_the_hash_kept_is_a_format_violation(
        honest: tuple[list[Record], Path]) -> None:
    records = copy.deepcopy(honest[0])
    uri, entry = next(iter(_meshes(records).items()))
    data = bytearray(_bytes(entry))
    data[100] ^= 0x01
    _put(entry, bytes(data), rehash=False)
    report = verify(records)
    assert not report.accepted
    assert any(v.invariant == "format" and "sha256" in v.message and uri in v.message
               for v in report.violations), explain(report)


def test_a_mesh_moved_with_the_hash_updated_makes_a_reading_false(
        honest: tuple[list[Record], Path]) -> None:
    records = copy.deepcopy(honest[0])
    uri = _uri_of(records, _reported_link(records))
    entry = _meshes(records)[uri]
    _put(entry, _scaled_stl(_bytes(entry), 0.25), rehash=True)
    report = verify(records)
    assert not report.accepted
    assert ("ground-truth", "sensor-false") in checks(report), explain(report)


def test_a_mesh_dropped_from_the_header_is_a_format_violation(
        honest: tuple[list[Record], Path]) -> None:
    records = copy.deepcopy(honest[0])
    uri = next(iter(_meshes(records)))
    del _meshes(records)[uri]
    report = verify(records)
    assert not report.accepted
    assert any(v.invariant == "format" and uri in v.message for v in report.violations), \
        explain(report)


def test_a_mesh_entry_the_body_does_not_use_is_a_format_violation(
        honest: tuple[list[Record], Path]) -> None:
    records = copy.deepcopy(honest[0])
    meshes = _meshes(records)
    meshes["package://nowhere/extra.stl"] = dict(next(iter(meshes.values())))
    report = verify(records)
    assert not report.accepted and "format" in {v.invariant for v in report.violations}


@pytest.mark.parametrize("scene", [SCENE, "panda-vendor-shelf"])
def test_the_trace_moved_alone_to_another_folder_is_accepted(
        honest: tuple[list[Record], Path], tmp_path: Path, scene: str) -> None:
    """No mesh file, no ROS_PACKAGE_PATH, another working folder: the header is enough,
    for the vendor UR5 and the vendor Panda alike (verified with ground truth)."""
    trace = honest[1]
    if scene != SCENE:
        trace = tmp_path / f"{scene}.jsonl"
        produce(builtin(scene), trace)
    moved = tmp_path / "elsewhere" / "t.jsonl"
    moved.parent.mkdir()
    shutil.copy(trace, moved)
    env = {k: v for k, v in subprocess_env().items()
           if k not in ("ROS_PACKAGE_PATH", "AMENT_PREFIX_PATH")}
    r = subprocess.run([sys.executable, "-m", "graspcert.verifier", "--json", str(moved)],
                       capture_output=True, text=True, cwd=moved.parent, env=env, timeout=600)
    assert r.returncode == 0, r.stdout + r.stderr
    report = json.loads(r.stdout.splitlines()[0])
    assert report["accepted"] is True and report["ground_truth"] is True, r.stdout
