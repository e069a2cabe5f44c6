"""Random scenes: the one generator behind the campaign families, the honest sweep and the
tests' random scenarios.

The random scenes of the campaigns, the benchmarks and the tests are drawn through this
module and its spatial part, :mod:`graspcert.campaigns.chains` (a few purpose-built
scenes aside: the many-obstacle ones of the broad-phase tests and benchmark, the
extreme-number ones of tests/support/extreme_scenes.py, the baselines' cost figures):

* the campaign families (``cspace-clutter``, ``planar-clutter``, ``spatial-shelf``:
  :mod:`graspcert.campaigns.families`, docs/campaigns-families.md) draw from a
  :class:`Draw` and ask :func:`refusal` whether the loader takes a draft; each family's
  documented parameters and its draft stay beside each other there;
* the honest sweep (``benchmarks/honest_sweep.py``, ``tests/test_honest_sweep.py``) takes
  :func:`honest_scene` of a seed: a configuration space of 2 to 6 joints or a planar arm
  of 2 to 4 links, drawn to favour exact touching (below);
* the tests' hypothesis strategies (``tests/support/strategies.py``) run the same two
  builders, :func:`cspace_scene` and :func:`arm_scene`, on the smaller lattices of
  :data:`SMALL`, and :func:`graspcert.campaigns.chains.spatial_chain` (a random URDF
  chain and its scenario), with hypothesis's draws in place of a seed's.

A builder takes a *source* of draws (:class:`Source`: whole numbers, choices, numbers in
[0, 1)) and returns a scenario mapping in the structure of a scenario file
(``reference.scenario.parse`` reads it, :func:`graspcert.campaigns.toml_out.dumps` writes
it as a file that ``graspcert run`` reads back to the same scenario).  Three sources:

* :class:`Draw` (the families): ``random.Random`` seeded by a string, only its
  ``random()`` called, whole numbers made from it by scaling: the same on any machine and
  Python (docs/campaigns-families.md, "Determinism").
* :class:`Seeded` (the honest sweep): ``random.Random(seed)`` with its ``randint`` and
  ``choice``: the stream the sweep's seeds have always drawn.
* ``tests.support.strategies.Drawn``: hypothesis's ``draw``, so that hypothesis shrinks
  the scene.

**Every scene loads.**  :func:`first_accepted` draws a scene again, from the same source,
while the loader refuses it (a start inside an obstacle or the arm itself, an object no
lattice configuration reaches), up to :data:`ATTEMPTS` times; :func:`honest_scene` and the
cspace and arm strategies use it, so a seed or an example never stands for a scene that is
not run.  A seed whose first draw the loader takes is the scene it always was (the first
draw makes the same calls in the same order); only a refused draw is replaced, by the
next draw of the same stream, so a change to the loader's geometry can change which seeds
are redrawn (``tests/test_honest_sweep.py`` pins the first seeds' scenes).

The honest builders (:func:`cspace_scene`, :func:`arm_scene`):

* ``cspace n`` (n joints): boxes and balls in joint units with faces, centres and radii on
  quarter steps (so faces and sphere surfaces hit lattice values), some boxes reaching
  beyond X (slabs); both adjacencies.
* ``arm n links, <limits>, self-collision on|off``: joint limits exactly ±π
  (``math.pi``) in 40 % of arm scenes, ±3.0, ±2.5, asymmetric ones such as [-π, 1.0], or
  a per-joint mix; self-collision on in 60 %; circles and polygons, among them rectangles
  with an edge on y = 0 or x = 0 (a link at angle 0 or ±π lies along the edge) and shapes
  with a vertex or a tangent point at a joint position of the straight arm; odd point
  counts (0 is a lattice value) and even ones; explicit targets (sometimes the straight or
  the folded arm) or ``targets.object`` with a tolerance, sometimes with ``max_targets``.

Both draw both memory modes and both target orders (``options``).
"""

from __future__ import annotations

import dataclasses
import math
import random
from collections.abc import Callable, Mapping, Sequence
from fractions import Fraction
from types import MappingProxyType
from typing import Any, Protocol, TypeVar

from graspcert.reference.scenario import ScenarioError, parse

__all__ = ["ATTEMPTS", "HONEST", "SMALL", "Draw", "Seeded", "Sizes", "Source", "Spec",
           "arm_scene", "cspace_scene", "family", "first_accepted", "honest_draws",
           "honest_kind", "honest_scene", "lattice_size", "limits_label", "refusal"]

