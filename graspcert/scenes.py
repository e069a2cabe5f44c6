"""Scenes as they come: a MoveIt ``.scene`` file's world as a scenario's obstacles.

The ``.scene`` text format is the one MoveIt's motion-planning panel exports: a scene
name, then objects, each ``* name``, in the newer variant its pose (a line of three
numbers, a line of a quaternion x y z w), then a shape count, and per shape its kind and
sizes, its pose (in the newer variant relative to the object's), and an RGBA colour; in
the newer variant a subframe count and subframes follow; a line ``.`` ends the file.
:func:`read_scene` turns boxes, spheres, cylinders and meshes into ``[[obstacles]]`` of a
``urdf`` scenario (boxes and cylinders at their pose, docs/spatial.md "Obstacles at any
pose", "Cylinder obstacles"; a mesh as an OBJ file of its vertices as written and its
triangles, "Mesh obstacles", refused when it is not closed); cones and planes are not
imported yet, and are listed (:attr:`Scene.skipped`).
:func:`import_scene` puts them in a scenario whose robot, lattice, sensor, start and
targets come from another one.  A PlanningScene message in YAML is read by
:mod:`graspcert.scenes_yaml` into the same :class:`Scene`.

Numbers are kept as written where no composition is needed: a shape of an object at
the identity pose (the old format, or a zero object pose) keeps its own numbers; an
object pose that is not the identity is composed in float64 (position R·p + t, the
Hamilton product of the quaternions) and the scenario then states the composed numbers,
which are what is judged.  Units are metres, as MoveIt's.
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from graspcert.reference.scenario import ScenarioError

SHAPE_WORDS = {"box": 3, "sphere": 1, "cylinder": 2, "cone": 2, "plane": 4}
Quat = tuple[float, float, float, float]  # w, x, y, z
Vec = tuple[float, float, float]


class SceneError(ValueError):
    """A scene file that cannot be read; the message is one line naming the place."""


@dataclass
class Scene:
    """A scene's name, its obstacles (scenario tables) and what was not imported."""

    name: str
    obstacles: list[dict[str, Any]] = field(default_factory=list)
    skipped: list[str] = field(default_factory=list)  # "cylinder of 'pole'", ...
    joints: dict[str, float] = field(default_factory=dict)  # a robot state's, by name
    frames: dict[str, tuple[Vec, Quat]] = field(default_factory=dict)  # each in the base
    meshes: dict[str, str] = field(default_factory=dict)  # a mesh obstacle's file: OBJ text

    def add_mesh(self, name: str, vertices: Sequence[Sequence[str]],
                 triangles: Sequence[Sequence[int]], at: Vec, quat: Quat, what: str) -> None:
        """A mesh obstacle: its OBJ text (the vertices' numbers as written, the triangles
        as given) under a file name of its own, and its ``[[obstacles]]`` table naming the
        file; :class:`SceneError` for a triangle naming no vertex or a mesh not closed."""
        edges: dict[tuple[int, int], int] = {}
        for t in triangles:
            if len(t) != 3 or any(not 0 <= i < len(vertices) for i in t):
                raise SceneError(f"{what}: the triangle {list(t)} names a vertex it does not "
                                 f"have ({len(vertices)} vertices)")
            for a, b in ((t[0], t[1]), (t[1], t[2]), (t[2], t[0])):
                edges[(min(a, b), max(a, b))] = edges.get((min(a, b), max(a, b)), 0) + 1
        bad = sum(1 for n in edges.values() if n != 2)
        if not triangles or bad:
            raise SceneError(f"{what}: not a closed mesh ({bad} of {len(edges)} edges not in "
                             "exactly two triangles): it bounds no solid")
        stem = re.sub(r"[^A-Za-z0-9._-]+", "-", name).strip("-") or "mesh"
        file = f"{stem}.obj"
        k = 1
        while file in self.meshes:
            k += 1
            file = f"{stem}-{k}.obj"
        self.meshes[file] = "".join(f"v {x} {y} {z}\n" for x, y, z in vertices) + "".join(
            f"f {a + 1} {b + 1} {c + 1}\n" for a, b, c in triangles)
        self.obstacles.append({"mesh": {"file": file, "pose": {
            "position": list(at), "quaternion": dict(zip("wxyz", quat, strict=True))}}})


