"""Invariant 11, ``ground-truth`` (docs/invariants.md; docs/accepted.md G4, C5): the run
agrees with the world, and a false "cannot grasp" is caught or left unproved.

Forged traces built from traces/examples/*.jsonl or from runs of the reference on small
scenes: a near-touching reading decided exactly, claims that rest on undecided points
(the exact path switched off), an object's B_T that leaves a grasp out or is not its
subsample, the margin relative to the scene's scale, a grasp exactly at the
tolerance, and the note that names a left-out reachable grasp.
"""

from __future__ import annotations

import copy
from pathlib import Path

import numpy as np
import pytest

from graspcert.verifier.header import subsample
from graspcert.verifier.lattice import Lattice
from graspcert.verifier.world import planar, search
from graspcert.verifier.world.spec import WorldSpec
from tests.support.traces import Record, checks, example, produce, verify

NEAR_TOUCH = """
name = "near-touch"
[space]
lower = [-1.0, -3.0]
upper = [1.0, 3.0]
points = [21, 61]
[robot]
kind = "planar-arm"
links = [1.0, 0.5]
[[obstacles]]
circle = { center = [1.2000000005, 0.0], radius = 0.2 }
%s
[sensor]
radius = 0.15
[start]
q = [-0.5, 2.5]
[targets]
configurations = [[0.5, 2.5]]
"""


def run_toml(tmp_path: Path, name: str, text: str) -> list[Record]:
    """Run the reference on a scenario given as TOML text; the trace's records."""
    import graspcert

    sc = tmp_path / f"{name}.toml"
    sc.write_text(text, "utf-8")
    return produce(graspcert.load_scenario(sc), tmp_path / f"{name}.jsonl")


def near_touch_forgery(tmp_path: Path) -> list[Record]:
    """A trace run with an extra tiny circle on the near-touching column, its header's
    world put back to the honest one, claiming 'cannot grasp'."""
    recs = run_toml(tmp_path, "blocked", NEAR_TOUCH % "[[obstacles]]\ncircle = { center = "
                    "[0.5, 0.0], radius = 0.001 }")
    assert recs[-1]["claim"] == "cannot-grasp"
    recs[0]["scenario"]["obstacles"] = recs[0]["scenario"]["obstacles"][:1]
    return recs


def test_near_touch_is_decided_exactly(tmp_path: Path) -> None:
    """The first link's tip clears a circle by 5e-10 along the column k_0 = 10, which
    float geometry cannot judge but the exact path can: the honest run is accepted, and
    the forgery (that column reported forbidden, 'cannot grasp') is caught."""
    honest = run_toml(tmp_path, "honest", NEAR_TOUCH % "")
    assert honest[-1]["claim"] == "grasped"
    assert verify(honest).accepted
    report = verify(near_touch_forgery(tmp_path))
    # the forged reading is caught where it is made; the claim needs no search
    assert checks(report) == {("ground-truth", "sensor-false")}


