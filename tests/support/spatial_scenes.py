"""Random spatial chains for tests: a URDF text and a scenario mapping that uses it.

A chain of 3 or 4 actuated joints (revolute, sometimes prismatic), each link with one
or two collision primitives (sphere, box, cylinder), joint origins and rpy with a few
decimals, axes along a coordinate axis or tilted; a few obstacle boxes and spheres
near the arm's reach; the object at the tool point of a random configuration. The
lattice is small (4 to 6 points per joint), so an omniscient search over it is cheap.

Exact touches are wanted (spheres of two decimals meet at exactly the sum of their
radii), but not those neither side can decide: a capsule or a sphere whose centre
keeps one coordinate rational while the others are not (a turn about a coordinate
axis keeps that coordinate) can rest exactly on the face of an obstacle box, and
then its cores are irrational and the touch undecided (docs/spatial.md, "Deciding
exactly"; tests/test_spatial_agree.py shows it).  So the obstacle boxes' faces are
moved off the grid the arm's rational coordinates live on (multiples of 1/600: two
decimals, half sizes, prismatic steps of 0.2/3, 0.2/4 or 0.2/5) by 0.0003.
"""

from __future__ import annotations

import json
import math
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from hypothesis import strategies as st

from tests.support.urdf_text import joint, link, robot

AXES = ("1 0 0", "0 1 0", "0 0 1", "0 0 -1", "0.6 0.8 0", "0 0.6 0.8")


def _dec(draw: Any, lo: float, hi: float, places: int = 2) -> float:
    """A short decimal in [lo, hi]."""
    k = draw(st.integers(round(lo * 10**places), round(hi * 10**places)))
    return k / 10**places


def _primitive(draw: Any, length: float) -> str:
    kind = draw(st.sampled_from(("sphere", "box", "cylinder", "cylinder")))
    z = _dec(draw, 0.0, max(length, 0.01))
    rpy = draw(st.sampled_from(("0 0 0", "0 0 0", "0.3 0 0", "0 1.1 0.2")))
    origin = f'<origin xyz="0 0 {z:g}" rpy="{rpy}"/>'
    if kind == "sphere":
        shape = f'<sphere radius="{_dec(draw, 0.02, 0.06):g}"/>'
    elif kind == "box":
        sx, sy, sz = (_dec(draw, 0.02, 0.1) for _ in range(3))
        shape = f'<box size="{sx:g} {sy:g} {sz:g}"/>'
    else:
        shape = (f'<cylinder radius="{_dec(draw, 0.015, 0.04):g}" '
                 f'length="{_dec(draw, 0.05, max(length, 0.06)):g}"/>')
    return f"<collision>{origin}<geometry>{shape}</geometry></collision>"


