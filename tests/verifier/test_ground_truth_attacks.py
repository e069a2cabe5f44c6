"""Forged traces against ground truth now that "cannot be grasped" rests on the local proof.

The verifier no longer searches the world for a reachable target: a "cannot grasp" is
proved by Procedure1 removals (targets a true reading reported forbidden), Procedure2
removals (closed certificates over known points, each truly forbidden) and, for an
object, B_T holding every grasp (docs/accepted.md, C5).  Each test here forges a
trace whose claim is false in the world (or whose run is not the Algorithm's) and
checks that the verifier names the rule it breaks; the honest counterparts are
accepted.  The last tests compare the producer's and the verifier's exact geometry,
and both with a brute 300-digit evaluation of docs/model.md, on configurations built
to touch exactly.
"""

from __future__ import annotations

import itertools
import json
import math
import tempfile
from fractions import Fraction
from pathlib import Path
from typing import Any

import mpmath
import numpy as np
import pytest

from graspcert import verifier
from graspcert.reference.algorithm import header_fields
from graspcert.reference.scenario import parse
from graspcert.reference.world import Circle, PlanarArmWorld, Polygon
from graspcert.traces.io import header_record
from graspcert.verifier import world as vw
from graspcert.verifier.records import type_header
from graspcert.verifier.world.spec import type_world
from tests.support.traces import produce, verify

Record = dict[str, Any]
PI = math.pi


def _spec(space: dict[str, Any], robot: dict[str, Any], obstacles: list[Any], start: list[float],
          targets: dict[str, Any], radius: float = 1.0, memory: str = "persistent") -> Record:
    return {"name": "attack", "space": space, "robot": robot, "obstacles": obstacles,
            "sensor": {"radius": radius}, "start": {"q": start}, "targets": targets,
            "options": {"memory": memory, "target_order": "first"}}


def _header(spec: Record) -> Record:
    return header_record(header_fields(parse(spec)))


def _trace(header: Record, events: list[Record]) -> list[Record]:
    return [header] + [{"seq": i, **e} for i, e in enumerate(events, start=1)]


def _end(claim: str, grasp: list[int] | None, **totals: int) -> Record:
    keys = ("moves", "path_changes", "sensor_calls", "plans", "algorithm1_calls",
            "known_forbidden", "targets_left")
    return {"type": "end", "claim": claim, "grasp": grasp,
            "totals": {k: totals.get(k, 0) for k in keys}}


def _checks(report: verifier.Report) -> set[tuple[str, str | None]]:
    return {(v.invariant, v.check) for v in report.violations}


# a 1-joint configuration space of 9 points: joint value k / 8 * 8 = k
LINE = {"lower": [0.0], "upper": [8.0], "points": [9], "adjacency": "axis"}
CSPACE = {"kind": "cspace"}


def _box(lo: float, hi: float) -> Record:
    return {"box": {"lower": [lo], "upper": [hi]}}


# ------------------------------------------------------------ a false "cannot grasp"


def test_certificate_closed_by_a_free_point_reported_forbidden_is_sensor_false() -> None:
    """The certificate {q0} is closed only because the free neighbour [1] is reported
    forbidden: the local proof is valid relative to the readings (accepted without a
    world), but the reading is false in the world."""
    hdr = _header(_spec(LINE, CSPACE, [], [0.0], {"configurations": [[8.0]]}))
    events = [
        {"type": "select", "target": [8], "index": 0, "n_bt": 1},
        {"type": "algorithm1", "call": 1, "from": [0], "target": [8]},
        {"type": "sense", "at": [0], "forbidden": [[1]]},
        {"type": "procedure1", "removed": [], "n_bt": 1},
        {"type": "plan", "from": [0], "to": [8], "result": "unreachable",
         "certificate": {"contains": "start", "points": [[0]]}, "expanded": 1},
        {"type": "procedure2", "removed": [8], "n_bt": 0},
        _end("cannot-grasp", None, sensor_calls=1, plans=1, algorithm1_calls=1,
             known_forbidden=1),
    ]
    forged = _trace(hdr, events)
    assert verify(forged, world=False).accepted
    report = verify(forged)
    assert not report.accepted
    assert ("ground-truth", "sensor-false") in _checks(report)


