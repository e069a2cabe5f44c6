"""Extreme but legal numbers on the verifier's side, end to end through ``graspcert-verify``.

Extreme but legal URDF numbers broke the float passes: a false "grasped" was ACCEPTED.
Each forged trace here is made the way tests/verifier/test_ground_truth_attacks.py
makes them: the producer runs the scene *without* the obstacle that matters (a
genuinely grasped trace), and the obstacle is then put into the header, so that only
the verifier's own geometry can catch the lie.  The slow exact oracle of
tests/support/exact_oracle.py confirms, before each check, that the forged claim is
false in the model of docs/spatial.md (and that the honest one is true).

1. ``<axis xyz="0 1e154 1e154">``: the float length is inf, the float axis 0;
2. ``<axis xyz="0 3e-162 3e-162">``: the squares are subnormal, the float "unit" axis
   0.954 long; the sphere is 2.5 mm inside the box at j1 = 1.5;
3. the same overflowing axis on the grasp side: B_T from the object by the verifier's
   own walk, and "grasped" at a point whose true tool point is 0.07 from the object
   (tolerance 0.01);
4. ``<axis xyz="0 1e200 0">``: squaring 1e200 raised OverflowError, an internal error
   for an honest trace;
5. a fixed joint with ``rpy="0 0 10000000000.3"`` (its float is 7.6e-7 rad off): a
   reading that calls a forbidden configuration free is rejected, and the honest run
   is accepted;

and the one new refusal: a mimic rule composed beyond 1e300 is REJECTED at the header
(format, check ``header``), in one line, never an internal error.  Two more: an honest
trace stays ACCEPTED when its URDF writes an axis the extreme way (``0 1e154 1e154``
for ``0 1 1``: the same unit axis), and a joint origin 1.5e154 away is judged (the
verifier squared its float scale: an internal error).
"""

from __future__ import annotations

import copy
import hashlib
import json
import subprocess
from pathlib import Path
from typing import Any

import pytest

from graspcert.reference.scenario import parse
from tests.support.exact_oracle import Chain, Joint, Prim, Scene3, forbidden3, grasps3
from tests.support.traces import lines, produce, verify_cli

Record = dict[str, Any]

FLOOR = {"box": {"lower": [-1.0, -1.0, -1.0], "upper": [1.0, 1.0, -0.3]}}
FAR = {"box": {"lower": [-1.0, -1.0, 5.0], "upper": [1.0, 1.0, 6.0]}}
UNDERFLOW_BOX = {"box": {"lower": [-1.0, -1.0, -1.0], "upper": [1.0, 1.0, -0.40016773461365564]}}
RPY_SPHERE = {"sphere": {"center": [0.9989616922724581, -0.10988891504124669, 0.0],
                         "radius": 0.05}}


def _arm1(axis: tuple[str, str, str], mimic: tuple[str, ...] | None = None) -> Chain:
    """/tmp/iss18/arm1.urdf: a sphere 0.5 out along x on l1, turning about ``axis``;
    with ``mimic`` (multiplier, offset[, multiplier, offset]) one or two mimic links
    hang off l1, following j1."""
    links: dict[str, tuple[Prim, ...]] = {
        "base": (), "l1": (Prim("sphere", ("0.05",), ("0.5", "0", "0")),), "l2": ()}
    joints = [Joint("j1", "revolute", "base", "l1", axis=axis, limits=("0", "3")),
              Joint("j2", "revolute", "l1", "l2", axis=("0", "0", "1"), limits=("-1", "1"))]
    if mimic is not None:
        links["m1"] = (Prim("sphere", ("0.02",), ("0", "0.2", "0")),)
        joints.append(Joint("jm1", "continuous", "l1", "m1", axis=("1", "0", "0"),
                            mimic=("j1", mimic[0], mimic[1])))
        if len(mimic) > 2:
            links["m2"] = (Prim("sphere", ("0.02",), ("0", "0", "0.2")),)
            joints.append(Joint("jm2", "continuous", "m1", "m2",
                                mimic=("jm1", mimic[2], mimic[3])))
    return Chain(links, tuple(joints))


