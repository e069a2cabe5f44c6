"""Extreme but legal numbers, judged by both sides as a slow exact oracle does.

The model (docs/spatial.md, docs/model.md) gives every number the decimal of its
float's shortest repr and every pose its exact real value; each side decides exactly
(float64 beyond a margin, then balls or intervals, then exact).  The float passes
broke on numbers at the edges of float64: an axis whose squared length overflows
(``0 1e154 1e154``: the float unit axis is 0) or underflows (``0 3e-162 3e-162``), an
rpy angle whose float is 7.6e-7 off its decimal (``10000000000.3``), a squared
component that raises OverflowError (``0 1e200 0``).

The search below draws URDF numbers across the whole float range (subnormals, 1e-300,
many-digit decimals, values near 1e154 whose squares overflow, angles like 1e10+0.3
and 1e300) for small arms (2 joints; sphere and box bodies, fixed and mimic links;
boxes and spheres as obstacles; self-collision; a tool point grasp), places obstacles
and the object at small relative gaps from where the arm truly is (or from where a
naive float64 forward kinematics puts it), and requires both the producer
(``SpatialArmWorld``: ``forbidden``, ``grasps``, ``grasp_targets``) and the verifier
(``SpatialWorld``: ``classify``, ``grasp_verdicts``, ``grasp_walk``) to give the
oracle's answer on every lattice point.  The oracle (tests/support/exact_oracle.py)
is its own code: outward-rounded intervals from the exact Fractions, 200 bits doubling
to 12800; a point it cannot decide (an exact touch) is left out.  Planar arms and
configuration-space balls get the same treatment with their own generators.

A number both sides refuse must be refused alike: a mimic rule composed beyond 1e300
(the agreed new refusal, ``beyond the numbers judged``), a header number beyond the
scenario limit 1e100, a planar link below 1e-100.  Every other finite float64 in a
URDF must be judged (not refused, not crashed on).
"""

from __future__ import annotations

import contextlib
import copy
import signal
from collections.abc import Iterator
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, Phase, assume, given, settings
from hypothesis import strategies as st

from graspcert.reference.algorithm import header_fields
from graspcert.reference.scenario import ScenarioError, parse
from graspcert.traces.io import header_record
from graspcert.verifier.world.spec import type_header_and_world
from graspcert.verifier.world.urdf_grasps import grasp_walk
from tests.support.exact_oracle import (
    Chain,
    Joint,
    Prim,
    Scene3,
    cspace_forbidden,
    forbidden3,
    grasps3,
    planar_forbidden,
    planar_grasps,
)
from tests.support.extreme_scenes import (
    cspace_worlds,
    extreme_chains,
    extreme_cspace,
    extreme_planar,
    planar_worlds,
    producer_world,
    verifier_world,
)

# derandomized (CI is reproducible), and no shrinking: a failing search reports its first
# counterexample at once and the file keeps its time budget either way
SEARCH = settings(deadline=None, derandomize=True, database=None,
                  phases=[Phase.explicit, Phase.reuse, Phase.generate],
                  suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much,
                                         HealthCheck.data_too_large])
BEYOND = "beyond the numbers judged"

# ------------------------------------- the five scenes that once gave a false ACCEPTED


def _arm1(axis: tuple[str, str, str]) -> Chain:
    """/tmp/iss18/arm1.urdf: a sphere 0.5 out along x on l1, turning about ``axis``."""
    return Chain({"base": (), "l1": (Prim("sphere", ("0.05",), ("0.5", "0", "0")),), "l2": ()},
                 (Joint("j1", "revolute", "base", "l1", axis=axis, limits=("0", "3")),
                  Joint("j2", "revolute", "l1", "l2", axis=("0", "0", "1"),
                        limits=("-1", "1"))))


