"""Problem sets as a benchmark: families of MoveIt scenes and requests of this project's
own making, imported with ``graspcert import-problems`` and run as campaigns.

    python benchmarks/problem_sets.py                  # 3 families x 12 problems; results file
    python benchmarks/problem_sets.py --count 4 --no-write

Three families of problems for the built-in UR5 on the lattice of ``ur5-enclosed``,
written as a benchmark suite ships them (``sceneNNNN.yaml`` PlanningScene messages,
``requestNNNN.yaml`` MotionPlanRequest messages), from a seeded random generator:

* ``crate``: the crate of ``ur5-enclosed`` whose six plates are each turned by up to
  ``--turn`` radians about a random axis (boxes at a pose), a joint goal anywhere;
* ``pillars``: three to six boxes standing at random, turned about z, and a sphere,
  a joint goal anywhere;
* ``bottles``: a board, three to five bottles standing on it (solid cylinders, a few
  leaning) and a stone (a closed mesh, an octahedron stretched at random and turned),
  a joint goal anywhere.

Per family: the share of runs grasped and proved impossible (cannot-grasp), the
medians of the moves against the omniscient shortest path (over grasped runs), of the
path changes, and of the CPU seconds of the run and of its verification (the campaign's
``cpu_s`` and ``verify_cpu_s``, both measured in the worker), beside the published
planners' success rates a reader may hold next to them: every answer here is
certified, and the world is unknown to the robot.  Results go to
``benchmarks/results/problem-sets.md`` with the command.
"""

from __future__ import annotations

import argparse
import csv
import math
import random
import statistics
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from graspcert.campaigns import driver  # noqa: E402
from graspcert.campaigns.spec import load  # noqa: E402
from graspcert.cli import main as graspcert_main  # noqa: E402

JOINTS = ["shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint", "wrist_1_joint",
          "wrist_2_joint", "wrist_3_joint"]
LOWER = [0.0, -1.5, 0.3, -2.4, -1.8, -0.3]
UPPER = [3.6, -0.3, 1.5, -1.2, -1.2, 0.3]
START = [0.0, -0.9, 0.9, -2.4, -1.8, -0.3]
CRATE = [((0.16, -0.45, -0.1), (0.18, 0.45, 0.6)), ((0.93, -0.45, -0.1), (0.95, 0.45, 0.6)),
         ((0.16, -0.45, -0.1), (0.95, -0.43, 0.6)), ((0.16, 0.43, -0.1), (0.95, 0.45, 0.6)),
         ((0.16, -0.45, -0.1), (0.95, 0.45, -0.08)), ((0.16, -0.45, 0.58), (0.95, 0.45, 0.6))]


def _quat(axis: tuple[float, float, float], angle: float) -> tuple[float, float, float, float]:
    """x, y, z, w of a turn about ``axis`` (rounded to 7 digits, as a file holds it)."""
    n = math.sqrt(sum(a * a for a in axis)) or 1.0
    s = math.sin(angle / 2)
    x, y, z = (round(a / n * s, 7) for a in axis)
    return x, y, z, round(math.cos(angle / 2), 7)


def _box(ident: str, size: tuple[float, ...], at: tuple[float, ...],
         q: tuple[float, float, float, float]) -> str:
    return (f"    - id: {ident}\n      header: {{frame_id: base_link}}\n"
            f"      primitives: [{{type: 1, dimensions: [{size[0]}, {size[1]}, {size[2]}]}}]\n"
            f"      primitive_poses: [{{position: {{x: {at[0]}, y: {at[1]}, z: {at[2]}}}, "
            f"orientation: {{x: {q[0]}, y: {q[1]}, z: {q[2]}, w: {q[3]}}}}}]\n")


def _cylinder(ident: str, height: float, radius: float, at: tuple[float, ...],
              q: tuple[float, float, float, float]) -> str:
    return (f"    - id: {ident}\n      header: {{frame_id: base_link}}\n"
            f"      primitives: [{{type: 3, dimensions: [{height}, {radius}]}}]\n"
            f"      primitive_poses: [{{position: {{x: {at[0]}, y: {at[1]}, z: {at[2]}}}, "
            f"orientation: {{x: {q[0]}, y: {q[1]}, z: {q[2]}, w: {q[3]}}}}}]\n")


