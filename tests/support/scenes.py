"""A deterministic generator of honest scenes: ``scene(seed)`` is a fixed scenario mapping.

Used by the honest sweep (``benchmarks/honest_sweep.py``, ``tests/test_honest_sweep.py``)
and, through :data:`scenes`, by hypothesis tests.  Each seed draws from its own
``random.Random(seed)``, so seed -> scene never changes with the code under test: the
generator reads nothing from the producer or the verifier.  The mapping has the TOML
structure that :func:`reference.scenario.parse` accepts; :func:`to_toml` writes it as a
file that ``graspcert run`` reads back to the same scenario.

Families (:func:`family`):

* ``cspace n`` (n = 2 … 6 joints): boxes and balls in joint units with faces, centres
  and radii on quarter steps (so faces and sphere surfaces hit lattice values), some
  boxes reaching beyond X; lattices of at most 4,096 points; both adjacencies.
* ``arm n links, <limits>, self-collision on|off`` (n = 2 … 4): joint limits exactly
  ±π (``math.pi``) in 40 % of arm scenes, ±3.0, ±2.5, asymmetric ones such as
  [-π, 1.0], or a per-joint mix; self-collision on in 60 %; circles and polygons,
  among them rectangles with an edge on y = 0 or x = 0 (a link at angle 0 or ±π lies
  along the edge) and shapes with a vertex or a tangent point at a joint position of
  the straight arm; odd point counts (0 is a lattice value) and even ones; explicit
  targets (sometimes the straight or the folded arm) or ``targets.object`` with a
  tolerance, sometimes with ``max_targets``.

Both families draw both memory modes and both target orders.  A scene may be one the
loader refuses (a start inside an obstacle, an object no lattice configuration
reaches); the sweep counts those as skipped.
"""

from __future__ import annotations

import json
import math
import random
from fractions import Fraction
from typing import Any

from hypothesis import strategies as st

Spec = dict[str, Any]

PI = math.pi  # written as 3.141592653589793
CSPACE_SHARE = 0.35  # the rest are planar arms
# cspace: the most points per joint for n joints (the largest lattices: 8^4 = 4^6 = 4,096)
CSPACE_MAX_POINTS = {2: 41, 3: 15, 4: 8, 5: 5, 6: 4}
# planar arm: the range of points per joint for n links (the largest: 8^4 = 4,096)
ARM_POINTS = {2: (9, 31), 3: (7, 15), 4: (5, 8)}
LIMIT_MODES = (("pi", 0.40), ("3.0", 0.15), ("2.5", 0.15), ("asym", 0.15), ("mixed", 0.15))
ASYMMETRIC = ((-PI, 1.0), (-1.0, PI), (-PI, 2.5), (-2.0, 3.0), (-3.0, PI))
SYMMETRIC = ((-PI, PI), (-3.0, 3.0), (-2.5, 2.5))
LINKS = (0.5, 0.6, 0.75, 0.8, 1.0)


def _f(x: Fraction | float) -> float:
    """The float whose shortest repr is the decimal x (x has few digits)."""
    return float(x)


def _pick(rng: random.Random, weighted: tuple[tuple[str, float], ...]) -> str:
    u = rng.random()
    for name, w in weighted:
        if u < w:
            return name
        u -= w
    return weighted[-1][0]


def _options(rng: random.Random) -> dict[str, str]:
    return {"memory": rng.choice(["persistent", "per-call"]),
            "target_order": rng.choice(["first", "nearest"])}


def _round_up(x: float) -> float:
    """x rounded up to 9 decimals (a short decimal radius that still covers x)."""
    return math.ceil(x * 1e9) / 1e9


# ------------------------------------------------------------------------------ cspace


