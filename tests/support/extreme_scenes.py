"""Scenes with extreme but legal numbers (docs/spatial.md, "Numbers"), for the agreement search.

A scene is described in the terms of :mod:`tests.support.exact_oracle` (a
:class:`Chain` and its obstacles), so the oracle never parses what the sides parse.
Numbers are drawn across the whole float range: subnormals (5e-324, 3e-162), tiny
(1e-300), many-digit decimals (0.1000000000000000055511151231257827, whose decimal is
0.1), values near 1e154 whose squares overflow, angles like 1e10+0.3 and 1e300.

Obstacles and the object are placed near the arm on purpose, at a lattice point (the
*pivot*), at a relative gap drawn from ±1e-14 … ±0.5 of the radii: either near the
exact position (the oracle's, at 2000 bits) or near the position a naive float64
forward kinematics gives (plain NumPy: the axis divided by its float length, the rpy
angles' float cosines).  Where the two differ, one of the sides' float passes is
tempted to trust the wrong one.  Header numbers (lattice, obstacles, tool, object,
tolerance) stay within the scenario limit 1e100; URDF numbers need not.
"""

from __future__ import annotations

import math
from fractions import Fraction
from typing import Any

import numpy as np
from hypothesis import strategies as st

from tests.support.exact_oracle import Chain, Iv, Joint, Prim, Scene3, dec, place3

# ------------------------------------------------------------------------- number pools

BIG = ("1e300", "-1e300", "1e200", "1.7976931348623157e308", "1e154", "-1.5e154", "3e250")
TINY = ("5e-324", "3e-162", "1e-300", "2.2250738585072014e-308", "-7e-310", "1e-200",
        "-3e-162")
MANY = ("0.1000000000000000055511151231257827", "0.30000000000000004", "1.0000000000000002",
        "0.9999999999999999", "3.14159265358979323846264338327950288", "-0.29999999999999998")
NORMAL = ("0", "0", "0.5", "-0.25", "0.3", "1", "0.125")
ANGLES = ("0", "0", "0", "0.3", "-1.2", "10000000000.3", "1e300", "1e15", "3.141592653589793",
          "1e-300", "5e-324", "1e22", "-1e200", "1.5707963267948966",
          "0.1000000000000000055511151231257827")
AXES = (("0", "0", "1"), ("1", "0", "0"), ("0", "1", "1"), ("0", "1e154", "1e154"),
        ("0", "3e-162", "3e-162"), ("0", "1e200", "0"), ("1e-300", "0", "0"),
        ("5e-324", "5e-324", "0"), ("1e300", "1e300", "1e300"),
        ("1.7976931348623157e308", "0", "1.7976931348623157e308"),
        ("0.1000000000000000055511151231257827", "0", "0"), ("3", "4", "0"),
        ("1e-170", "1e-170", "1e-170"), ("-1e154", "1", "1e154"), ("2e-308", "0", "-1e-308"),
        ("0", "-5e-324", "0"), ("1e160", "1e-160", "0"))
REVOLUTE = (("0", "3"), ("-1", "1"), ("0", "1.5707963267948966"),
            ("10000000000.3", "10000000001.3"), ("1e15", "1.000000000000002e15"),
            ("-1e100", "1e100"), ("0", "1e-300"), ("5e-324", "1e-323"),
            ("3.141592653589793", "6.283185307179586"), ("-0.30000000000000004", "0.5"),
            ("1e22", "1.0000000000000002e22"))
PRISMATIC = (("0", "0.2"), ("-0.1", "0.1"), ("0", "1e-300"), ("1e50", "2e50"),
             ("-1e100", "1e100"), ("0", "0.30000000000000004"), ("5e-324", "1.5e-323"))
RADII = ("0.05", "0.05", "0.1000000000000000055511151231257827", "1e-300", "5e-324", "3e-162",
         "0.3", "1e50", "1.0000000000000002")
OBSTACLE_RADII = ("0.05", "0.05", "1e-300", "0.1000000000000000055511151231257827", "3e-162",
                  "1e-100", "0.5", "1e99")
MULTIPLIERS = ("1", "-1", "2.5", "1e300", "-1e300", "1e301", "1.7976931348623157e308",
               "1e-300", "5e-324", "0", "1e200", "-1e160")
OFFSETS = ("0", "0.3", "1e300", "-1e301", "1e308", "5e-324", "10000000000.3", "1e200")
TOLERANCES = ("0.01", "0.5", "1e-300", "1e-9", "3e-162", "0.1000000000000000055511151231257827")
GAPS = (-0.5, -0.05, -1e-3, -1e-6, -1e-9, -1e-14, 1e-14, 1e-9, 1e-6, 1e-3, 0.05, 2.0)
# exact unit directions (rational: the distance along them is exactly the gap)
DIRECTIONS = ((1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1),
              (Fraction(3, 5), Fraction(4, 5), 0), (0, Fraction(-3, 5), Fraction(4, 5)),
              (Fraction(2, 3), Fraction(-2, 3), Fraction(1, 3)))
