"""A header's urdf world with mesh primitives, built by hand (no producer): a tiny URDF
text, the ``meshes`` entries of files written by :mod:`tests.verifier.mesh_files`, and
the verifier's own typing (:func:`graspcert.verifier.world.spec.type_world`) and world."""

from __future__ import annotations

import hashlib
from collections.abc import Sequence
from types import SimpleNamespace
from typing import Any

import numpy as np

from graspcert.verifier.lattice import Lattice
from graspcert.verifier.world import build
from graspcert.verifier.world.spec import WorldSpec, type_world
from graspcert.verifier.world.urdf import SpatialWorld
from tests.support.urdf_text import joint, link, robot
from tests.verifier.mesh_files import entry

LATTICE = Lattice((-1.0,), (1.0,), (3,), "axis")  # q in {-1, 0, 1}; row [1]: q = 0
ZERO_ROW = np.array([[1]], dtype=np.int64)


def mesh_col(uri: str, xyz: str = "0 0 0", rpy: str = "0 0 0", scale: str | None = None
             ) -> str:
    sc = f' scale="{scale}"' if scale is not None else ""
    return (f'<collision><origin xyz="{xyz}" rpy="{rpy}"/><geometry><mesh filename="{uri}"'
            f'{sc}/></geometry></collision>')


def geo_col(shape: str, xyz: str = "0 0 0", rpy: str = "0 0 0") -> str:
    return f'<collision><origin xyz="{xyz}" rpy="{rpy}"/><geometry>{shape}</geometry></collision>'


def one_link(collisions: str) -> str:
    """base --(j, about z at the origin)--> l1 carrying ``collisions``."""
    return robot(link("base") + link("l1", collisions)
                 + joint("j", "revolute", "base", "l1", '<axis xyz="0 0 1"/>'))


def two_links(first: str, second: str, at: str = "0 0 0") -> str:
    """base --(j about z)--> l1 (``first``); base --(fixed, at ``at``)--> l2 (``second``):
    l1 and l2 are not adjacent, so self-collision tests them."""
    return robot(link("base") + link("l1", first) + link("l2", second)
                 + joint("j", "revolute", "base", "l1", '<axis xyz="0 0 1"/>')
                 + joint("f", "fixed", "base", "l2", f'<origin xyz="{at}"/>'))


def robot_field(text: str, files: dict[str, bytes], self_collision: bool = False,
                meshes: dict[str, Any] | None = None) -> dict[str, Any]:
    """The header's scenario.robot for this URDF text and these mesh files."""
    out: dict[str, Any] = {
        "kind": "urdf", "urdf": "hand.urdf", "urdf_text": text,
        "urdf_sha256": hashlib.sha256(text.encode()).hexdigest(), "base": "base",
        "tip": "l1", "joints": ["j"], "tool": [0.0, 0.0, 0.0],
        "self_collision": self_collision, "allowed_pairs": [], "fixed_joints": {}}
    if meshes is not None:
        out["meshes"] = meshes
    elif files:
        out["meshes"] = {uri: entry(data) for uri, data in files.items()}
    return out


def typed(robot_: dict[str, Any], obstacles: Sequence[dict[str, Any]] = ()) -> WorldSpec:
    hdr = SimpleNamespace(kind="urdf", robot=robot_, obstacles=list(obstacles),
                          targets_spec={}, lattice=LATTICE)
    spec = type_world(hdr)  # type: ignore[arg-type]
    assert spec is not None
    return spec


def world(text: str, files: dict[str, bytes], obstacles: Sequence[dict[str, Any]] = (),
          self_collision: bool = False) -> SpatialWorld:
    """The world of this URDF text (the files it names are its header's meshes)."""
    used = {uri: data for uri, data in files.items() if f'"{uri}"' in text}
    spec = typed(robot_field(text, used, self_collision), obstacles)
    w = build(spec, LATTICE)
    assert isinstance(w, SpatialWorld)
    return w


def box(lo: Sequence[float], hi: Sequence[float]) -> dict[str, Any]:
    return {"box": {"lower": list(lo), "upper": list(hi)}}


def sphere(c: Sequence[float], r: float) -> dict[str, Any]:
    return {"sphere": {"center": list(c), "radius": r}}


def verdict(w: SpatialWorld, rows: np.ndarray = ZERO_ROW) -> int:
    return int(w.classify(rows)[0])