def cspace_scene(rng: random.Random, name: str) -> Spec:
    n = rng.randint(2, 6)
    points = [rng.randint(3, CSPACE_MAX_POINTS[n]) for _ in range(n)]
    scale = Fraction(rng.choice(["1", "0.1", "0.25", "0.3", "0.2", "0.5"]))
    lower = [Fraction(rng.choice(["0", "-1", "-0.7", "-0.5", "2"])) for _ in range(n)]
    upper = [lo + (p - 1) * scale for lo, p in zip(lower, points, strict=True)]
    adjacency = rng.choice(["axis", "full"])

    def quarter(i: int, lo: int = -1, hi: int = 1) -> Fraction:
        # a quarter step, so that obstacle faces often fall exactly on lattice values
        return lower[i] + rng.randint(lo, 4 * (points[i] - 1) + hi) * scale / 4

    obstacles: list[Spec] = []
    for _ in range(rng.randint(0, 5)):
        kind = rng.random()
        if kind < 0.5:
            a = [quarter(i) for i in range(n)]
            b = [quarter(i) for i in range(n)]
            obstacles.append({"box": {
                "lower": [_f(min(x, y)) for x, y in zip(a, b, strict=True)],
                "upper": [_f(max(x, y)) for x, y in zip(a, b, strict=True)]}})
        elif kind < 0.6:
            # a slab reaching far beyond X on every joint but one
            j = rng.randrange(n)
            k = quarter(j, 0, 0)
            lo = [_f(lower[i] - 100) for i in range(n)]
            hi = [_f(upper[i] + 100) for i in range(n)]
            lo[j], hi[j] = _f(k), _f(k + rng.randint(0, 2) * scale / 2)
            obstacles.append({"box": {"lower": lo, "upper": hi}})
        else:
            # balls centred on quarter steps with quarter-step radii: their surfaces
            # pass through lattice points (a ball of one step round a lattice point)
            obstacles.append({"ball": {"center": [_f(quarter(i)) for i in range(n)],
                                       "radius": _f(rng.randint(1, 8) * scale / 4)}})
    if adjacency == "full":
        radius = _round_up(float(scale) * math.sqrt(n) * rng.choice([1.0, 1.2, 1.5]))
    else:
        radius = _f(scale * Fraction(rng.choice(["1", "1.5", "2", "3"])))

    def value(k: list[int]) -> list[float]:
        return [_f(lower[i] + k[i] * scale) for i in range(n)]

    start = [rng.randrange(p) for p in points]
    targets: list[list[int]] = []
    for _ in range(rng.randint(1, 4)):
        t = [rng.randrange(p) for p in points]
        if t not in targets:
            targets.append(t)
    return {
        "name": name,
        "space": {"lower": [_f(x) for x in lower], "upper": [_f(x) for x in upper],
                  "points": points, "adjacency": adjacency},
        "robot": {"kind": "cspace"},
        "obstacles": obstacles,
        "sensor": {"radius": radius},
        "start": {"q": value(start)},
        "targets": {"configurations": [value(t) for t in targets]},
        "options": _options(rng),
    }


# ------------------------------------------------------------------------- planar arm


def _limits(rng: random.Random, n: int) -> list[tuple[float, float]]:
    mode = _pick(rng, LIMIT_MODES)
    if mode == "pi":
        return [(-PI, PI)] * n
    if mode in ("3.0", "2.5"):
        v = float(mode)
        return [(-v, v)] * n
    if mode == "asym":
        return [rng.choice(ASYMMETRIC) for _ in range(n)]
    return [rng.choice(SYMMETRIC + ASYMMETRIC) for _ in range(n)]


def _straight_joints(base: tuple[float, float], links: list[float]) -> list[tuple[float, float]]:
    """Joint positions (and the tip) of the arm straight along +x: all angles 0."""
    out, x = [], base[0]
    for length in links:
        x += length
        out.append((x, base[1]))
    return out


def _arm_obstacle(rng: random.Random, base: tuple[float, float], links: list[float]) -> Spec:
    reach = sum(links)
    bx, by = base
    joints = _straight_joints(base, links)
    kind = rng.random()
    d = rng.randint(1, 4) / 10  # sizes in tenths
    if kind < 0.2:
        # a free circle somewhere within reach
        return {"circle": {"center": [round(bx + rng.uniform(-reach, reach), 2),
                                      round(by + rng.uniform(-reach, reach), 2)],
                           "radius": rng.randint(1, 4) / 10}}
    if kind < 0.3:
        # a circle tangent to the straight arm at one of its joints (or the tip)
        jx, jy = rng.choice(joints)
        s = rng.choice([-1, 1])
        return {"circle": {"center": [jx, round(jy + s * d, 10)], "radius": d}}
    if kind < 0.55:
        # a rectangle with an edge on the line y = base_y, on either side of the base:
        # at angle 0 (or +-pi for joint 1) link 1 lies along that edge
        x0 = round(bx + rng.choice([-1, 1]) * rng.randint(1, int(reach * 10)) / 10, 10)
        x1 = round(x0 + rng.choice([-1, 1]) * d, 10)
        y1 = round(by + rng.choice([-1, 1]) * d, 10)
        lo_x, hi_x = min(x0, x1), max(x0, x1)
        return {"polygon": [[lo_x, by], [hi_x, by], [hi_x, y1], [lo_x, y1]]}
    if kind < 0.65:
        # a rectangle with an edge on x = base_x (link 1 at +-pi/2 lies near it)
        y0 = round(by + rng.choice([-1, 1]) * rng.randint(1, int(reach * 10)) / 10, 10)
        y1 = round(y0 + rng.choice([-1, 1]) * d, 10)
        x1 = round(bx + rng.choice([-1, 1]) * d, 10)
        lo_y, hi_y = min(y0, y1), max(y0, y1)
        return {"polygon": [[bx, lo_y], [x1, lo_y], [x1, hi_y], [bx, hi_y]]}
    if kind < 0.8:
        # a triangle with a vertex at a joint of the straight arm
        jx, jy = rng.choice(joints)
        s = rng.choice([-1, 1])
        return {"polygon": [[jx, jy], [round(jx + d, 10), round(jy + s * d, 10)],
                            [round(jx - d, 10), round(jy + s * d, 10)]]}
    if kind < 0.9:
        # a free triangle (the oracle tests' shape)
        cx = round(bx + rng.uniform(-reach, reach), 1)
        cy = round(by + rng.uniform(-reach, reach), 1)
        return {"polygon": [[cx, cy], [round(cx + d, 10), cy], [round(cx + d / 2, 10),
                                                                 round(cy + d, 10)]]}
    # a non-convex L-shape with its inner corner at a joint of the straight arm
    jx, jy = rng.choice(joints)
    return {"polygon": [[jx, jy], [round(jx + d, 10), jy], [round(jx + d, 10),
                                                             round(jy + d, 10)],
                        [round(jx - d, 10), round(jy + d, 10)],
                        [round(jx - d, 10), round(jy - d, 10)], [jx, round(jy - d, 10)]]}