HEADER_LIMIT = 1e100
WIDEST = ("-1.7976931348623157e308", "1.7976931348623157e308")  # a mimic slide's limits
PLACE_PRECS = (300, 1200, 4800)  # bits tried for placing near the exact position


def _leaves(v: Any) -> Any:
    if isinstance(v, (list, tuple)):
        for x in v:
            yield from _leaves(x)
    else:
        yield v


def _sharp(compute: Any) -> Any:
    """``compute(prec)`` (a list of intervals, or of lists of them) at the first precision
    that makes every interval narrow (angles up to ~1e400 need thousands of bits)."""
    out = None
    for prec in PLACE_PRECS:
        out = compute(prec)
        flat = list(_leaves(out))
        if all(_width(x) <= 1e-30 * (1 + abs(float(x.mid()))) for x in flat):
            return out
    return out


class Extremes:
    """Where a scene's few extreme numbers go: each number asks :meth:`pick`, which
    draws from the extreme pool while the scene's budget (1 to 3) lasts and the draw
    says so, else from the ordinary pool.  A scene with one or two extreme numbers is
    a clear counterexample; one with ten mostly measures how slow the exact paths
    are (docs/spatial.md: the expansion grows as 2^k with k non-zero angles)."""

    def __init__(self, draw: Any) -> None:
        self.draw = draw
        self.left = draw(st.integers(1, 3))

    def pick(self, normal: tuple[Any, ...], extreme: tuple[Any, ...]) -> Any:
        if self.left and self.draw(st.integers(0, 5)) == 0:
            self.left -= 1
            return self.draw(st.sampled_from(extreme))
        return self.draw(st.sampled_from(normal))


EXTREME = BIG + TINY + MANY
NORMAL_ANGLES = ("0", "0", "0", "0.3", "-1.2", "1.5707963267948966")
NORMAL_AXES = (("0", "0", "1"), ("1", "0", "0"), ("0", "1", "1"), ("3", "4", "0"))
NORMAL_REVOLUTE = (("0", "3"), ("-1", "1"), ("0", "1.5707963267948966"), ("-0.5", "0.5"))
NORMAL_PRISMATIC = (("0", "0.2"), ("-0.1", "0.1"))
NORMAL_RADII = ("0.05", "0.05", "0.3", "0.1")


def _triple(x: Extremes) -> tuple[str, str, str]:
    return (x.pick(NORMAL, EXTREME), x.pick(NORMAL, EXTREME), x.pick(NORMAL, EXTREME))


def _rpy(x: Extremes) -> tuple[str, str, str]:
    if x.draw(st.booleans()):
        return ("0", "0", "0")
    return (x.pick(NORMAL_ANGLES, ANGLES), x.pick(NORMAL_ANGLES, ANGLES),
            x.pick(NORMAL_ANGLES, ANGLES))


def _axis(x: Extremes) -> tuple[str, str, str]:
    if x.left and x.draw(st.integers(0, 7)) == 0:  # any triple, not all zero
        x.left -= 1
        a: tuple[str, str, str] = (x.draw(st.sampled_from(("0", *EXTREME))),
                                   x.draw(st.sampled_from(("0", *EXTREME))),
                                   x.draw(st.sampled_from(("0", *EXTREME))))
        return a if any(dec(v) != 0 for v in a) else ("0", "0", "1e-300")
    out: tuple[str, str, str] = x.pick(NORMAL_AXES, AXES)
    return out


def _prim(x: Extremes, boxes_ok: bool) -> Prim:
    draw = x.draw
    xyz = draw(st.sampled_from((("0.5", "0", "0"), ("0", "0", "0.3"), ("0", "0", "0"))))
    if draw(st.integers(0, 2)) == 0:
        xyz = _triple(x)
    rpy = _rpy(x)
    if boxes_ok and draw(st.integers(0, 2)) == 0:
        size = tuple(x.pick(NORMAL_RADII, RADII) for _ in range(3))
        return Prim("box", size, xyz, rpy)
    return Prim("sphere", (x.pick(NORMAL_RADII, RADII),), xyz, rpy)