def _per_call_run(memory: str, stale_certificate: bool, plan_from: list[int] | None = None
                  ) -> list[Record]:
    """Boxes at 1 and 6; q0 = 2; B_T = [6, 0].  Call 1 walks to 5, senses 6 (a target)
    and drops it; call 2 (from 5) is for 0, which the box at 1 really cuts off.  The
    honest run walks to 2, is blocked by 1, senses it and proves 0 unreachable; the
    forged one proves it at once from 5, with a certificate closed against [1], a point
    known only from call 1."""
    hdr = _header(_spec(LINE, CSPACE, [_box(1.0, 1.0), _box(6.0, 6.0)], [2.0],
                        {"configurations": [[6.0], [0.0]]}, memory=memory))
    ev: list[Record] = [
        {"type": "select", "target": [6], "index": 0, "n_bt": 2},
        {"type": "algorithm1", "call": 1, "from": [2], "target": [6]},
        {"type": "sense", "at": [2], "forbidden": [[1]]},
        {"type": "procedure1", "removed": [], "n_bt": 2},
        {"type": "plan", "from": [2], "to": [6], "result": "path",
         "path": [[2], [3], [4], [5], [6]], "expanded": 5},
        {"type": "moves", "points": [[3], [4], [5]]},
        {"type": "blocked", "at": [5], "next": [6]},
        {"type": "sense", "at": [5], "forbidden": [[6]]},
        {"type": "procedure1", "removed": [[6]], "n_bt": 1},
        {"type": "select", "target": [0], "index": 0, "n_bt": 1},
        {"type": "algorithm1", "call": 2, "from": [5], "target": [0]},
        {"type": "sense", "at": [5], "forbidden": [[6]]},
        {"type": "procedure1", "removed": [], "n_bt": 1},
    ]
    cert = {"contains": "start", "points": [[2], [3], [4], [5]]}
    if stale_certificate:
        ev += [{"type": "plan", "from": plan_from or [5], "to": [0], "result": "unreachable",
                "certificate": cert, "expanded": 4},
               {"type": "procedure2", "removed": [0], "n_bt": 0},
               _end("cannot-grasp", None, moves=3, path_changes=1, sensor_calls=3, plans=2,
                    algorithm1_calls=2, known_forbidden=2)]
    else:
        ev += [{"type": "plan", "from": [5], "to": [0], "result": "path",
                "path": [[5], [4], [3], [2], [1], [0]], "expanded": 6},
               {"type": "moves", "points": [[4], [3], [2]]},
               {"type": "blocked", "at": [2], "next": [1]},
               {"type": "sense", "at": [2], "forbidden": [[1]]},
               {"type": "procedure1", "removed": [], "n_bt": 1},
               {"type": "plan", "from": [2], "to": [0], "result": "unreachable",
                "certificate": cert, "expanded": 4},
               {"type": "procedure2", "removed": [0], "n_bt": 0},
               _end("cannot-grasp", None, moves=6, path_changes=2, sensor_calls=4, plans=3,
                    algorithm1_calls=2, known_forbidden=2)]
    return _trace(hdr, ev)


def test_per_call_certificate_closed_against_an_earlier_call_is_refused() -> None:
    """With per-call memory the known set restarts at each Algorithm 1 call: a
    certificate closed only against a point sensed in an earlier call leaks (even
    though the point is truly forbidden and the claim happens to be true)."""
    assert verify(_per_call_run("per-call", stale_certificate=False)).accepted
    report = verify(_per_call_run("per-call", stale_certificate=True))
    assert ("certificate", "closed") in _checks(report)
    # with persistent memory the same certificate is a valid proof
    assert verify(_per_call_run("persistent", stale_certificate=True)).accepted


def test_procedure2_after_a_plan_from_elsewhere_is_refused() -> None:
    """The failed plan is from [2] (where the certificate's start is) but the robot
    stands at [5]."""
    report = verify(_per_call_run("persistent", stale_certificate=True, plan_from=[2]))
    assert ("plan", "from-robot") in _checks(report)