FLOOR = (((-1.0, -1.0, -1.0), (1.0, 1.0, -0.3)),)
ARM1: dict[str, Any] = {"lower": (0.0, -1.0), "upper": (3.0, 1.0), "points": (7, 3)}
FALSE_ACCEPT_SCENES = {
    # 1: the unit axis is (0, 1, 1)/√2; the float length is inf, the float axis 0
    "axis-overflow": Scene3(_arm1(("0", "1e154", "1e154")), **ARM1, boxes=FLOOR),
    # 2: squares subnormal; at j1 = 1.5 the sphere is 2.5 mm inside the box's top face
    "axis-underflow": Scene3(_arm1(("0", "3e-162", "3e-162")), **ARM1,
                             boxes=(((-1.0, -1.0, -1.0), (1.0, 1.0, -0.40016773461365564)),)),
    # 3: the object at the naive float tool point of (6, 1); the true one is 0.07 away
    "axis-overflow-grasp": Scene3(_arm1(("0", "1e154", "1e154")), **ARM1, tool=(0.5, 0.0, 0.0),
                                  obj=(-0.4949962483002227, 0.0, 0.0), tol=0.01),
    # 4: squaring 1e200 overflows; the unit axis is (0, 1, 0)
    "axis-1e200": Scene3(_arm1(("0", "1e200", "0")), **ARM1, boxes=FLOOR),
    # 5: a fixed joint's yaw 1e10+0.3, 7.6e-7 rad off its float; the obstacle meets the
    # sphere by 2e-7 at j1 = 0 and misses the float sphere by 5.6e-7
    "rpy-1e10+0.3": Scene3(
        Chain({"base": (), "l1": (), "f": (Prim("sphere", ("0.05",), ("1", "0", "0")),),
               "l2": ()},
              (Joint("j1", "revolute", "base", "l1", axis=("0", "0", "1"), limits=("0", "1")),
               Joint("jf", "fixed", "l1", "f", rpy=("0", "0", "10000000000.3")),
               Joint("j2", "revolute", "l1", "l2", axis=("0", "0", "1"), limits=("-1", "1")))),
        (0.0, -1.0), (1.0, 1.0), (3, 3),
        spheres=(((0.9989616922724581, -0.10988891504124669, 0.0), 0.05),)),
}
# further holes the search found (beyond those five)
FURTHER_SCENES = {
    # the squares of 1e-170 underflow to 0: both sides refused "the zero vector" for
    # the legal axis (1, 1, 1)/√3
    "axis-squares-vanish": Scene3(_arm1(("1e-170", "1e-170", "1e-170")), **ARM1, boxes=FLOOR),
    # a fixed joint's yaw 1e300: its float is 5e283 rad off the decimal; the producer's
    # float pass frees (0, *) (the sphere meets the obstacle by 2e-7) and forbids (1, *)
    "rpy-1e300": Scene3(
        Chain({"base": (), "l1": (), "f": (Prim("sphere", ("0.05",), ("1", "0", "0")),),
               "l2": ()},
              (Joint("j1", "revolute", "base", "l1", axis=("0", "0", "1"), limits=("0", "1")),
               Joint("jf", "fixed", "l1", "f", rpy=("0", "0", "1e300")),
               Joint("j2", "revolute", "l1", "l2", axis=("0", "0", "1"), limits=("-1", "1")))),
        (0.0, -1.0), (1.0, 1.0), (3, 3),
        spheres=(((-0.07576358310930793, -1.0238660158210418, 0.0), 0.05),)),
    # a joint origin 1.5e154 away: the verifier squared its float scale (OverflowError)
    "origin-1.5e154": Scene3(
        Chain({"base": (Prim("sphere", ("0.05",)),),
               "l1": (Prim("sphere", ("0.05",), ("0.5", "0", "0")),),
               "l2": (Prim("sphere", ("0.05",)),)},
              (Joint("j1", "revolute", "base", "l1", axis=("0", "0", "1"), limits=("0", "3")),
               Joint("j2", "revolute", "l1", "l2", xyz=("0", "0", "1.5e154"),
                     axis=("0", "0", "1"), limits=("-1", "1")))),
        (0.0, -1.0), (3.0, 1.0), (3, 3), spheres=(((0.5, 0.0, 0.0), 0.01),)),
}