class _Words:
    """The file's whitespace-separated words, with their line numbers."""

    def __init__(self, lines: list[str], start: int) -> None:
        self._items = [(n + 1, w) for n, line in enumerate(lines) if n >= start
                       for w in line.split()]
        self._at = 0

    @property
    def line(self) -> int:
        """The line of the word read last."""
        return self._items[max(0, min(self._at, len(self._items)) - 1)][0] if self._items else 0

    def next(self, what: str) -> str:
        if self._at >= len(self._items):
            raise SceneError(f"the file ends while reading {what} (truncated? a scene ends "
                             "with a line '.')")
        self._at += 1
        return self._items[self._at - 1][1]

    def number(self, what: str) -> float:
        word = self.next(what)
        try:
            v = float(word)
        except ValueError:
            raise SceneError(f"line {self.line}: {what}: {word!r} is not a number") from None
        if not math.isfinite(v):
            raise SceneError(f"line {self.line}: {what}: {word!r} is not finite")
        return v

    def decimal(self, what: str) -> str:
        """A number's word as written when it is a plain decimal, else its float's repr
        (an OBJ file's reader takes the decimal it reads exactly)."""
        v = self.number(what)
        word = self._items[self._at - 1][1]
        return word if re.fullmatch(r"[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?", word) else repr(v)

    def count(self, what: str) -> int:
        word = self.next(what)
        if not re.fullmatch(r"\d+", word):
            raise SceneError(f"line {self.line}: {what}: {word!r} is not a whole number")
        return int(word)

    def rest_of_line(self) -> str:
        """The remaining words of the current word's line, joined (an object's name)."""
        if self._at >= len(self._items):
            return ""
        line = self._items[self._at][0]
        words = []
        while self._at < len(self._items) and self._items[self._at][0] == line:
            words.append(self._items[self._at][1])
            self._at += 1
        return " ".join(words)


def read_scene(text: str) -> Scene:
    """The boxes, spheres, cylinders and meshes of a ``.scene`` file's text;
    :class:`SceneError` (one line) for a file that is not one, or is cut short."""
    lines = text.splitlines()
    if not lines or not lines[0].strip():
        raise SceneError("not a MoveIt .scene file: the first line, the scene's name, is "
                         "missing")
    if lines[0].lstrip().startswith(("{", "[", "<", "world:", "name:")):
        raise SceneError("not a MoveIt .scene file (it looks like JSON, XML or YAML)")
    scene = Scene(lines[0].strip())
    new_format = _new_format(lines)
    words = _Words(lines, 1)
    while True:
        marker = words.next("the next object ('* name') or the end ('.')")
        if marker == ".":
            return scene
        if marker != "*":
            raise SceneError(f"line {words.line}: {marker!r}: expected '* name' or '.'")
        name = words.rest_of_line() or f"object {len(scene.obstacles) + len(scene.skipped)}"
        pose = _pose(words, f"the pose of {name!r}") if new_format else None
        for i in range(words.count(f"the number of shapes of {name!r}")):
            _shape(words, scene, name, i, pose)
        if new_format:
            for _ in range(words.count(f"the number of subframes of {name!r}")):
                words.next(f"a subframe's name of {name!r}")
                _pose(words, f"a subframe's pose of {name!r}")


def _new_format(lines: list[str]) -> bool:
    """The newer variant: the line after the first ``* name`` holds a pose (several
    numbers), not a shape count."""
    for i, line in enumerate(lines[1:], start=1):
        if line.strip().startswith("*"):
            nxt = next((x.strip() for x in lines[i + 1:] if x.strip()), "")
            return " " in nxt
    return False