def test_certificate_leaning_on_a_point_never_sensed_is_refused() -> None:
    """A truly forbidden point ([1], a box) that no reading reported cannot close a
    certificate."""
    hdr = _header(_spec(LINE, CSPACE, [_box(1.0, 1.0)], [0.0], {"configurations": [[8.0]]},
                        radius=1.0))
    # the sensor at 0 sees {0, 1}; a forger that leaves out [1] is sensor-misses, so the
    # certificate is checked against a reading without it
    events = [
        {"type": "select", "target": [8], "index": 0, "n_bt": 1},
        {"type": "algorithm1", "call": 1, "from": [0], "target": [8]},
        {"type": "sense", "at": [0], "forbidden": []},
        {"type": "procedure1", "removed": [], "n_bt": 1},
        {"type": "plan", "from": [0], "to": [8], "result": "unreachable",
         "certificate": {"contains": "start", "points": [[0]]}, "expanded": 1},
        {"type": "procedure2", "removed": [8], "n_bt": 0},
        _end("cannot-grasp", None, sensor_calls=1, plans=1, algorithm1_calls=1),
    ]
    report = verify(_trace(hdr, events))
    assert ("certificate", "closed") in _checks(report)
    assert ("ground-truth", "sensor-misses") in _checks(report)


def test_forbidden_q0_is_refused() -> None:
    """q0 inside a box: the header's start is checked against the world."""
    hdr = _header(_spec(LINE, CSPACE, [], [0.0], {"configurations": [[1.0]]}))
    hdr["scenario"]["obstacles"] = [_box(0.0, 1.0)]
    events = [
        {"type": "select", "target": [1], "index": 0, "n_bt": 1},
        {"type": "algorithm1", "call": 1, "from": [0], "target": [1]},
        {"type": "sense", "at": [0], "forbidden": [[1]]},
        {"type": "procedure1", "removed": [[1]], "n_bt": 0},
        _end("cannot-grasp", None, sensor_calls=1, algorithm1_calls=1, known_forbidden=1),
    ]
    report = verify(_trace(hdr, events))
    assert ("ground-truth", "start") in _checks(report)
    # q0 is judged with its ball Y(q0); a stencil without the offset 0 changes nothing
    for stencil in ([[-1], [1]], [[1]]):
        hdr["stencil"] = stencil
        report = verify(_trace(hdr, events))
        assert ("ground-truth", "start") in _checks(report), stencil
        assert ("sensor", "stencil") in _checks(report), stencil


def test_full_adjacency_certificate_leaking_through_a_diagonal_is_refused() -> None:
    """A 5-joint space with full adjacency: every axis neighbour of q0 is a box, the
    diagonals are free.  A certificate {q0} is closed under axis moves only."""
    n = 5
    space = {"lower": [0.0] * n, "upper": [2.0] * n, "points": [3] * n, "adjacency": "full"}
    centre = [1] * n
    boxes = []
    walls = []
    for i, d in itertools.product(range(n), (-1, 1)):
        p = list(centre)
        p[i] += d
        walls.append(p)
        boxes.append({"box": {"lower": [float(x) for x in p], "upper": [float(x) for x in p]}})
    spec = _spec(space, CSPACE, boxes, [1.0] * n, {"configurations": [[0.0] * n]},
                 radius=2.25)  # sqrt(5) = 2.236...: the ball covers all 3^5 points
    hdr = _header(spec)
    assert verify(produce_honest(spec)).accepted
    events = [
        {"type": "select", "target": [0] * n, "index": 0, "n_bt": 1},
        {"type": "algorithm1", "call": 1, "from": centre, "target": [0] * n},
        {"type": "sense", "at": centre, "forbidden": sorted(walls)},
        {"type": "procedure1", "removed": [], "n_bt": 1},
        {"type": "plan", "from": centre, "to": [0] * n, "result": "unreachable",
         "certificate": {"contains": "start", "points": [centre]}, "expanded": 1},
        {"type": "procedure2", "removed": [0] * n, "n_bt": 0},
        _end("cannot-grasp", None, sensor_calls=1, plans=1, algorithm1_calls=1,
             known_forbidden=len(walls)),
    ]
    report = verify(_trace(hdr, events))
    assert not report.accepted
    assert ("certificate", "closed") in _checks(report)
    assert not any(v.invariant == "ground-truth" for v in report.violations)


def produce_honest(spec: Record) -> list[Record]:
    with tempfile.TemporaryDirectory() as d:
        return produce(parse(spec), Path(d) / "t.jsonl")