def _rpy_chain() -> Chain:
    """Case 5: a sphere 1 m out on a link fixed to l1 with yaw 10000000000.3."""
    return Chain({"base": (), "l1": (), "f": (Prim("sphere", ("0.05",), ("1", "0", "0")),),
                  "l2": ()},
                 (Joint("j1", "revolute", "base", "l1", axis=("0", "0", "1"), limits=("0", "1")),
                  Joint("jf", "fixed", "l1", "f", rpy=("0", "0", "10000000000.3")),
                  Joint("j2", "revolute", "l1", "l2", axis=("0", "0", "1"),
                        limits=("-1", "1"))))


ARM1_SPACE = {"lower": [0.0, -1.0], "upper": [3.0, 1.0], "points": [7, 3], "adjacency": "axis"}
RPY_SPACE = {"lower": [0.0, -1.0], "upper": [1.0, 1.0], "points": [3, 3], "adjacency": "axis"}


def _spec(chain: Chain, space: dict[str, Any], obstacles: list[Record], start: list[float],
          target: list[float], tool: list[float] | None = None) -> Record:
    robot: Record = {"kind": "urdf", "urdf": "arm.urdf", "urdf_text": chain.urdf(),
                     "base": "base", "tip": "l2", "self_collision": False}
    if tool is not None:
        robot["tool"] = tool
    return {"name": "extreme", "space": space, "robot": robot, "obstacles": obstacles,
            "sensor": {"radius": 1.0}, "start": {"q": start},
            "targets": {"configurations": [target]},
            "options": {"memory": "persistent", "target_order": "first"}}


def _scene(chain: Chain, space: dict[str, Any], obstacles: list[Record],
           tool: tuple[float, float, float] = (0.0, 0.0, 0.0),
           obj: tuple[float, float, float] = (0.0, 0.0, 0.0), tol: float = 1.0) -> Scene3:
    """The oracle's view of a scene."""
    return Scene3(chain, tuple(space["lower"]), tuple(space["upper"]), tuple(space["points"]),
                  boxes=tuple((tuple(o["box"]["lower"]), tuple(o["box"]["upper"]))
                              for o in obstacles if "box" in o),
                  spheres=tuple((tuple(o["sphere"]["center"]), o["sphere"]["radius"])
                                for o in obstacles if "sphere" in o),
                  tool=tool, obj=obj, tol=tol)


def _run(spec: Record, tmp_path: Path) -> list[Record]:
    return produce(parse(spec), tmp_path / "honest.jsonl")


def _stood_on(records: list[Record]) -> list[tuple[int, ...]]:
    """q0 and every point the robot moved into."""
    out = [tuple(records[0]["q0"])]
    for r in records[1:]:
        if r["type"] == "moves":
            out += [tuple(p) for p in r["points"]]
    return out


def _claim(records: list[Record]) -> str:
    claim: str = records[-1]["claim"]
    return claim


def _forged(records: list[Record], **scenario: Any) -> list[Record]:
    """The trace with header scenario fields replaced (obstacles, targets)."""
    out = copy.deepcopy(records)
    out[0]["scenario"].update(copy.deepcopy(scenario))
    return out


def _with_urdf(records: list[Record], text: str) -> list[Record]:
    out = copy.deepcopy(records)
    robot = out[0]["scenario"]["robot"]
    robot["urdf_text"] = text
    robot["urdf_sha256"] = hashlib.sha256(text.encode("utf-8")).hexdigest()
    return out


def _verify(records: list[Record], tmp_path: Path, name: str = "trace.jsonl"
            ) -> tuple[subprocess.CompletedProcess[str], Record]:
    """``graspcert-verify --json`` on the records: (the process, its one JSON object)."""
    path = tmp_path / name
    path.write_text("\n".join(lines(records)) + "\n", encoding="utf-8")
    proc = verify_cli(str(path), "--json")
    out = proc.stdout.strip().splitlines()
    assert len(out) == 1, f"expected one JSON line, got {proc.stdout!r} / {proc.stderr!r}"
    assert "Traceback" not in proc.stderr, proc.stderr
    return proc, json.loads(out[0])