def test_cannot_grasp_through_unsure_points_is_not_proved(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """The same traces with the exact path switched off (precision cap 0), so that the
    near-touching column stays UNSURE, as a sign undecided at the cap would: a
    'cannot grasp' true only if the unsure points are forbidden is not proved."""
    monkeypatch.setattr(planar, "PRECISION_CAP", 0)
    honest = run_toml(tmp_path, "honest", NEAR_TOUCH % "")
    assert honest[-1]["claim"] == "grasped"
    # the honest run walks along that column: its grasp is not proved either (strict:
    # the robot stood where float geometry cannot tell free from touching)
    assert checks(verify(honest)) == {("ground-truth", "unsure-trajectory")}
    assert verify(honest, world=False).accepted
    recs = near_touch_forgery(tmp_path)
    report = verify(recs)
    assert not report.accepted
    assert ("ground-truth", "cannot-grasp-unsure") in checks(report)
    hit = next(v for v in report.violations if v.check == "cannot-grasp-unsure")
    assert hit.seq == recs[-1]["seq"]  # named at the end record, not the header
    # without ground truth the trace is a correct run on its own sensor readings
    assert verify(recs, world=False).accepted


OBJECT = """
name = "object"
[space]
lower = [-3.0, -3.0]
upper = [3.0, 3.0]
points = [61, 61]
[robot]
kind = "planar-arm"
links = [1.0, 0.8]
[[obstacles]]
circle = { center = [0.45, 0.95], radius = 0.15 }
[sensor]
radius = 0.25
[start]
q = [0.0, 0.0]
[targets]
%s
"""


def test_object_targets_must_be_every_grasp(tmp_path: Path) -> None:
    """The object has three grasps and the arm reaches one; a run given only the two
    sealed-off ones as explicit configurations, relabelled as the object's B_T, claims
    'cannot grasp': rejected because B_T leaves a grasp out."""
    honest = run_toml(tmp_path, "full", OBJECT % "object = [1.2, 0.8]\ntolerance = 0.06")
    assert honest[-1]["claim"] == "grasped"
    assert len(honest[0]["targets"]) == 3 and verify(honest).accepted
    recs = run_toml(tmp_path, "part", OBJECT % "configurations = [[1.1, -1.2], [1.2, -1.4]]")
    assert recs[-1]["claim"] == "cannot-grasp"
    recs[0]["scenario"]["targets"] = {"object": [1.2, 0.8], "tolerance": 0.06}
    report = verify(recs)
    assert not report.accepted and ("ground-truth", "grasp-missing") in checks(report)
    missing = next(v for v in report.violations if v.check == "grasp-missing")
    assert missing.point is not None and missing.point not in [tuple(t) for t in recs[0]["targets"]]


def test_object_targets_subsample_and_order() -> None:
    """With max_targets, B_T must be the subsample of the scanned grasps; and the grasps
    of an object are listed in lattice order."""
    recs = example("two-link-detour")
    hdr = recs[0]
    assert "object" in hdr["scenario"]["targets"] and len(hdr["targets"]) == 4
    assert verify(recs).accepted
    sub = copy.deepcopy(recs)
    sub[0]["scenario"]["targets"]["max_targets"] = 2
    want = subsample([tuple(t) for t in hdr["targets"]], 2)
    sub[0]["targets"] = [list(t) for t in want]
    assert ("ground-truth", "grasp-subsample") not in checks(verify(sub))
    wrong = copy.deepcopy(sub)
    wrong[0]["targets"] = [hdr["targets"][1], hdr["targets"][3]]
    assert ("ground-truth", "grasp-subsample") in checks(verify(wrong))
    swapped = copy.deepcopy(recs)
    swapped[0]["targets"] = [hdr["targets"][1], hdr["targets"][0], hdr["targets"][2]]
    assert ("format", "header-targets") in checks(verify(swapped))


def test_unjudged_points_without_the_search(tmp_path: Path,
                                              monkeypatch: pytest.MonkeyPatch) -> None:
    """Where the full-knowledge search is skipped (a large lattice), 'cannot grasp' must
    not rest on a point reported forbidden that ground truth cannot confirm (modelled
    with the exact path switched off)."""
    recs = near_touch_forgery(tmp_path)
    monkeypatch.setattr(search, "MAX_SEARCH", 10)
    monkeypatch.setattr(planar, "PRECISION_CAP", 0)
    report = verify(recs)
    hit = [v for v in report.violations if v.check == "cannot-grasp-unsure"]
    assert hit and "reported forbidden" in hit[0].message and "skipped" in hit[0].message
    assert any("search skipped" in n for n in report.notes)


def test_object_grasps_unscanned_leave_cannot_grasp_unproved(
        monkeypatch: pytest.MonkeyPatch) -> None:
    """colliding-object's "cannot grasp" needs no search (every point it rests on is
    judged, every grasp in B_T); when the grasp scan is skipped (a large lattice) the
    claim is not proved (cannot-grasp-unsure, "not scanned")."""
    recs = example("colliding-object")
    assert recs[-1]["claim"] == "cannot-grasp" and verify(recs).accepted
    monkeypatch.setattr(search, "MAX_SEARCH", 10)
    assert verify(recs).accepted  # every point it rests on is judged, all grasps in B_T
    monkeypatch.setattr(planar, "MAX_GRASP_SCAN", 10)
    report = verify(recs)
    assert checks(report) == {("ground-truth", "cannot-grasp-unsure")}
    assert "not scanned" in report.violations[0].message
    # with the search allowed, it still cannot settle the claim: it would check B_T's
    # targets only, not the grasps the missing scan might have found
    monkeypatch.setattr(search, "MAX_SEARCH", 2_000_000)
    report = verify(recs)
    assert checks(report) == {("ground-truth", "cannot-grasp-unsure")}
    assert "may leave a grasp out" in report.violations[0].message


def scaled(recs: list[Record], k: float) -> list[Record]:
    """The same trace in a workspace scaled by k: the joint lattice is unchanged, so an
    honest trace stays honest."""
    out = copy.deepcopy(recs)
    sc = out[0]["scenario"]
    sc["robot"]["links"] = [x * k for x in sc["robot"]["links"]]
    sc["robot"]["base"] = [x * k for x in sc["robot"]["base"]]
    for ob in sc["obstacles"]:
        if "circle" in ob:
            ob["circle"] = {"center": [x * k for x in ob["circle"]["center"]],
                            "radius": ob["circle"]["radius"] * k}
        else:
            ob["polygon"] = [[x * k, y * k] for x, y in ob["polygon"]]
    sc["targets"]["object"] = [x * k for x in sc["targets"]["object"]]
    sc["targets"]["tolerance"] *= k
    return out


@pytest.mark.parametrize("k", [1e-10, 1e-40, 1e6, 1e40])
def test_margin_is_relative_to_the_scene(k: float) -> None:
    """A 1e-9 margin in absolute units made a scene of 1e-10 links all UNSURE, so any
    reading passed; scaled by k, an honest trace is accepted and a sensor reading
    that drops a forbidden point is caught."""
    recs = scaled(example("two-link-detour"), k)
    assert verify(recs).accepted
    forged = copy.deepcopy(recs)
    i = next(i for i, r in enumerate(forged) if r.get("type") == "sense" and r["forbidden"])
    forged[i]["forbidden"] = forged[i]["forbidden"][1:]
    assert ("ground-truth", "sensor-misses") in checks(verify(forged))


def test_grasp_at_the_tolerance_is_decided(monkeypatch: pytest.MonkeyPatch) -> None:
    """The tolerance set to the grasp's own float tip distance: float geometry cannot
    tell whether the tip is inside, the exact path can (checked here against mpmath at
    200 digits); with the exact path off (precision cap 0) 'grasped' is not proved."""
    import mpmath

    recs = example("two-link-reach")
    hdr = recs[0]
    grasp = recs[-1]["grasp"]
    robot, tspec = hdr["scenario"]["robot"], hdr["scenario"]["targets"]
    spec = WorldSpec("planar-arm", links=tuple(robot["links"]), base=tuple(robot["base"]),
                     grasp_object=tuple(tspec["object"]))
    sp = hdr["scenario"]["space"]
    lat = Lattice(tuple(sp["lower"]), tuple(sp["upper"]), tuple(sp["points"]), "axis")
    w = planar.PlanarArmWorld(spec, lat)
    gap = float(w.tip_gaps(np.array([grasp], dtype=np.int64), spec.grasp_object)[0])
    edge = copy.deepcopy(recs)
    edge[0]["scenario"]["targets"]["tolerance"] = gap
    with mpmath.workdps(200):
        theta = mpmath.mpf(0)
        x, y = mpmath.mpf(repr(robot["base"][0])), mpmath.mpf(repr(robot["base"][1]))
        for i, k in enumerate(grasp):
            lo, hi, n = (mpmath.mpf(repr(sp["lower"][i])), mpmath.mpf(repr(sp["upper"][i])),
                         sp["points"][i])
            theta += lo + k * (hi - lo) / (n - 1)
            x += mpmath.mpf(repr(robot["links"][i])) * mpmath.cos(theta)
            y += mpmath.mpf(repr(robot["links"][i])) * mpmath.sin(theta)
        ox, oy = (mpmath.mpf(repr(c)) for c in tspec["object"])
        inside = (x - ox) ** 2 + (y - oy) ** 2 <= mpmath.mpf(repr(gap)) ** 2
    want = set() if inside else {("ground-truth", "grasp-target")}
    assert checks(verify(edge)) == want
    monkeypatch.setattr(planar, "PRECISION_CAP", 0)
    assert ("ground-truth", "unsure-grasp") in checks(verify(edge))


def test_max_targets_note_says_the_object_can_be_grasped(tmp_path: Path) -> None:
    """With max_targets the claim is about the subsample; when a grasp it left out is
    reachable, the verdict says so (the third review's scene: the one grasp kept is
    elbow-up and a small circle makes it forbidden; the elbow-down grasps are free)."""
    recs = run_toml(tmp_path, "sub", """
name = "subsample-cannot-grasp"
[space]
lower = [-3.0, -3.0]
upper = [3.0, 3.0]
points = [121, 121]
[robot]
kind = "planar-arm"
links = [1.0, 1.0]
[[obstacles]]
circle = { center = [0.98, -0.18], radius = 0.1 }
[sensor]
radius = 0.25
[start]
q = [0.0, 0.0]
[targets]
object = [1.2, 0.8]
tolerance = 0.06
max_targets = 1
""")

    assert recs[-1]["claim"] == "cannot-grasp"
    report = verify(recs)
    assert report.accepted, report.violations[:2]
    assert any("holds for B_T only" in n and "max_targets = 1" in n for n in report.notes)
    whole = copy.deepcopy(recs)
    del whole[0]["scenario"]["targets"]["max_targets"]  # B_T must then be every grasp
    assert ("ground-truth", "grasp-missing") in checks(verify(whole))