@pytest.mark.parametrize("obstacle, start, point", [
    # a box face exactly at the lattice value 0.4 (decimal: step 0.2)
    ({"box": {"lower": [0.4, 0.4], "upper": [1.0, 1.0]}}, [0.2, 0.4], [2, 2]),
    # a ball whose surface passes through (0.6, 0.8): 0.36 + 0.64 = 1 exactly
    ({"ball": {"center": [0.0, 0.0], "radius": 1.0}}, [0.8, 0.8], [3, 4]),
])
def test_reading_that_omits_a_point_on_an_obstacle_boundary_is_sensor_misses(
        obstacle: Record, start: list[float], point: list[int]) -> None:
    """Closed obstacles: a lattice point exactly on a box face or a ball's surface is
    forbidden (the first reading, at q0 beside it, reports it), and a reading that
    leaves it out is false."""
    space = {"lower": [0.0, 0.0], "upper": [2.0, 2.0], "points": [11, 11], "adjacency": "axis"}
    spec = _spec(space, CSPACE, [obstacle], start, {"configurations": [[0.0, 2.0]]},
                 radius=0.45)
    honest = produce_honest(spec)
    assert verify(honest).accepted
    forged = json.loads(json.dumps(honest))
    hits = [r for r in forged if r.get("type") == "sense" and point in r["forbidden"]]
    assert hits, "the honest run senses the boundary point"
    hits[0]["forbidden"].remove(point)
    report = verify(forged)
    assert ("ground-truth", "sensor-misses") in _checks(report)


# ------------------------------------------------------------ an object's grasps


ARM2 = {"kind": "planar-arm", "links": [1.0, 1.0], "base": [0.0, 0.0], "self_collision": True}
ARM_SPACE = {"lower": [-PI, -PI], "upper": [PI, PI], "points": [9, 9], "adjacency": "axis"}


def _object_header(targets: list[list[int]], max_targets: int | None = None) -> Record:
    """Tip within 0.5 of (0, 1.5): the grasps are the lattice points whose tip is there."""
    tg: dict[str, Any] = {"object": [0.0, 1.5], "tolerance": 0.5}
    if max_targets is not None:
        tg["max_targets"] = max_targets
    hdr = _header(_spec(ARM_SPACE, ARM2, [], [0.0, 0.0], tg, radius=0.8))
    hdr["targets"] = targets
    return hdr


def _grasps() -> list[list[int]]:
    return _header(_spec(ARM_SPACE, ARM2, [], [0.0, 0.0],
                         {"object": [0.0, 1.5], "tolerance": 0.5}, radius=0.8))["targets"]


def test_grasp_set_with_a_grasp_left_out_is_grasp_missing() -> None:
    grasps = _grasps()
    assert len(grasps) >= 2
    report = verify(_trace(_object_header(grasps[1:]), []))
    assert ("ground-truth", "grasp-missing") in _checks(report)


def test_max_targets_subsample_other_than_the_ranks_is_refused() -> None:
    grasps = _grasps()
    report = verify(_trace(_object_header([grasps[-1]], max_targets=1), []))
    assert ("ground-truth", "grasp-subsample") in _checks(report)


# ------------------------------------------------------------ a false "grasped"


def _grasp_trace(hdr: Record, q0: list[int], path: list[list[int]]) -> list[Record]:
    g = path[-1]
    return _trace(hdr, [
        {"type": "select", "target": g, "index": 0, "n_bt": 1},
        {"type": "algorithm1", "call": 1, "from": q0, "target": g},
        {"type": "sense", "at": q0, "forbidden": []},
        {"type": "procedure1", "removed": [], "n_bt": 1},
        {"type": "plan", "from": q0, "to": g, "result": "path", "path": [q0, *path],
         "expanded": 2},
        {"type": "moves", "points": path},
        _end("grasped", g, moves=len(path), sensor_calls=1, plans=1, algorithm1_calls=1,
             targets_left=1),
    ])