# ---------------------------------------------------------------- helpers


EXAMPLE_SECONDS = 30  # one scene, both sides (9 points): beyond this is a hang, not a wait


@contextlib.contextmanager
def _deadline(seconds: float, what: str) -> Iterator[None]:
    """Fail (instead of hanging CI) when the sides take longer than ``seconds`` on one
    scene; the alarm repeats, since one raised inside a garbage-collector callback is
    swallowed."""
    def ring(signum: int, frame: Any) -> None:
        raise TimeoutError(f"{what}: the sides took more than {seconds} s")

    old = signal.signal(signal.SIGALRM, ring)
    signal.setitimer(signal.ITIMER_REAL, seconds, 1.0)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)


def _build(make: Any, scene: Scene3, broad: bool) -> tuple[Any, str | None]:
    """The world, or the one-line refusal (a ValueError: URDFError, UrdfRefused).
    Anything else (OverflowError, ...) is a crash and propagates."""
    try:
        return make(scene, broad_phase=broad), None
    except ValueError as e:
        return None, str(e)


def _codes(points: tuple[int, ...], rows: list[tuple[int, ...]]) -> list[int]:
    return [int(np.ravel_multi_index(r, points)) for r in rows]


# ---------------------------------------------------------------- A. the urdf world


@pytest.mark.parametrize("name", list(FALSE_ACCEPT_SCENES) + list(FURTHER_SCENES))
def test_the_pinned_scenes_agree_with_the_oracle(name: str) -> None:
    """The five scenes that once gave a false ACCEPTED (on the sides' worlds; their traces are in
    tests/verifier/test_extreme_numbers.py) and the further holes the search found."""
    _agree_urdf({**FALSE_ACCEPT_SCENES, **FURTHER_SCENES}[name], broad=name != "axis-1e200")


@settings(SEARCH, max_examples=70)
@given(scene=extreme_chains(), broad=st.booleans())
def test_urdf_numbers_agree_with_the_oracle(scene: Scene3, broad: bool) -> None:
    _agree_urdf(scene, broad)


@settings(SEARCH, max_examples=30)
@given(scene=extreme_chains(cylinders_only=True), broad=st.booleans())
def test_cylinders_at_extreme_numbers_agree_with_the_oracle(scene: Scene3, broad: bool) -> None:
    """Issue 23: arms of spheres among solid cylinders placed at the relative gaps of the
    search (down to 1e-14) beside a cylinder's side or over a cap, at every magnitude:
    both sides, their float passes included, judge as the oracle (its square root in
    intervals)."""
    _agree_urdf(scene, broad)


def _agree_urdf(scene: Scene3, broad: bool) -> None:
    """Refused alike (the mimic rule) or judged as the oracle judges: every decided
    lattice point's verdict and grasp on both sides, and B_T by both walks."""
    where = f"\n  URDF: {scene.chain.urdf()}\n  scene: {scene}"
    with _deadline(EXAMPLE_SECONDS, f"a scene{where}"):
        _agree_urdf_in_time(scene, broad, where)


