"""Benchmark PI's planners side by side: the same scenes, every planner.

    python benchmarks/planner_bench.py                       # every scene; results file
    python benchmarks/planner_bench.py six-joint-giga        # one scene (name or file)
    python benchmarks/planner_bench.py --budget 120 --no-write
    python benchmarks/planner_bench.py --baseline a633072 six-joint-giga   # old vs new code
    python benchmarks/planner_bench.py --families --count 15   # campaign family scenes

Scenes: the two slab scenes (``benchmarks/scenes/``: a 16^6 lattice, two
slab walls whose openings lie at the far end of a joint from where the robot meets
them, opposite corners, a sensor radius of 2.25 and of 1 lattice step) and every
built-in.  Per scene and planner (``options.planner``), each run in a child process
of its own (so that its peak resident memory, ru_maxrss, is its own):

* ``cpu``: CPU seconds of the whole run (``time.process_time``, best of
  ``--repeat``), trace written to a temporary file; a run that passes ``--budget``
  CPU seconds is stopped at its next path change and shown as ``> budget``;
* ``expanded``: points expanded by PI over the run (the sum of the ``plan``
  records' ``expanded``), ``plans``, ``path changes``, ``moves``;
* ``moves / best``: moves against the omniscient shortest path from q0 to the
  nearest reachable target (``benchmarks/run_bench.py``), where the run grasps and
  the world is not a URDF arm (judging its points one by one would take minutes);
* ``peak MB``: the child's peak resident memory (Python and NumPy included).

Results go to ``benchmarks/results/planner.md`` with the command.

``--families``: scenes of the campaign families instead (``campaigns/families.py``,
:data:`FAMILY_SETS`), every planner on every scene in this one process, the planners
alternating run by run, best of ``--repeat`` (more for runs under 20 ms); PI's own CPU
(inside ``plan``) beside the whole run's, moves beside the omniscient shortest path.
Results go to ``benchmarks/results/planner-families.md`` (:mod:`benchmarks.planner_families`).
"""

from __future__ import annotations

import argparse
import json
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

import graspcert  # noqa: E402
from benchmarks.cpu import best, known_revision  # noqa: E402
from graspcert import scenarios  # noqa: E402
from graspcert.reference.algorithm import Run  # noqa: E402
from graspcert.reference.planner import PLANNERS  # noqa: E402
from graspcert.reference.scenario import Scenario  # noqa: E402
from graspcert.traces.io import TraceWriter, read_all  # noqa: E402

SCENES = ROOT / "benchmarks" / "scenes"


class _OverBudget(Exception):
    """A run passed its CPU budget."""


def scene_names() -> list[str]:
    return [str(p.relative_to(ROOT)) for p in sorted(SCENES.glob("*.toml"))] + scenarios.names()


def _run_once(sc: Scenario, trace: Path, budget: float) -> Run:
    t0 = time.process_time()

    def check(_run: Run) -> None:
        if time.process_time() - t0 > budget:
            raise _OverBudget

    with TraceWriter(trace) as w:
        run = Run(sc, w, on_progress=check)
        run.algorithm()
    return run