def arm_scene(rng: random.Random, name: str) -> Spec:
    n = rng.randint(2, 4)
    lo_p, hi_p = ARM_POINTS[n]
    points = [rng.randint(lo_p, hi_p)] * n if rng.random() < 0.7 else \
        [rng.randint(lo_p, hi_p) for _ in range(n)]
    limits = _limits(rng, n)
    links = [rng.choice(LINKS) for _ in range(n)]
    base = (0.0, 0.0) if rng.random() < 0.8 else (0.5, -0.25)
    self_collision = rng.random() < 0.6
    obstacles = [_arm_obstacle(rng, base, links) for _ in range(rng.randint(0, 4))]

    steps = [(hi - lo) / (p - 1) for (lo, hi), p in zip(limits, points, strict=True)]
    adjacency = "full" if rng.random() < 0.3 else "axis"
    move = math.hypot(*steps) if adjacency == "full" else max(steps)
    radius = _round_up(move * rng.choice([1.0, 1.0, 1.5, 2.0]))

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
        u = rng.random()
        if u < 0.15:
            return [(p - 1) // 2 for p in points]
        if u < 0.3:
            return [rng.choice([0, p - 1]) for p in points]
        return [rng.randrange(p) for p in points]

    targets: Spec
    if rng.random() < 0.3:
        reach = sum(links)
        ang = rng.uniform(-PI, PI)
        dist = rng.uniform(0.2, 1.0) * reach
        targets = {"object": [round(base[0] + dist * math.cos(ang), 2),
                              round(base[1] + dist * math.sin(ang), 2)],
                   "tolerance": rng.choice([0.1, 0.15, 0.2, 0.3])}
        if rng.random() < 0.4:
            targets["max_targets"] = rng.choice([5, 10, 30])
    else:
        ks: list[list[int]] = []
        for _ in range(rng.randint(1, 4)):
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
        "options": _options(rng),
    }


# ------------------------------------------------------------------------------ public


def scene(seed: int) -> Spec:
    """The honest scene of this seed (a scenario mapping for reference.scenario.parse)."""
    rng = random.Random(seed)
    name = f"sweep-{seed}"
    if rng.random() < CSPACE_SHARE:
        return cspace_scene(rng, name)
    return arm_scene(rng, name)


scenes: st.SearchStrategy[Spec] = st.integers(0, 2**31).map(scene)
"""The hypothesis strategy: a seed, drawn and shrunk as an integer, mapped to its scene."""


def limits_label(spec: Spec) -> str:
    """``±π`` (every joint exactly [-π, π]), ``part π`` (some bound ±π), ``no π``."""
    lower, upper = spec["space"]["lower"], spec["space"]["upper"]
    if all(lo == -PI and hi == PI for lo, hi in zip(lower, upper, strict=True)):
        return "±π"
    if any(abs(v) == PI for v in [*lower, *upper]):
        return "part π"
    return "no π"


def family(spec: Spec) -> str:
    """The tally key: ``cspace n`` or ``arm n links, <limits>, self-collision on|off``."""
    n = len(spec["space"]["points"])
    if spec["robot"]["kind"] == "cspace":
        return f"cspace {n}"
    sc = "on" if spec["robot"].get("self_collision", True) else "off"
    return f"arm {n} links, {limits_label(spec)}, self-collision {sc}"


def lattice_size(spec: Spec) -> int:
    return math.prod(spec["space"]["points"])


# ------------------------------------------------------------------------ writing files


def _toml_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if not math.isfinite(v):
            raise ValueError(f"no TOML for {v!r}")
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v)  # a JSON string is a TOML basic string for these names
    if isinstance(v, list):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{k} = {_toml_value(x)}" for k, x in v.items()) + " }"
    raise TypeError(f"no TOML for {type(v).__name__}")


def to_toml(spec: Spec) -> str:
    """The scenario as a TOML file (floats by repr, so they read back bit for bit)."""
    out = []
    for k, v in spec.items():
        if not isinstance(v, dict | list) or (isinstance(v, list) and not (
                k == "obstacles" and v)):
            out.append(f"{k} = {_toml_value(v)}")
    for k, v in spec.items():
        if isinstance(v, dict):
            out.append(f"\n[{k}]")
            out.extend(f"{kk} = {_toml_value(vv)}" for kk, vv in v.items())
    for ob in spec.get("obstacles") or []:
        out.append("\n[[obstacles]]")
        out.extend(f"{kk} = {_toml_value(vv)}" for kk, vv in ob.items())
    return "\n".join(out) + "\n"