def _checks(report: Record) -> set[tuple[str, str | None]]:
    return {(v["invariant"], v["check"]) for v in report.get("violations", [])}


def _rejected(proc: subprocess.CompletedProcess[str], report: Record, *want: tuple[str, str]
              ) -> None:
    assert report["status"] == "REJECTED" and proc.returncode == 1, (
        f"expected REJECTED (exit 1) naming {sorted(want)}; got {report['status']} (exit "
        f"{proc.returncode}) {report.get('error', '')} {proc.stderr[-400:]}")
    missing = set(want) - _checks(report)
    assert not missing, (f"missing {sorted(missing)}; the verifier reported "
                         f"{sorted(_checks(report))}")


def _accepted(proc: subprocess.CompletedProcess[str], report: Record) -> None:
    assert report["status"] == "ACCEPTED" and proc.returncode == 0, (
        f"expected ACCEPTED (exit 0); got {report['status']} (exit {proc.returncode}) "
        f"{report.get('error', '')} "
        f"{[(v['invariant'], v['check'], v['message']) for v in report.get('violations', [])][:3]}")


# ------------------------------------------------------------------ 1 and 2: a false "grasped"


TRAJECTORY = ("ground-truth", "trajectory")
MISSES = ("ground-truth", "sensor-misses")


@pytest.mark.parametrize("axis, box, inside, want", [
    # case 1: the float axis is 0; (2, 1) is in the box and in the first reading
    (("0", "1e154", "1e154"), FLOOR, (2, 1), {TRAJECTORY, MISSES}),
    # case 2: 2.5 mm inside at (3, 1), beyond the first reading (two steps of j1 reach)
    (("0", "3e-162", "3e-162"), UNDERFLOW_BOX, (3, 1), {TRAJECTORY}),
], ids=["axis-overflow", "axis-underflow"])
def test_a_false_grasp_through_a_box_is_rejected(axis: tuple[str, str, str], box: Record,
                                                 inside: tuple[int, int],
                                                 want: set[tuple[str, str]],
                                                 tmp_path: Path) -> None:
    """The robot walks j1 from 0 to 3 through configurations where the sphere is in
    the box; the trace, honest without the box, claims those free."""
    chain = _arm1(axis)
    honest = _run(_spec(chain, ARM1_SPACE, [], [0.0, 0.0], [3.0, 0.0]), tmp_path)
    assert _claim(honest) == "grasped" and inside in _stood_on(honest)
    assert forbidden3(_scene(chain, ARM1_SPACE, [box]), inside) is True  # the lie
    proc, report = _verify(_forged(honest, obstacles=[box]), tmp_path)
    _rejected(proc, report, *want)


# ------------------------------------------------------------------ 3: the grasp side


def test_a_grasp_of_an_object_the_tool_point_misses_is_rejected(tmp_path: Path) -> None:
    """With the overflowing axis, the float tool point of (6, 1) is (-0.495, 0, 0); an
    object there with tolerance 0.01 is 0.07 from the true tool point.  B_T = [(6, 1)]
    (what the float walk finds) and "grasped" there must be refused: the target does
    not grasp."""
    chain = _arm1(("0", "1e154", "1e154"))
    honest = _run(_spec(chain, ARM1_SPACE, [], [0.0, 0.0], [3.0, 0.0], tool=[0.5, 0.0, 0.0]),
                  tmp_path)
    assert _claim(honest) == "grasped" and honest[-1]["grasp"] == [6, 1]
    obj = (-0.4949962483002227, 0.0, 0.0)
    scene = _scene(chain, ARM1_SPACE, [], tool=(0.5, 0.0, 0.0), obj=obj, tol=0.01)
    assert grasps3(scene, (6, 1)) is False
    assert not any(grasps3(scene, r) for r in scene.rows())  # B_T from the object is empty
    forged = _forged(honest, targets={"object": list(obj), "tolerance": 0.01})
    proc, report = _verify(forged, tmp_path)
    _rejected(proc, report, ("ground-truth", "grasp-target"))


