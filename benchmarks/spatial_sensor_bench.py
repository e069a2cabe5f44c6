"""Benchmark the producer's spatial world: one sensor call, and the B_T walk.

    python benchmarks/spatial_sensor_bench.py
    python benchmarks/spatial_sensor_bench.py --points 16 --repeat 3 --no-walk

A sensor call is ``SpatialArmWorld.forbidden`` on the sensor ball round a lattice
point (about 1,000 stencil points on a 7-joint Panda lattice), among three obstacles,
without and with self-collision (the cover pairs that meet everywhere allowed; see
docs/urdf.md), for the Panda and the UR5.  The walk is
``SpatialArmWorld.grasp_targets`` on a 16^7 Panda lattice.  CPU seconds
(``time.process_time``), the least of ``--repeat`` runs; printed, not stored.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from benchmarks.cpu import best  # noqa: E402
from graspcert.reference.lattice import Lattice  # noqa: E402
from graspcert.reference.sensor import ball_stencil  # noqa: E402
from graspcert.reference.spatial import (  # noqa: E402
    ObstacleBox,
    ObstacleSphere,
    SpatialArmWorld,
)
from graspcert.reference.urdf import builtin_arm  # noqa: E402

ALLOWED = {
    "panda": [("panda_hand", "panda_link7"), ("panda_leftfinger", "panda_rightfinger"),
              ("panda_link0", "panda_link2"), ("panda_link2", "panda_link4"),
              ("panda_link3", "panda_link5"), ("panda_link5", "panda_link7")],
    "ur5": [("base_link", "upper_arm_link"), ("forearm_link", "wrist_2_link")],
}
BOXES = (ObstacleBox((0.3, -0.2, 0.0), (0.5, 0.2, 0.4)),
         ObstacleBox((-0.8, -0.8, -0.2), (0.8, 0.8, -0.12)))
SPHERES = (ObstacleSphere((0.4, 0.3, 0.5), 0.08),)


def _world(name: str, points: int, self_collision: bool) -> SpatialArmWorld:
    arm = builtin_arm(name)
    lo = tuple(j.limits[0] if j.limits else -3.0 for j in arm.joints)
    hi = tuple(j.limits[1] if j.limits else 3.0 for j in arm.joints)
    lat = Lattice(lo, hi, (points,) * arm.n)
    return SpatialArmWorld(lat, arm, boxes=BOXES, spheres=SPHERES,
                           self_collision=self_collision,
                           allowed_pairs=frozenset(frozenset(p) for p in ALLOWED[name]))


def sensor(name: str, points: int, radius_steps: float, repeat: int) -> None:
    for self_collision in (False, True):
        w = _world(name, points, self_collision)
        lat = w.lattice
        step = max(float(s) for s in lat.steps)
        stencil = ball_stencil(lat, radius_steps * step)
        centre = np.array([p // 2 for p in lat.points], dtype=np.int64)
        y = centre[None, :] + stencil
        y = y[lat.inside_mask(y)]
        seconds = best(lambda w=w, y=y: w.forbidden(y), repeat)  # type: ignore[misc]
        hit = w.forbidden(y)
        print(f"{name:5s} self_collision={self_collision!s:5s}  {len(y):5d} points  "
              f"{1e3 * seconds:7.1f} ms CPU  forbidden {int(hit.sum()):5d}  "
              f"exact configurations {w.exact_decided}")


def walk(points: int) -> None:
    w = _world("panda", points, False)
    obj, tol = (0.45, 0.0, 0.55), 0.03
    t = time.process_time()
    found = w.grasp_targets(obj, tol)
    seconds = time.process_time() - t
    print(f"panda B_T walk on {points}^7 = {w.lattice.size:.3g} points: {len(found)} grasp "
          f"points in {seconds:.2f} s CPU (exact grasp checks {w.exact_grasps})")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--points", type=int, default=16, help="lattice points per joint")
    ap.add_argument("--radius", type=float, default=2.2,
                    help="sensor radius in (largest) lattice steps")
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--no-walk", action="store_true")
    args = ap.parse_args()
    for name in ("panda", "ur5"):
        sensor(name, args.points, args.radius, args.repeat)
    if not args.no_walk:
        walk(args.points)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
