"""Benchmark the URDF arms' forward kinematics, producer and verifier side by side.

    python benchmarks/urdf_fk_bench.py                # 10^4 configurations per arm
    python benchmarks/urdf_fk_bench.py --count 1000

For each built-in arm (``graspcert.reference.urdf.BUILTIN_ARMS``) the same random
configurations (uniform within the joint limits, fixed seed) go through the producer's
batch kinematics (``UrdfArm.primitive_poses``, ``UrdfArm.tip_poses``) and the
verifier's own (``SpatialArm.body_frames``, ``SpatialArm.tip_frame``), in one process;
CPU seconds (``time.process_time``), the least of ``--repeat`` runs.  The largest
difference between the two sides' primitive and tip positions is reported too.
Results go to ``benchmarks/results/urdf-fk.md`` with the command that produced them.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from benchmarks.cpu import best, machine, publish  # noqa: E402
from graspcert.reference import urdf  # noqa: E402
from graspcert.verifier.world.urdf_reader import read_urdf  # noqa: E402


def bench(name: str, count: int, repeat: int) -> dict[str, Any]:
    arm = urdf.builtin_arm(name)
    _, base, tip = urdf.BUILTIN_ARMS[name]
    mine = read_urdf(urdf.builtin_path(name), base, tip, dict(arm.held))
    rng = np.random.default_rng(0)
    lo = np.array([j.limits[0] if j.limits else -np.pi for j in arm.joints])
    hi = np.array([j.limits[1] if j.limits else np.pi for j in arm.joints])
    q = lo + (hi - lo) * rng.random((count, arm.n))
    poses = arm.primitive_poses(q)
    _, trans = mine.body_frames(q)
    tips = arm.tip_poses(q)
    _, tip_t = mine.tip_frame(q)
    diff = max(float(np.max(np.abs(poses[:, :, :3, 3] - trans))),
               float(np.max(np.abs(tips[:, :3, 3] - tip_t))))
    return {
        "arm": name, "joints": arm.n, "primitives": len(arm.primitives),
        "producer_all": best(lambda: arm.primitive_poses(q), repeat),
        "verifier_all": best(lambda: mine.body_frames(q), repeat),
        "producer_tip": best(lambda: arm.tip_poses(q), repeat),
        "verifier_tip": best(lambda: mine.tip_frame(q), repeat),
        "max_diff": diff,
    }


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--count", type=int, default=10_000, help="configurations per arm")
    ap.add_argument("--repeat", type=int, default=7, help="least of N timings (default 7)")
    ap.add_argument("--no-write", action="store_true", help="print only")
    a = ap.parse_args()
    rows = [bench(name, a.count, a.repeat) for name in urdf.BUILTIN_ARMS]
    command = "python benchmarks/urdf_fk_bench.py" + "".join(
        f" {x}" for x in sys.argv[1:])
    lines = [
        "# URDF forward kinematics",
        "",
        f"Command: `{command}`",
        "",
        machine(),
        "",
        f"{a.count:,} random configurations within the joint limits per arm, producer "
        "(`graspcert.reference.urdf`) and verifier (`graspcert.verifier.world.urdf_reader`) "
        "side by "
        f"side in one process; CPU seconds, the least of {a.repeat} runs.",
        "",
        "| arm | joints | primitives | all poses: producer (s) | all poses: verifier (s) "
        "| tip: producer (s) | tip: verifier (s) | largest difference (m) |",
        "|---|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for r in rows:
        lines.append(f"| {r['arm']} | {r['joints']} | {r['primitives']} | "
                     f"{r['producer_all']:.4f} | {r['verifier_all']:.4f} | "
                     f"{r['producer_tip']:.4f} | {r['verifier_tip']:.4f} | "
                     f"{r['max_diff']:.1e} |")
    publish(lines, ROOT / "benchmarks" / "results" / "urdf-fk.md", not a.no_write)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
