"""Benchmark the spatial (URDF) built-ins: run, B_T, sensor call, verification, memory.

    python benchmarks/spatial_bench.py                 # every urdf built-in; results file
    python benchmarks/spatial_bench.py panda-shelf     # one scenario
    python benchmarks/spatial_bench.py --no-write      # table on stdout only

Per scenario, in a child process of its own (so that its peak resident memory,
ru_maxrss, is its own; it includes ~100 MB of Python, NumPy, python-flint, mpmath and
yourdfpy), all in CPU seconds (``time.process_time``), best of ``--repeat``:

* ``load``: the scenario read and checked, the URDF loaded, B_T formed;
* ``B_T``: the producer's pruned walk for the object's grasps alone
  (``SpatialArmWorld.grasp_targets``), and the verifier's own walk (``grasp_walk``);
* ``sense``: one sensor call at q0: the world judging every lattice point of the
  sensor ball Y(q0) (``forbidden`` on the stencil around q0, clipped to X);
  ``verifier sense``: the verifier's ``classify`` on the same points;
* ``run``: the Algorithm from q0 to its claim, writing the trace;
* ``verify``: the trace checked with ground truth, and with ``--no-world``; their
  difference is what ground truth costs, and ``truth / run`` is its ratio to the
  producer's time (load + run), the aim being at most 0.5.

Results go to ``benchmarks/results/spatial.md`` with the command that produced them.
"""

from __future__ import annotations

import argparse
import json
import platform
import resource
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import numpy as np  # noqa: E402

import graspcert  # noqa: E402
from benchmarks.cpu import best  # noqa: E402
from graspcert import scenarios, verifier  # noqa: E402


def spatial_builtins() -> list[str]:
    out = []
    for name in scenarios.names():
        text = scenarios.path(name).read_text(encoding="utf-8")
        if 'kind = "urdf"' in text:
            out.append(name)
    return out


def measure(name: str, repeat: int) -> dict[str, Any]:
    """Every figure for one scenario (run in the child process)."""
    from graspcert.reference.spatial import SpatialArmWorld
    from graspcert.verifier import world as vw
    from graspcert.verifier.records import type_header
    from graspcert.verifier.world.spec import type_world
    from graspcert.verifier.world.urdf import SpatialWorld
    from graspcert.verifier.world.urdf_grasps import grasp_walk

    out: dict[str, Any] = {"scenario": name}
    sc = graspcert.load_scenario(name)
    out["load"] = best(lambda: graspcert.load_scenario(name), repeat)
    w = sc.world
    assert isinstance(w, SpatialArmWorld)
    lat = sc.lattice
    out["joints"] = lat.dim
    out["lattice"] = lat.size
    out["targets"] = len(sc.targets)
    tspec = sc.spec["targets"]
    with tempfile.TemporaryDirectory() as d:
        trace = Path(d) / "run.jsonl"
        out["run"] = best(lambda: graspcert.run(sc, trace), repeat)
        res = graspcert.run(sc, trace)
        out["claim"] = res.claim
        out["path_changes"] = res.counts.path_changes
        out["with_world"] = best(lambda: verifier.check(trace), repeat)
        out["no_world"] = best(lambda: verifier.check(trace, world=False), repeat)
        report = verifier.check(trace)
        out["verdict"] = "ACCEPTED" if report.accepted else "REJECTED"
        # the verifier's world, from the header of the trace just written
        with trace.open(encoding="utf-8") as f:
            hdr, _ = type_header(json.loads(f.readline()))
    assert hdr is not None and type_world(hdr) is not None
    vworld = vw.build(type_world(hdr), hdr.lattice)
    vlat = hdr.lattice
    ball = np.asarray(sc.stencil, dtype=np.int64) + np.asarray(sc.q0, dtype=np.int64)
    ball = ball[np.all((ball >= 0) & (ball < np.asarray(lat.points)), axis=1)]
    out["ball"] = len(ball)
    out["sense"] = best(lambda: w.forbidden(ball), repeat)
    out["v_sense"] = best(lambda: vworld.classify(ball), repeat)
    if "object" in tspec:
        obj = tuple(tspec["object"])
        tol = tspec["tolerance"]
        out["bt"] = best(lambda: w.grasp_targets(obj, tol), repeat)
        assert isinstance(vworld, SpatialWorld)
        out["v_bt"] = best(lambda: grasp_walk(vworld, vlat, obj, tol), repeat)
    out["peak_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    return out


def row(m: dict[str, Any]) -> str:
    truth = m["with_world"] - m["no_world"]
    producer = m["load"] + m["run"]

    def f(key: str) -> str:
        return f"{m[key]:.3f}" if key in m else "-"

    return (f"| {m['scenario']} | {m['joints']} | {m['lattice']:,} | {m['targets']:,} | "
            f"{m['claim']} ({m['path_changes']} changes) | {f('load')} | {f('bt')} | "
            f"{f('v_bt')} | {m['ball']} | {1000 * m['sense']:.1f} | "
            f"{1000 * m['v_sense']:.1f} | {f('run')} | {f('with_world')} | "
            f"{f('no_world')} | {truth / producer:.2f} | {m['peak_mb']:.0f} | "
            f"{m['verdict']} |")


HEAD = ("| scenario | n | lattice | B_T | claim | load s | B_T s | verifier B_T s | "
        "ball | sense ms | verifier sense ms | run s | verify s | --no-world s | "
        "truth / (load + run) | peak MB | verifier |\n" + "|---" * 17 + "|")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("names", nargs="*", help="scenarios (default: every urdf built-in)")
    ap.add_argument("--repeat", type=int, default=2)
    ap.add_argument("--no-write", action="store_true")
    ap.add_argument("--child", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.child:
        print(json.dumps(measure(args.child, args.repeat)))
        return 0
    names = args.names or spatial_builtins()
    rows = []
    for name in names:
        done = subprocess.run([sys.executable, __file__, "--child", name, "--repeat",
                               str(args.repeat)], capture_output=True, text=True, check=True)
        rows.append(row(json.loads(done.stdout.strip().splitlines()[-1])))
        print(rows[-1], flush=True)
    cmd = "python benchmarks/spatial_bench.py" + (" " + " ".join(args.names)
                                                  if args.names else "")
    text = (f"# Spatial built-ins\n\nCommand: `{cmd}` (CPU seconds, best of {args.repeat}; "
            f"{platform.processor() or platform.machine()}, Python "
            f"{platform.python_version()}).\n\n{HEAD}\n" + "\n".join(rows) + "\n")
    print(text)
    if not args.no_write:
        (ROOT / "benchmarks" / "results" / "spatial.md").write_text(text, encoding="utf-8")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
