"""The producer and the verifier judge meshed arms the same way, on every lattice point.

Random small chains (``graspcert.campaigns.chains.spatial_chain`` with mesh elements:
boxes of quads, tetrahedra and octahedra in OBJ, ASCII and binary STL, some scaled,
some turned) among boxes and spheres, and arms built to touch: two slides and a turn
carrying meshes among obstacles on a grid, resting exactly on their faces, edges and
corners at lattice points where the meshes' poses are rational, so that both sides
must decide the touch exactly.  Each side
decides with its own code (docs/spatial.md, "Meshes: which set a mesh stands for");
neither may stay undecided and the answers must be identical.  The vendors' arms get
the same comparison on random configurations of their scenes.
"""

from __future__ import annotations

import itertools
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from graspcert.reference.spatial import SpatialArmWorld
from tests.support.agree import agree, load_chain
from tests.support.strategies import spatial_chains
from tests.support.traces import builtin

BASE_MESH = ("v -0.05 -0.04 0\nv 0.05 -0.04 0\nv 0.05 0.04 0\nv -0.05 0.04 0\n"
             "v -0.05 -0.04 0.06\nv 0.05 -0.04 0.06\nv 0.05 0.04 0.06\nv -0.05 0.04 0.06\n"
             "f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n")


SLIDES = """<?xml version="1.0"?><robot name="slides"><link name="base"/>
<joint name="x" type="prismatic"><parent link="base"/><child link="a"/><axis xyz="1 0 0"/>
<limit lower="-0.1" upper="0.1"/></joint><link name="a"/>
<joint name="y" type="prismatic"><parent link="a"/><child link="b"/><axis xyz="0 1 0"/>
<limit lower="-0.1" upper="0.1"/></joint><link name="b"/>
<joint name="t" type="revolute"><parent link="b"/><child link="c"/><axis xyz="0 0 1"/>
<limit lower="-0.6" upper="0.6"/></joint>
<link name="c"><collision><geometry><mesh filename="box.obj"/></geometry></collision>
<collision><origin xyz="0.1 0 0"/><geometry><mesh filename="m.stl" scale="{scale}"/>
</geometry></collision></link>
<joint name="tool_joint" type="fixed"><parent link="c"/><child link="tool"/>
<origin xyz="0.15 0 0"/></joint><link name="tool"/></robot>"""


@st.composite
def touching_slides(draw: Any) -> dict[str, Any]:
    """Two slides and a turn carrying a box mesh and a tetrahedron or octahedron: the
    slides' values are rational, so at the turn's 0 every lattice point places the
    meshes rationally, and obstacles on a 1/100 grid rest exactly on their side faces,
    edges and corners at many of them, which both sides must decide exactly."""
    grid = st.integers(-20, 20).map(lambda k: k / 100)
    small = st.integers(1, 8).map(lambda k: k / 100)
    obstacles: list[dict[str, Any]] = []
    for _ in range(draw(st.integers(1, 4))):
        if draw(st.booleans()):
            # z faces off the meshes' z grid by 0.0003: a turn about z keeps z rational,
            # and a face resting on a turned face would be an exact touch of irrational
            # cores (docs/spatial.md, "Deciding exactly": undecided on both sides)
            lo = [draw(grid), draw(grid), draw(st.integers(-6, 6).map(lambda k: k / 100))]
            hi = [round(v + draw(small), 2) for v in lo]
            lo[2], hi[2] = round(lo[2] + 0.0003, 4), round(hi[2] - 0.0003, 4)
            obstacles.append({"box": {"lower": lo, "upper": hi}})
        else:
            # centres' z off the grid too (0.0303 is 0.0003 off the box's half height)
            obstacles.append({"sphere": {"center": [draw(grid), draw(grid), draw(
                st.sampled_from([0.0303, 0.0697, -0.0197]))], "radius": draw(small)}})
    shape = draw(st.sampled_from(["tetra", "octa"]))
    files = {"box.obj": BASE_MESH.encode(),
             "m.stl": (TETRA_STL if shape == "tetra" else OCTA_STL).encode()}
    scale = draw(st.sampled_from(["1 1 1", "2 1 1", "1 1 0.5"]))
    scenario = {
        "name": "slides",
        "space": {"lower": [-0.1, -0.1, -0.6], "upper": [0.1, 0.1, 0.6], "points": [5, 5, 5],
                  "adjacency": "axis"},
        "robot": {"kind": "urdf", "urdf": "arm.urdf", "base": "base", "tip": "tool",
                  "self_collision": False},
        "obstacles": obstacles,
        "sensor": {"radius": 0.31},
        "start": {"q": [draw(st.sampled_from([-0.1, 0.1])), draw(st.sampled_from([-0.1, 0.1])),
                        0.6]},
        "targets": {"object": [0.0, 0.0, 0.0], "tolerance": 0.5},
    }
    return {"urdf": SLIDES.replace("{scale}", scale), "scenario": scenario, "files": files}


def _stl(corners: list[tuple[float, float, float]], tris: list[tuple[int, int, int]]) -> str:
    out = ["solid s"]
    for t in tris:
        out.append("facet normal 0 0 0\n outer loop")
        out += [" vertex " + " ".join(f"{c:g}" for c in corners[i]) for i in t]
        out.append(" endloop\nendfacet")
    return "\n".join([*out, "endsolid s"]) + "\n"


TETRA_STL = _stl([(0, 0, 0), (0.04, 0, 0), (0, 0.04, 0), (0, 0, 0.04)],
                 [(0, 2, 1), (0, 1, 3), (1, 2, 3), (2, 0, 3)])
OCTA_STL = _stl([(0.03, 0, 0), (-0.03, 0, 0), (0, 0.03, 0), (0, -0.03, 0), (0, 0, 0.03),
                 (0, 0, -0.03)],
                [(0, 2, 4), (2, 1, 4), (1, 3, 4), (3, 0, 4), (2, 0, 5), (1, 2, 5), (3, 1, 5),
                 (0, 3, 5)])


@settings(max_examples=60, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.filter_too_much, HealthCheck.too_slow])
@given(st.one_of(spatial_chains(meshes=0.6), touching_slides()))
def test_random_meshed_chains_agree_on_every_lattice_point(chain: dict[str, Any]) -> None:
    sc = load_chain(chain)
    assert isinstance(sc.world, SpatialArmWorld)
    rows = np.array(list(itertools.product(*(range(p) for p in sc.lattice.points))),
                    dtype=np.int64)
    agree(sc, rows)


@pytest.mark.parametrize("name", ["ur5-vendor-wall", "panda-vendor-shelf"])
def test_vendor_arms_agree_on_random_configurations(name: str) -> None:
    sc = builtin(name)
    rng = np.random.default_rng(7)
    rows = np.stack([rng.integers(0, p, 600) for p in sc.lattice.points], axis=1)
    rows = np.concatenate([rows, np.array(sc.q0)[None] + sc.stencil])
    rows = rows[((rows >= 0) & (rows < np.array(sc.lattice.points))).all(axis=1)]
    agree(sc, rows)