@pytest.mark.parametrize("obstacle", [
    {"polygon": [[0.5, 0.0], [3.0, 0.0], [3.0, 1.0]]},  # link 1 along the edge y = 0
    {"circle": {"center": [1.5, 0.25], "radius": 0.25}},  # tangent to link 2 at (1.5, 0)
])
def test_grasp_on_an_exactly_touching_configuration_is_refused(obstacle: Record) -> None:
    """The straight arm at angle 0 touches the obstacle (closed): it is forbidden, so
    a trace that stands there is false, and its reading at q0 is too."""
    space = {"lower": [-2.0, -1.0], "upper": [2.0, 1.0], "points": [3, 3], "adjacency": "axis"}
    hdr = _header(_spec(space, ARM2, [], [2.0, 0.0], {"configurations": [[0.0, 0.0]]},
                        radius=2.0))
    hdr["scenario"]["obstacles"] = [obstacle]
    report = verify(_grasp_trace(hdr, [2, 1], [[1, 1]]))
    assert ("ground-truth", "trajectory") in _checks(report)
    assert ("ground-truth", "sensor-misses") in _checks(report)


def test_grasp_with_the_tip_exactly_at_the_tolerance_holds_and_just_beyond_does_not() -> None:
    """The straight arm's tip (2, 0) is exactly 0.5 from (2.5, 0): a grasp (closed); with
    the tolerance one ulp below 0.5 it is not."""
    space = {"lower": [-2.0, -1.0], "upper": [2.0, 1.0], "points": [3, 3], "adjacency": "axis"}
    spec = _spec(space, ARM2, [], [2.0, 0.0], {"object": [2.5, 0.0], "tolerance": 0.5},
                 radius=2.0)
    hdr = _header(spec)
    assert hdr["targets"] == [[1, 1]]
    assert verify(_grasp_trace(hdr, [2, 1], [[1, 1]])).accepted
    hdr["scenario"]["targets"]["tolerance"] = 0.49999999999999994
    report = verify(_grasp_trace(hdr, [2, 1], [[1, 1]]))
    assert ("ground-truth", "grasp-target") in _checks(report)


# ------------------------------------------------------------ the geometry itself


def test_a_link_shorter_than_1e_100_is_refused() -> None:
    """A hole found in review: on an arm of one link of 1e-161 the float64 pass squared
    a subnormal distance (2.002e-161 - 1e-161 = 1.002e-161 squared lost its precision)
    and judged the link to meet a disc of radius 1e-161 that it misses by 2e-164, with
    a margin of 1e-170 that assumed no underflow.  A forged "cannot grasp" that drops
    the free, adjacent target as sensed forbidden was ACCEPTED.  Such a header is now
    refused, as the producer's loader refuses it (links >= 1e-100)."""
    spec = _spec({"lower": [0.0], "upper": [3.0], "points": [2], "adjacency": "axis"},
                 {"kind": "planar-arm", "links": [1.0], "base": [0.0, 0.0],
                  "self_collision": True},
                 [{"circle": {"center": [5.0, 0.0], "radius": 1.0}}], [3.0],
                 {"configurations": [[0.0]]}, radius=3.0)
    hdr = _header(spec)
    hdr["scenario"]["robot"]["links"] = [1e-161]
    hdr["scenario"]["obstacles"] = [{"circle": {"center": [2.002e-161, 0.0], "radius": 1e-161}}]
    # exactly (the decimals): the disc is 2e-164 away from the link at angle 0
    gap = Fraction("2.002e-161") - Fraction("1e-161") - Fraction("1e-161")
    assert gap > 0
    events = [
        {"type": "select", "target": [0], "index": 0, "n_bt": 1},
        {"type": "algorithm1", "call": 1, "from": [1], "target": [0]},
        {"type": "sense", "at": [1], "forbidden": [[0]]},
        {"type": "procedure1", "removed": [[0]], "n_bt": 0},
        _end("cannot-grasp", None, sensor_calls=1, algorithm1_calls=1, known_forbidden=1),
    ]
    report = verify(_trace(hdr, events))
    assert not report.accepted
    assert ("ground-truth", "no-world") in _checks(report)
    assert any(v.invariant == "format" and "links[0]" in v.message for v in report.violations)
    # 1e-100, the loader's shortest link, is still a world the verifier judges
    hdr["scenario"]["robot"]["links"] = [1e-100]
    hdr["scenario"]["obstacles"] = [{"circle": {"center": [2.002e-100, 0.0], "radius": 1e-100}}]
    h, problems = type_header(hdr)
    assert h is not None and type_world(h) is not None, problems


mpmath.mp.dps = 320
ZERO = mpmath.mpf(10) ** -250


