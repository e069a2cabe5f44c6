"""Random scene families: many small scenarios, each fixed by (family, seed, index, params).

A campaign's ``[generate]`` table asks a family for ``count`` scenes
(docs/campaigns.md; this module's own account is docs/campaigns-families.md; it is over
600 lines on purpose: each family's documented parameters stay beside the draft that
uses them)::

    from graspcert.campaigns.families import FAMILIES, generate
    data = generate("planar-clutter", seed=1, index=17, params={"max_links": 3})
    scenario = graspcert.reference.scenario.parse(data)

:func:`generate` returns the scenario *data* that ``tomllib.loads`` would give for a
file of docs/scenarios.md (plain str, int, float, bool, list and dict values only), and
every dict it returns is one that :func:`graspcert.reference.scenario.parse` accepts:
the start is free and B_T is not empty.  A draw that fails either check (the loader is
asked: :func:`graspcert.campaigns.scenes.refusal`) is replaced by the next draw of the
same stream, a bounded number of times.  The draws and the loader's check are those of
the repository's one scene generator, :mod:`graspcert.campaigns.scenes`; each family's
parameters and its draft stay here, side by side (the parameters' type, :class:`Param`,
and the exact arithmetic on their values: :mod:`graspcert.campaigns.params`).

Determinism.  Each scene draws from its own :class:`~graspcert.campaigns.scenes.Draw`:
a ``random.Random`` seeded by the string
``"graspcert-families:{family}:{seed}:{index}"`` and uses only its ``random()``
method, the one whose sequence Python promises to keep for a given seed.  Every number
is then built in exact rationals from whole-number draws and written as a short decimal
(or, for lattice values, the float nearest the exact value), with no libm call (no
``sin``, ``cos`` or ``pow`` whose last bit may differ between machines).  So a
(family, seed, index, params) gives the same dict on any machine and Python >= 3.11,
and index 17 does not depend on drawing indices 0 to 16 first.

The families:

* ``cspace-clutter``: 2 to 6 joints in a configuration space of whole-number joint
  values; boxes, balls and walls (a slab across one joint, with or without a gap);
  target configurations.
* ``planar-clutter``: a planar arm of 2 to 4 links among circles, triangles and
  rectangles; an object to grasp (B_T found by the loader's scan) or target
  configurations.
* ``spatial-shelf``: a built-in URDF arm (``ur5`` or ``panda``, docs/spatial.md) before
  a shelf of boards with boxes on them; an object on a board.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from fractions import Fraction
from types import MappingProxyType
from typing import Any

from graspcert.campaigns.params import (
    ADJACENCY,
    FULL_SENSOR,
    SELF_COLLISION,
    FamilyError,
    Param,
    Value,
    ceil_to,
    dec,
    how_many,
    root_floor,
    sensor_radius,
)
from graspcert.campaigns.scenes import Draw, refusal

__all__ = ["ARM_WINDOWS", "FAMILIES", "Draw", "Family", "FamilyError", "Param", "generate"]

Data = dict[str, Any]

SCENE_ATTEMPTS = 8  # whole scenes drawn before giving up
START_ATTEMPTS = 40  # starts drawn per scene
TARGET_ATTEMPTS = 12  # target draws per scene, once the start is free

# ------------------------------------------------------------------------- summaries

PLURALS = MappingProxyType({"box": "boxes", "wall with a gap": "walls with a gap"})


def _count(n: int, what: str) -> str:
    """``1 box``, ``3 boxes``, ``2 walls with a gap``, ``2 sealed walls``."""
    return f"{n} {what if n == 1 else PLURALS.get(what, what + 's')}"


def _floats(xs: Sequence[Fraction]) -> list[float]:
    return [float(x) for x in xs]


# ---------------------------------------------------------------------------- families


@dataclass
class Draft:
    """A scene being drawn: everything but the start, and how to draw the start and
    the targets again when the loader refuses them."""

    data: Data
    start: Callable[[], list[float]]
    targets: Callable[[], Data]
    summary: str


@dataclass(frozen=True)
class Family:
    """A family of random scenes: its name, a one-line description, its parameter
    table, and how one scene is drafted from its draws."""

    name: str
    description: str
    params: tuple[Param, ...]
    draft: Callable[[Draw, Mapping[str, Value]], Draft] = field(repr=False, compare=False)
    at_most: tuple[tuple[str, str], ...] = ()  # (a, b): parameter a must not exceed b
    shares: tuple[str, ...] = ()  # parameters that must add up to at most 1

    def defaults(self) -> dict[str, Value]:
        return {p.name: p.default for p in self.params}

    def rows(self) -> list[tuple[str, str, str, str]]:
        """The parameter table: (name, default, allowed values, meaning) per parameter,
        the default written as in TOML."""
        return [(p.name, _toml(p.default), p.allowed, p.meaning) for p in self.params]

    def markdown(self) -> str:
        """The parameter table in Markdown (docs/campaigns-families.md holds these)."""
        lines = ["| parameter | default | allowed | meaning |", "|---|---|---|---|"]
        lines += [f"| `{n}` | `{d}` | {a} | {m} |" for n, d, a, m in self.rows()]
        return "\n".join(lines)

    def resolve(self, params: Mapping[str, object] | None = None) -> dict[str, Value]:
        """The defaults with ``params`` applied, each checked (:class:`FamilyError`)."""
        out = self.defaults()
        by_name = {p.name: p for p in self.params}
        for key, value in (params or {}).items():
            if key not in by_name:
                raise FamilyError(f"{self.name}: unknown parameter {key!r} "
                                  f"(parameters: {', '.join(by_name)})")
            out[key] = by_name[key].check(self.name, value)
        for a, b in self.at_most:
            if out[a] > out[b]:  # type: ignore[operator]  # both numbers of one kind
                raise FamilyError(f"{self.name}: parameter {a!r} ({out[a]!r}) must not "
                                  f"exceed {b!r} ({out[b]!r})")
        if self.shares and sum(dec(float(out[k])) for k in self.shares) > 1:
            named = " + ".join(f"{k!r} ({out[k]!r})" for k in self.shares)
            raise FamilyError(f"{self.name}: parameters {named} must add up to at most 1")
        return out

    def generate(self, seed: int, index: int,
                 params: Mapping[str, object] | None = None) -> Data:
        """Scene ``index`` of ``seed``: see :func:`generate`."""
        for what, v in (("seed", seed), ("index", index)):
            if isinstance(v, bool) or not isinstance(v, int) or v < 0:
                raise FamilyError(f"{self.name}: {what} must be a whole number >= 0, "
                                  f"got {v!r}")
        p = self.resolve(params)
        draw = Draw(f"graspcert-families:{self.name}:{seed}:{index}")
        name = f"{self.name}-s{seed}-{index:05d}"
        for _ in range(SCENE_ATTEMPTS):
            d = self.draft(draw, p)
            data = _settle(self.name, d, name)
            if data is not None:
                data["description"] = (f"{self.name} (seed {seed}, index {index}): "
                                       f"{d.summary}")
                return data
        raise FamilyError(
            f"{self.name}: no valid scene for seed {seed}, index {index} in "
            f"{SCENE_ATTEMPTS} draws (every start forbidden or B_T empty): "
            "use fewer or smaller obstacles")


def _toml(v: Value) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return f'"{v}"'
    return repr(v)


def _refusal(family: str, data: Data) -> str | None:
    """None if the loader accepts the scene, else which part it refuses: "start" (a
    forbidden start) or "targets" (B_T empty).  The families draw nothing else the
    loader could refuse; if it did, that is one line naming the family."""
    msg = refusal(data)
    if msg is None:
        return None
    if msg.startswith("start.q:"):
        return "start"
    if msg.startswith("targets:"):
        return "targets"
    raise FamilyError(f"{family}: the loader refuses the scene drawn for "
                      f"{data['name']} ({msg})")


def _settle(family: str, d: Draft, name: str) -> Data | None:
    """The draft with a free start and a non-empty B_T, or None to draw a new scene.

    The start is drawn again (up to START_ATTEMPTS times) while it is forbidden, then
    the targets (up to TARGET_ATTEMPTS times) while B_T is empty."""
    data: Data = {"name": name, "description": "", **d.data, "start": {"q": d.start()}}
    refused = _refusal(family, data)
    for _ in range(START_ATTEMPTS - 1):
        if refused != "start":
            break
        data["start"] = {"q": d.start()}
        refused = _refusal(family, data)
    for _ in range(TARGET_ATTEMPTS - 1):
        if refused != "targets":
            break
        data["targets"] = d.targets()
        refused = _refusal(family, data)
    return data if refused is None else None


def _lattice_value(lower: Fraction, step: Fraction, k: int) -> float:
    return float(lower + k * step)


def _distinct_points(draw: Draw, points: Sequence[int], count: int) -> list[list[int]]:
    """``count`` distinct lattice index points, uniformly (fewer if the draws repeat)."""
    out: list[list[int]] = []
    for _ in range(4 * count):
        if len(out) == count:
            break
        k = [draw.integer(0, p - 1) for p in points]
        if k not in out:
            out.append(k)
    return out


# ---------------------------------------------------------------------- cspace-clutter

CSPACE_PARAMS = (
    *how_many("joints", 2, 6),
    Param("lattice", 4096, "most lattice points: every joint gets the largest number of "
          "values s with s^n <= lattice (at least 3); joint values are 0, 1, ..., s-1",
          64, 1_000_000),
    ADJACENCY,
    Param("obstacles", 6, "number of obstacles", 0, 40),
    Param("obstacle_size", 0.2, "largest half-width of a box and radius of a ball, as a "
          "fraction of a joint's range", 0.05, 0.5),
    Param("ball_share", 0.25, "share of the obstacles that are balls", 0.0, 1.0),
    Param("wall_share", 0.25, "share of the obstacles that are walls: a slab one lattice "
          "value thick across one joint, spanning the others, with a gap of 0, 1 or 2 "
          "values (drawn uniformly) at one end of another joint; the rest are boxes",
          0.0, 1.0),
    Param("targets", 2, "number of target configurations (distinct lattice points, drawn "
          "uniformly; they may be forbidden)", 1, 20),
    Param("sensor", 2.0, f"sensor radius in lattice steps {FULL_SENSOR}, sqrt(n) steps)",
          1.0, 8.0),
)


def _cspace_draft(draw: Draw, p: Mapping[str, Value]) -> Draft:
    """Configuration-space clutter: joint values 0 .. s-1 (step 1), obstacles on half
    steps (box faces and ball centres) and quarter steps (ball radii)."""
    n = draw.integer(int(p["min_joints"]), int(p["max_joints"]))
    s = max(3, root_floor(int(p["lattice"]), n))
    top = s - 1
    adjacency = str(p["adjacency"])
    half_max = max(1, math.floor(2 * dec(float(p["obstacle_size"])) * top))  # half steps
    ball_share, wall_share = float(p["ball_share"]), float(p["wall_share"])

    obstacles: list[Data] = []
    kinds = {"box": 0, "ball": 0, "wall with a gap": 0, "sealed wall": 0}
    for _ in range(int(p["obstacles"])):
        u = draw.unit()
        centre = [Fraction(draw.integer(0, 2 * top), 2) for _ in range(n)]
        if u < ball_share:
            radius = Fraction(draw.integer(2, max(2, 2 * half_max)), 4)
            obstacles.append({"ball": {"center": _floats(centre), "radius": float(radius)}})
            kinds["ball"] += 1
        elif u < ball_share + wall_share:
            j = draw.integer(0, n - 1)
            at = Fraction(draw.integer(1, top - 1))
            lo = [Fraction(-1, 2)] * n
            hi = [Fraction(2 * top + 1, 2)] * n
            lo[j] = hi[j] = at
            gap = draw.integer(0, 2)
            g = draw.choice([i for i in range(n) if i != j])
            if gap and draw.chance(0.5):
                lo[g] = Fraction(2 * gap - 1, 2)  # values 0 .. gap-1 of joint g stay free
            elif gap:
                hi[g] = Fraction(2 * (top - gap) + 1, 2)
            obstacles.append({"box": {"lower": _floats(lo), "upper": _floats(hi)}})
            kinds["wall with a gap" if gap else "sealed wall"] += 1
        else:
            half = [Fraction(draw.integer(1, half_max), 2) for _ in range(n)]
            obstacles.append({"box": {
                "lower": _floats([c - h for c, h in zip(centre, half, strict=True)]),
                "upper": _floats([c + h for c, h in zip(centre, half, strict=True)])}})
            kinds["box"] += 1
    radius = sensor_radius(Fraction(1), dec(float(p["sensor"])), n, adjacency)
    points = [s] * n

    def start() -> list[float]:
        return [float(draw.integer(0, top)) for _ in range(n)]

    def targets() -> Data:
        ks = _distinct_points(draw, points, int(p["targets"]))
        return {"configurations": [[float(k) for k in t] for t in ks]}

    data: Data = {
        "space": {"lower": [0.0] * n, "upper": [float(top)] * n, "points": points,
                  "adjacency": adjacency},
        "robot": {"kind": "cspace"},
        "obstacles": obstacles,
        "sensor": {"radius": float(radius)},
        "targets": targets(),
    }
    made = ", ".join(_count(v, k) for k, v in kinds.items() if v)
    summary = (f"{n} joints, {s}^{n} lattice ({adjacency} moves), "
               f"{len(obstacles)} obstacles ({made or 'none'}), "
               f"{len(data['targets']['configurations'])} target configurations, "
               f"sensor radius {float(radius)!r}")
    return Draft(data, start, targets, summary)


# ---------------------------------------------------------------------- planar-clutter

PLANAR_PARAMS = (
    *how_many("links", 2, 4),
    Param("lattice", 3000, "most lattice points: every joint gets the largest odd number "
          "of values s with s^n <= lattice (at least 3; odd, so that 0 is a value)",
          27, 1_000_000),
    Param("joint_limit", 3.0, "every joint ranges over [-joint_limit, joint_limit] "
          "(radians)", 0.5, 3.14),
    ADJACENCY,
    SELF_COLLISION,
    Param("obstacles", 6, "number of obstacles", 0, 20),
    Param("obstacle_size", 0.2, "largest radius of a circle and half-side of a "
          "triangle's or rectangle's bounding square, as a fraction of the arm's reach "
          "(the sum of its links); each is at least 0.05 of the reach", 0.05, 0.5),
    Param("polygon_share", 0.5, "share of the obstacles that are polygons (triangles and "
          "axis-aligned rectangles, half each); the rest are circles", 0.0, 1.0),
    Param("target", "mixed", 'what to grasp: "object" (a point in the workspace, B_T = '
          'the configurations whose tip lies within the tolerance), "configurations", '
          'or "mixed" (each scene one or the other, half each)',
          choices=("object", "configurations", "mixed")),
    Param("tolerance", 0.05, "grasp tolerance of an object, as a fraction of the reach",
          0.005, 0.5),
    Param("max_targets", 20, "max_targets of an object (docs/scenarios.md)", 1, 1000),
    Param("targets", 2, "number of target configurations (when the target is "
          "configurations)", 1, 20),
    Param("sensor", 2.0, f"sensor radius in lattice steps {FULL_SENSOR})", 1.0, 8.0),
)

CM = Fraction(1, 100)


def _grid_point(draw: Draw, r_max: Fraction, r_min: Fraction) -> tuple[Fraction, Fraction]:
    """A point on the centimetre grid with r_min <= |p| <= r_max, by rejection; after
    64 rejected draws, the grid point on the +x axis at r_min rounded up."""
    m = math.floor(r_max * 100)
    for _ in range(64):
        x, y = draw.integer(-m, m) * CM, draw.integer(-m, m) * CM
        if r_min * r_min <= x * x + y * y <= r_max * r_max:
            return x, y
    return math.ceil(r_min * 100) * CM, Fraction(0)


def _centimetres(draw: Draw, lo: Fraction, hi: Fraction) -> Fraction:
    """A multiple of 1 cm from lo to hi (rounded inwards; lo if they cross)."""
    a, b = math.ceil(lo * 100), math.floor(hi * 100)
    return draw.integer(a, max(a, b)) * CM


def _planar_obstacle(draw: Draw, reach: Fraction, size: Fraction,
                     polygon_share: float) -> tuple[str, Data]:
    rho = _centimetres(draw, reach / 20, size * reach)
    # keep clear of the base: every point of the shape lies within 1.5 rho of its
    # centre (sqrt 2 < 1.5), so the base, and a tenth of the reach round it, stay free
    cx, cy = _grid_point(draw, reach * Fraction(11, 10), Fraction(3, 2) * rho + reach / 10)
    kind = "circle"
    if draw.chance(polygon_share):
        kind = draw.choice(["triangle", "rectangle"])
    if kind == "circle":
        return kind, {"circle": {"center": _floats([cx, cy]), "radius": float(rho)}}
    if kind == "triangle":
        m = math.floor(rho * 100)
        for _ in range(32):
            v = [(cx + draw.integer(-m, m) * CM, cy + draw.integer(-m, m) * CM)
                 for _ in range(3)]
            area2 = ((v[1][0] - v[0][0]) * (v[2][1] - v[0][1])
                     - (v[1][1] - v[0][1]) * (v[2][0] - v[0][0]))
            if abs(area2) >= rho * rho:  # not a sliver
                return kind, {"polygon": [_floats(list(q)) for q in v]}
        kind = "rectangle"
    a = _centimetres(draw, rho / 2, rho)
    b = _centimetres(draw, rho / 2, rho)
    corners = [(cx - a, cy - b), (cx + a, cy - b), (cx + a, cy + b), (cx - a, cy + b)]
    return kind, {"polygon": [_floats(list(q)) for q in corners]}


def _planar_draft(draw: Draw, p: Mapping[str, Value]) -> Draft:
    """A planar arm among workspace clutter, its base at the origin."""
    n = draw.integer(int(p["min_links"]), int(p["max_links"]))
    links = [draw.integer(8, 20) * Fraction(5, 100) for _ in range(n)]  # 0.4 .. 1.0
    reach = sum(links, Fraction(0))
    s = max(3, root_floor(int(p["lattice"]), n))
    s -= 1 - s % 2  # odd
    limit = dec(float(p["joint_limit"]))
    step = 2 * limit / (s - 1)
    adjacency = str(p["adjacency"])
    size = dec(float(p["obstacle_size"]))
    kinds: dict[str, int] = {}
    obstacles: list[Data] = []
    for _ in range(int(p["obstacles"])):
        kind, ob = _planar_obstacle(draw, reach, size, float(p["polygon_share"]))
        obstacles.append(ob)
        kinds[kind] = kinds.get(kind, 0) + 1
    radius = sensor_radius(step, dec(float(p["sensor"])), n, adjacency)
    mode = str(p["target"])
    if mode == "mixed":
        mode = draw.choice(["object", "configurations"])
    tolerance = ceil_to(dec(float(p["tolerance"])) * reach, 3)

    def value(k: int) -> float:
        return _lattice_value(-limit, step, k)  # exactly 0.0 in the middle

    def start() -> list[float]:
        return [value(draw.integer(0, s - 1)) for _ in range(n)]

    def targets() -> Data:
        if mode == "object":
            x, y = _grid_point(draw, reach * Fraction(95, 100), reach / 5)
            return {"object": _floats([x, y]), "tolerance": float(tolerance),
                    "max_targets": int(p["max_targets"])}
        ks = _distinct_points(draw, [s] * n, int(p["targets"]))
        return {"configurations": [[value(k) for k in t] for t in ks]}

    data: Data = {
        "space": {"lower": [float(-limit)] * n, "upper": [float(limit)] * n,
                  "points": [s] * n, "adjacency": adjacency},
        "robot": {"kind": "planar-arm", "links": _floats(links), "base": [0.0, 0.0],
                  "self_collision": bool(p["self_collision"])},
        "obstacles": obstacles,
        "sensor": {"radius": float(radius)},
        "targets": targets(),
    }
    made = ", ".join(_count(v, k) for k, v in sorted(kinds.items()))
    what = (f"an object (tolerance {float(tolerance)!r})" if mode == "object"
            else f"{len(data['targets']['configurations'])} target configurations")
    summary = (f"{n} links {_floats(links)}, {s}^{n} lattice ({adjacency} moves, joints "
               f"within +-{float(limit)!r}), self-collision "
               f"{'on' if p['self_collision'] else 'off'}, {len(obstacles)} obstacles "
               f"({made or 'none'}), {what}, sensor radius {float(radius)!r}")
    return Draft(data, start, targets, summary)


# ----------------------------------------------------------------------- spatial-shelf

@dataclass(frozen=True)
class ArmWindow:
    """Where a built-in arm works in a shelf scene: the bounds of X, joint by joint,
    a whole number of lattice steps ``step`` apart (radians), and the direction the
    arm reaches at the middle of the window (``facing`` +1: towards +x, -1: towards
    -x); the shelf stands across that direction."""

    lower: tuple[str, ...]
    upper: tuple[str, ...]
    step: str
    facing: int

    def points(self) -> list[int]:
        step = Fraction(self.step)
        return [int((Fraction(hi) - Fraction(lo)) / step) + 1
                for lo, hi in zip(self.lower, self.upper, strict=True)]


ARM_WINDOWS: Mapping[str, ArmWindow] = MappingProxyType({
    # UR5 (base_link -> tool0), 5x5x5x4x3x2 = 3,000 points; towards -x at pan 0. The
    # tool point lies on wrist_3's axis, so that joint only doubles the lattice.
    "ur5": ArmWindow(("-0.8", "-2.0", "0.4", "-2.0", "-2.0", "0.0"),
                     ("0.8", "-0.4", "2.0", "-0.8", "-1.2", "0.4"), "0.4", -1),
    # Panda (panda_link0 -> panda_hand_tcp), 5x4x2x4x2x4x2 = 2,560 points; towards +x
    "panda": ArmWindow(("-0.8", "-0.2", "-0.2", "-2.6", "-0.2", "1.6", "0.4"),
                       ("0.8", "1.0", "0.2", "-1.4", "0.2", "2.8", "0.8"), "0.4", 1),
})

SPATIAL_PARAMS = (
    Param("arm", "ur5", 'the built-in arm (docs/urdf.md) and its window (ARM_WINDOWS); '
          '"mixed": each scene one or the other, half each',
          choices=("ur5", "panda", "mixed")),
    Param("boards", 2, "most boards to stand things on: each scene has 1 to boards of "
          "them, drawn uniformly, the lowest 0 to 30 cm above the base, each next one "
          "and the top 40 to 55 cm higher", 1, 4),
    Param("sides", True, "whether the shelf has side walls (it always has a back and "
          "a top)"),
    Param("items", 2, "number of boxes (4 to 10 cm wide and deep, 5 to 15 cm high) "
          "standing on the boards", 0, 10),
    Param("tolerance", 0.06, "grasp tolerance of the object, in metres", 0.01, 0.3),
    Param("max_targets", 10, "max_targets of the object (docs/scenarios.md)", 1, 200),
    Param("sensor", 1.5, "sensor radius in lattice steps", 1.0, 4.0),
    SELF_COLLISION,
)

PLATE = 2  # cm: thickness of the shelf's boards and walls
FLOOR = -10  # cm: where the back and the sides start, below the base


def _spatial_draft(draw: Draw, p: Mapping[str, Value]) -> Draft:
    """A shelf across the arm's reach: boards and a top (2 cm plates), a back, sides,
    boxes standing on the boards, and the object 8 to 20 cm above a board, in the
    front 20 cm of the shelf.

    The shelf is drawn in whole centimetres in its own coordinates (``a`` forward,
    ``b`` sideways, ``z`` up) and turned to face the arm: x = facing·a, y = facing·b
    (docs/campaigns-families.md)."""
    arm = str(p["arm"])
    if arm == "mixed":
        arm = draw.choice(["ur5", "panda"])
    win = ARM_WINDOWS[arm]
    lower = [Fraction(v) for v in win.lower]
    step = Fraction(win.step)
    points = win.points()
    cm = draw.integer

    near = cm(30, 50)  # the open front
    far = near + cm(20, 35)  # the back's front face
    middle, half = cm(-10, 10), cm(20, 35)
    left, right = middle - half, middle + half
    levels = [cm(0, 30)]  # the boards' top faces, then the top's
    for _ in range(draw.integer(1, int(p["boards"]))):
        levels.append(levels[-1] + cm(40, 55))
    *boards, top = levels

    def place(a: tuple[int, int], b: tuple[int, int], z: tuple[int, int]) -> Data:
        """A box given in shelf centimetres, in the base frame (metres)."""
        xs = sorted(win.facing * v for v in a)
        ys = sorted(win.facing * v for v in b)
        return {"box": {"lower": _floats([xs[0] * CM, ys[0] * CM, z[0] * CM]),
                        "upper": _floats([xs[1] * CM, ys[1] * CM, z[1] * CM])}}

    obstacles = [place((near, far), (left, right), (z - PLATE, z)) for z in levels]
    obstacles.append(place((far, far + PLATE), (left, right), (FLOOR, top)))
    if p["sides"]:
        obstacles.append(place((near, far), (left - PLATE, left), (FLOOR, top)))
        obstacles.append(place((near, far), (right, right + PLATE), (FLOOR, top)))
    for _ in range(int(p["items"])):
        z = draw.choice(boards)
        d, w, h = cm(4, 10), cm(4, 10), cm(5, 15)
        a, b = cm(near, far - d), cm(left, right - w)
        obstacles.append(place((a, a + d), (b, b + w), (z, z + h)))
    radius = sensor_radius(step, dec(float(p["sensor"])), len(points), "axis")
    tolerance = dec(float(p["tolerance"]))

    def start() -> list[float]:
        return [_lattice_value(lo, step, draw.integer(0, n - 1))
                for lo, n in zip(lower, points, strict=True)]

    def targets() -> Data:
        z = draw.choice(boards) + cm(8, 20)
        a = cm(near + 3, min(far, near + 20) - 3)
        b = cm(left + 3, right - 3)
        return {"object": _floats([win.facing * a * CM, win.facing * b * CM, z * CM]),
                "tolerance": float(tolerance), "max_targets": int(p["max_targets"])}

    data: Data = {
        "space": {"lower": _floats(lower), "upper": [float(v) for v in win.upper],
                  "points": points},
        "robot": {"kind": "urdf", "urdf": arm, "self_collision": bool(p["self_collision"])},
        "obstacles": obstacles,
        "sensor": {"radius": float(radius)},
        "targets": targets(),
    }
    summary = (f"{arm} ({'x'.join(map(str, points))} lattice), self-collision "
               f"{'on' if p['self_collision'] else 'off'}; a shelf {near} to {far} cm "
               f"ahead, {2 * half} cm wide, {_count(len(boards), 'board')} at "
               f"{boards} cm, top at {top} cm{', sides' if p['sides'] else ', no sides'}, "
               f"{_count(int(p['items']), 'box')} on the boards; sensor radius "
               f"{float(radius)!r}")
    return Draft(data, start, targets, summary)


# ---------------------------------------------------------------------------- registry

FAMILIES: Mapping[str, Family] = MappingProxyType({f.name: f for f in (
    Family("cspace-clutter",
           "2 to 6 joints in configuration space among random boxes, balls and walls",
           CSPACE_PARAMS, _cspace_draft, (("min_joints", "max_joints"),),
           ("ball_share", "wall_share")),
    Family("planar-clutter",
           "a planar arm of 2 to 4 links among random circles, triangles and rectangles",
           PLANAR_PARAMS, _planar_draft, (("min_links", "max_links"),)),
    Family("spatial-shelf",
           "a built-in URDF arm (ur5 or panda) before a random shelf of boards and boxes",
           SPATIAL_PARAMS, _spatial_draft),
)})
"""The families by name (read only)."""


def generate(family: str, seed: int, index: int,
             params: Mapping[str, object] | None = None) -> dict[str, Any]:
    """Scene ``index`` of ``seed`` in ``family``: a scenario data dict that
    :func:`graspcert.reference.scenario.parse` accepts, named
    ``f"{family}-s{seed}-{index:05d}"``, with a description naming the family and its
    drawn values.  ``params`` overrides the family's documented parameters.

    Raises :class:`FamilyError` (one line) for an unknown family, a bad seed or index,
    or a parameter with a wrong name, type or value.
    """
    fam = FAMILIES.get(family) if isinstance(family, str) else None
    if fam is None:
        raise FamilyError(f"unknown family {family!r} (known: {', '.join(FAMILIES)})")
    return fam.generate(seed, index, params)