def _agree_urdf_in_time(scene: Scene3, broad: bool, where: str) -> None:
    prod, p_err = _build(producer_world, scene, broad)
    ver, v_err = _build(verifier_world, scene, broad)
    if scene.chain.beyond_mimic_range():
        for side, err in (("producer", p_err), ("verifier", v_err)):
            assert err is not None, f"the {side} judged a mimic rule composed beyond 1e300{where}"
            assert BEYOND in err and "\n" not in err, f"the {side} refused with {err!r}{where}"
        return
    assert p_err is None and v_err is None, (
        f"a legal URDF refused: producer {p_err!r}, verifier {v_err!r}{where}")
    rows = scene.rows()
    known = [(r, t) for r in rows if (t := forbidden3(scene, r)) is not None]
    assume(known)
    pts = np.array([r for r, _ in known], dtype=np.int64)
    _same("producer forbidden", known, prod.forbidden(pts), where)
    _same("verifier classify", known, ver.classify(pts), where)
    # the grasp of every decided point, and B_T by both walks when every point is decided
    gknown = [(r, t) for r in rows if (t := grasps3(scene, r)) is not None]
    if gknown:
        gpts = np.array([r for r, _ in gknown], dtype=np.int64)
        _same("producer grasps", gknown, prod.grasps(gpts, scene.obj, scene.tol), where)
        _same("verifier grasp_verdicts", gknown, ver.grasp_verdicts(gpts, scene.obj, scene.tol),
              where)
    if len(gknown) == len(rows):
        targets = [r for r, t in gknown if t]
        got = prod.grasp_targets(scene.obj, scene.tol)
        assert got == targets, f"producer B_T walk: {got}, the oracle's: {targets}{where}"
        sure, maybe = grasp_walk(ver, ver.lattice, scene.obj, scene.tol)
        codes = _codes(scene.points, targets)
        assert [int(c) for c in sure] == codes, (
            f"verifier B_T walk: codes {sure.tolist()}, the oracle's: {codes}{where}")
        assert [int(c) for c in maybe] == codes, f"verifier B_T walk left points unsure{where}"


def _same(name: str, known: list[tuple[tuple[int, ...], bool]], got: Any, where: str) -> None:
    """A side's answers (True/1: forbidden or grasps; 2: undecided) are the oracle's."""
    bad = [(r, int(g), int(w)) for (r, w), g in zip(known, got, strict=True) if int(g) != int(w)]
    assert not bad, (f"{name}: {len(bad)} of {len(known)} points differ from the oracle "
                     f"(point, side, oracle; 2 = undecided): {bad[:4]}{where}")


@pytest.mark.parametrize("mimic, beyond", [
    # (multiplier, offset) of m1 mimicking j1, then of m2 mimicking m1 (or None)
    ((("1e301", "0"), None), True),
    ((("-1e301", "0"), None), True),
    ((("1", "-1e301"), None), True),
    ((("1.7976931348623157e308", "0"), None), True),
    ((("1e300", "-1e300"), None), False),  # at the bound, not beyond it
    ((("1e200", "0"), ("1e200", "0")), True),  # composed: 1e400
    ((("2", "1e200"), ("1e101", "0")), True),  # composed offset 1e301
    ((("1e-300", "1e300"), ("-1", "0")), False),
])
def test_a_mimic_rule_beyond_1e300_is_refused_alike(mimic: Any, beyond: bool) -> None:
    """The one new refusal, at load on both sides (a URDFError for the producer's
    loader, ScenarioError for the scenario; UrdfRefused for the verifier, a header
    problem naming it): one line with 'beyond the numbers judged'.  A rule at the
    bound is judged (the search above judges such arms)."""
    (m1, o1), second = mimic
    links: dict[str, tuple[Prim, ...]] = {
        "base": (), "l1": (Prim("sphere", ("0.05",), ("0.5", "0", "0")),), "l2": (),
        "m1": (Prim("sphere", ("0.05",), ("0", "0.3", "0")),)}
    joints = [Joint("j1", "revolute", "base", "l1", axis=("0", "0", "1"), limits=("0", "1")),
              Joint("j2", "revolute", "l1", "l2", axis=("0", "1", "0"), limits=("0", "1")),
              Joint("jm1", "continuous", "l1", "m1", axis=("1", "0", "0"),
                    mimic=("j1", m1, o1))]
    if second is not None:
        links["m2"] = (Prim("sphere", ("0.05",), ("0", "0", "0.3")),)
        joints.append(Joint("jm2", "continuous", "m1", "m2",
                            mimic=("jm1", second[0], second[1])))
    scene = Scene3(Chain(links, tuple(joints)), (0.0, 0.0), (1.0, 1.0), (2, 2))
    assert scene.chain.beyond_mimic_range() == beyond
    _, p_err = _build(producer_world, scene, True)
    _, v_err = _build(verifier_world, scene, True)
    spec = _urdf_spec(scene.chain.urdf())
    try:
        parse(spec)
        s_err = None
    except ScenarioError as e:
        s_err = str(e)
    if not beyond:
        assert p_err is None and v_err is None and s_err is None, (p_err, v_err, s_err)
        return
    for side, err in (("producer loader", p_err), ("verifier reader", v_err),
                      ("producer scenario", s_err)):
        assert err is not None, f"the {side} judged a mimic rule composed beyond 1e300"
        assert BEYOND in err and "\n" not in err, f"the {side}: {err!r}"


