"""Bad collision meshes from the command line: one line naming the link and the mesh,
exit status 2, nothing written (docs/urdf.md, "Meshes")."""

from __future__ import annotations

import struct
import subprocess
import sys
from pathlib import Path

import pytest

from tests.support import subprocess_env

TETRA = "v 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nv 0 0 0.1\nf 1 3 2\nf 1 2 4\nf 2 3 4\nf 3 1 4\n"
SCENE = """name = "bad-mesh"
[space]
lower = [-1.0]
upper = [1.0]
points = [5]
[robot]
kind = "urdf"
urdf = "arm.urdf"
base = "base"
tip = "l"
[sensor]
radius = 0.6
[start]
q = [0.0]
[targets]
configurations = [[1.0]]
"""


def urdf(name: str) -> str:
    return ('<robot name="r"><link name="base"/><joint name="j" type="revolute">'
            '<parent link="base"/><child link="l"/><axis xyz="0 0 1"/>'
            '<limit lower="-1" upper="1"/></joint><link name="l"><collision><geometry>'
            f'<mesh filename="{name}"/></geometry></collision></link></robot>')


BAD: list[tuple[str, bytes | None, str]] = [
    ("gone.obj", None, "link 'l': mesh gone.obj: no file at"),
    ("empty.obj", b"  \n", "link 'l': empty.obj: the file is empty"),
    ("arm.dae", b"<COLLADA/>", "a .dae mesh is not read (read: STL, OBJ)"),
    ("nan.obj", TETRA.replace("v 0.1 0 0", "v nan 0 0").encode(), "is not finite"),
    ("open.obj", TETRA.rsplit("f", 1)[0].encode(), "mesh 'open.obj' is open: 3 edges"),
    ("short.stl", b"x" * 80 + struct.pack("<I", 5) + b"\0" * 20,
     "a binary STL of 5 triangles needs 334 bytes"),
    ("huge.stl", b"x" * 80 + struct.pack("<I", 3_000_000),
     "3,000,000 triangles, more than the 2,000,000 read"),
    ("idx.obj", b"v 0 0 0\nf 1 2 3\n", "face names vertex 2"),
]


@pytest.mark.parametrize(("name", "data", "needle"), BAD, ids=[b[0] for b in BAD])
def test_a_bad_mesh_is_one_line_and_nothing_is_written(tmp_path: Path, name: str,
                                                       data: bytes | None, needle: str) -> None:
    (tmp_path / "arm.urdf").write_text(urdf(name))
    if data is not None:
        (tmp_path / name).write_bytes(data)
    (tmp_path / "s.toml").write_text(SCENE)
    out = tmp_path / "t.jsonl"
    r = subprocess.run([sys.executable, "-m", "graspcert", "run", str(tmp_path / "s.toml"),
                        "-o", str(out)], capture_output=True, text=True, env=subprocess_env(),
                       timeout=120)
    assert r.returncode == 2, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and needle in lines[0], r.stderr
    assert "Traceback" not in r.stderr and not out.exists()