def _mp(x: float | Fraction) -> mpmath.mpf:
    f = x if isinstance(x, Fraction) else Fraction(repr(float(x)))
    return mpmath.mpf(f.numerator) / f.denominator


def _sign(v: mpmath.mpf, scale: mpmath.mpf) -> int:
    return 0 if abs(v) <= ZERO * scale else (1 if v > 0 else -1)


def _brute_forbidden(spec: Record, k: list[int]) -> bool:
    """docs/model.md "Worlds", evaluated with 320 digits (values below 1e-250 are 0:
    the scenes below touch exactly or miss by far more)."""
    sp, rb = spec["space"], spec["robot"]
    th = mpmath.mpf(0)
    pts = [(_mp(rb["base"][0]), _mp(rb["base"][1]))]
    for i, ki in enumerate(k):
        lo, hi = Fraction(repr(sp["lower"][i])), Fraction(repr(sp["upper"][i]))
        th += _mp(lo + ki * (hi - lo) / (sp["points"][i] - 1))
        ln = _mp(rb["links"][i])
        pts.append((pts[-1][0] + ln * mpmath.cos(th), pts[-1][1] + ln * mpmath.sin(th)))

    def orient(a: Any, b: Any, c: Any) -> int:
        v = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
        return _sign(v, 1 + sum(abs(x) for p in (a, b, c) for x in p) ** 2)

    def on(a: Any, b: Any, c: Any) -> bool:
        s = 1 + sum(abs(x) for p in (a, b, c) for x in p)
        return all(_sign(min(a[j], b[j]) - c[j], s) <= 0 and _sign(c[j] - max(a[j], b[j]), s) <= 0
                   for j in (0, 1))

    def meet(a: Any, b: Any, c: Any, d: Any) -> bool:
        o1, o2, o3, o4 = orient(a, b, c), orient(a, b, d), orient(c, d, a), orient(c, d, b)
        return ((o1 * o2 < 0 and o3 * o4 < 0) or (o1 == 0 and on(a, b, c))
                or (o2 == 0 and on(a, b, d)) or (o3 == 0 and on(c, d, a))
                or (o4 == 0 and on(c, d, b)))

    def inside(p: Any, poly: list[Any]) -> bool:
        odd = False
        for (x1, y1), (x2, y2) in zip(poly, poly[1:] + poly[:1], strict=True):
            if (y1 > p[1]) != (y2 > p[1]) and p[0] < x1 + (p[1] - y1) * (x2 - x1) / (y2 - y1):
                odd = not odd
        return odd

    links = list(itertools.pairwise(pts))
    for ob in spec["obstacles"]:
        if "circle" in ob:
            c = (_mp(ob["circle"]["center"][0]), _mp(ob["circle"]["center"][1]))
            r = _mp(ob["circle"]["radius"])
            for a, b in links:
                dx, dy = b[0] - a[0], b[1] - a[1]
                t = min(max(((c[0] - a[0]) * dx + (c[1] - a[1]) * dy) / (dx * dx + dy * dy), 0), 1)
                ex, ey = a[0] + t * dx - c[0], a[1] + t * dy - c[1]
                if _sign(ex * ex + ey * ey - r * r, 1 + r * r + c[0] ** 2 + c[1] ** 2) <= 0:
                    return True
        else:
            poly = [(_mp(x), _mp(y)) for x, y in ob["polygon"]]
            for a, b in links:
                if any(meet(a, b, e, f) for e, f in zip(poly, poly[1:] + poly[:1], strict=True)):
                    return True
                if inside(a, poly) or inside(b, poly):
                    return True
    if rb["self_collision"]:
        for i, j in itertools.combinations(range(len(links)), 2):
            if j >= i + 2 and meet(*links[i], *links[j]):
                return True
    return False