OCTAHEDRON = ([(1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)],
              [(0, 2, 4), (2, 1, 4), (1, 3, 4), (3, 0, 4), (2, 0, 5), (1, 2, 5), (3, 1, 5),
               (0, 3, 5)])


def _stone(ident: str, half: tuple[float, ...], at: tuple[float, ...],
           q: tuple[float, float, float, float]) -> str:
    verts = ", ".join(f"{{x: {v[0] * half[0]}, y: {v[1] * half[1]}, z: {v[2] * half[2]}}}"
                      for v in OCTAHEDRON[0])
    tris = ", ".join(f"{{vertex_indices: [{a}, {b}, {c}]}}" for a, b, c in OCTAHEDRON[1])
    return (f"    - id: {ident}\n      header: {{frame_id: base_link}}\n"
            f"      meshes: [{{vertices: [{verts}], triangles: [{tris}]}}]\n"
            f"      mesh_poses: [{{position: {{x: {at[0]}, y: {at[1]}, z: {at[2]}}}, "
            f"orientation: {{x: {q[0]}, y: {q[1]}, z: {q[2]}, w: {q[3]}}}}}]\n")


def _scene(objects: str) -> str:
    return f"name: generated\nworld:\n  collision_objects:\n{objects}"


def _request(goal: list[float]) -> str:
    joints = ", ".join(f"{{joint_name: {j}, position: {v}}}" for j, v in zip(JOINTS, goal,
                                                                            strict=True))
    return (f"start_state:\n  joint_state:\n    name: [{', '.join(JOINTS)}]\n"
            f"    position: [{', '.join(map(str, START))}]\n"
            f"goal_constraints:\n  - joint_constraints: [{joints}]\n")


def write_family(folder: Path, family: str, count: int, rng: random.Random,
                 turn: float) -> None:
    folder.mkdir(parents=True)
    for k in range(1, count + 1):
        objects = ""
        if family == "crate":
            for i, (lo, hi) in enumerate(CRATE):
                axis = (rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1))
                size = tuple(round(b - a, 4) for a, b in zip(lo, hi, strict=True))
                at = tuple(round((a + b) / 2, 4) for a, b in zip(lo, hi, strict=True))
                objects += _box(f"plate{i}", size, at, _quat(axis, rng.uniform(-turn, turn)))
        elif family == "bottles":
            objects += _box("board", (0.5, 0.9, 0.02), (0.6, 0.0, 0.1), (0.0, 0.0, 0.0, 1.0))
            for i in range(rng.randint(3, 5)):
                at = (round(rng.uniform(0.4, 0.8), 3), round(rng.uniform(-0.4, 0.4), 3), 0.235)
                lean = _quat((rng.uniform(-1, 1), rng.uniform(-1, 1), 0.0),
                             rng.uniform(0.0, 0.2))
                objects += _cylinder(f"bottle{i}", 0.25, 0.035, at, lean)
            half = tuple(round(rng.uniform(0.04, 0.1), 3) for _ in range(3))
            at = (round(rng.uniform(0.4, 0.8), 3), round(rng.uniform(-0.4, 0.4), 3), 0.3)
            axis = (rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1))
            objects += _stone("stone", half, at, _quat(axis, rng.uniform(-math.pi, math.pi)))
        else:
            for i in range(rng.randint(3, 6)):
                at = (round(rng.uniform(0.2, 0.9), 3), round(rng.uniform(-0.6, 0.6), 3), 0.3)
                objects += _box(f"pillar{i}", (0.08, 0.08, 0.6), at,
                                _quat((0.0, 0.0, 1.0), rng.uniform(-math.pi, math.pi)))
            bx, by = round(rng.uniform(0.3, 0.8), 3), round(rng.uniform(-0.5, 0.5), 3)
            objects += (f"    - id: ball\n      header: {{frame_id: base_link}}\n"
                        "      primitives: [{type: 2, dimensions: [0.07]}]\n"
                        f"      primitive_poses: [{{position: {{x: {bx}, y: {by}, z: 0.5}}}}]\n")
        goal = [round(rng.uniform(lo, hi), 3) for lo, hi in zip(LOWER, UPPER, strict=True)]
        (folder / f"scene{k:04d}.yaml").write_text(_scene(objects), encoding="utf-8")
        (folder / f"request{k:04d}.yaml").write_text(_request(goal), encoding="utf-8")