def _urdf_spec(text: str) -> dict[str, Any]:
    return {"name": "extreme", "space": {"lower": [0.0, 0.0], "upper": [1.0, 1.0],
                                         "points": [2, 2], "adjacency": "axis"},
            "robot": {"kind": "urdf", "urdf": "inline.urdf", "urdf_text": text, "base": "base",
                      "tip": "l2", "self_collision": False},
            "obstacles": [], "sensor": {"radius": 1.0}, "start": {"q": [0.0, 0.0]},
            "targets": {"configurations": [[1.0, 1.0]]}}


# ---------------------------------------------------------------- planar arms and cspace


@settings(SEARCH, max_examples=40)
@given(arm=extreme_planar())
def test_planar_numbers_agree_with_the_oracle(arm: Any) -> None:
    prod, ver = planar_worlds(arm)
    rows = arm.rows()
    known = [(r, t) for r in rows if (t := planar_forbidden(arm, r)) is not None]
    assume(known)
    pts = np.array([r for r, _ in known], dtype=np.int64)
    where = f"\n  arm: {arm}"
    _same("producer forbidden", known, prod.forbidden(pts), where)
    _same("verifier classify", known, ver.classify(pts), where)
    gknown = [(r, t) for r in rows if (t := planar_grasps(arm, r)) is not None]
    if gknown:
        gpts = np.array([r for r, _ in gknown], dtype=np.int64)
        _same("producer grasps", gknown, prod.grasps(gpts, arm.obj, arm.tol), where)
        _same("verifier grasp_verdicts", gknown, ver.grasp_verdicts(gpts, arm.obj, arm.tol),
              where)


@settings(SEARCH, max_examples=150)
@given(sc=extreme_cspace())
def test_cspace_numbers_agree_with_the_oracle(sc: dict[str, Any]) -> None:
    prod, ver = cspace_worlds(sc)
    rows = [tuple(int(v) for v in r) for r in np.ndindex(*sc["points"])]
    want = [cspace_forbidden(sc["lower"], sc["upper"], sc["points"], sc["boxes"], sc["balls"], r)
            for r in rows]
    pts = np.array(rows, dtype=np.int64)
    known = list(zip(rows, want, strict=True))
    _same("producer forbidden", known, prod.forbidden(pts), f"\n  space: {sc}")
    _same("verifier classify", known, ver.classify(pts), f"\n  space: {sc}")


# ---------------------------------------------------------------- refused alike

PLANAR_SPEC: dict[str, Any] = {
    "name": "extreme", "space": {"lower": [-1.0, -1.0], "upper": [1.0, 1.0], "points": [3, 3],
                                 "adjacency": "axis"},
    "robot": {"kind": "planar-arm", "links": [1.0, 1.0], "base": [0.0, 0.0],
              "self_collision": False},
    "obstacles": [{"circle": {"center": [50.0, 50.0], "radius": 1.0}}],
    "sensor": {"radius": 1.5}, "start": {"q": [-1.0, -1.0]},
    "targets": {"configurations": [[1.0, 1.0]]}}