Spec = dict[str, Any]
T = TypeVar("T")

ATTEMPTS = 50  # draws of a scene before first_accepted gives up (about 1 in 5 is refused)


# ------------------------------------------------------------------------------ sources


class Source(Protocol):
    """The draws a builder makes; the three sources (module docstring) give them."""

    def integer(self, lo: int, hi: int) -> int:
        """A whole number from lo to hi, both included."""
        ...

    def unit(self) -> float:
        """A number in [0, 1)."""
        ...

    def choice(self, seq: Sequence[T]) -> T:
        """One element of a non-empty sequence."""
        ...

    def chance(self, p: float) -> bool:
        """True with probability p."""
        ...

    def uniform(self, a: float, b: float) -> float:
        """A number between a and b."""
        ...


class Draw:
    """The random draws of one family scene (docs/campaigns-families.md, "Determinism").

    Only ``random.Random.random`` is called; whole numbers come from it by scaling.
    """

    def __init__(self, key: str) -> None:
        self._rng = random.Random(key)

    def integer(self, lo: int, hi: int) -> int:
        """A whole number from lo to hi, both included, uniformly."""
        n = hi - lo + 1
        if n <= 0:
            raise ValueError(f"empty range {lo}..{hi}")
        return lo + min(int(self._rng.random() * n), n - 1)

    def unit(self) -> float:
        """A number in [0, 1), uniformly."""
        return self._rng.random()

    def chance(self, p: float) -> bool:
        """True with probability p."""
        return self._rng.random() < p

    def choice(self, seq: Sequence[T]) -> T:
        return seq[self.integer(0, len(seq) - 1)]

    def uniform(self, a: float, b: float) -> float:
        return a + (b - a) * self._rng.random()


class Seeded:
    """The honest sweep's draws: ``random.Random(seed)`` and its own ``randint``,
    ``choice`` and ``uniform`` (the stream the sweep's seeds have drawn since it began;
    Python keeps ``random()`` for a seed, and these have not changed since 3.2)."""

    def __init__(self, seed: int) -> None:
        self._rng = random.Random(seed)

    def integer(self, lo: int, hi: int) -> int:
        return self._rng.randint(lo, hi)

    def unit(self) -> float:
        return self._rng.random()

    def choice(self, seq: Sequence[T]) -> T:
        return self._rng.choice(seq)

    def chance(self, p: float) -> bool:
        return self._rng.random() < p

    def uniform(self, a: float, b: float) -> float:
        return self._rng.uniform(a, b)


# ----------------------------------------------------------------------- every scene loads


def refusal(data: Spec) -> str | None:
    """None if the loader takes the scenario mapping, else its one-line message
    (``start.q: …`` for a forbidden start, ``targets: …`` for an empty B_T, …)."""
    try:
        parse(data)
    except ScenarioError as e:
        return str(e)
    return None


def first_accepted(build: Callable[[], Spec], refused: list[str] | None = None) -> Spec:
    """``build()`` until the loader takes what it gives, at most :data:`ATTEMPTS` times
    (each call draws on from the same source).  The loader's message for each refused draw
    is appended to ``refused``; after the last attempt, ValueError."""
    for _ in range(ATTEMPTS):
        spec = build()
        why = refusal(spec)
        if why is None:
            return spec
        if refused is not None:
            refused.append(why)
    raise ValueError(f"no scene the loader takes in {ATTEMPTS} draws ({spec['name']})")


# ------------------------------------------------------------------------------ sizes


@dataclasses.dataclass(frozen=True)
class Sizes:
    """How large the builders' scenes are: the number of joints of a configuration space
    and, per number of joints, the most points per joint; the number of links of a planar
    arm and, per number of links, the range of points per joint."""

    joints: tuple[int, int]
    cspace_points: Mapping[int, int]
    links: tuple[int, int]
    arm_points: Mapping[int, tuple[int, int]]


HONEST = Sizes((2, 6), MappingProxyType({2: 41, 3: 15, 4: 8, 5: 5, 6: 4}),
               (2, 4), MappingProxyType({2: (9, 31), 3: (7, 15), 4: (5, 8)}))
"""The honest sweep's: lattices of at most 4,096 points (8^4 = 4^6; 8^4 for 4 links)."""

SMALL = Sizes((2, 4), MappingProxyType({2: 12, 3: 7, 4: 5}),
              (2, 3), MappingProxyType({2: (13, 25), 3: (7, 11)}))