FAMILIES = """The families (the script's docstring): `crate`, the six plates of ur5-enclosed's
crate each turned a little (boxes at a pose); `pillars`, boxes standing at random, turned
about z, and a sphere; `bottles`, a board with three to five solid cylinders on it, some
leaning, and a stone that is a closed mesh. A configuration near a cylinder's curved side
or rim is decided by the exact path (docs/spatial.md, "Cylinder obstacles"); the run's CPU
seconds include it."""


def _median(values: list[float]) -> str:
    return f"{statistics.median(values):.3g}" if values else "—"


def run_family(tmp: Path, family: str, count: int, seed: int, turn: float,
               jobs: int) -> dict[str, str]:
    folder = tmp / family
    write_family(folder, family, count, random.Random(f"{seed}-{family}"), turn)
    imported = tmp / f"{family}-set"
    code = graspcert_main(["import-problems", str(folder), "--robot", "ur5-enclosed", "-o",
                           str(imported)])
    if code != 0:
        raise SystemExit(f"problem_sets: import-problems ended with {code}")
    results = tmp / f"{family}-results"
    driver.run(load(imported / "campaign.toml"), results, jobs=jobs,
               progress=driver.Progress(count, stream=open("/dev/null", "w")))  # noqa: SIM115
    rows = list(csv.DictReader(open(results / "results.csv", encoding="utf-8")))  # noqa: SIM115
    ok = [r for r in rows if r["outcome"] == "ok"]
    grasped = [r for r in ok if r["claim"] == "grasped"]
    ratios = [float(r["moves"]) / float(r["omniscient"]) for r in grasped
              if r["omniscient"] not in ("", None) and float(r["omniscient"]) > 0]
    return {
        "family": family, "runs": str(len(rows)), "ok": str(len(ok)),
        "grasped": f"{len(grasped) / len(rows):.0%}",
        "cannot-grasp": f"{sum(r['claim'] == 'cannot-grasp' for r in ok) / len(rows):.0%}",
        "moves / omniscient": _median(ratios),
        "path changes": _median([float(r["path_changes"]) for r in ok]),
        "CPU s (run)": _median([float(r["cpu_s"]) for r in ok]),
        "CPU s (verify)": _median([float(r["verify_cpu_s"]) for r in ok]),
    }


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0] if __doc__ else None)
    p.add_argument("--count", type=int, default=12, help="problems per family (default 12)")
    p.add_argument("--seed", type=int, default=2026)
    p.add_argument("--turn", type=float, default=0.15,
                   help="the crate plates' largest turn, radians (default 0.15)")
    p.add_argument("--jobs", type=int, default=2)
    p.add_argument("--no-write", action="store_true", help="print only")
    a = p.parse_args(argv)
    with tempfile.TemporaryDirectory(prefix="graspcert-problems-") as tmp:
        table = [run_family(Path(tmp), f, a.count, a.seed, a.turn, a.jobs)
                 for f in ("crate", "pillars", "bottles")]
    head = list(table[0])
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    lines += ["| " + " | ".join(row[h] for h in head) + " |" for row in table]
    text = "\n".join(lines)
    print(text)
    if not a.no_write:
        cmd = "python benchmarks/problem_sets.py" + "".join(
            f" {arg}" for arg in (argv if argv is not None else sys.argv[1:]))
        out = ROOT / "benchmarks" / "results" / "problem-sets.md"
        out.write_text(f"# Problem sets as campaigns\n\nMade by `{cmd}` (seed {a.seed}, "
                       f"{a.count} problems per family, UR5 on the lattice of "
                       "ur5-enclosed; medians; shares of all runs).\n\n" + text + "\n\n"
                       + FAMILIES + "\n", encoding="utf-8")
        print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
