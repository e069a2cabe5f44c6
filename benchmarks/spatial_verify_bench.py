"""Benchmark the verifier's ground truth for the urdf world (verifier/world/urdf.py).

    python benchmarks/spatial_verify_bench.py
    python benchmarks/spatial_verify_bench.py --repeat 5 --tolerance 0.01

On the built-in Panda (read from its file with the verifier's own parser), among two
boxes and a sphere, with self-collision: CPU seconds (``benchmarks.cpu.best``) of
``SpatialWorld.classify`` on 1,000 random configurations and on a sensor ball of about
1,000 (the lattice offsets of squared length at most 4 round a centre), once with the
cover's by-construction pairs allowed (so that many configurations are free and every
pair is judged) and once without (every configuration is forbidden; the pass stops at
each one's first meeting pair).  Then ``grasp_walk`` on a 16^7 lattice for a few
tolerances, with the number of grasps found.  Figures are printed, nothing written.
"""

from __future__ import annotations

import argparse
import itertools
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from benchmarks.cpu import best  # noqa: E402
from graspcert.verifier.lattice import Lattice  # noqa: E402
from graspcert.verifier.world.urdf import SpatialWorld  # noqa: E402
from graspcert.verifier.world.urdf_grasps import grasp_walk  # noqa: E402
from graspcert.verifier.world.urdf_reader import parse_urdf  # noqa: E402

PANDA = ROOT / "reference" / "robots" / "panda.urdf"
# pairs of the Panda's cover that meet by construction (tests/verifier/test_spatial.py)
BY_CONSTRUCTION = [("panda_link0", "panda_link2"), ("panda_link2", "panda_link4"),
                   ("panda_link3", "panda_link5"), ("panda_link5", "panda_link7"),
                   ("panda_hand", "panda_link7"), ("panda_leftfinger", "panda_rightfinger")]
BOXES = [((0.3, -0.2, 0.0), (0.5, 0.2, 0.4)), ((-0.5, 0.4, 0.2), (-0.2, 0.7, 0.6))]
SPHERES = [((0.4, 0.3, 0.5), 0.08)]


def ball_offsets(n: int) -> np.ndarray:
    """Lattice offsets d with sum d_i^2 <= 4 (about 1,000 in 7 dimensions)."""
    out = [d for d in itertools.product(range(-2, 3), repeat=n) if sum(x * x for x in d) <= 4]
    return np.array(out, dtype=np.int64)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--tolerance", type=float, action="append",
                    help="grasp tolerances to walk (default 0.01 and 0.03)")
    args = ap.parse_args()
    arm = parse_urdf(PANDA.read_text(), "panda_link0", "panda_hand_tcp")
    lo = tuple(j.limits[0] for j in arm.joints if j.limits)
    hi = tuple(j.limits[1] for j in arm.joints if j.limits)
    lat = Lattice(lo, hi, (16,) * 7, "axis")
    rows = np.random.default_rng(0).integers(0, 16, (1000, 7))
    offs = ball_offsets(7)
    ball = np.clip(np.full(7, 8) + offs, 0, 15)
    print(f"panda: {len(arm.bodies)} primitives, lattice 16^7, {len(BOXES)} boxes, "
          f"{len(SPHERES)} sphere, self-collision")
    for label, allowed in (("by-construction pairs allowed", BY_CONSTRUCTION),
                           ("no pair allowed", [])):
        w = SpatialWorld(arm, lat, tool=(0.0, 0.0, 0.0), boxes=BOXES, spheres=SPHERES,
                         self_collision=True, allowed_pairs=[frozenset(p) for p in allowed])
        for what, batch in (("1,000 random", rows), (f"ball of {len(ball)}", ball)):
            got = w.classify(batch)
            cpu = best(lambda b=batch, w=w: w.classify(b), args.repeat)
            counts = np.bincount(got, minlength=3)
            print(f"  classify {what:>14}, {label:>30}: {cpu * 1e3:7.1f} ms CPU "
                  f"(free {counts[0]}, forbidden {counts[1]}, unsure {counts[2]})")
        print(f"    {w.describe()}")
    w = SpatialWorld(arm, lat, tool=(0.0, 0.0, 0.0), boxes=BOXES, spheres=SPHERES,
                     self_collision=True, allowed_pairs=[])
    for tol in args.tolerance or [0.01, 0.03]:
        obj = (0.45, 0.0, 0.55)
        sure, maybe = grasp_walk(w, lat, obj, tol)
        cpu = best(lambda t=tol, o=obj: grasp_walk(w, lat, o, t), args.repeat)
        print(f"  grasp_walk 16^7, object {obj}, tolerance {tol}: {cpu:6.2f} s CPU, "
              f"{len(sure)} grasps ({len(maybe) - len(sure)} undecided)")
    print(f"    {w.describe()}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