TOUCHING = {
    "link along an edge at angle 0": (
        ([-PI], [PI], [9]), [1.0], [0.0, 0.0], [{"polygon": [[0.5, 0.0], [2.0, 0.0], [2.0, 1.0]]}]),
    "tangent circle": (
        ([-PI], [PI], [9]), [1.0], [0.0, 0.0],
        [{"circle": {"center": [0.5, 0.25], "radius": 0.25}}]),
    "symmetric zig-zag on y = 0": (
        ([-1.0, -2.0, -1.0], [1.0, 2.0, 1.0], [5, 9, 5]), [0.7, 0.7, 0.5], [0.0, 0.0],
        [{"polygon": [[-3.0, -1.0], [3.0, -1.0], [3.0, 0.0], [-3.0, 0.0]]}]),
    "folded links at -3.141592653589793, self-collision": (
        ([0.0, -PI, -PI], [1.0, PI, PI], [2, 3, 3]), [1.0, 0.5, 1.0], [0.0, 0.0], []),
    "collinear links meeting a vertex": (
        ([-PI, -PI], [PI, PI], [9, 9]), [1.0, 1.0], [0.0, 0.0],
        [{"polygon": [[2.0, 0.0], [3.0, -1.0], [3.0, 1.0]]}]),
    "vertex at 2^31": (
        ([-PI, -PI], [PI, PI], [13, 13]), [1.0, 1.0], [0.0, 0.0],
        [{"polygon": [[2.0, 0.0], [2147483648.0, 0.0], [2147483648.0, 2147483648.0]]}]),
    "circle of radius 1e15 - 2 tangent at the straight tip": (
        ([-PI, -PI], [PI, PI], [13, 13]), [1.0, 1.0], [0.0, 0.0],
        [{"circle": {"center": [1e15, 0.0], "radius": 1e15 - 2.0}}]),
    "base at 1e15": (
        ([-PI, -PI], [PI, PI], [9, 9]), [1.0, 1.0], [1e15, 1e15],
        [{"polygon": [[1e15 + 0.5, 1e15], [1e15 + 3.0, 1e15], [1e15 + 3.0, 1e15 - 1.0]]}]),
    "tiny links 1e-90": (
        ([-PI, -PI], [PI, PI], [9, 9]), [1e-90, 1e-90], [0.0, 0.0],
        [{"circle": {"center": [1e-90, 1e-90], "radius": 1e-90}},
         {"polygon": [[-1e-90, 0.0], [-3e-90, 0.0], [-3e-90, -1e-90]]}]),
    "joint limits 1e15": (
        ([-1e15, -1e15, -1e15], [1e15, 1e15, 1e15], [5, 5, 5]), [1.0, 1.0, 1.0], [0.0, 0.0],
        [{"polygon": [[0.5, 0.0], [3.0, 0.0], [3.0, -1.0]]}]),
}


@pytest.mark.parametrize("name", list(TOUCHING))
def test_producer_verifier_and_brute_force_agree_on_exact_touching(name: str) -> None:
    (lower, upper, points), links, base, obstacles = TOUCHING[name]
    space = {"lower": lower, "upper": upper, "points": points, "adjacency": "axis"}
    robot = {"kind": "planar-arm", "links": links, "base": base, "self_collision": False}
    spec = _spec(space, robot, [], lower, {"configurations": [lower]},
                 radius=2 * max(u - lo for lo, u in zip(lower, upper, strict=True)))
    hdr = _header(spec)  # the producer's loader accepts the scene (without obstacles)
    hdr["scenario"]["obstacles"] = obstacles
    hdr["scenario"]["robot"]["self_collision"] = True
    spec = hdr["scenario"]
    h, problems = type_header(hdr)
    assert h is not None and type_world(h) is not None, problems
    world = vw.build(type_world(h), h.lattice)
    sc = parse({**spec, "obstacles": [], "robot": {**spec["robot"], "self_collision": False}})
    ref = PlanarArmWorld(sc.lattice, tuple(links), tuple(base),
                         tuple(Circle(tuple(o["circle"]["center"]), o["circle"]["radius"])
                               for o in obstacles if "circle" in o),
                         tuple(Polygon(tuple(map(tuple, o["polygon"])))
                               for o in obstacles if "polygon" in o), True)
    rows = np.array(list(itertools.product(*(range(p) for p in points))), dtype=np.int64)
    ours = world.classify(rows)
    theirs = ref.forbidden(rows)
    assert not (ours == vw.UNSURE).any()
    brute = [_brute_forbidden(spec, r) for r in rows.tolist()]
    differ = [(r, bool(p), int(v), b) for r, p, v, b in
              zip(rows.tolist(), theirs, ours, brute, strict=True)
              if bool(p) != (v == vw.FORBIDDEN) or bool(p) != b]
    assert not differ, differ[:3]
