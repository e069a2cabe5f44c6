"""Benchmark collision meshes in the spatial world, side by side with primitive bodies.

    python benchmarks/mesh_world_bench.py            # print
    python benchmarks/mesh_world_bench.py --write    # and write benchmarks/results/mesh-world.md

Two pairs of scenes, each the same task with the arm as graspcert's built-in (spheres,
boxes and cylinders) and as its vendor ships it (example-robot-data's URDF, collision
meshes and SRDF; the ``robots`` extra): ``panda-shelf`` against ``panda-vendor-shelf``
and ``ur5-enclosed`` against ``ur5-vendor-wall`` (a different scene: only the arm's
figures compare).  For each: the triangles of the arm's meshes; one sensor call at the
start (``SpatialArmWorld.forbidden`` on the sensor ball, the least CPU time of 3); how
many (configuration, mesh pair) entries the float pass judged in that call, per CPU
second, and the share it left to the exact path; then a whole run (``graspcert run``)
and its verification with ground truth (``graspcert-verify``), each in a child process
of its own, as child CPU seconds (``resource.getrusage``), with the verifier's verdict
and how many configurations its exact path decided (and left undecided).
"""

from __future__ import annotations

import argparse
import json
import os
import re
import resource
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from benchmarks.cpu import best, machine, publish  # noqa: E402
from graspcert.reference.scenario import load  # noqa: E402
from graspcert.reference.spatial import SpatialArmWorld  # noqa: E402

PAIRS = [("panda-shelf", "panda-vendor-shelf"), ("ur5-enclosed", "ur5-vendor-wall")]
OUT = ROOT / "benchmarks" / "results" / "mesh-world.md"


def child_cpu(args: list[str]) -> tuple[float, str]:
    """CPU seconds (user + system) of one child process, and its standard output."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    r = subprocess.run(args, capture_output=True, text=True, env=env, check=False)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if r.returncode != 0:
        raise SystemExit(f"{' '.join(args)} failed ({r.returncode}): {r.stderr.strip()}")
    return (after.ru_utime - before.ru_utime + after.ru_stime - before.ru_stime), r.stdout


def scene_row(name: str, folder: Path) -> list[str]:
    sc = load(str(ROOT / "scenarios" / f"{name}.toml"))
    w = sc.world
    assert isinstance(w, SpatialArmWorld)
    tris = sum(len(b.mesh.tri) for b in w._bodies if b.mesh is not None)
    size = np.array(sc.lattice.points)
    pts = np.array(sc.q0)[None] + sc.stencil
    pts = pts[((pts >= 0) & (pts < size)).all(axis=1)]
    w.forbidden(pts)  # warm
    e0, o0 = w.mesh_entries, w.mesh_open
    cpu = best(lambda: w.forbidden(pts), 3)
    entries = (w.mesh_entries - e0) // 3
    opened = (w.mesh_open - o0) // 3
    trace = folder / f"{name}.jsonl"
    run_cpu, _ = child_cpu([sys.executable, "-m", "graspcert", "run", name, "-o", str(trace),
                            "--force"])
    ver_cpu, out = child_cpu([sys.executable, "-m", "graspcert.verifier", "--json", str(trace)])
    report = json.loads(out.splitlines()[0])
    exact = next((m.group(1) for n in report["notes"]
                  if (m := re.search(r"exact path decided (\d+, undecided \d+)", n))), "–")
    rate = f"{entries / cpu:,.0f}" if entries and cpu > 0 else "–"
    share = f"{opened / entries:.4f}" if entries else "–"
    return [f"| {name} | {tris:,} | {len(pts):,} | {cpu * 1000:.1f} | {entries:,} | {rate} "
            f"| {share} | {run_cpu:.1f} | {ver_cpu:.1f} | {ver_cpu / run_cpu:.2f} "
            f"| {report['status']}; exact path decided {exact} |"]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
    ap.add_argument("--write", action="store_true", help=f"write {OUT.relative_to(ROOT)}")
    a = ap.parse_args()
    lines = ["# Collision meshes against primitive bodies", "",
             "`python benchmarks/mesh_world_bench.py --write`. " + machine(), "",
             "| scene | triangles | sensor ball | sensor call (CPU ms) | mesh entries "
             "| entries per CPU s | left to exact | run (CPU s) | verify (CPU s) "
             "| verify / run | verifier |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    with tempfile.TemporaryDirectory() as tmp:
        for pair in PAIRS:
            for name in pair:
                lines += scene_row(name, Path(tmp))
    publish(lines, OUT, a.write)


if __name__ == "__main__":
    main()
