"""Vendors' robot descriptions as they are installed (the ``robots`` extra brings
example-robot-data): every collision mesh of its Panda and UR5 is found through its
``package://`` URI and read exactly (reference/uris.py, reference/meshes.py)."""

from __future__ import annotations

import importlib.metadata
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

from graspcert.reference.meshes import open_edges, parse_scale, read_mesh
from graspcert.reference.uris import resolve, this_process
from tests.support import ROOT, subprocess_env

try:
    importlib.metadata.distribution("example-robot-data")
except importlib.metadata.PackageNotFoundError:  # pragma: no cover - the test extra has it
    pytest.skip("the robots extra (example-robot-data) is not installed", allow_module_level=True)

PANDA_SRDF = "package://example-robot-data/robots/panda_description/srdf/panda.srdf"
ARMS = {  # the arm's URDF, and its collision meshes as the vendor ships them
    "panda": ("package://example-robot-data/robots/panda_description/urdf/panda.urdf", 9),
    "ur5": ("package://example-robot-data/robots/ur_description/urdf/ur5_robot.urdf", 7),
}


@pytest.mark.parametrize("arm", sorted(ARMS))
def test_every_collision_mesh_of_a_vendor_arm_is_found_and_read(arm: str) -> None:
    uri, expected = ARMS[arm]
    places = this_process()
    urdf = resolve(uri, Path.cwd(), places)
    meshes = [m for c in ET.parse(urdf).getroot().iter("collision") for m in c.iter("mesh")]
    assert len(meshes) == expected
    for m in meshes:
        name = m.get("filename", "")
        assert name.startswith("package://"), name
        mesh = read_mesh(resolve(name, urdf.parent, places).read_bytes(), name,
                         parse_scale(m.get("scale")))
        assert len(mesh.triangles) >= 100, name
        assert open_edges(mesh) == [], f"{name} is not closed"
        lo, hi = mesh.bounds()
        assert all(0 < h - lo_k < 1 for lo_k, h in zip(lo, hi, strict=True)), name  # metres


def test_the_vendors_panda_srdf_applies_to_the_built_in_panda(tmp_path: Path) -> None:
    """example-robot-data's panda.srdf, named by its package:// URI, gives the built-in
    Panda (the same link names) its 35 disabled pairs; the header records the URI."""
    scene = tmp_path / "s.toml"
    scene.write_text((ROOT / "scenarios" / "panda-shelf.toml").read_text().replace(
        'urdf = "panda"', 'urdf = "panda"\nsrdf = "' + PANDA_SRDF + '"'))
    r = subprocess.run([sys.executable, "-m", "graspcert", "check", str(scene)],
                       capture_output=True, text=True, env=subprocess_env(), timeout=600)
    assert r.returncode == 0, r.stderr
    line = next(x for x in r.stdout.splitlines() if x.strip().startswith("srdf"))
    assert f"{PANDA_SRDF}: 35 disabled pairs; 35 kept" in line and "0 dropped" in line


def test_check_counts_the_vendor_ur5_s_meshes() -> None:
    """``graspcert check`` on a meshed arm says how many meshes, triangles and bytes the
    trace will carry."""
    r = subprocess.run([sys.executable, "-m", "graspcert", "check", "ur5-vendor-wall"],
                       capture_output=True, text=True, env=subprocess_env(), timeout=600)
    assert r.returncode == 0, r.stderr
    line = next(x for x in r.stdout.splitlines() if x.strip().startswith("meshes"))
    assert "7 collision meshes on 7 links, 5,328 triangles, all closed; 7 files" in line