@st.composite
def spatial_chains(draw: Any, joints: tuple[int, int] = (3, 4)) -> dict[str, Any]:
    """{"urdf": text, "scenario": mapping with robot.urdf = "arm.urdf", "tip": name}."""
    n = draw(st.integers(*joints))
    parts = [link("base", _primitive(draw, 0.05))]
    lengths = [_dec(draw, 0.12, 0.3) for _ in range(n)]
    limits: list[tuple[float, float]] = []
    prev = "base"
    for i in range(n):
        kind = draw(st.sampled_from(("revolute", "revolute", "revolute", "prismatic")))
        lim = (-0.1, 0.1) if kind == "prismatic" else (-1.5, 1.5)
        limits.append(lim)
        dz = 0.05 if i == 0 else lengths[i - 1]
        rpy = draw(st.sampled_from(("0 0 0", "0 0 0", "1.5708 0 0", "0 -1.5708 0", "0.2 0.1 0")))
        inner = f'<origin xyz="0 0 {dz:g}" rpy="{rpy}"/><axis xyz="{draw(st.sampled_from(AXES))}"/>'
        name = f"l{i + 1}"
        parts.append(joint(f"j{i + 1}", kind, prev, name, inner, lim))
        prims = "".join(_primitive(draw, lengths[i])
                        for _ in range(draw(st.integers(1, 2))))
        parts.append(link(name, prims))
        prev = name
    parts.append(joint("tool_joint", "fixed", prev, "tool",
                       f'<origin xyz="0 0 {lengths[-1]:g}"/>'))
    parts.append(link("tool"))
    text = robot("".join(parts), name="random-chain")
    points = [draw(st.integers(4, 6)) for _ in range(n)]
    obstacles: list[dict[str, Any]] = []
    for _ in range(draw(st.integers(1, 4))):
        c = [_dec(draw, -0.5, 0.5), _dec(draw, -0.5, 0.5), _dec(draw, 0.0, 0.7)]
        if draw(st.booleans()):
            h = [_dec(draw, 0.03, 0.15) for _ in range(3)]
            # faces off the arm's grid by 0.0003 (see the module docstring)
            lo = [round(a - b - 0.0003, 4) for a, b in zip(c, h, strict=True)]
            hi = [round(a + b + 0.0003, 4) for a, b in zip(c, h, strict=True)]
            obstacles.append({"box": {"lower": lo, "upper": hi}})
        else:
            obstacles.append({"sphere": {"center": c, "radius": _dec(draw, 0.03, 0.15)}})
    start = [0.0] * n
    steps = [(hi - lo) / (p - 1) for (lo, hi), p in zip(limits, points, strict=True)]
    adjacency = draw(st.sampled_from(("axis", "full")))
    reach = math.sqrt(sum(x * x for x in steps)) if adjacency == "full" else max(steps)
    radius = round(reach * draw(st.sampled_from((1.01, 1.5))), 6)
    scenario: dict[str, Any] = {
        "name": "random-chain",
        "space": {"lower": [lo for lo, _ in limits], "upper": [hi for _, hi in limits],
                  "points": points, "adjacency": adjacency},
        "robot": {"kind": "urdf", "urdf": "arm.urdf", "base": "base", "tip": "tool",
                  "self_collision": draw(st.booleans())},
        "obstacles": obstacles,
        "sensor": {"radius": radius},
        "start": {"q": start},
        "targets": {"object": [_dec(draw, -0.4, 0.4), _dec(draw, -0.4, 0.4),
                               _dec(draw, 0.1, 0.8)],
                    "tolerance": _dec(draw, 0.1, 0.3)},
    }
    # q0 = 0 must be a lattice point: snap the start to the lattice value nearest 0
    scenario["start"]["q"] = [lo + round((0 - lo) / s) * s for (lo, _), s in
                              zip(limits, steps, strict=True)]
    return {"urdf": text, "scenario": scenario}


def _toml(v: Any) -> str:
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{k} = {_toml(x)}" for k, x in v.items()) + " }"
    return json.dumps(v)


def to_toml(sc: dict[str, Any]) -> str:
    """The scenario mapping as a TOML file (tables, then [[obstacles]])."""
    out = [f"name = {json.dumps(sc['name'])}"]
    for key in ("space", "robot", "sensor", "start", "targets", "options"):
        if key in sc:
            out.append(f"[{key}]")
            out += [f"{k} = {_toml(v)}" for k, v in sc[key].items()]
    for ob in sc.get("obstacles", []):
        out.append("[[obstacles]]")
        out += [f"{k} = {_toml(v)}" for k, v in ob.items()]
    return "\n".join(out) + "\n"


@contextmanager
def written(chain: dict[str, Any]) -> Iterator[Path]:
    """The chain's URDF and scenario written to a temporary folder; yields the TOML path."""
    with tempfile.TemporaryDirectory() as d:
        (Path(d) / "arm.urdf").write_text(chain["urdf"], encoding="utf-8")
        path = Path(d) / "scene.toml"
        path.write_text(to_toml(chain["scenario"]), encoding="utf-8")
        yield path