def _pose(words: _Words, what: str) -> tuple[Vec, Quat]:
    p = tuple(words.number(f"{what}, position") for _ in range(3))
    x, y, z, w = (words.number(f"{what}, orientation (x y z w)") for _ in range(4))
    if w == x == y == z == 0:
        raise SceneError(f"line {words.line}: {what}: a quaternion of norm 0 is no rotation")
    return (p[0], p[1], p[2]), (w, x, y, z)


def _shape(words: _Words, scene: Scene, name: str, i: int,
           outer: tuple[Vec, Quat] | None) -> None:
    kind = words.next(f"shape {i} of {name!r}")
    what = f"the {kind} of {name!r}"
    verts: list[tuple[str, ...]] = []
    tris: list[tuple[int, ...]] = []
    if kind == "mesh":
        nv, nt = words.count(f"{what}: vertices"), words.count(f"{what}: triangles")
        verts = [tuple(words.decimal(f"{what}: a vertex") for _ in range(3)) for _ in range(nv)]
        tris = [tuple(words.count(f"{what}: a triangle") for _ in range(3)) for _ in range(nt)]
        sizes: list[float] = []
    elif kind in SHAPE_WORDS:
        sizes = [words.number(f"{what}: its size") for _ in range(SHAPE_WORDS[kind])]
    else:
        raise SceneError(f"line {words.line}: {kind!r}: not a shape of a .scene file "
                         f"(box, sphere, cylinder, cone, mesh, plane)")
    at, quat = _pose(words, f"the pose of {what}")
    for _ in range(4):
        words.number(f"the colour of {what}")
    if kind not in ("box", "sphere", "mesh", "cylinder"):
        scene.skipped.append(f"{kind} of {name!r}")
        return
    if any(s < 0 for s in sizes):
        raise SceneError(f"line {words.line}: {what}: a size is negative")
    if outer is not None and not _identity(outer):
        at, quat = compose(outer, (at, quat))
    if kind == "mesh":
        scene.add_mesh(name, verts, tris, at, quat, f"line {words.line}: {what}")
        return
    if kind == "cylinder":  # radius, then length, as MoveIt writes it
        if not sizes[0] > 0:
            raise SceneError(f"line {words.line}: {what}: the radius must be > 0")
        scene.obstacles.append(posed_cylinder(sizes[0], sizes[1], at, quat))
        return
    if kind == "sphere":
        if not sizes[0] > 0:
            raise SceneError(f"line {words.line}: {what}: the radius must be > 0")
        scene.obstacles.append({"sphere": {"center": list(at), "radius": sizes[0]}})
        return
    scene.obstacles.append(posed_box(sizes, at, quat))


def posed_box(size: list[float], at: Vec, quat: Quat) -> dict[str, Any]:
    """A scenario's ``box`` at a pose (docs/spatial.md, "Obstacles at any pose")."""
    return {"box": {"size": size, "pose": {
        "position": list(at), "quaternion": dict(zip("wxyz", quat, strict=True))}}}


def posed_cylinder(radius: float, length: float, at: Vec, quat: Quat) -> dict[str, Any]:
    """A scenario's solid ``cylinder`` at a pose (docs/spatial.md, "Cylinder obstacles")."""
    return {"cylinder": {"radius": radius, "length": length, "pose": {
        "position": list(at), "quaternion": dict(zip("wxyz", quat, strict=True))}}}


def _identity(pose: tuple[Vec, Quat]) -> bool:
    (px, py, pz), (w, x, y, z) = pose
    return px == py == pz == 0 and x == y == z == 0 and w > 0