"""The property tests': at most 12^2, 7^3 or 5^4 points in configuration space and 25^2 or
11^3 for an arm, so that an omniscient search or a networkx graph over them is cheap."""


# ------------------------------------------------------------------------------ honest

PI = math.pi  # written as 3.141592653589793
CSPACE_SHARE = 0.35  # the honest sweep's configuration spaces; the rest are planar arms
LIMIT_MODES = (("pi", 0.40), ("3.0", 0.15), ("2.5", 0.15), ("asym", 0.15), ("mixed", 0.15))
ASYMMETRIC = ((-PI, 1.0), (-1.0, PI), (-PI, 2.5), (-2.0, 3.0), (-3.0, PI))
SYMMETRIC = ((-PI, PI), (-3.0, 3.0), (-2.5, 2.5))
LINKS = (0.5, 0.6, 0.75, 0.8, 1.0)


def _pick(src: Source, weighted: tuple[tuple[str, float], ...]) -> str:
    u = src.unit()
    for name, w in weighted:
        if u < w:
            return name
        u -= w
    return weighted[-1][0]


def _options(src: Source) -> dict[str, str]:
    return {"memory": src.choice(["persistent", "per-call"]),
            "target_order": src.choice(["first", "nearest"])}


def _round_up(x: float) -> float:
    """x rounded up to 9 decimals (a short decimal radius that still covers x)."""
    return math.ceil(x * 1e9) / 1e9


def cspace_scene(src: Source, name: str, sizes: Sizes = HONEST) -> Spec:
    """A configuration space among boxes, slabs and balls (module docstring)."""
    n = src.integer(*sizes.joints)
    points = [src.integer(3, sizes.cspace_points[n]) for _ in range(n)]
    scale = Fraction(src.choice(["1", "0.1", "0.25", "0.3", "0.2", "0.5"]))
    lower = [Fraction(src.choice(["0", "-1", "-0.7", "-0.5", "2"])) for _ in range(n)]
    upper = [lo + (p - 1) * scale for lo, p in zip(lower, points, strict=True)]
    adjacency = src.choice(["axis", "full"])

    def quarter(i: int, lo: int = -1, hi: int = 1) -> Fraction:
        # a quarter step, so that obstacle faces often fall exactly on lattice values
        return lower[i] + src.integer(lo, 4 * (points[i] - 1) + hi) * scale / 4

    obstacles: list[Spec] = []
    for _ in range(src.integer(0, 5)):
        kind = src.unit()
        if kind < 0.5:
            a = [quarter(i) for i in range(n)]
            b = [quarter(i) for i in range(n)]
            obstacles.append({"box": {
                "lower": [float(min(x, y)) for x, y in zip(a, b, strict=True)],
                "upper": [float(max(x, y)) for x, y in zip(a, b, strict=True)]}})
        elif kind < 0.6:
            # a slab reaching far beyond X on every joint but one
            j = src.integer(0, n - 1)
            k = quarter(j, 0, 0)
            lo = [float(lower[i] - 100) for i in range(n)]
            hi = [float(upper[i] + 100) for i in range(n)]
            lo[j], hi[j] = float(k), float(k + src.integer(0, 2) * scale / 2)
            obstacles.append({"box": {"lower": lo, "upper": hi}})
        else:
            # balls centred on quarter steps with quarter-step radii: their surfaces
            # pass through lattice points (a ball of one step round a lattice point)
            obstacles.append({"ball": {"center": [float(quarter(i)) for i in range(n)],
                                       "radius": float(src.integer(1, 8) * scale / 4)}})
    if adjacency == "full":
        radius = _round_up(float(scale) * math.sqrt(n) * src.choice([1.0, 1.2, 1.5]))
    else:
        radius = float(scale * Fraction(src.choice(["1", "1.5", "2", "3"])))

    def value(k: list[int]) -> list[float]:
        return [float(lower[i] + k[i] * scale) for i in range(n)]

    start = [src.integer(0, p - 1) for p in points]
    targets: list[list[int]] = []
    for _ in range(src.integer(1, 4)):
        t = [src.integer(0, p - 1) for p in points]
        if t not in targets:
            targets.append(t)
    return {
        "name": name,
        "space": {"lower": [float(x) for x in lower], "upper": [float(x) for x in upper],
                  "points": points, "adjacency": adjacency},
        "robot": {"kind": "cspace"},
        "obstacles": obstacles,
        "sensor": {"radius": radius},
        "start": {"q": value(start)},
        "targets": {"configurations": [value(t) for t in targets]},
        "options": _options(src),
    }


