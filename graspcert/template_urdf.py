"""``graspcert new FILE --robot urdf --urdf PATH``: a template for the user's own arm.

The template names the URDF's real joints, with their limits as the box X, the tip
(the last link of the longest chain from the root link, or ``--tip``), the start in
the middle of X and the object at the start's tool point, so that B_T is not empty.
If links of the arm meet at that start, their pairs are written as ``allowed_pairs``
with a comment saying so (a vendor's arm often has neighbouring covers that touch);
a start where a link meets anything else is refused in one line.  The template is
parsed before it is written: what is written runs.
"""

from __future__ import annotations

import json
import math
import os
import textwrap
import tomllib
import xml.etree.ElementTree as ET
from pathlib import Path

from graspcert import placing
from graspcert.authoring import toml_pairs
from graspcert.reference.scenario import ScenarioError, StartForbidden, parse
from graspcert.reference.scenario_robots import read_world
from graspcert.reference.urdf import URDFError, files_near, loads_urdf
from graspcert.reference.uris import UriError, resolve, this_process
from graspcert.traces.files import FileProblem, file_text

__all__ = ["MANY", "POINTS", "longest_chain_tip", "urdf_template"]

POINTS = 5  # lattice points per joint (3 beyond MANY joints): the start is the middle one
MANY = 8
CONTINUOUS = (-math.pi, math.pi)  # the bounds written for a continuous joint


def longest_chain_tip(text: str, where: str) -> tuple[str, str]:
    """(the root link, the last link of the longest chain of joints from it; the
    first such in document order)."""
    try:
        root = ET.fromstring(text)
    except ET.ParseError as e:
        raise ScenarioError(f"--urdf: {where}: not readable XML ({e})") from None
    links = [lk.get("name", "") for lk in root.findall("link") if lk.get("name")]
    children: dict[str, list[str]] = {}
    has_parent = set()
    for j in root.findall("joint"):
        p, c = j.find("parent"), j.find("child")
        if p is None or c is None:
            continue
        children.setdefault(p.get("link", ""), []).append(c.get("link", ""))
        has_parent.add(c.get("link", ""))
    roots = [lk for lk in dict.fromkeys(links) if lk not in has_parent]
    if len(roots) != 1:
        raise ScenarioError(f"--urdf: {where} has {len(roots)} root links "
                            f"({', '.join(map(repr, roots[:5]))}); a URDF arm has one")
    best = (0, roots[0])
    stack = [(roots[0], 0)]
    seen = set()
    while stack:  # depth first, in document order; a cycle is refused by the reader
        name, depth = stack.pop()
        if name in seen:
            continue
        seen.add(name)
        if depth > best[0]:
            best = (depth, name)
        stack.extend((c, depth + 1) for c in reversed(children.get(name, [])))
    return roots[0], best[1]


def _num(v: float) -> str:
    return repr(float(v))


def _list(vs: list[float]) -> str:
    return "[" + ", ".join(_num(v) for v in vs) + "]"


def _relative(path: Path, file: Path) -> str:
    """``path`` as the scenario ``file`` names it: relative to its folder if it can be."""
    try:
        return os.path.relpath(path.resolve(), file.resolve().parent)
    except ValueError:  # another drive
        return str(path.resolve())


def _locate(given: str, file: Path, what: str) -> tuple[Path, str]:
    """(the file, how the template names it): a ``package://`` or ``file://`` URI is
    found as ROS tools find it (reference/uris.py) and written as given; a path is
    written relative to the template's folder."""
    if "://" in given:
        try:
            return resolve(given, Path.cwd(), this_process()), given
        except UriError as e:
            raise ScenarioError(f"{what}: {e}") from None
    path = Path(given)
    if not path.is_file():
        raise ScenarioError(f"{what}: {path}: no such file")
    return path, _relative(path, file)


