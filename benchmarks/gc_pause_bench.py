"""What pausing the cycle collector saves the verifier: ``verifier.check`` (the collector
paused for the pass, the pass's state freed before it resumes; docs/verifier.md) against
the same pass with the collector left running, and against the pass paused but finished
after the collector resumed, its state alive; CPU seconds, the three timed in turn
within each round, the least kept.

    python benchmarks/gc_pause_bench.py             # table on stdout
    python benchmarks/gc_pause_bench.py --write     # and benchmarks/results/gc-pause.md

The traces are made by the reference from the built-ins and the slab scenes of
``benchmarks/scenes/`` (the scenes of ``benchmarks/verify_bench.py``).
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import benchmarks.cpu  # noqa: E402, F401 - first: one BLAS thread (see there)
import graspcert  # noqa: E402
from benchmarks.cpu import best_of_each, machine, publish  # noqa: E402
from benchmarks.verify_bench import SLABS  # noqa: E402
from graspcert import scenarios, verifier  # noqa: E402
from graspcert.verifier.checker import Checker  # noqa: E402
from graspcert.verifier.report import Report  # noqa: E402

OUT = ROOT / "benchmarks" / "results" / "gc-pause.md"


def collector_running(trace: Path) -> Report:
    """The pass of ``verifier.check`` without the pause (a plain file, read as it reads)."""
    checker = Checker(world=True)
    with open(trace, encoding="utf-8") as f:
        for line in f:
            checker.feed(line)
    return checker.finish()


def state_alive(trace: Path) -> Report:
    """The pass paused, but finished after the collector resumes, its state still alive
    (as ``verifier.check`` did before it freed the state inside the pause)."""
    with open(trace, encoding="utf-8") as f:
        checker = Checker(world=True)
        with verifier.cycles_paused():
            for line in f:
                checker.feed(line)
    return checker.finish()


def main() -> int:
    ap = argparse.ArgumentParser(description=(__doc__ or "").split("\n", 1)[0])
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument("--write", action="store_true", help=f"write {OUT.relative_to(ROOT)}")
    a = ap.parse_args()
    scenes = [(n, n) for n in scenarios.names()] + [
        (n, str(ROOT / "benchmarks" / "scenes" / f"{n}.toml")) for n in SLABS]
    lines = ["# The cycle collector paused during a check", "",
             f"Command: `python benchmarks/gc_pause_bench.py{' --write' if a.write else ''}"
             f"{f' --repeat {a.repeat}' if a.repeat != 7 else ''}`", "", machine(), "",
             "CPU seconds of `verifier.check` (collector paused, state freed before it "
             "resumes), of the same pass with the collector running, and of the pass "
             "paused but finished after the collector resumes with its state alive; timed "
             "in turn, the least of the rounds; the verdicts must agree.", "",
             "| scenario | paused (s) | running (s) | paused / running | state alive (s) "
             "| paused / state alive |",
             "|---|---:|---:|---:|---:|---:|"]
    with tempfile.TemporaryDirectory() as tmp:
        for name, source in scenes:
            trace = Path(tmp) / f"{name}.jsonl"
            graspcert.run(graspcert.load_scenario(source), trace)
            ok = (verifier.check(trace).accepted, collector_running(trace).accepted,
                  state_alive(trace).accepted)
            assert all(ok), name
            got = best_of_each({"paused": lambda t=trace: verifier.check(t),
                                "running": lambda t=trace: collector_running(t),
                                "alive": lambda t=trace: state_alive(t)}, a.repeat)
            lines.append(f"| {name} | {got['paused']:.4f} | {got['running']:.4f} | "
                         f"{got['paused'] / got['running']:.2f} | {got['alive']:.4f} | "
                         f"{got['paused'] / got['alive']:.2f} |")
            print(lines[-1], flush=True)
    publish(lines, OUT, a.write)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