def _limits(src: Source, n: int) -> list[tuple[float, float]]:
    mode = _pick(src, LIMIT_MODES)
    if mode == "pi":
        return [(-PI, PI)] * n
    if mode in ("3.0", "2.5"):
        v = float(mode)
        return [(-v, v)] * n
    if mode == "asym":
        return [src.choice(ASYMMETRIC) for _ in range(n)]
    return [src.choice(SYMMETRIC + ASYMMETRIC) for _ in range(n)]


def _straight_joints(base: tuple[float, float], links: list[float]) -> list[tuple[float, float]]:
    """Joint positions (and the tip) of the arm straight along +x: all angles 0."""
    out, x = [], base[0]
    for length in links:
        x += length
        out.append((x, base[1]))
    return out


def _arm_obstacle(src: Source, base: tuple[float, float], links: list[float]) -> Spec:
    reach = sum(links)
    bx, by = base
    joints = _straight_joints(base, links)
    kind = src.unit()
    d = src.integer(1, 4) / 10  # sizes in tenths
    if kind < 0.2:
        # a free circle somewhere within reach
        return {"circle": {"center": [round(bx + src.uniform(-reach, reach), 2),
                                      round(by + src.uniform(-reach, reach), 2)],
                           "radius": src.integer(1, 4) / 10}}
    if kind < 0.3:
        # a circle tangent to the straight arm at one of its joints (or the tip)
        jx, jy = src.choice(joints)
        s = src.choice([-1, 1])
        return {"circle": {"center": [jx, round(jy + s * d, 10)], "radius": d}}
    if kind < 0.55:
        # a rectangle with an edge on the line y = base_y, on either side of the base:
        # at angle 0 (or +-pi for joint 1) link 1 lies along that edge
        x0 = round(bx + src.choice([-1, 1]) * src.integer(1, int(reach * 10)) / 10, 10)
        x1 = round(x0 + src.choice([-1, 1]) * d, 10)
        y1 = round(by + src.choice([-1, 1]) * d, 10)
        lo_x, hi_x = min(x0, x1), max(x0, x1)
        return {"polygon": [[lo_x, by], [hi_x, by], [hi_x, y1], [lo_x, y1]]}
    if kind < 0.65:
        # a rectangle with an edge on x = base_x (link 1 at +-pi/2 lies near it)
        y0 = round(by + src.choice([-1, 1]) * src.integer(1, int(reach * 10)) / 10, 10)
        y1 = round(y0 + src.choice([-1, 1]) * d, 10)
        x1 = round(bx + src.choice([-1, 1]) * d, 10)
        lo_y, hi_y = min(y0, y1), max(y0, y1)
        return {"polygon": [[bx, lo_y], [x1, lo_y], [x1, hi_y], [bx, hi_y]]}
    if kind < 0.8:
        # a triangle with a vertex at a joint of the straight arm
        jx, jy = src.choice(joints)
        s = src.choice([-1, 1])
        return {"polygon": [[jx, jy], [round(jx + d, 10), round(jy + s * d, 10)],
                            [round(jx - d, 10), round(jy + s * d, 10)]]}
    if kind < 0.9:
        # a free triangle
        cx = round(bx + src.uniform(-reach, reach), 1)
        cy = round(by + src.uniform(-reach, reach), 1)
        return {"polygon": [[cx, cy], [round(cx + d, 10), cy], [round(cx + d / 2, 10),
                                                                 round(cy + d, 10)]]}
    # a non-convex L-shape with its inner corner at a joint of the straight arm
    jx, jy = src.choice(joints)
    return {"polygon": [[jx, jy], [round(jx + d, 10), jy], [round(jx + d, 10),
                                                             round(jy + d, 10)],
                        [round(jx - d, 10), round(jy + d, 10)],
                        [round(jx - d, 10), round(jy - d, 10)], [jx, round(jy - d, 10)]]}