def compose(outer: tuple[Vec, Quat], inner: tuple[Vec, Quat]) -> tuple[Vec, Quat]:
    """outer ∘ inner, in float64: the inner position turned by the outer (unit) rotation
    plus the outer position; the Hamilton product of the quaternions."""
    (t, (w, x, y, z)), (p, (w2, x2, y2, z2)) = outer, inner
    n = w * w + x * x + y * y + z * z
    r = ((w * w + x * x - y * y - z * z, 2 * (x * y - w * z), 2 * (x * z + w * y)),
         (2 * (x * y + w * z), w * w - x * x + y * y - z * z, 2 * (y * z - w * x)),
         (2 * (x * z - w * y), 2 * (y * z + w * x), w * w - x * x - y * y + z * z))
    at = tuple(t[i] + sum(r[i][j] * p[j] for j in range(3)) / n for i in range(3))
    q = (w * w2 - x * x2 - y * y2 - z * z2, w * x2 + x * w2 + y * z2 - z * y2,
         w * y2 - x * z2 + y * w2 + z * x2, w * z2 + x * y2 - y * x2 + z * w2)
    return (at[0], at[1], at[2]), q


def import_scene(scene: Scene, base: Mapping[str, Any],
                 joints: Sequence[str] = ()) -> dict[str, Any]:
    """The scenario ``base`` (a ``urdf`` scenario's tables) with the scene's obstacles
    and name, and its robot state as the start when that names every chain joint
    (``joints``, in the lattice's order)."""
    if (base.get("robot") or {}).get("kind") != "urdf":
        raise ScenarioError("--robot: the scenario's robot must be of kind urdf (a scene is "
                            "3-D, in metres)")
    out = {k: v for k, v in base.items() if k != "obstacles"}
    out["name"] = re.sub(r"[^A-Za-z0-9._-]+", "-", scene.name).strip("-") or "scene"
    out["description"] = (f"The MoveIt scene {scene.name!r} ({len(scene.obstacles)} "
                          f"obstacles), with the robot of {base.get('name', 'a scenario')!r}.")
    out["obstacles"] = scene.obstacles
    if scene.joints:
        missing = [j for j in joints if j not in scene.joints]
        if joints and not missing:
            out["start"] = {"q": [scene.joints[j] for j in joints]}
        else:
            scene.skipped.append(f"the robot state (no position for {missing[0]!r})"
                                 if missing else "the robot state")
    return out


def read_scene_file(path: Path, base: str = "") -> Scene:
    """:func:`read_scene` of a ``.scene`` file, or a PlanningScene YAML's
    (:mod:`graspcert.scenes_yaml`, its frames resolved to ``base``); one-line
    :class:`SceneError` for an unreadable one."""
    suffix = path.suffix.lower()
    if suffix not in (".scene", ".yaml", ".yml"):
        raise SceneError(f"{path}: a MoveIt scene file ends in .scene (the text format) or "
                         ".yaml (a PlanningScene message)")
    try:
        data = path.read_bytes()
    except OSError as e:
        raise SceneError(f"{path}: cannot read the file ({e.strerror or 'error'})") from None
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError:
        raise SceneError(f"{path}: not a text file (not UTF-8)") from None
    try:
        if suffix == ".scene":
            return read_scene(text)
        from graspcert.scenes_yaml import read_planning_scene

        return read_planning_scene(yaml_document(text), base)
    except SceneError as e:
        raise SceneError(f"{path}: {e}") from None


def yaml_document(text: str) -> Any:
    """A YAML document (PyYAML, the ``scenes`` extra), one-line errors."""
    try:
        import yaml
    except ImportError:
        raise SceneError("reading YAML needs PyYAML: pip install 'graspcert[scenes]'") from None
    try:
        return yaml.safe_load(text)
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        where = f" at line {mark.line + 1}" if mark is not None else ""
        raise SceneError(f"not valid YAML{where} "
                         f"({getattr(e, 'problem', None) or 'unreadable'})") from None


def lines_of(obstacles: list[dict[str, Any]]) -> Iterator[str]:
    """One word per obstacle kind, counted (for the command's summary line)."""
    kinds: dict[str, int] = {}
    for ob in obstacles:
        (k, _), = ob.items()
        kinds[k] = kinds.get(k, 0) + 1
    for k, n in sorted(kinds.items()):
        yield f"{n} {k}{'es' if k == 'box' and n != 1 else 's' if n != 1 else ''}"