def naive_frames(chain: Chain, values: list[float]) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Forward kinematics as a naive float64 program would do it (for placing
    obstacles where a float pass is tempted; never for deciding)."""
    rules = chain.rules()
    out = {chain.base: (np.eye(3), np.zeros(3))}

    def rpy(r: float, p: float, y: float) -> np.ndarray:
        rx = np.array([[1, 0, 0], [0, math.cos(r), -math.sin(r)], [0, math.sin(r), math.cos(r)]])
        ry = np.array([[math.cos(p), 0, math.sin(p)], [0, 1, 0], [-math.sin(p), 0, math.cos(p)]])
        rz = np.array([[math.cos(y), -math.sin(y), 0], [math.sin(y), math.cos(y), 0], [0, 0, 1]])
        out: np.ndarray = rz @ ry @ rx
        return out

    with np.errstate(all="ignore"):
        todo = list(chain.joints)
        while todo:
            rest = []
            for j in todo:
                if j.parent not in out:
                    rest.append(j)
                    continue
                rot, t = out[j.parent]
                t = t + rot @ np.array([float(x) for x in j.xyz])
                rot = rot @ rpy(*(float(a) for a in j.rpy))
                if j.kind != "fixed":
                    col, gain, bias = rules[j.name]
                    v = float(bias) + (float(gain) * values[col] if col >= 0 else 0.0)
                    a = np.array([float(x) for x in (j.axis or ("1", "0", "0"))])
                    n = math.sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2])
                    u = a / n if n else a
                    if j.kind == "prismatic":
                        t = t + v * (rot @ u)
                    else:
                        c, s = math.cos(v) if math.isfinite(v) else 1.0, \
                            math.sin(v) if math.isfinite(v) else 0.0
                        k = np.array([[0, -u[2], u[1]], [u[2], 0, -u[0]], [-u[1], u[0], 0]])
                        rot = rot @ (c * np.eye(3) + s * k + (1 - c) * np.outer(u, u))
                out[j.child] = (rot, t)
            todo = rest
    return out


def _fits(v: Any) -> bool:
    return all(math.isfinite(float(x)) and abs(float(x)) <= 1e90 for x in v)


def _prim_position(draw: Any, scene: Scene3, key: str, row: tuple[int, ...]
                   ) -> tuple[list[Fraction], list[list[Fraction]], Prim] | None:
    """Where primitive ``key`` is at ``row``: (centre, rotation, prim), exact (the
    oracle's midpoints) or naive float, as drawn; None if beyond the header's range."""
    link, i = key.split("/")
    p = scene.chain.links[link][int(i)]
    if draw(st.booleans()):
        rot, t = _sharp(lambda prec: list(place3(scene, row, prec)[key][0]))
        centre = [x.mid() for x in t]
        r = [[x.mid() for x in line] for line in rot]
        wide = any(_width(x) > 1e-30 * (1 + abs(x.mid())) for x in t)
        if wide:
            return None
    else:
        frames = naive_frames(scene.chain, [float(v) for v in scene.values(row)])
        rot0, t0 = frames[link]
        tp = t0 + rot0 @ np.array([float(x) for x in p.xyz])
        # the primitive's own rpy, naively as well
        from tests.support.exact_oracle import rpy_matrix
        pr = rpy_matrix(*(dec(a) for a in p.rpy), 200)
        rp = rot0 @ np.array([[float(x.mid()) for x in line] for line in pr])
        if not (_fits(tp) and np.isfinite(rp).all()):
            return None
        centre = [Fraction(float(x)) for x in tp]
        r = [[Fraction(float(x)) for x in line] for line in rp]
    if not _fits([float(x) for x in centre]):
        return None
    return centre, r, p


def _width(x: Iv) -> float:
    a, b = x.v
    from tests.support.exact_oracle import _frac
    return float(_frac(b) - _frac(a))


def _f(x: Fraction) -> float:
    return float(x)


def _obstacle_near(draw: Any, scene: Scene3, keys: list[str], row: tuple[int, ...],
                   boxes_ok: bool, cylinder: bool = False) -> dict[str, Any] | None:
    key = draw(st.sampled_from(keys))
    got = _prim_position(draw, scene, key, row)
    if got is None:
        return None
    c, rot, p = got
    gap = Fraction(draw(st.sampled_from(GAPS)))
    ro = dec(draw(st.sampled_from(OBSTACLE_RADII)))
    if p.shape == "sphere":
        rp = dec(p.size[0])
        if boxes_ok and (cylinder or draw(st.integers(0, 3)) == 0):  # a cylinder's side, a cap
            return _cylinder_near(draw, c, rp, gap, ro)
        if boxes_ok and draw(st.booleans()):
            a, s = draw(st.integers(0, 2)), draw(st.sampled_from((-1, 1)))
            face = c[a] + s * rp * (1 + gap)
            w = max(rp, Fraction(1, 10)) * 3
            lo = [x - w for x in c]
            hi = [x + w for x in c]
            if s > 0:
                lo[a], hi[a] = face, face + w
            else:
                lo[a], hi[a] = face - w, face
            lo_f, hi_f = [_f(x) for x in lo], [_f(x) for x in hi]
            if not (_fits(lo_f) and _fits(hi_f)) or any(x > y for x, y in zip(lo_f, hi_f,
                                                                               strict=True)):
                return None
            return {"box": (tuple(lo_f), tuple(hi_f))}
        d = draw(st.sampled_from(DIRECTIONS))
        centre = [x + Fraction(di) * (rp + ro) * (1 + gap) for x, di in zip(c, d, strict=True)]
    else:
        h = [dec(s) / 2 for s in p.size]
        if draw(st.booleans()):  # off a face
            a, s = draw(st.integers(0, 2)), draw(st.sampled_from((-1, 1)))
            local = [Fraction(0)] * 3
            local[a] = s * (h[a] + ro * (1 + gap))
        else:  # off a corner, along a direction of the corner's signs
            sg = [draw(st.sampled_from((-1, 1))) for _ in range(3)]
            n = (Fraction(2, 3), Fraction(2, 3), Fraction(1, 3))
            local = [si * (hi + ni * ro * (1 + gap)) for si, hi, ni in zip(sg, h, n, strict=True)]
        centre = [c[i] + sum(rot[i][k] * local[k] for k in range(3)) for i in range(3)]
    cf = tuple(_f(x) for x in centre)
    if not _fits(cf) or not float(ro) <= HEADER_LIMIT:
        return None
    return {"sphere": (cf, float(ro))}


CYLINDER_TURNS = (("1", "0", "0", "0"), ("2", "0", "0", "1"), ("1", "1", "0", "0"),
                  ("3", "1", "-1", "2"), ("0.5", "-0.3", "0.7", "1"))


def _cylinder_near(draw: Any, c: list[Fraction], rp: Fraction, gap: Fraction,
                   rc: Fraction) -> dict[str, Any] | None:
    """A solid cylinder of radius rc, turned by a rational quaternion, placed so that the
    sphere's centre c lies (1 + gap)·rp from its side (along (3/5, 4/5, 0) of its frame)
    or from a cap (along its axis, over the disc)."""
    from tests.support.exact_oracle import dec as decimal

    quat = draw(st.sampled_from(CYLINDER_TURNS))
    w, x, y, z = (decimal(v) for v in quat)
    n = w * w + x * x + y * y + z * z
    rot = [[(w * w + x * x - y * y - z * z) / n, 2 * (x * y - w * z) / n, 2 * (x * z + w * y) / n],
           [2 * (x * y + w * z) / n, (w * w - x * x + y * y - z * z) / n, 2 * (y * z - w * x) / n],
           [2 * (x * z - w * y) / n, 2 * (y * z + w * x) / n, (w * w - x * x - y * y + z * z) / n]]
    rc = dec(repr(float(rc)))
    length = dec(repr(float(rc * draw(st.sampled_from((0, 1, 3))))))
    half = length / 2
    reach = rp * (1 + gap)
    local = ([Fraction(3, 5) * (rc + reach), Fraction(4, 5) * (rc + reach), Fraction(0)]
             if draw(st.booleans()) else [Fraction(0), Fraction(0), half + reach])
    centre = [c[i] - sum(rot[i][k] * local[k] for k in range(3)) for i in range(3)]
    cf = tuple(_f(v) for v in centre)
    if not _fits(cf) or not float(rc) <= HEADER_LIMIT or not float(length) <= HEADER_LIMIT:
        return None
    return {"cylinder": (repr(float(rc)), repr(float(length)), tuple(repr(v) for v in cf),
                         quat)}


@st.composite
def extreme_chains(draw: Any, cylinders_only: bool = False) -> Scene3:
    """A 2-joint chain base → l1 → l2 (tip), maybe with mimic links off l1, among
    obstacles placed near it, with a grasp object near its tool point; with
    ``cylinders_only``, an arm of spheres among solid cylinders."""
    x = Extremes(draw)
    boxes_ok = not cylinders_only and draw(st.booleans())  # arm boxes (no obstacle boxes)
    kinds = [draw(st.sampled_from(("revolute", "revolute", "continuous", "prismatic")))
             for _ in range(2)]
    ranges = [x.pick(NORMAL_PRISMATIC, PRISMATIC) if k == "prismatic"
              else x.pick(NORMAL_REVOLUTE, REVOLUTE) for k in kinds]
    joints = []
    for i, (k, rng) in enumerate(zip(kinds, ranges, strict=True)):
        xyz = draw(st.sampled_from((("0", "0", "0.3"), ("0.5", "0", "0"), ("0", "0", "0"))))
        if draw(st.booleans()):
            xyz = _triple(x)
        joints.append(Joint(f"j{i + 1}", k, "base" if i == 0 else "l1", f"l{i + 1}", xyz,
                            _rpy(x), _axis(x), None if k == "continuous" else rng))
    links: dict[str, tuple[Prim, ...]] = {"base": (), "l1": (_prim(x, boxes_ok),),
                                          "l2": (_prim(x, boxes_ok),)}
    if draw(st.integers(0, 2)) == 0:  # mimic links off l1 (and off the first of them)
        depth = draw(st.integers(1, 2))
        master = "j1"
        parent = "l1"
        for d in range(depth):
            name = f"m{d + 1}"
            kind = draw(st.sampled_from(("continuous", "prismatic")))
            rule = (master, x.pick(("1", "-1", "2.5", "0.5"), MULTIPLIERS),
                    x.pick(("0", "0.3"), OFFSETS))
            joints.append(Joint(f"j{name}", kind, parent, name, _triple(x), _rpy(x), _axis(x),
                                None if kind == "continuous" else WIDEST, rule))
            links[name] = (Prim("sphere", (x.pick(NORMAL_RADII, RADII),), _triple(x)),)
            master, parent = f"j{name}", name
    if draw(st.integers(0, 2)) == 0:  # a link fixed to l1 or l2 (a fixed joint's rpy)
        joints.append(Joint("jf", "fixed", draw(st.sampled_from(("l1", "l2"))), "f",
                            _triple(x), _rpy(x)))
        links["f"] = (_prim(x, boxes_ok),)
    if draw(st.booleans()):
        links["base"] = (Prim("sphere", ("0.05",), ("0", "0", "0")),)  # moved below
    lower = tuple(float(lo) for lo, _ in ranges)
    upper = tuple(float(hi) for _, hi in ranges)
    points = (3, 3)
    chain = Chain(links, tuple(joints))
    self_collision = draw(st.booleans())
    allowed: frozenset[frozenset[str]] = frozenset()
    if self_collision:  # box–box self pairs are left out of the oracle: allow them
        adj = chain.adjacent()
        names = [n for n, ps in links.items() if any(p.shape == "box" for p in ps)]
        allowed = frozenset(frozenset((a, b)) for i, a in enumerate(names)
                            for b in names[i + 1:] if frozenset((a, b)) not in adj)
    scene = Scene3(chain, lower, upper, points, self_collision=self_collision, allowed=allowed)
    if chain.beyond_mimic_range():
        return scene  # refused by both: nothing to place
    rows = scene.rows()
    # the base sphere next to l2's sphere at a pivot (self-collision)
    if links["base"] and links["l2"][0].shape == "sphere":
        got = _prim_position(draw, scene, "l2/0", draw(st.sampled_from(rows)))
        if got is not None:
            c, _, p = got
            gap = Fraction(draw(st.sampled_from(GAPS)))
            rb = dec(x.pick(NORMAL_RADII, RADII))
            d = draw(st.sampled_from(DIRECTIONS))
            xyz = [x + Fraction(di) * (dec(p.size[0]) + rb) * (1 + gap)
                   for x, di in zip(c, d, strict=True)]
            links = {**links, "base": (Prim("sphere", (repr(float(rb)),),
                                            tuple(repr(float(x)) for x in xyz)),)}  # type: ignore[arg-type]
            chain = Chain(links, tuple(joints))
            scene = Scene3(chain, lower, upper, points, self_collision=self_collision,
                           allowed=allowed)
    arm_boxes = any(p.shape == "box" for ps in links.values() for p in ps)
    keys = [f"{n}/{i}" for n, ps in links.items() for i in range(len(ps))]
    boxes: list[Any] = []
    spheres: list[Any] = []
    cylinders: list[Any] = []
    for _ in range(draw(st.integers(1, 3))):
        ob = _obstacle_near(draw, scene, keys, draw(st.sampled_from(rows)), not arm_boxes,
                            cylinders_only)
        if ob is None:
            continue
        ((kind, body),) = ob.items()
        {"box": boxes, "sphere": spheres, "cylinder": cylinders}[kind].append(body)
    tool = x.pick(((0.0, 0.0, 0.0), (0.1, 0.0, 0.0)),
                  ((1e-300, 0.0, 0.0), (0.1, 0.30000000000000004, 0.0), (5e-324, 0.0, 3e-162)))
    scene = Scene3(chain, lower, upper, points, tuple(boxes), tuple(spheres), self_collision,
                   allowed, tool, cylinders=tuple(cylinders))
    # the object near the tool point at a pivot, at a gap of the tolerance
    tol = dec(x.pick(("0.01", "0.5"), TOLERANCES))
    pivot = draw(st.sampled_from(rows))
    obj: tuple[float, float, float] = (0.0, 0.0, 0.0)
    if draw(st.booleans()):
        from tests.support.exact_oracle import tool_point
        t = _sharp(lambda prec: tool_point(scene, scene.values(pivot), prec))
        centre = [x.mid() for x in t]
    else:
        frames = naive_frames(chain, [float(v) for v in scene.values(pivot)])
        rot, tt = frames["l2"]
        with np.errstate(all="ignore"):
            p = tt + rot @ np.array(tool)
        centre = [Fraction(float(x)) if math.isfinite(float(x)) else Fraction(0) for x in p]
    gap = Fraction(draw(st.sampled_from(GAPS)))
    d = draw(st.sampled_from(DIRECTIONS))
    cx, cy, cz = (_f(x + Fraction(di) * tol * (1 + gap)) for x, di in zip(centre, d, strict=True))
    if _fits((cx, cy, cz)):
        obj = (cx, cy, cz)
    else:
        tol = Fraction(1)
    return Scene3(chain, lower, upper, points, tuple(boxes), tuple(spheres), self_collision,
                  allowed, tool, obj, float(tol), cylinders=tuple(cylinders))


# ------------------------------------------------------------------------- both sides' worlds


def producer_world(scene: Scene3, broad_phase: bool = True) -> Any:
    """The producer's world for a scene (raises what the producer raises)."""
    from graspcert.reference.lattice import Lattice
    from graspcert.reference.meshes import read_mesh
    from graspcert.reference.spatial import (
        ObstacleBox,
        ObstacleCylinder,
        ObstacleMesh,
        ObstaclePosedBox,
        ObstacleSphere,
        SpatialArmWorld,
    )
    from graspcert.reference.urdf import loads_urdf

    arm = loads_urdf(scene.chain.urdf(), scene.chain.base, scene.chain.tip)
    meshes = tuple(ObstacleMesh(f"mesh{i}.obj", read_mesh(obj_text(m), f"mesh{i}.obj"),
                                _f3(m[2]), _f4(m[3])) for i, m in enumerate(scene.meshes))
    return SpatialArmWorld(Lattice(scene.lower, scene.upper, scene.points), arm,
                           tool=scene.tool,
                           boxes=(*(ObstacleBox(lo, hi) for lo, hi in scene.boxes),
                                  *(ObstaclePosedBox(_f3(s), _f3(a), _f4(q))
                                    for s, a, q in scene.posed)),
                           spheres=tuple(ObstacleSphere(c, r) for c, r in scene.spheres),
                           meshes=meshes, self_collision=scene.self_collision,
                           cylinders=tuple(ObstacleCylinder(float(r), float(length), _f3(a),
                                                            _f4(q))
                                           for r, length, a, q in scene.cylinders),
                           allowed_pairs=scene.allowed,
                           broad_phase=broad_phase)


def obj_text(m: Any) -> bytes:
    """A Scene3 mesh obstacle's OBJ file: its vertices' decimals as written, its faces."""
    lines = [f"v {x} {y} {z}" for x, y, z in m[0]]
    lines += [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in m[1]]
    return ("\n".join(lines) + "\n").encode()


def _f3(v: Any) -> tuple[float, float, float]:
    return (float(v[0]), float(v[1]), float(v[2]))


def _f4(v: Any) -> tuple[float, float, float, float]:
    return (float(v[0]), float(v[1]), float(v[2]), float(v[3]))


def verifier_world(scene: Scene3, broad_phase: bool = True) -> Any:
    """The verifier's world for a scene (raises what the verifier raises)."""
    from graspcert.verifier.lattice import Lattice
    from graspcert.verifier.world.urdf import SpatialWorld
    from graspcert.verifier.world.urdf_mesh_read import read_mesh
    from graspcert.verifier.world.urdf_reader import parse_urdf

    arm = parse_urdf(scene.chain.urdf(), scene.chain.base, scene.chain.tip)
    one = (Fraction(1), Fraction(1), Fraction(1))
    meshes = [(read_mesh(obj_text(m), f"mesh{i}.obj", one), _f3(m[2]), _f4(m[3]))
              for i, m in enumerate(scene.meshes)]
    return SpatialWorld(arm, Lattice(scene.lower, scene.upper, scene.points, "axis"),
                        tool=scene.tool, boxes=list(scene.boxes), spheres=list(scene.spheres),
                        posed=[(_f3(s), _f3(a), _f4(q)) for s, a, q in scene.posed],
                        meshes=meshes, cylinders=[((float(r), float(n)), _f3(a), _f4(q))
                                                  for r, n, a, q in scene.cylinders],
                        self_collision=scene.self_collision, allowed_pairs=scene.allowed,
                        broad_phase=broad_phase)


# ------------------------------------------------------------------------- planar arms

LINKS = ("1", "0.5", "1e-100", "1e100", "0.1000000000000000055511151231257827", "3e-50", "1e50",
         "1.0000000000000002", "2.2250738585072014e-100")
PLANAR_RANGES = (("0", "3"), ("-3.141592653589793", "3.141592653589793"),
                 ("10000000000.3", "10000000001.3"), ("-1e100", "1e100"), ("0", "1e-300"),
                 ("1e15", "1.000000000000002e15"), ("1e22", "1.0000000000000002e22"),
                 ("5e-324", "1e-323"), ("0.1000000000000000055511151231257827", "0.5"))
BASES = (("0", "0"), ("1e15", "1e15"), ("1e-100", "0"), ("1e100", "-1e100"), ("0.3", "-7e-310"))
CIRCLE_RADII = ("0.25", "1e-300", "5e-324", "1e-100", "0.1000000000000000055511151231257827",
                "1e99", "3e-162")


def _planar_joints(arm: Any, row: tuple[int, ...]) -> list[tuple[Fraction, Fraction]]:
    from tests.support.exact_oracle import planar_joints
    pts = _sharp(lambda prec: planar_joints(arm, arm.values(row), prec))
    return [(x.mid(), y.mid()) for x, y in pts]


def _planar_naive(arm: Any, row: tuple[int, ...]) -> list[tuple[Fraction, Fraction]]:
    theta = 0.0
    x, y = float(arm.base[0]), float(arm.base[1])
    out = [(Fraction(x), Fraction(y))]
    for ln, v in zip(arm.links, arm.values(row), strict=True):
        theta += float(v)
        x, y = x + float(ln) * math.cos(theta), y + float(ln) * math.sin(theta)
        out.append((Fraction(x), Fraction(y)))
    return out


@st.composite
def extreme_planar(draw: Any) -> Any:
    """A planar arm of 2 or 3 links with extreme (legal: within 1e-100 … 1e100) numbers,
    circles and triangles placed near its joints at a pivot, an object near its tip."""
    from tests.support.exact_oracle import Planar

    n = draw(st.integers(2, 3))
    links = tuple(float(draw(st.sampled_from(LINKS))) for _ in range(n))
    base_t = draw(st.sampled_from(BASES))
    base = (float(base_t[0]), float(base_t[1]))
    ranges = [draw(st.sampled_from(PLANAR_RANGES)) for _ in range(n)]
    lower = tuple(float(a) for a, _ in ranges)
    upper = tuple(float(b) for _, b in ranges)
    points = (3,) * n
    arm = Planar(links, base, lower, upper, points, self_collision=draw(st.booleans()))
    rows = arm.rows()
    circles: list[Any] = []
    polygons: list[Any] = []

    def near(row: tuple[int, ...]) -> list[tuple[Fraction, Fraction]]:
        return _planar_joints(arm, row) if draw(st.booleans()) else _planar_naive(arm, row)

    for _ in range(draw(st.integers(1, 3))):
        pts = near(draw(st.sampled_from(rows)))
        i = draw(st.integers(1, n))
        px, py = pts[i]
        gap = Fraction(draw(st.sampled_from(GAPS)))
        scale = max(dec(links[i - 1]), Fraction(1, 10**90))
        if draw(st.booleans()):
            r = dec(draw(st.sampled_from(CIRCLE_RADII)))
            d = draw(st.sampled_from(((1, 0), (0, -1), (Fraction(3, 5), Fraction(4, 5)))))
            c = (float(px + d[0] * r * (1 + gap)), float(py + d[1] * r * (1 + gap)))
            if _fits(c) and float(r) > 0:
                circles.append((c, float(r)))
        else:  # a triangle with a vertical edge at x = P_i.x + gap·link, beside joint i
            w = scale
            g = gap * scale
            tri = ((px + g, py - w), (px + g + w, py), (px + g, py + w))
            tf = tuple((float(x), float(y)) for x, y in tri)
            area2 = ((dec(tf[1][0]) - dec(tf[0][0])) * (dec(tf[2][1]) - dec(tf[0][1]))
                     - (dec(tf[1][1]) - dec(tf[0][1])) * (dec(tf[2][0]) - dec(tf[0][0])))
            if all(_fits(v) for v in tf) and area2 != 0 and len(set(tf)) == 3:
                polygons.append(tf)
    tip = near(draw(st.sampled_from(rows)))[-1]
    tol = dec(draw(st.sampled_from(TOLERANCES)))
    gap = Fraction(draw(st.sampled_from(GAPS)))
    obj = (float(tip[0] + tol * (1 + gap)), float(tip[1]))
    if not _fits(obj):
        obj, tol = (0.0, 0.0), Fraction(1)
    return Planar(links, base, lower, upper, points, tuple(circles), tuple(polygons),
                  arm.self_collision, obj, float(tol))


def planar_worlds(arm: Any) -> tuple[Any, Any]:
    """(producer world, verifier world) of a planar arm."""
    from graspcert.reference.lattice import Lattice as RefLattice
    from graspcert.reference.world import Circle, PlanarArmWorld, Polygon
    from graspcert.verifier.lattice import Lattice as VerLattice
    from graspcert.verifier.world import PlanarArmWorld as VerPlanar
    from graspcert.verifier.world.spec import WorldSpec

    prod = PlanarArmWorld(RefLattice(arm.lower, arm.upper, arm.points), arm.links, arm.base,
                          tuple(Circle(c, r) for c, r in arm.circles),
                          tuple(Polygon(p) for p in arm.polygons), arm.self_collision)
    spec = WorldSpec("planar-arm", circles=arm.circles, polygons=arm.polygons, links=arm.links,
                     base=arm.base, self_collision=arm.self_collision, grasp_object=arm.obj,
                     grasp_tolerance=arm.tol)
    ver = VerPlanar(spec, VerLattice(arm.lower, arm.upper, arm.points, "axis"))
    return prod, ver


# ------------------------------------------------------------------------- cspace

CSPACE_RANGES = (("0", "1"), ("1e15", "1.0000000000000004e15"), ("-1e100", "1e100"),
                 ("0", "1e-300"), ("1e-300", "3e-300"), ("5e-324", "2e-323"),
                 ("0.1", "0.30000000000000004"), ("10000000000.3", "10000000001.3"),
                 ("-1e-100", "1e100"))


@st.composite
def extreme_cspace(draw: Any) -> dict[str, Any]:
    """A 2-D configuration space with extreme limits, balls whose surfaces pass near
    lattice points (at relative gaps down to 1e-14) and boxes whose faces lie at a
    lattice value or one float step off it."""
    ranges = [draw(st.sampled_from(CSPACE_RANGES)) for _ in range(2)]
    lower = tuple(float(a) for a, _ in ranges)
    upper = tuple(float(b) for _, b in ranges)
    points: tuple[int, int] = (draw(st.integers(3, 5)), draw(st.integers(3, 5)))

    def value(i: int, k: int) -> Fraction:
        a = dec(lower[i])
        return a + Fraction(k) * (dec(upper[i]) - a) / (points[i] - 1)

    balls: list[Any] = []
    boxes: list[Any] = []
    for _ in range(draw(st.integers(1, 4))):
        k = [draw(st.integers(0, p - 1)) for p in points]
        v = [value(i, k[i]) for i in range(2)]
        if draw(st.booleans()):
            r = dec(draw(st.sampled_from(("1e-300", "5e-324", "0.25", "1e99", "1e-15",
                                          "3e-162", "1e15"))))
            gap = Fraction(draw(st.sampled_from(GAPS)))
            d = draw(st.sampled_from(((1, 0), (0, -1), (Fraction(3, 5), Fraction(4, 5)))))
            c = (float(v[0] + d[0] * r * (1 + gap)), float(v[1] + d[1] * r * (1 + gap)))
            if _fits(c):
                balls.append((c, float(r)))
        else:
            lo, hi = [], []
            for i in range(2):
                f = float(v[i])
                shift = draw(st.sampled_from((0, 1, -1)))
                face = float(np.nextafter(f, math.inf if shift > 0 else -math.inf)) \
                    if shift else f
                if draw(st.booleans()):
                    lo.append(face)
                    hi.append(float(upper[i]) + 1.0 if upper[i] < 1e99 else upper[i])
                else:
                    lo.append(float(lower[i]) - 1.0 if lower[i] > -1e99 else lower[i])
                    hi.append(face)
            if all(a <= b for a, b in zip(lo, hi, strict=True)):
                boxes.append((tuple(lo), tuple(hi)))
    return {"lower": lower, "upper": upper, "points": points, "boxes": boxes, "balls": balls}


def cspace_worlds(sc: dict[str, Any]) -> tuple[Any, Any]:
    from graspcert.reference.lattice import Lattice as RefLattice
    from graspcert.reference.world import Ball, Box, CSpaceWorld
    from graspcert.verifier.lattice import Lattice as VerLattice
    from graspcert.verifier.world import CSpaceWorld as VerCSpace
    from graspcert.verifier.world.spec import WorldSpec

    prod = CSpaceWorld(RefLattice(sc["lower"], sc["upper"], sc["points"]),
                       tuple(Box(lo, hi) for lo, hi in sc["boxes"]),
                       tuple(Ball(c, r) for c, r in sc["balls"]))
    spec = WorldSpec("cspace", boxes=tuple(sc["boxes"]), balls=tuple(sc["balls"]))
    ver = VerCSpace(spec, VerLattice(sc["lower"], sc["upper"], sc["points"], "axis"))
    return prod, ver