# ------------------------------------------------------------------ 4: no internal error


def test_an_axis_whose_square_overflows_is_judged(tmp_path: Path) -> None:
    """``0 1e200 0`` is the unit axis (0, 1, 0): an honest trace (a far box) is
    ACCEPTED, exit 0, and the same trace with the floor box in its header is
    REJECTED; neither is an internal error."""
    chain = _arm1(("0", "1e200", "0"))
    honest = _run(_spec(chain, ARM1_SPACE, [FAR], [0.0, 0.0], [3.0, 0.0]), tmp_path)
    assert _claim(honest) == "grasped"
    scene = _scene(chain, ARM1_SPACE, [FAR])
    assert not any(forbidden3(scene, p) for p in _stood_on(honest))
    proc, report = _verify(honest, tmp_path, "honest.jsonl")
    _accepted(proc, report)
    # with the floor: j1 = 1 … 2.5 puts the sphere below z = -0.3 (exactly, as for (0,1,0))
    assert forbidden3(_scene(chain, ARM1_SPACE, [FLOOR]), (2, 1)) is True
    proc, report = _verify(_forged(honest, obstacles=[FAR, FLOOR]), tmp_path)
    _rejected(proc, report, TRAJECTORY, MISSES)


@pytest.mark.parametrize("extreme, plain, top", [
    ("0 1e154 1e154", "0 1 1", -0.3),  # case 1's axis
    ("0 3e-162 3e-162", "0 1 1", -0.3),  # case 2's
    ("0 1e200 0", "0 1 0", -0.3),  # case 4's
    ("1e-170 1e-170 1e-170", "1 1 1", -0.19),  # squares that vanish: "the zero vector"
])
def test_an_honest_trace_stays_accepted_under_the_same_axis_written_extreme(
        extreme: str, plain: str, top: float, tmp_path: Path) -> None:
    """An axis is divided by its exact length, so ``0 1e154 1e154`` is the axis
    ``0 1 1``.  The producer's run with the plain axis above a floor box at z = ``top``
    (its readings report points in the box) stays an honest trace when the header's
    URDF writes the axis the extreme way, and must still be ACCEPTED: judged, not
    refused, not crashed on."""
    x, y, z = plain.split()
    chain = _arm1((x, y, z))
    floor = {"box": {"lower": [-1.0, -1.0, -1.0], "upper": [1.0, 1.0, top]}}
    run = _run(_spec(chain, ARM1_SPACE, [floor], [0.0, 0.0], [3.0, 0.0]), tmp_path)
    assert any(r["type"] == "sense" and r["forbidden"] for r in run)
    text = chain.urdf()
    assert text.count(f'<axis xyz="{plain}"/>') == 1
    proc, report = _verify(_with_urdf(run, text.replace(f'<axis xyz="{plain}"/>',
                                                       f'<axis xyz="{extreme}"/>')), tmp_path)
    _accepted(proc, report)


def test_an_origin_whose_square_overflows_is_judged(tmp_path: Path) -> None:
    """A further hole: a joint origin 1.5e154 away (on a link without primitives)
    made the verifier square its float scale (OverflowError, exit 3) for an honest
    trace; it must be ACCEPTED."""
    chain = Chain({"base": (), "l1": (Prim("sphere", ("0.05",), ("0.5", "0", "0")),),
                   "l2": ()},
                  (Joint("j1", "revolute", "base", "l1", axis=("0", "0", "1"),
                         limits=("0", "3")),
                   Joint("j2", "revolute", "l1", "l2", xyz=("0", "0", "1.5e154"),
                         axis=("0", "0", "1"), limits=("-1", "1"))))
    far = {"sphere": {"center": [0.0, 0.0, 5.0], "radius": 0.1}}
    honest = _run(_spec(chain, ARM1_SPACE, [far], [0.0, 0.0], [3.0, 0.0]), tmp_path)
    assert _claim(honest) == "grasped"
    proc, report = _verify(honest, tmp_path, "honest.jsonl")
    _accepted(proc, report)


# ------------------------------------------------------------------ 5: the rpy margin


