"""The float pass of mesh primitives in the mesh's own frame (verifier/world/
urdf_mesh_local.py: leaves of triangles, the other body moved into the mesh's frame)
against the exact path alone, on a mesh of many leaves posed at random near boxes,
spheres and capsules: touching exactly (the row q = 0, all numbers eighths),
1e-12 apart, and turned by an irrational angle (q = +-1)."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from graspcert.verifier.world import urdf as sp
from graspcert.verifier.world.urdf_mesh_local import LEAF, MeshIndex
from tests.verifier.mesh_files import obj
from tests.verifier.mesh_scene import box, geo_col, mesh_col, one_link, sphere, two_links, world

GRID = "package://m/grid.obj"
ROWS = np.array([[0], [1], [2]], dtype=np.int64)  # q = -1, 0, 1


def _grid_cube(n: int) -> bytes:
    """The cube [-1, 1]^3 with each face cut into n x n squares (2 triangles each)."""
    verts: list[tuple[float, float, float]] = []
    index: dict[tuple[float, float, float], int] = {}

    def at(p: tuple[float, float, float]) -> int:
        if p not in index:
            index[p] = len(verts)
            verts.append(p)
        return index[p]

    faces: list[tuple[int, ...]] = []
    ticks = [-1.0 + 2.0 * k / n for k in range(n + 1)]
    for axis in range(3):
        for side in (-1.0, 1.0):
            for i in range(n):
                for j in range(n):
                    quad = []
                    for di, dj in ((0, 0), (1, 0), (1, 1), (0, 1)):
                        p = [0.0, 0.0, 0.0]
                        p[axis] = side
                        p[(axis + 1) % 3] = ticks[i + di]
                        p[(axis + 2) % 3] = ticks[j + dj]
                        quad.append(at((p[0], p[1], p[2])))
                    faces.append(tuple(quad if side > 0 else quad[::-1]))
    return obj(verts, faces)


FILES = {GRID: _grid_cube(4)}  # 192 triangles: 12 leaves
EIGHTH = st.integers(-12, 12).map(lambda k: k / 8)
ANGLE = st.sampled_from(["0", "0.5", "1.5707963267948966", "-0.75"])
NUDGE = st.sampled_from([0.0, 1e-12, -1e-12])


def test_the_grid_cube_has_many_leaves() -> None:
    w = world(one_link(mesh_col(GRID)), FILES)
    ix = w.index[0]
    assert isinstance(ix, MeshIndex)
    assert len(ix.leaves) * LEAF >= 192 and len(ix.leaves) > 4


@settings(max_examples=12, deadline=None)
@given(st.tuples(EIGHTH, EIGHTH, EIGHTH), st.tuples(ANGLE, ANGLE, ANGLE),
       st.tuples(EIGHTH, EIGHTH, EIGHTH), st.tuples(EIGHTH, EIGHTH, EIGHTH), NUDGE,
       st.sampled_from(["box", "sphere", "capsule"]))
def test_the_mesh_frame_pass_agrees_with_the_exact_path_alone(  # type: ignore[no-untyped-def]
        xyz, rpy, p1, p2, nudge, kind) -> None:
    """Every row judged with the float pass and with the exact path alone: the same
    verdict wherever the exact path decides."""
    mesh = mesh_col(GRID, xyz="{} {} {}".format(*xyz), rpy=" ".join(rpy),
                    scale="0.5 0.375 0.25")
    lo = [min(a, b) + nudge for a, b in zip(p1, p2, strict=True)]
    hi = [max(a, b) + abs(nudge) for a, b in zip(p1, p2, strict=True)]  # never below lo
    if kind == "box":
        text, obstacles = one_link(mesh), [box(lo, hi)]
    elif kind == "sphere":
        text, obstacles = one_link(mesh), [sphere(p1, abs(p2[0]) + 0.125 + nudge)]
    else:
        cyl = geo_col('<cylinder radius="0.125" length="0.75"/>')
        text, obstacles = two_links(mesh, cyl, "{} {} {}".format(*p1)), []
    fast = world(text, FILES, obstacles, self_collision=True)
    slow = world(text, FILES, obstacles, self_collision=True)
    slow.float_ok = False
    got, want = fast.classify(ROWS).tolist(), slow.classify(ROWS).tolist()
    for g, x in zip(got, want, strict=True):
        assert x == sp.UNSURE or g == x, (got, want)