def urdf_template(name: str, file: Path, urdf: str, tip: str | None,
                  srdf: str | None = None) -> str:
    """The template's text, parsed once to make sure it runs; ``srdf``, an SRDF whose
    disabled pairs the arm's allowed pairs take (docs/scenarios.md, ``robot.srdf``).
    Either may be a path or a ``package://`` URI."""
    srdf_line = ""
    if srdf is not None:
        _, srdf_name = _locate(srdf, file, "--srdf")
        srdf_line = (f"srdf = {json.dumps(srdf_name)}"
                     "   # its disabled pairs are allowed pairs\n")
    path, rel = _locate(urdf, file, "--urdf")
    try:
        text = file_text(path)
    except FileProblem as e:
        raise ScenarioError(f"--urdf: {path}: {e}") from None
    base, longest = longest_chain_tip(text, str(path))
    tip = tip or longest
    try:
        arm = loads_urdf(text, base, tip, where=str(path), meshes=files_near(path.parent))
    except URDFError as e:
        raise ScenarioError(f"--urdf: {' '.join(str(e).split())}") from None
    lower = [j.limits[0] if j.limits else CONTINUOUS[0] for j in arm.joints]
    upper = [j.limits[1] if j.limits else CONTINUOUS[1] for j in arm.joints]
    if any(not lo < hi for lo, hi in zip(lower, upper, strict=True)):
        bad = next(j.name for j, lo, hi in zip(arm.joints, lower, upper, strict=True)
                   if not lo < hi)
        raise ScenarioError(f"--urdf: joint {bad!r} cannot move (its limits are equal); "
                            "hold it with robot.fixed_joints in a scenario written by hand")
    points = POINTS if len(arm.joints) <= MANY else 3
    start = [lo + (points // 2) * ((hi - lo) / (points - 1)) for lo, hi in
             zip(lower, upper, strict=True)]
    step = max((hi - lo) / (points - 1) for lo, hi in zip(lower, upper, strict=True))
    joints = "\n".join(textwrap.wrap(", ".join(j.name for j in arm.joints), 80,
                                      initial_indent="#   ", subsequent_indent="#   "))

    def render(pairs: list[list[str]], obj: list[float]) -> str:
        allowed = ""
        if pairs:
            allowed = ("# these links meet at the start (graspcert check lists such pairs);\n"
                       "# allowed pairs are never tested: keep only links that may touch\n"
                       f"{toml_pairs(pairs)}\n")
        return f'''\
# A spatial arm from your URDF ({path.name}), from {base!r} to {tip!r}: its joints,
# in chain order, with their limits as X:
{joints}
# Obstacles are boxes and spheres in metres in the arm's base frame
# (docs/scenarios.md, docs/spatial.md).
# graspcert fk {file} [--q v1,v2,...] prints the tool point and every link's origin
# at the start (or at the given joint values): use it to place the object and the
# obstacles.  Run it:  graspcert run {file}
name = {json.dumps(name)}
description = {json.dumps(f"The arm of {path.name}, from {base!r} to {tip!r}.")}

[space]                       # one entry per joint, in chain order
lower = {_list(lower)}
upper = {_list(upper)}
points = {[points] * len(arm.joints)}  # object targets search the lattice: keep it small

[robot]
kind = "urdf"
urdf = {json.dumps(rel)}
base = {json.dumps(base)}
tip = {json.dumps(tip)}
tool = [0.0, 0.0, 0.0]        # the tool point in the tip link's frame
self_collision = true
{srdf_line}{allowed}
# [[obstacles]]               # a box: its lowest and highest corners (base frame)
# box = {{ lower = [0.4, -0.2, 0.0], upper = [0.5, 0.2, 0.3] }}
# [[obstacles]]
# sphere = {{ center = [0.4, 0.3, 0.5], radius = 0.05 }}

[sensor]
radius = {_num(1.5 * step)}   # joint units (radians; metres for a prismatic joint)

[start]
q = {_list(start)}   # the middle of X

[targets]                     # the tool point within tolerance of the object
object = {_list(obj)}   # the start's tool point: move it
tolerance = 0.02
'''
    folder = file.parent  # the relative URDF path resolves from there
    data = tomllib.loads(render([], [0.0, 0.0, 0.0]))
    lattice, world, _, _, _ = read_world(data, folder)
    obj = placing.forward(placing.Scene(str(file), data, lattice, world), start)["tool_point"]
    pairs: list[list[str]] = []
    try:
        parse(tomllib.loads(render(pairs, obj)), folder=folder)
    except StartForbidden as e:
        if not e.meetings or any(m.links is None for m in e.meetings):
            raise ScenarioError(f"--urdf: {e}") from None
        pairs = e.suggested_pairs()
    out = render(pairs, obj)
    parse(tomllib.loads(out), folder=folder)  # what is written runs
    return out