def test_a_reading_that_calls_a_forbidden_point_free_is_rejected(tmp_path: Path) -> None:
    """At j1 = 0 the sphere on the 1e10+0.3 yaw meets the obstacle by 2e-7 (and misses
    its float image by 5.6e-7).  The run without the obstacle walks there and grasps;
    with the obstacle in the header its first reading calls (0, 1) free: REJECTED."""
    chain = _rpy_chain()
    honest = _run(_spec(chain, RPY_SPACE, [], [1.0, 0.0], [0.0, 0.0]), tmp_path)
    assert _claim(honest) == "grasped" and honest[-1]["grasp"] == [0, 1]
    assert forbidden3(_scene(chain, RPY_SPACE, [RPY_SPHERE]), (0, 1)) is True
    proc, report = _verify(_forged(honest, obstacles=[RPY_SPHERE]), tmp_path)
    _rejected(proc, report, MISSES, TRAJECTORY)


def test_the_honest_run_beside_the_1e10_yaw_is_accepted(tmp_path: Path) -> None:
    """The producer's own run of the scene with the obstacle: its first reading must
    report the target (0, 1) forbidden (it is), so it cannot grasp, and the verifier
    accepts that.  (The unfixed producer's float pass wrote FREE there.)"""
    chain = _rpy_chain()
    scene = _scene(chain, RPY_SPACE, [RPY_SPHERE])
    assert [r for r in scene.rows() if forbidden3(scene, r)] == [(0, 0), (0, 1), (0, 2)]
    run = _run(_spec(chain, RPY_SPACE, [RPY_SPHERE], [1.0, 0.0], [0.0, 0.0]), tmp_path)
    first = next(r for r in run if r["type"] == "sense")
    assert [0, 1] in first["forbidden"], (
        f"the producer's first reading at {first['at']} reports {first['forbidden']} "
        "forbidden; the exact model forbids (0, 0), (0, 1), (0, 2)")
    assert _claim(run) == "cannot-grasp"
    proc, report = _verify(run, tmp_path)
    _accepted(proc, report)


# ------------------------------------------------------------------ the mimic refusal


@pytest.mark.parametrize("mimic", [
    ("1e301", "0"),
    ("1", "-1e301"),
    ("1e200", "0", "1e200", "0"),  # composed: 1e400
], ids=["multiplier", "offset", "composed"])
def test_a_mimic_rule_beyond_1e300_is_rejected_at_the_header(mimic: tuple[str, ...],
                                                             tmp_path: Path) -> None:
    """A header whose URDF holds such a rule is refused as a header fault (exit 1, a
    ``format`` violation with check ``header`` saying 'beyond the numbers judged', in
    one line), never an internal error; the same trace with the rule at 1 is accepted."""
    legal = ("1", "0") if len(mimic) == 2 else ("1", "0", "1", "0")
    chain = _arm1(("0", "0", "1"), legal)
    honest = _run(_spec(chain, ARM1_SPACE, [], [0.0, 0.0], [3.0, 0.0]), tmp_path)
    proc, report = _verify(honest, tmp_path, "honest.jsonl")
    _accepted(proc, report)
    beyond = _arm1(("0", "0", "1"), mimic)
    assert beyond.beyond_mimic_range()
    proc, report = _verify(_with_urdf(honest, beyond.urdf()), tmp_path)
    _rejected(proc, report, ("format", "header"))
    msgs = [v["message"] for v in report["violations"]
            if (v["invariant"], v["check"]) == ("format", "header")]
    assert any("beyond the numbers judged" in m for m in msgs), msgs
    assert all("\n" not in m for m in msgs)
    # the plain output: the status on one line, the refusal on one line of stderr
    plain = verify_cli(str(tmp_path / "trace.jsonl"))
    assert plain.returncode == 1 and len(plain.stdout.strip().splitlines()) == 1
    assert plain.stdout.startswith("REJECTED")
    assert "Traceback" not in plain.stderr
    assert any("format at header" in ln and "beyond the numbers judged" in ln
               for ln in plain.stderr.splitlines()), plain.stderr
