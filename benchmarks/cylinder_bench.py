"""What a cylinder obstacle costs: its float pass is by the box and capsule round it and
a box in it (docs/spatial.md, "Cylinder obstacles"), and a configuration near its curved
side or rim is judged by the exact path.

    python benchmarks/cylinder_bench.py                 # writes benchmarks/results/cylinders.md
    python benchmarks/cylinder_bench.py --repeat 1 --no-write

The built-in ``ur5-bottles`` (a board, three solid cylinders, a mesh stone) is judged at
every lattice point (7,644) twice, side by side in one process: as written, and with
each cylinder replaced by the box of the same pose that holds it (sizes 2r, 2r, length),
which the float pass decides.  Per variant: the CPU seconds (``time.process_time``, the
least of ``--repeat`` rounds, the variants taken in turn) of the producer's
``forbidden`` and of the verifier's ``classify`` over every point, the points sent to
the exact path, and how many points are forbidden (the box, a superset, forbids more).
"""

from __future__ import annotations

import argparse
import copy
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import graspcert  # noqa: E402
from benchmarks.cpu import best_of_each, machine, publish  # noqa: E402  (before NumPy)
from graspcert import scenarios  # noqa: E402
from tests.support.agree import verifier_world  # noqa: E402


def _as_boxes(data: dict[str, object]) -> dict[str, object]:
    out = copy.deepcopy(data)
    obstacles = out["obstacles"]
    assert isinstance(obstacles, list)
    for i, ob in enumerate(obstacles):
        if "cylinder" in ob:
            c = ob["cylinder"]
            r = c["radius"]
            obstacles[i] = {"box": {"size": [2 * r, 2 * r, c["length"]], "pose": c["pose"]}}
    return out


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0] if __doc__ else None)
    p.add_argument("--repeat", type=int, default=3)
    p.add_argument("--no-write", action="store_true")
    a = p.parse_args(argv)
    import tomllib

    import numpy as np  # after benchmarks.cpu has set the BLAS threads

    path = scenarios.path("ur5-bottles")
    data = tomllib.loads(path.read_text("utf-8"))
    data["obstacles"][-1]["mesh"]["file"] = str(path.parent / "ur5-bottles-stone.obj")
    variants = {"cylinders": graspcert.scenario_from_dict(data),
                "bounding boxes": graspcert.scenario_from_dict(_as_boxes(data))}
    sc0 = variants["cylinders"]
    rows = np.array(np.meshgrid(*(range(n) for n in sc0.lattice.points), indexing="ij"),
                    dtype=np.int64).reshape(sc0.lattice.dim, -1).T
    worlds = {k: verifier_world(sc)[0] for k, sc in variants.items()}
    fns = {}
    for k, sc in variants.items():
        fns[f"{k}: producer"] = (lambda s=sc: s.world.forbidden(rows))
        fns[f"{k}: verifier"] = (lambda w=worlds[k]: w.classify(rows))
    cpu = best_of_each(fns, a.repeat)
    lines = ["# Cylinder obstacles: CPU seconds\n",
             f"Made by `python benchmarks/cylinder_bench.py --repeat {a.repeat}`: the "
             f"built-in ur5-bottles judged at all {len(rows):,} lattice points, as written "
             "and with each cylinder replaced by its bounding box (least of the rounds, "
             f"variants in turn). {machine()}\n",
             "| obstacles | producer CPU s | verifier CPU s | producer exact-path points "
             "| forbidden points |", "|---|---|---|---|---|"]
    for k, sc in variants.items():
        before = sc.world.exact_decided
        forbidden = int(sc.world.forbidden(rows).sum())
        exact = sc.world.exact_decided - before
        lines.append(f"| {k} | {cpu[f'{k}: producer']:.3f} | {cpu[f'{k}: verifier']:.3f} "
                     f"| {exact:,} | {forbidden:,} |")
    ratio_p = cpu["cylinders: producer"] / max(cpu["bounding boxes: producer"], 1e-9)
    ratio_v = cpu["cylinders: verifier"] / max(cpu["bounding boxes: verifier"], 1e-9)
    lines.append(f"\nCylinders / bounding boxes: producer {ratio_p:.1f}×, verifier "
                 f"{ratio_v:.1f}×.")
    publish(lines, ROOT / "benchmarks" / "results" / "cylinders.md", not a.no_write)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
