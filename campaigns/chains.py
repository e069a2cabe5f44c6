"""Random URDF chains: the scene generator's spatial builder (the rest of it, its sources
and the honest scenes, is :mod:`graspcert.campaigns.scenes`).

:func:`spatial_chain` takes a :class:`~graspcert.campaigns.scenes.Source` like the other
builders and returns a URDF text and a scenario mapping that uses it; the loader needs
the URDF as a file, so :func:`write_chain` writes both (the tests' hypothesis strategy
over it, ``tests.support.strategies.spatial_chains``, draws with hypothesis's draws).
The URDF text helpers (:func:`urdf_robot`, :func:`urdf_link`, :func:`urdf_joint`) are
the tests' too.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

from graspcert.campaigns.scenes import Source, Spec
from graspcert.campaigns.toml_out import dumps

__all__ = ["spatial_chain", "urdf_joint", "urdf_link", "urdf_robot", "write_chain"]



def urdf_robot(body: str, name: str = "r") -> str:
    """A URDF document holding ``body``."""
    return f'<?xml version="1.0"?><robot name="{name}">{body}</robot>'


def urdf_link(name: str, inner: str = "") -> str:
    return f'<link name="{name}">{inner}</link>'


def urdf_joint(name: str, kind: str, parent: str, child: str, inner: str = "",
               limits: tuple[float, float] = (-1.0, 1.0)) -> str:
    """A joint; revolute and prismatic ones get ``<limit>`` from ``limits``."""
    lim = (f'<limit lower="{limits[0]:g}" upper="{limits[1]:g}"/>'
           if kind in ("revolute", "prismatic") else "")
    return (f'<joint name="{name}" type="{kind}"><parent link="{parent}"/>'
            f'<child link="{child}"/>{inner}{lim}</joint>')


AXES = ("1 0 0", "0 1 0", "0 0 1", "0 0 -1", "0.6 0.8 0", "0 0.6 0.8")


def _dec(src: Source, lo: float, hi: float, places: int = 2) -> float:
    """A short decimal in [lo, hi]."""
    scale: int = 10**places
    return src.integer(round(lo * scale), round(hi * scale)) / scale


def _mesh_text(kind: str, corners: list[tuple[float, float, float]],
               faces: list[tuple[int, ...]]) -> bytes:
    """A mesh file of the given corners and faces (indices from 0, polygons allowed):
    OBJ as written, STL (ASCII or binary) fan-triangulated."""
    if kind == "obj":
        lines = [f"v {x:g} {y:g} {z:g}" for x, y, z in corners]
        lines += ["f " + " ".join(str(i + 1) for i in f) for f in faces]
        return ("\n".join(lines) + "\n").encode()
    tris = [(f[0], f[j], f[j + 1]) for f in faces for j in range(1, len(f) - 1)]
    if kind == "stl":  # ASCII
        out = ["solid m"]
        for t in tris:
            out.append("facet normal 0 0 0\nouter loop")
            out += [f"vertex {corners[i][0]:g} {corners[i][1]:g} {corners[i][2]:g}" for i in t]
            out.append("endloop\nendfacet")
        return ("\n".join([*out, "endsolid m"]) + "\n").encode()
    import struct

    data = bytearray(b"graspcert random mesh".ljust(80) + struct.pack("<I", len(tris)))
    for t in tris:
        data += struct.pack("<3f", 0.0, 0.0, 0.0)
        for i in t:
            data += struct.pack("<3f", *corners[i])
        data += b"\0\0"
    return bytes(data)


def _mesh_primitive(src: Source, length: float, files: dict[str, bytes]) -> str:
    """A closed mesh (a box of quads, a tetrahedron or an octahedron) of two-decimal
    corners, in OBJ, ASCII STL or binary STL (``.stl`` too: recognised by its length),
    its file added to ``files``."""
    shape = src.choice(("box", "tetra", "octa"))
    a, b, c = (_dec(src, 0.02, 0.06) for _ in range(3))
    z = _dec(src, 0.0, max(length, 0.01))
    if shape == "box":
        corners = [(x, y, w) for w in (0.0, c * 2) for x, y in ((-a, -b), (a, -b), (a, b), (-a, b))]
        faces: list[tuple[int, ...]] = [(0, 3, 2, 1), (4, 5, 6, 7), (0, 1, 5, 4), (1, 2, 6, 5),
                                        (2, 3, 7, 6), (3, 0, 4, 7)]
    elif shape == "tetra":
        corners = [(0.0, 0.0, 0.0), (a, 0.0, 0.0), (0.0, b, 0.0), (0.0, 0.0, c)]
        faces = [(0, 2, 1), (0, 1, 3), (1, 2, 3), (2, 0, 3)]
    else:
        corners = [(a, 0.0, 0.0), (-a, 0.0, 0.0), (0.0, b, 0.0), (0.0, -b, 0.0),
                   (0.0, 0.0, c), (0.0, 0.0, -c)]
        faces = [(0, 2, 4), (2, 1, 4), (1, 3, 4), (3, 0, 4), (2, 0, 5), (1, 2, 5),
                 (3, 1, 5), (0, 3, 5)]
    fmt = src.choice(("obj", "stl", "bin"))
    name = f"m{len(files)}.{'obj' if fmt == 'obj' else 'stl'}"
    files[name] = _mesh_text(fmt, corners, faces)
    rpy = src.choice(("0 0 0", "0 0 0", "0.3 0 0", "0 1.1 0.2"))
    scale = src.choice(("", "", ' scale="1 1 1.5"', ' scale="2 2 2"'))
    return (f'<collision><origin xyz="0 0 {z:g}" rpy="{rpy}"/><geometry>'
            f'<mesh filename="{name}"{scale}/></geometry></collision>')


def _primitive(src: Source, length: float) -> str:
    kind = src.choice(("sphere", "box", "cylinder", "cylinder"))
    z = _dec(src, 0.0, max(length, 0.01))
    rpy = src.choice(("0 0 0", "0 0 0", "0.3 0 0", "0 1.1 0.2"))
    origin = f'<origin xyz="0 0 {z:g}" rpy="{rpy}"/>'
    if kind == "sphere":
        shape = f'<sphere radius="{_dec(src, 0.02, 0.06):g}"/>'
    elif kind == "box":
        sx, sy, sz = (_dec(src, 0.02, 0.1) for _ in range(3))
        shape = f'<box size="{sx:g} {sy:g} {sz:g}"/>'
    else:
        shape = (f'<cylinder radius="{_dec(src, 0.015, 0.04):g}" '
                 f'length="{_dec(src, 0.05, max(length, 0.06)):g}"/>')
    return f"<collision>{origin}<geometry>{shape}</geometry></collision>"


def spatial_chain(src: Source, joints: tuple[int, int] = (3, 4),
                  meshes: float = 0.0) -> dict[str, Any]:
    """A random serial chain and a scene round it: ``{"urdf": text, "scenario": mapping
    with robot.urdf = "arm.urdf", "files": {name: bytes}}`` (:func:`write_chain` writes
    them all); with ``meshes`` > 0 each collision element is, with that chance, a
    closed mesh (``_mesh_primitive``) whose file is in ``files``.

    3 or 4 actuated joints (revolute, sometimes prismatic), each link with one or two
    collision primitives (sphere, box, cylinder), joint origins and rpy with a few
    decimals, axes along a coordinate axis or tilted; a few obstacle boxes and spheres near
    the arm's reach; the object somewhere in front of it; 4 to 6 points per joint, so that
    an omniscient search over the lattice is cheap.  The start is the lattice point
    nearest q = 0, and the loader may refuse the scene (the tests draw again).

    Exact touches are wanted (spheres of two decimals meet at exactly the sum of their
    radii), but not those neither side can decide: a capsule or a sphere whose centre
    keeps one coordinate rational while the others are not (a turn about a coordinate
    axis keeps that coordinate) can rest exactly on the face of an obstacle box, and then
    its cores are irrational and the touch undecided (docs/spatial.md, "Deciding
    exactly"; tests/test_spatial_agree.py shows it).  So the obstacle boxes' faces are
    moved off the grid the arm's rational coordinates live on (multiples of 1/600: two
    decimals, half sizes, prismatic steps of 0.2/3, 0.2/4 or 0.2/5) by 0.0003.
    """
    n = src.integer(*joints)
    files: dict[str, bytes] = {}

    def element(length: float) -> str:
        if meshes > 0 and src.chance(meshes):
            return _mesh_primitive(src, length, files)
        return _primitive(src, length)

    parts = [urdf_link("base", element(0.05))]
    lengths = [_dec(src, 0.12, 0.3) for _ in range(n)]
    limits: list[tuple[float, float]] = []
    prev = "base"
    for i in range(n):
        kind = src.choice(("revolute", "revolute", "revolute", "prismatic"))
        lim = (-0.1, 0.1) if kind == "prismatic" else (-1.5, 1.5)
        limits.append(lim)
        dz = 0.05 if i == 0 else lengths[i - 1]
        rpy = src.choice(("0 0 0", "0 0 0", "1.5708 0 0", "0 -1.5708 0", "0.2 0.1 0"))
        inner = f'<origin xyz="0 0 {dz:g}" rpy="{rpy}"/><axis xyz="{src.choice(AXES)}"/>'
        name = f"l{i + 1}"
        parts.append(urdf_joint(f"j{i + 1}", kind, prev, name, inner, lim))
        prims = "".join(element(lengths[i]) for _ in range(src.integer(1, 2)))
        parts.append(urdf_link(name, prims))
        prev = name
    parts.append(urdf_joint("tool_joint", "fixed", prev, "tool",
                            f'<origin xyz="0 0 {lengths[-1]:g}"/>'))
    parts.append(urdf_link("tool"))
    text = urdf_robot("".join(parts), name="random-chain")
    points = [src.integer(4, 6) for _ in range(n)]
    obstacles: list[Spec] = []
    for _ in range(src.integer(1, 4)):
        c = [_dec(src, -0.5, 0.5), _dec(src, -0.5, 0.5), _dec(src, 0.0, 0.7)]
        if src.chance(0.5):
            h = [_dec(src, 0.03, 0.15) for _ in range(3)]
            # faces off the arm's grid by 0.0003 (see the docstring)
            lo = [round(a - b - 0.0003, 4) for a, b in zip(c, h, strict=True)]
            hi = [round(a + b + 0.0003, 4) for a, b in zip(c, h, strict=True)]
            obstacles.append({"box": {"lower": lo, "upper": hi}})
        else:
            obstacles.append({"sphere": {"center": c, "radius": _dec(src, 0.03, 0.15)}})
    steps = [(hi - lo) / (p - 1) for (lo, hi), p in zip(limits, points, strict=True)]
    adjacency = src.choice(("axis", "full"))
    reach = math.sqrt(sum(x * x for x in steps)) if adjacency == "full" else max(steps)
    radius = round(reach * src.choice((1.01, 1.5)), 6)
    scenario: Spec = {
        "name": "random-chain",
        "space": {"lower": [lo for lo, _ in limits], "upper": [hi for _, hi in limits],
                  "points": points, "adjacency": adjacency},
        "robot": {"kind": "urdf", "urdf": "arm.urdf", "base": "base", "tip": "tool",
                  "self_collision": src.chance(0.5)},
        "obstacles": obstacles,
        "sensor": {"radius": radius},
        # q0 = 0 must be a lattice point: the lattice value nearest 0 on every joint
        "start": {"q": [lo + round((0 - lo) / s) * s
                        for (lo, _), s in zip(limits, steps, strict=True)]},
        "targets": {"object": [_dec(src, -0.4, 0.4), _dec(src, -0.4, 0.4),
                               _dec(src, 0.1, 0.8)],
                    "tolerance": _dec(src, 0.1, 0.3)},
    }
    return {"urdf": text, "scenario": scenario, "files": files}


def write_chain(chain: dict[str, Any], folder: Path) -> Path:
    """A :func:`spatial_chain`'s ``arm.urdf`` and ``scene.toml`` in ``folder``; the path
    of the scenario file (``reference.scenario.load`` reads it)."""
    (folder / "arm.urdf").write_text(chain["urdf"], encoding="utf-8")
    for name, data in chain.get("files", {}).items():
        (folder / name).write_bytes(data)
    path = folder / "scene.toml"
    path.write_text(dumps(chain["scenario"]), encoding="utf-8")
    return path