def arm_scene(src: Source, name: str, sizes: Sizes = HONEST) -> Spec:
    """A planar arm among circles and polygons that touch it exactly (module docstring)."""
    n = src.integer(*sizes.links)
    lo_p, hi_p = sizes.arm_points[n]
    points = [src.integer(lo_p, hi_p)] * n if src.chance(0.7) else \
        [src.integer(lo_p, hi_p) for _ in range(n)]
    limits = _limits(src, n)
    links = [src.choice(LINKS) for _ in range(n)]
    base = (0.0, 0.0) if src.chance(0.8) else (0.5, -0.25)
    self_collision = src.chance(0.6)
    obstacles = [_arm_obstacle(src, base, links) for _ in range(src.integer(0, 4))]

    steps = [(hi - lo) / (p - 1) for (lo, hi), p in zip(limits, points, strict=True)]
    adjacency = "full" if src.chance(0.3) else "axis"
    move = math.hypot(*steps) if adjacency == "full" else max(steps)
    radius = _round_up(move * src.choice([1.0, 1.0, 1.5, 2.0]))

    def value(k: list[int]) -> list[float]:
        out = []
        for i, ki in enumerate(k):
            lo, hi = limits[i]
            if ki == 0:
                out.append(lo)
            elif ki == points[i] - 1:
                out.append(hi)
            elif lo == -hi and 2 * ki == points[i] - 1:
                out.append(0.0)
            else:
                out.append(lo + ki * steps[i])
        return out

    def special() -> list[int]:
        # the straight arm (0 where it is a lattice value), the folded arm (ends), or random
        u = src.unit()
        if u < 0.15:
            return [(p - 1) // 2 for p in points]
        if u < 0.3:
            return [src.choice([0, p - 1]) for p in points]
        return [src.integer(0, p - 1) for p in points]

    targets: Spec
    if src.chance(0.3):
        reach = sum(links)
        ang = src.uniform(-PI, PI)
        dist = src.uniform(0.2, 1.0) * reach
        targets = {"object": [round(base[0] + dist * math.cos(ang), 2),
                              round(base[1] + dist * math.sin(ang), 2)],
                   "tolerance": src.choice([0.1, 0.15, 0.2, 0.3])}
        if src.chance(0.4):
            targets["max_targets"] = src.choice([5, 10, 30])
    else:
        ks: list[list[int]] = []
        for _ in range(src.integer(1, 4)):
            t = special()
            if t not in ks:
                ks.append(t)
        targets = {"configurations": [value(t) for t in ks]}
    return {
        "name": name,
        "space": {"lower": [lo for lo, _ in limits], "upper": [hi for _, hi in limits],
                  "points": points, "adjacency": adjacency},
        "robot": {"kind": "planar-arm", "links": links, "base": list(base),
                  "self_collision": self_collision},
        "obstacles": obstacles,
        "sensor": {"radius": radius},
        "start": {"q": value(special())},
        "targets": targets,
        "options": _options(src),
    }


def honest_kind(seed: int) -> str:
    """``"cspace"`` or ``"planar-arm"``: the kind of :func:`honest_scene` of this seed (its
    first draw, which a redraw keeps)."""
    return "cspace" if random.Random(seed).random() < CSPACE_SHARE else "planar-arm"


def honest_draws(seed: int) -> tuple[Spec, list[str]]:
    """:func:`honest_scene` of this seed, and the loader's message for each draw it
    refused on the way (none for about four seeds in five)."""
    src = Seeded(seed)
    build = cspace_scene if src.unit() < CSPACE_SHARE else arm_scene
    refused: list[str] = []
    spec = first_accepted(lambda: build(src, f"sweep-{seed}"), refused)
    return spec, refused


def honest_scene(seed: int) -> Spec:
    """The honest scene of this seed: a scenario mapping the loader takes, the same for
    the same seed (the first draw of ``random.Random(seed)`` picks the kind, 35 %
    configuration spaces; the kind's builder draws until the loader takes its scene)."""
    return honest_draws(seed)[0]


def limits_label(spec: Spec) -> str:
    """``±π`` (every joint exactly [-π, π]), ``part π`` (some bound ±π), ``no π``."""
    lower, upper = spec["space"]["lower"], spec["space"]["upper"]
    if all(lo == -PI and hi == PI for lo, hi in zip(lower, upper, strict=True)):
        return "±π"
    if any(abs(v) == PI for v in [*lower, *upper]):
        return "part π"
    return "no π"


def family(spec: Spec) -> str:
    """The honest sweep's tally key: ``cspace n`` or ``arm n links, <limits>,
    self-collision on|off``."""
    n = len(spec["space"]["points"])
    if spec["robot"]["kind"] == "cspace":
        return f"cspace {n}"
    sc = "on" if spec["robot"].get("self_collision", True) else "off"
    return f"arm {n} links, {limits_label(spec)}, self-collision {sc}"


def lattice_size(spec: Spec) -> int:
    return math.prod(spec["space"]["points"])