def measure(scene: str, planner: str, repeat: int, budget: float) -> dict[str, Any]:
    """Every figure of one scene and planner (run in the child process)."""
    sc = graspcert.load_scenario(str(ROOT / scene) if scene.endswith(".toml") else scene)
    sc = sc.with_options(planner=planner)
    out: dict[str, Any] = {"scene": sc.name, "planner": planner, "points": sc.lattice.size}
    with tempfile.TemporaryDirectory() as d:
        trace = Path(d) / "t.jsonl"
        try:
            out["cpu"] = best(lambda: _run_once(sc, trace, budget), repeat)
        except _OverBudget:
            out["cpu"] = None
            out["peak_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
            return out
        recs = read_all(trace)
    end = recs[-1]["totals"]
    out["claim"] = recs[-1]["claim"]
    out["expanded"] = sum(r["expanded"] for r in recs if r["type"] == "plan")
    for key in ("plans", "path_changes", "moves"):
        out[key] = end[key]
    out["peak_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    if out["claim"] == "grasped" and sc.spec["robot"]["kind"] != "urdf":
        from benchmarks.run_bench import omniscient_shortest

        shortest = omniscient_shortest(sc)
        out["best_moves"] = shortest
        out["ratio"] = out["moves"] / shortest if shortest else None
    return out


def _child(scene: str, planner: str, repeat: int, budget: float,
           script: Path | None = None) -> dict[str, Any]:
    """One measurement in a child process; ``script``: this benchmark as another
    checkout of the repository has it (that checkout's code is imported, since the
    script puts its own folder first on the path)."""
    cmd = [sys.executable, str(script or __file__), "--one", scene, planner, "--repeat",
           str(repeat), "--budget", str(budget)]
    done = subprocess.run(cmd, capture_output=True, text=True, check=True)
    row: dict[str, Any] = json.loads(done.stdout.splitlines()[-1])
    return row


def _fmt(row: dict[str, Any], budget: float) -> str:
    def n(key: str) -> str:
        v = row.get(key)
        return "" if v is None else f"{v:,}"

    cpu = f"> {budget:g}" if row["cpu"] is None else f"{row['cpu']:.2f}"
    ratio = "" if row.get("ratio") is None else f"{row['ratio']:.2f}"
    return (f"| {row['scene']} | {row['planner']} | {cpu} | {n('expanded')} | {n('plans')} | "
            f"{n('path_changes')} | {n('moves')} | {n('best_moves')} | {ratio} | "
            f"{row['peak_mb']:.0f} |")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("scenes", nargs="*", help="scene files or built-in names (default: all)")
    ap.add_argument("--repeat", type=int, default=1, help="runs per figure; the best counts")
    ap.add_argument("--budget", type=float, default=300.0, help="CPU seconds per run")
    ap.add_argument("--no-write", action="store_true", help="table on stdout only")
    ap.add_argument("--baseline", metavar="REV",
                    help="also run every scene and planner with the code of git revision "
                         "REV (a temporary checkout), alternating with this tree's, in this "
                         "one run; rows are marked with the revision")
    ap.add_argument("--families", action="store_true",
                    help="campaign family scenes, every planner in this one process "
                         "(benchmarks/results/planner-families.md)")
    ap.add_argument("--count", type=int, default=15, help="--families: scenes per family")
    ap.add_argument("--one", nargs=2, metavar=("SCENE", "PLANNER"), help=argparse.SUPPRESS)
    a = ap.parse_args()
    if a.one:
        print(json.dumps(measure(a.one[0], a.one[1], a.repeat, a.budget)))
        return 0
    unknown = [n for n in a.scenes if n not in scene_names()
               and not (n.endswith(".toml") and Path(n).is_file())]
    if unknown:
        print(f"planner_bench.py: {unknown[0]!r}: not a built-in, a benchmarks/scenes/ file "
              "or a scenario file", file=sys.stderr)
        return 2
    if a.baseline:
        known_revision(ROOT, a.baseline, "--baseline")
        return _against(a)
    if a.families:
        from benchmarks.planner_families import run_families

        return run_families(a.count, a.repeat, not a.no_write, sys.argv[1:])
    names = a.scenes or scene_names()
    head = ("| scene | planner | CPU s | expanded | plans | path changes | moves | "
            "omniscient moves | moves / omniscient | peak MB |\n"
            "|---|---|--:|--:|--:|--:|--:|--:|--:|--:|")
    lines = [head]
    print(head, flush=True)
    for name in names:
        for planner in PLANNERS:
            try:
                line = _fmt(_child(name, planner, a.repeat, a.budget), a.budget)
            except subprocess.CalledProcessError as e:  # e.g. a vendor's arm not installed
                last = (e.stderr.strip().splitlines() or ["failed"])[-1]
                why = last.split(":")[0].rsplit(".", 1)[-1]  # the exception's name
                line = f"| {name} | {planner} | (not run: {why}) |||||||||"
            lines.append(line)
            print(line, flush=True)
    if not a.no_write:
        argv = " ".join(sys.argv[1:])
        text = (
            "# PI's planners side by side\n\n"
            f"Command: `python benchmarks/planner_bench.py{' ' + argv if argv else ''}`  \n"
            f"Machine: {platform.machine()}, Python {platform.python_version()}; CPU seconds "
            f"(`time.process_time`), best of {a.repeat}; a run over {a.budget:g} CPU s is "
            "stopped. Each run in its own process; peak MB includes Python and NumPy.\n\n"
            + "\n".join(lines) + "\n"
        )
        out = ROOT / "benchmarks" / "results" / "planner.md"
        out.write_text(text, encoding="utf-8")
        print(f"wrote {out.relative_to(ROOT)}")
    return 0


def _against(a: argparse.Namespace) -> int:
    """The old code and the new, side by side in one run (results on stdout only)."""
    names = a.scenes or scene_names()
    with tempfile.TemporaryDirectory() as d:
        old = Path(d) / "baseline"
        subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", "-q",
                        str(old), a.baseline], check=True)
        try:
            print("| scene | planner | code | CPU s | expanded | plans | path changes | "
                  "moves |\n|---|---|---|--:|--:|--:|--:|--:|", flush=True)
            for name in names:
                for planner in PLANNERS:
                    for tag, script in ((a.baseline, old / "benchmarks" / "planner_bench.py"),
                                        ("this tree", None)):
                        try:
                            row = _child(name, planner, a.repeat, a.budget, script)
                        except subprocess.CalledProcessError:
                            print(f"| {name} | {planner} | {tag} | (not available) |||||")
                            continue
                        cpu = "> budget" if row["cpu"] is None else f"{row['cpu']:.2f}"
                        print(f"| {name} | {planner} | {tag} | {cpu} | {row['expanded']:,} | "
                              f"{row['plans']:,} | {row['path_changes']:,} | "
                              f"{row['moves']:,} |", flush=True)
        finally:
            subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force",
                            str(old)], check=False)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
