"""Benchmark campaigns: throughput with 1 and 2 workers and on Dask, and the
overhead per run against bare loops, side by side in one invocation.

    python benchmarks/campaign_bench.py                 # 2,000 runs; results file
    python benchmarks/campaign_bench.py --runs 200 --no-write

The runs are ``--runs`` scenes of a family (default ``cspace-clutter``, seed 1), each
produced by the reference and checked by the verifier.  Measured, in this order:

* ``bare run loop``: ``graspcert run SCENE -o TRACE`` as a new process per scene (what
  a hand-written shell loop does; no verification), on the first ``--sample`` scenes;
* ``in-process loop``: ``graspcert.run`` then ``graspcert.verifier.check`` per scene in
  one process: the work of a run without any orchestration;
* ``campaign --jobs 1``, ``campaign --jobs 2``, ``campaign --dask local`` (a
  LocalCluster of 2 worker processes): the whole campaign, results and summary
  included.

Per row: runs, wall seconds, runs per second, CPU seconds per run (this process and
its children, ``resource.getrusage``; Dask's worker processes are children of the
LocalCluster, which runs here), and the wall time per run over the in-process loop's
(the campaign's overhead per run; with 2 workers it can be negative).  Results go to
``benchmarks/results/campaign.md`` with the command.
"""

from __future__ import annotations

import argparse
import os
import platform
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from graspcert import verifier  # noqa: E402
from graspcert.api import run  # noqa: E402
from graspcert.campaigns import driver, families  # noqa: E402
from graspcert.campaigns.spec import parse  # noqa: E402
from graspcert.campaigns.toml_out import dumps  # noqa: E402
from graspcert.reference.scenario import parse as parse_scenario  # noqa: E402


def _cpu() -> float:
    me = resource.getrusage(resource.RUSAGE_SELF)
    kids = resource.getrusage(resource.RUSAGE_CHILDREN)
    return me.ru_utime + me.ru_stime + kids.ru_utime + kids.ru_stime


def _measure(name: str, runs: int, fn: Any) -> dict[str, Any]:
    c0, t0 = _cpu(), time.monotonic()
    fn()
    wall, cpu = time.monotonic() - t0, _cpu() - c0
    print(f"{name}: {runs} runs, {wall:.1f} s", file=sys.stderr, flush=True)
    return {"name": name, "runs": runs, "wall": wall, "cpu": cpu}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--runs", type=int, default=2000)
    ap.add_argument("--sample", type=int, default=200,
                    help="scenes for the bare run loop (a process each)")
    ap.add_argument("--family", default="cspace-clutter")
    ap.add_argument("--no-write", action="store_true")
    a = ap.parse_args()
    quiet = open(os.devnull, "w")  # noqa: SIM115 - for the progress lines
    with tempfile.TemporaryDirectory() as d:
        tmp = Path(d)
        scenes = [families.generate(a.family, 1, i) for i in range(a.runs)]
        files = []
        for i, data in enumerate(scenes[:a.sample]):
            f = tmp / f"scene-{i}.toml"
            f.write_text(dumps(data), encoding="utf-8")
            files.append(f)
        exe = [sys.executable, "-m", "graspcert", "run"]

        def bare() -> None:
            for i, f in enumerate(files):
                subprocess.run([*exe, str(f), "-o", str(tmp / f"bare-{i}.jsonl")], check=True,
                               stdout=subprocess.DEVNULL)

        def inproc() -> None:
            for i, data in enumerate(scenes):
                t = tmp / f"inproc-{i}.jsonl.gz"
                run(parse_scenario(data), t)
                if not verifier.check(t).accepted:
                    raise SystemExit(f"scene {i}: REJECTED")

        spec_text = (f'name = "bench"\n[generate]\nfamily = "{a.family}"\ncount = {a.runs}\n'
                     'seed = 1\n')
        spec = parse(spec_text, tmp)

        def campaign(out: str, jobs: int, dask: str | None) -> Any:
            def go() -> None:
                s = driver.run(spec, tmp / out, jobs=jobs, dask=dask,
                               progress=driver.Progress(a.runs, stream=quiet))
                if s.status != 0:
                    raise SystemExit(f"{out}: {dict(s.outcomes)}")
            return go

        rows = [_measure("bare `graspcert run` loop (a process per run, no verify)",
                         len(files), bare),
                _measure("in-process loop (run + verify)", a.runs, inproc),
                _measure("campaign --jobs 1", a.runs, campaign("j1", 1, None)),
                _measure("campaign --jobs 2", a.runs, campaign("j2", 2, None)),
                _measure("campaign --dask local (2 workers)", a.runs,
                         campaign("dask", 2, "local"))]
    base = rows[1]["wall"] / rows[1]["runs"]
    lines = ["# Campaign throughput", "",
             f"Command: `python benchmarks/campaign_bench.py --runs {a.runs} --sample "
             f"{a.sample} --family {a.family}`  ",
             f"Machine: {platform.machine()}, {os.cpu_count()} cores, Python "
             f"{platform.python_version()}. Scenes: `{a.family}`, seed 1, indices 0 … "
             f"{a.runs - 1}. Wall seconds (monotonic clock); CPU seconds of this process "
             "and its children.", "",
             "| loop | runs | wall s | runs / s | CPU s / run | wall s / run over the "
             "in-process loop |", "|---|--:|--:|--:|--:|--:|"]
    for r in rows:
        per = r["wall"] / r["runs"]
        lines.append(f"| {r['name']} | {r['runs']:,} | {r['wall']:.1f} | "
                     f"{r['runs'] / r['wall']:.1f} | {r['cpu'] / r['runs']:.4f} | "
                     f"{per - base:+.4f} |")
    text = "\n".join(lines) + "\n"
    print(text)
    if not a.no_write:
        out = ROOT / "benchmarks" / "results" / "campaign.md"
        out.write_text(text, encoding="utf-8")
        print(f"wrote {out.relative_to(ROOT)}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
