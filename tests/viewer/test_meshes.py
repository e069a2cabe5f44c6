"""A meshed arm in the 3-D workspace (docs/viewer.md): the collision meshes are drawn as
meshes, their triangles once (static) and their vertices at every pose, posed by the
verifier's own kinematics and read from the header's mesh bytes by the verifier's
reader.  The traces are fresh runs of ``ur5-vendor-wall`` and ``panda-vendor-shelf``
(example-robot-data's UR5 and Panda, the ``robots`` extra)."""

from __future__ import annotations

import importlib.metadata
from pathlib import Path

import numpy as np
import pytest

from graspcert.viewer.record import save_rrd
from graspcert.viewer.spatial import read_scene
from tests.support.traces import builtin, produce
from tests.viewer.test_recording import count, last, read_rrd
from tests.viewer.test_spatial import joint_values, trajectory

try:
    importlib.metadata.distribution("example-robot-data")
except importlib.metadata.PackageNotFoundError:  # pragma: no cover - the test extra has it
    pytest.skip("the robots extra (example-robot-data) is not installed", allow_module_level=True)

pytestmark = pytest.mark.usefixtures("no_display")


@pytest.mark.parametrize("scene", ["ur5-vendor-wall", "panda-vendor-shelf"])
def test_a_vendor_arm_is_drawn_as_its_meshes(scene: str, tmp_path: Path) -> None:
    trace = tmp_path / "t.jsonl"
    records = produce(builtin(scene), trace)
    rrd = tmp_path / "t.rrd"
    save_rrd(trace, rrd)
    rows = read_rrd(rrd)
    h = records[0]
    scene = read_scene(h, h["scenario"]["space"]["points"])
    meshes = [b for b in scene.arm.bodies if b.mesh is not None]
    assert len(meshes) >= 6  # every link of either arm has a collision mesh
    verts = sum(len(b.mesh.floats) for b in meshes if b.mesh is not None)
    tris = scene.mesh_triangles()
    entity = "/workspace/arm/meshes"
    assert len(last(rows, entity, "Mesh3D:triangle_indices")) == len(tris)
    traj = trajectory(records)
    assert count(rows, entity, "Mesh3D:vertex_positions") == len(traj)
    drawn = np.array(last(rows, entity, "Mesh3D:vertex_positions"))
    assert drawn.shape == (verts, 3)
    # the last pose, from the verifier's frames and its reader's floats
    rot, pos = scene.arm.body_frames(joint_values(h, [traj[-1]]))
    want = np.concatenate([rot[0, i] @ b.mesh.floats.T + pos[0, i, :, None]
                           for i, b in enumerate(scene.arm.bodies) if b.mesh is not None],
                          axis=1).T
    np.testing.assert_allclose(drawn, want, atol=1e-5)
