"""Benchmark the reference run on every built-in scenario.

    python benchmarks/run_bench.py            # table on stdout, results in benchmarks/results/
    python benchmarks/run_bench.py --naive    # also time the naive pure-Python yardstick

Per scenario (each in its own process, so peak memory is its own): wall time of the
run, peak resident memory (ru_maxrss, including the ~30 MB of Python and NumPy), moves,
path changes, sensor calls, plans, trace size, and moves / omniscient shortest moves
(the shortest truly free path from q0 to the nearest reachable target, found with
full knowledge: campaigns/baselines.py's dense breadth-first search for lattices up to
5e6 points, else the reference planner given the true world as its known set).
Figures are written to ``benchmarks/results/reference.md`` together with the command
and the machine.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterator
from collections.abc import Set as AbstractSet
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import graspcert  # noqa: E402
from graspcert import scenarios  # noqa: E402
from graspcert.campaigns.baselines import omniscient  # noqa: E402
from graspcert.reference.planner import AStarPlanner  # noqa: E402
from graspcert.reference.planner import Path as PlanPath  # noqa: E402
from graspcert.reference.scenario import Scenario  # noqa: E402

DENSE_LIMIT = 5_000_000


class _TrueForbidden(AbstractSet[int]):
    """The whole true forbidden set, evaluated lazily point by point (cached)."""

    def __init__(self, sc: Scenario) -> None:
        self.sc = sc
        self.cache: dict[int, bool] = {}

    def __contains__(self, f: object) -> bool:
        assert isinstance(f, int)
        v = self.cache.get(f)
        if v is None:
            p = np.array([self.sc.lattice.unflat(f)], dtype=np.int64)
            v = self.cache[f] = bool(self.sc.world.forbidden(p)[0])
        return v

    def __iter__(self) -> Iterator[int]:
        raise NotImplementedError

    def __len__(self) -> int:
        raise NotImplementedError


def omniscient_shortest(sc: Scenario) -> int | None:
    if sc.lattice.size <= DENSE_LIMIT:
        return omniscient(sc, DENSE_LIMIT).moves
    planner = AStarPlanner(sc.lattice)
    best = None
    truth = _TrueForbidden(sc)
    for t in sc.targets:
        res = planner.plan(sc.q0, t, truth)  # type: ignore[arg-type]
        if isinstance(res, PlanPath):
            n = len(res.points) - 1
            best = n if best is None else min(best, n)
    return best


def one(name: str, naive: bool) -> dict[str, Any]:
    sc = graspcert.load_scenario(name)
    with tempfile.TemporaryDirectory() as d:
        trace = Path(d) / "t.jsonl"
        t0 = time.perf_counter()
        res = graspcert.run(sc, trace)
        wall = time.perf_counter() - t0
        size = trace.stat().st_size
    peak_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    c = res.counts
    row: dict[str, Any] = {
        "scenario": name, "points": sc.lattice.size, "claim": res.claim,
        "wall_s": wall, "peak_mb": peak_mb, "moves": c.moves, "path_changes": c.path_changes,
        "sensor_calls": c.sensor_calls, "plans": c.plans, "trace_kb": size / 1024,
    }
    if res.claim == "grasped":
        best = omniscient_shortest(sc)
        row["omniscient_moves"] = best
        row["moves_ratio"] = c.moves / best if best else None
    if naive:
        from benchmarks.naive import naive_run

        nr = naive_run(sc, budget_s=300)
        row["naive_s"] = nr.seconds
        row["naive_claim"] = nr.claim
        row["naive_path_changes"] = nr.path_changes
    return row


def baseline_mb() -> float:
    out = subprocess.run([sys.executable, "-c",
                          "import resource, numpy, graspcert; "
                          "print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)"],
                         capture_output=True, text=True, check=True, cwd=ROOT)
    return int(out.stdout) / 1024


def table(rows: list[dict[str, Any]], naive: bool) -> str:
    head = ["scenario", "lattice points", "claim", "wall s", "peak MB", "moves", "path changes",
            "sensor calls", "plans", "trace KB", "moves / omniscient"]
    if naive:
        head += ["naive s", "naive path changes", "naive / reference"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        ratio = r.get("moves_ratio")
        cells = [r["scenario"], f"{r['points']:,}", r["claim"], f"{r['wall_s']:.2f}",
                 f"{r['peak_mb']:.0f}", str(r["moves"]), str(r["path_changes"]),
                 str(r["sensor_calls"]), str(r["plans"]), f"{r['trace_kb']:.0f}",
                 "n/a (no grasp)" if r["claim"] != "grasped" else
                 f"{r['moves']}/{r['omniscient_moves']} = {ratio:.2f}"]
        if naive:
            timeout = " (stopped)" if r["naive_claim"] == "timeout" else ""
            cells += [f"{r['naive_s']:.1f}{timeout}", str(r["naive_path_changes"]),
                      f"{r['naive_s'] / r['wall_s']:.1f}×"]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--naive", action="store_true", help="also run the naive yardstick")
    ap.add_argument("--one", help=argparse.SUPPRESS)
    ap.add_argument("--only", nargs="*", help="scenario names (default: all built-ins)")
    a = ap.parse_args()
    if a.one:
        print(json.dumps(one(a.one, a.naive)))
        return 0
    rows = []
    for name in a.only or scenarios.names():
        out = subprocess.run([sys.executable, __file__, "--one", name]
                             + (["--naive"] if a.naive else []),
                             capture_output=True, text=True, check=True, cwd=ROOT)
        rows.append(json.loads(out.stdout))
        print(f"  {name}: {rows[-1]['wall_s']:.2f} s", file=sys.stderr)
    cmd = " ".join(["python benchmarks/run_bench.py", *sys.argv[1:]])
    text = "\n".join([
        "# Reference run benchmark",
        "",
        f"Command: `{cmd}`  ",
        f"Machine: {platform.machine()}, {os.cpu_count()} cores, "
        f"Python {platform.python_version()}, "
        f"NumPy {np.__version__}  ",
        f"Date: {time.strftime('%Y-%m-%d')}  ",
        f"Peak MB is the process's maximum resident set; Python with NumPy and graspcert "
        f"imported and nothing run is {baseline_mb():.0f} MB.",
        "",
        table(rows, a.naive),
        "",
    ])
    print(text)
    res_dir = ROOT / "benchmarks" / "results"
    res_dir.mkdir(exist_ok=True)
    (res_dir / ("reference-naive.md" if a.naive else "reference.md")).write_text(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