CSPACE_SPEC: dict[str, Any] = {
    "name": "extreme", "space": {"lower": [0.0, 0.0], "upper": [2.0, 2.0], "points": [3, 3],
                                 "adjacency": "axis"},
    "robot": {"kind": "cspace"},
    "obstacles": [{"ball": {"center": [50.0, 50.0], "radius": 1.0}},
                  {"box": {"lower": [40.0, 40.0], "upper": [41.0, 41.0]}}],
    "sensor": {"radius": 1.5}, "start": {"q": [0.0, 0.0]},
    "targets": {"configurations": [[2.0, 2.0]]}}
URDF_SPEC = _urdf_spec(_arm1(("0", "0", "1")).urdf())
URDF_SPEC["obstacles"] = [{"sphere": {"center": [50.0, 50.0, 50.0], "radius": 1.0}},
                          {"box": {"lower": [40.0, 40.0, 40.0], "upper": [41.0, 41.0, 41.0]}}]
URDF_SPEC["robot"]["tool"] = [0.1, 0.0, 0.0]


def _set(d: Any, key: str, value: Any) -> None:
    """Set a dotted key ("obstacles.0.ball.radius") of a nested mapping in place."""
    *path, last = [int(k) if k.isdigit() else k for k in key.split(".")]
    for k in path:
        d = d[k]
    d[last] = value


@pytest.mark.parametrize("base, key, value, refused", [
    (PLANAR_SPEC, "robot.links.0", 1e101, True),
    (PLANAR_SPEC, "robot.links.0", 1e100, False),
    (PLANAR_SPEC, "robot.links.1", 1e-101, True),
    (PLANAR_SPEC, "robot.links.1", 5e-324, True),
    (PLANAR_SPEC, "robot.links.1", 1e-100, False),
    (PLANAR_SPEC, "robot.base.0", -1e101, True),
    (PLANAR_SPEC, "robot.base.1", 1e100, False),
    (PLANAR_SPEC, "obstacles.0.circle.radius", 1e101, True),
    (PLANAR_SPEC, "obstacles.0.circle.radius", 5e-324, False),
    (PLANAR_SPEC, "obstacles.0.circle.center.0", 1.7976931348623157e308, True),
    (CSPACE_SPEC, "obstacles.0.ball.radius", 1e101, True),
    (CSPACE_SPEC, "obstacles.0.ball.radius", 5e-324, False),
    (CSPACE_SPEC, "obstacles.0.ball.center.1", -1e300, True),
    (CSPACE_SPEC, "obstacles.1.box.upper.0", 1e100, False),
    (CSPACE_SPEC, "obstacles.1.box.lower.0", -1.7976931348623157e308, True),
    (URDF_SPEC, "obstacles.0.sphere.radius", 1e101, True),
    (URDF_SPEC, "obstacles.0.sphere.radius", 5e-324, False),
    (URDF_SPEC, "obstacles.0.sphere.center.2", 3e-162, False),
    (URDF_SPEC, "obstacles.1.box.lower.0", -1e300, True),
    (URDF_SPEC, "robot.tool.0", 1e101, True),
    (URDF_SPEC, "robot.tool.0", 5e-324, False),
])
def test_header_numbers_out_of_range_are_refused_alike(base: dict[str, Any], key: str,
                                                       value: float, refused: bool) -> None:
    """The scenario limit (|x| ≤ 1e100, planar links ≥ 1e-100) is the verifier's too:
    the producer's loader and the verifier's header refuse the same numbers."""
    spec = copy.deepcopy(base)
    _set(spec, key, value)
    try:
        parse(spec)
        p_refused = False
    except ScenarioError:
        p_refused = True
    hdr = header_record(header_fields(parse(base)))
    _set(hdr["scenario"], key, value)
    typed, world, problems = type_header_and_world(hdr)
    v_refused = typed is None or world is None or bool(problems)
    assert (p_refused, v_refused) == (refused, refused), (
        f"{key} = {value!r}: the producer {'refused' if p_refused else 'accepted'} it, the "
        f"verifier {'refused' if v_refused else 'accepted'} it (problems {problems}); both "
        f"should {'refuse' if refused else 'accept'} it")
