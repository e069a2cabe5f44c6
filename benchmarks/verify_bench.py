"""Benchmark the verifier: verify time / run time per built-in, and a 10^6-event trace.

    python benchmarks/verify_bench.py                  # table on stdout, results file
    python benchmarks/verify_bench.py --events 200000  # a smaller synthetic trace

Part 1, per built-in scenario and slab scene of ``benchmarks/scenes/`` (in this
process): the reference's time from scenario to trace (loading the scenario, which
forms B_T, and the run writing its trace), the verify time of that trace with and
without ground truth, reading the trace alone, and their ratios (the aim is <= 0.5);
the four timed in turn, best of ``--repeat`` rounds (one for a run over 5 s; for a run
under 50 ms each side called SHORT_CALLS times, SHORT_BLOCK in a row within its turn,
and the run and verify also timed strictly alternating, shown beside; the median ratio
too).

Part 2: a synthetic trace of ``--events`` events (default 10^6) that the verifier
must ACCEPT: a cspace lattice of two rows, y = 0 free and y = 1 a box obstacle
except at x = 0; B_T is the row of forbidden points (i, 1).  For every target the
robot plans one step along y = 0 and one up, is blocked, senses the target
forbidden and Procedure1 drops it: 9 events per target (select, algorithm1, sense,
procedure1, plan, moves, blocked, sense, procedure1), many short plans, a long walk,
and a final "cannot grasp" that rests on those prunings (ground truth confirms every
reading; it makes no search).  It is verified in a child process so that
its peak resident memory (VmHWM on Linux, including ~30 MB of Python and NumPy; not
ru_maxrss, which counts the benchmark's own pages the child had before exec) is its own;
events per second are counted over the whole check.

Results go to ``benchmarks/results/verify.md`` with the command that produced them.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import benchmarks.cpu  # noqa: E402, F401 - first: one BLAS thread (see there)
import graspcert  # noqa: E402
from benchmarks.cpu import best, best_of_each, machine, times_of_each  # noqa: E402
from graspcert import scenarios, verifier  # noqa: E402
from graspcert.verifier.records import parse_line, type_event  # noqa: E402
from graspcert.verifier.world.spec import type_header_and_world  # noqa: E402


def read_only(trace: Path) -> None:
    """What every checker of the trace must do before any check: each line decoded as
    strict JSON and typed (the header with its world, every event), nothing checked."""
    with open(trace, encoding="utf-8") as f:
        first = next(f)
        hdr, _, _ = type_header_and_world(parse_line(first),
                                          bools="true" in first or "false" in first)
        n = hdr.lattice.n if hdr is not None else 0
        for line in f:  # as the verifier's driver reads (verifier/fields.py, points)
            type_event(parse_line(line), n, bools="true" in line or "false" in line)


def synthetic_trace(path: Path, events: int) -> int:
    """Write the synthetic trace of about ``events`` events; returns the count written."""
    n_targets = max(1, (events - 1) // 9)
    width = n_targets + 1
    header = {
        "type": "header", "format": "graspcert-trace", "version": 1,
        "producer": {"name": "benchmarks.verify_bench", "version": "1"},
        "scenario": {
            "name": "synthetic-row", "description": "a long walk past a row of forbidden targets",
            "space": {"lower": [0.0, 0.0], "upper": [float(width - 1), 1.0],
                      "points": [width, 2], "adjacency": "axis"},
            "robot": {"kind": "cspace"},
            "obstacles": [{"box": {"lower": [1.0, 1.0], "upper": [float(n_targets), 1.0]}}],
            "sensor": {"radius": 1.0},
            "start": {"q": [0.0, 0.0]},
            "targets": {"configurations": [[float(i), 1.0] for i in range(1, n_targets + 1)]},
            "options": {"memory": "persistent", "target_order": "first"},
        },
        "stencil": [[-1, 0], [0, -1], [0, 0], [0, 1], [1, 0]],
        "q0": [0, 0],
        "targets": [[i, 1] for i in range(1, n_targets + 1)],
    }
    seq = 0

    def rec(kind: str, **fields: Any) -> str:
        nonlocal seq
        seq += 1
        return json.dumps({"seq": seq, "type": kind, **fields}, separators=(",", ":"))

    with open(path, "w", encoding="utf-8") as f:
        f.write(json.dumps(header, separators=(",", ":")) + "\n")
        for i in range(1, n_targets + 1):
            here, step, target = [i - 1, 0], [i, 0], [i, 1]
            before = [[i - 1, 1]] if i > 1 else []
            left = n_targets - i + 1
            out = [
                rec("select", target=target, index=0, n_bt=left),
                rec("algorithm1", call=i, **{"from": here}, target=target),
                rec("sense", at=here, forbidden=before),
                rec("procedure1", removed=[], n_bt=left),
                rec("plan", **{"from": here}, to=target, result="path",
                    path=[here, step, target], expanded=3),
                rec("moves", points=[step]),
                rec("blocked", at=step, next=target),
                rec("sense", at=step, forbidden=[target]),
                rec("procedure1", removed=[target], n_bt=left - 1),
            ]
            f.write("\n".join(out) + "\n")
        totals = {"moves": n_targets, "path_changes": n_targets, "sensor_calls": 2 * n_targets,
                  "plans": n_targets, "algorithm1_calls": n_targets,
                  "known_forbidden": n_targets, "targets_left": 0}
        f.write(rec("end", claim="cannot-grasp", grasp=None, totals=totals) + "\n")
    return seq


SLABS = ("slab-one-step", "slab-wide-sensor", "slab-giga")  # benchmarks/scenes/
SHORT_BLOCK = 4  # calls in a row per turn for a run under 50 ms
SHORT_CALLS = 200  # calls of each side for a run under 50 ms (rounds of SHORT_BLOCK)


def builtins(folder: Path, repeat: int, short_calls: int = SHORT_CALLS) -> list[dict[str, Any]]:
    rows = []
    scenes = [(name, name) for name in scenarios.names()] + [
        (name, str(ROOT / "benchmarks" / "scenes" / f"{name}.toml")) for name in SLABS]
    for name, source in scenes:
        trace = folder / f"{name}.jsonl"
        # the producer's whole job, scenario to trace: loading forms B_T (for an object,
        # by a pruned walk of X), which the verifier's ground truth re-derives
        first = best(lambda source=source, trace=trace: graspcert.run(  # a run's cost, its
            graspcert.load_scenario(source), trace), 2)  # first call's imports paid before
        # rounds: one for the longest runs; for a run under 50 ms, SHORT_CALLS calls of
        # each side, SHORT_BLOCK in a row within its turn: the least of a few calls of a
        # few ms is the machine's noise more than the code's cost; the calls of a run
        # over it alternate (their least time is the one most disturbed by other work)
        short = first < 0.05
        reps, block = ((1, 1) if first > 5 else (max(1, short_calls // SHORT_BLOCK),
                                                  SHORT_BLOCK) if short else (repeat, 1))
        report = verifier.check(trace)
        assert report.accepted, (name, report.violations[:3])

        def run(source: str = source, trace: Path = trace) -> None:
            graspcert.run(graspcert.load_scenario(source), trace)

        def verify(trace: Path = trace) -> None:
            verifier.check(trace)

        got = times_of_each({
            "run": run, "verify": verify,
            "local": lambda trace=trace: verifier.check(trace, world=False),
            "read": lambda trace=trace: read_only(trace)}, reps, block)
        t_run, t_ver, t_loc, t_read = (min(got[k]) for k in ("run", "verify", "local", "read"))
        median = statistics.median(got["verify"]) / statistics.median(got["run"])
        # the two calls alternating one by one, as many calls: shown beside it
        alt = (best_of_each({"run": run, "verify": verify}, reps * block) if short
               else {"run": t_run, "verify": t_ver})
        rows.append({"scenario": name, "events": report.events, "run_s": t_run,
                     "verify_s": t_ver, "ratio": t_ver / t_run,
                     "local_s": t_loc, "local_ratio": t_loc / t_run,
                     "read_ratio": t_read / t_run, "block": block, "calls": reps * block,
                     "median_ratio": median, "alt_ratio": alt["verify"] / alt["run"]})
        print(f"  {name:22s} {report.events:6d} events  run {t_run:8.4f} s  verify "
              f"{t_ver:8.4f} s  ratio {t_ver / t_run:5.2f}  --no-world ratio "
              f"{t_loc / t_run:5.2f}  read ratio {t_read / t_run:5.2f}  median ratio "
              f"{median:5.2f}  alternating {alt['verify'] / alt['run']:5.2f}", flush=True)
    return rows


# a process's peak resident memory in kB: Linux's VmHWM belongs to the program's own
# address space (ru_maxrss also counts the parent's pages the child had before exec)
PEAK = """
def peak_kb():
    try:
        with open("/proc/self/status") as f:
            return next(int(x.split()[1]) for x in f if x.startswith("VmHWM:"))
    except (OSError, StopIteration):
        import resource
        return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
"""
CHILD = PEAK + """
import json, sys, time
from graspcert import verifier
t = time.process_time()
report = verifier.check(sys.argv[1])
dt = time.process_time() - t
print(json.dumps({"accepted": report.accepted, "events": report.events, "seconds": dt,
                  "notes": report.notes, "first": [v.message for v in report.violations[:3]],
                  "maxrss_kb": peak_kb()}))
"""


def synthetic(folder: Path, events: int) -> dict[str, Any]:
    trace = folder / "synthetic.jsonl"
    t = time.perf_counter()
    written = synthetic_trace(trace, events)
    t_gen = time.perf_counter() - t
    size = trace.stat().st_size
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    res = subprocess.run([sys.executable, "-c", CHILD, str(trace)], capture_output=True,
                         text=True, env=env, check=True)
    out: dict[str, Any] = json.loads(res.stdout)
    out.update({"written": written, "bytes": size, "generate_s": t_gen,
                "events_per_s": out["events"] / out["seconds"]})
    baseline = subprocess.run([sys.executable, "-c", PEAK + "from graspcert import verifier\n"
                               "print(peak_kb())"],
                              capture_output=True, text=True, env=env, check=True)
    out["baseline_kb"] = int(baseline.stdout)
    trace.unlink()
    return out


def write_results(path: Path, command: str, rows: list[dict[str, Any]],
                  syn: dict[str, Any], short_calls: int = SHORT_CALLS) -> None:
    lines = [
        "# Verifier benchmark",
        "",
        f"Command: `{command}`",
        "",
        machine(),
        "",
        "## Verify time against run time, per built-in scenario",
        "",
        "Run = the reference's whole job, scenario to trace: `load_scenario` (which forms "
        "B_T, for an object by a pruned walk of X) and the run writing its trace; verify = "
        "`verifier.check` of that trace "
        "with ground truth (CPU seconds, `time.process_time`, the least of several runs, "
        "producer and verifier side by side in one process, imports paid before; the "
        "aim, issue 21, is a ratio <= 0.5 everywhere); the slab scenes are "
        "benchmarks/scenes/; local = the same with `world=False` (`--no-world`): "
        "invariants 1-10 only, without "
        "re-evaluating the world at every sensed point; read = only reading the trace "
        "(each line decoded as strict JSON and typed, nothing checked: the floor of any "
        "checker of this format). The four are timed in turn within each round, the "
        "least of the rounds kept (one round for a run over 5 s).",
        "",
        f"A run under 50 ms (marked *) is timed in blocks: each side is called "
        f"{max(1, short_calls // SHORT_BLOCK) * SHORT_BLOCK} times (`--short-calls`), "
        f"{SHORT_BLOCK} in a row within its turn, each call timed. The least of a few "
        "calls of a few milliseconds on a shared machine is more the machine's noise than "
        "the code's cost (this table's earlier protocol was 28 calls: `--short-calls 28`); "
        "and a call that follows a call of the other side starts with the caches that "
        "side filled, the shorter call paying more for it in proportion, while in a block "
        "each call after the first starts with its own. The median column is the median "
        "verify call over the median run call, of the same calls. The last column times "
        "the same run and verify as many times again, strictly alternating one call each, "
        "beside it. NumPy's BLAS runs one thread (benchmarks/cpu.py): CPU seconds count "
        "every thread, and idle BLAS workers spin after a call, charged to whatever is "
        "timed next.",
        "",
        "| scenario | events | calls | run CPU (s) | verify CPU (s) | verify / run | local "
        "CPU (s) | local / run | read / run | verify / run, median | verify / run, "
        "alternating |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for r in rows:
        mark = "*" if r["block"] > 1 else ""
        lines.append(f"| {r['scenario']}{mark} | {r['events']} | {r['calls']} | "
                     f"{r['run_s']:.4f} | {r['verify_s']:.4f} | {r['ratio']:.2f} | "
                     f"{r['local_s']:.4f} | {r['local_ratio']:.2f} | {r['read_ratio']:.2f} | "
                     f"{r['median_ratio']:.2f} | {r['alt_ratio']:.2f} |")
    over = [r["scenario"] for r in rows if r["ratio"] > 0.5]
    over_alt = [r["scenario"] for r in rows if r["alt_ratio"] > 0.5]
    over_med = [r["scenario"] for r in rows if r["median_ratio"] > 0.5]
    lines += ["", (f"Verify / run above 0.5: {', '.join(over)}." if over
                   else "Every verify / run is at most 0.5."),
              "", (f"Median, above 0.5: {', '.join(over_med)}." if over_med
                   else "Median, every ratio is at most 0.5."),
              "", (f"Alternating, above 0.5: {', '.join(over_alt)}." if over_alt
                   else "Alternating, every ratio is at most 0.5.")]
    lines += [
        "",
        "## A synthetic trace of many events",
        "",
        "A valid trace (the verifier accepts it) of a long walk past a row of forbidden "
        "targets: 9 events per target, each target a short plan, a stop and a Procedure1 "
        "removal; a final 'cannot grasp' that rests on those prunings. Verified in a child "
        "process (CPU seconds); peak memory is that process's VmHWM (Linux).",
        "",
        "| events | file size | verify CPU (s) | events / CPU s | peak RSS | RSS of "
        "`from graspcert import verifier` "
        "alone | accepted |",
        "|---:|---:|---:|---:|---:|---:|---|",
        f"| {syn['events']:,} | {syn['bytes'] / 1e6:.1f} MB | {syn['seconds']:.1f} | "
        f"{syn['events_per_s']:,.0f} | {syn['maxrss_kb'] / 1024:.0f} MB | "
        f"{syn['baseline_kb'] / 1024:.0f} MB | {syn['accepted']} |",
        "",
        "Memory is the checker's state: the known forbidden set, the sensor centres and the "
        "path-changing points (one each per target here), the distinct points the robot has "
        "stood on (one per target here: the walk never returns), B_T, and the current plan; "
        "it does not grow with the trace's length otherwise.",
        "",
    ]
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("\n".join(lines), "utf-8")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0] if __doc__ else None)
    ap.add_argument("--events", type=int, default=1_000_000,
                    help="events in the synthetic trace (default 10^6)")
    ap.add_argument("--repeat", type=int, default=3, help="best of N timings (default 3)")
    ap.add_argument("--short-calls", type=int, default=SHORT_CALLS,
                    help=f"calls of each side for a run under 50 ms (default {SHORT_CALLS})")
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results" / "verify.md"))
    a = ap.parse_args()
    command = "python benchmarks/verify_bench.py" + "".join(
        f" {x}" for x in sys.argv[1:])
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        print("built-in scenarios:")
        rows = builtins(folder, a.repeat, a.short_calls)
        print(f"synthetic trace of {a.events:,} events:")
        syn = synthetic(folder, a.events)
    print(f"  {syn['events']:,} events, {syn['bytes'] / 1e6:.1f} MB, verified in "
          f"{syn['seconds']:.1f} s: {syn['events_per_s']:,.0f} events/s, peak RSS "
          f"{syn['maxrss_kb'] / 1024:.0f} MB (import alone {syn['baseline_kb'] / 1024:.0f} MB), "
          f"accepted {syn['accepted']} {syn['first'] or ''}")
    write_results(Path(a.out), command, rows, syn, a.short_calls)
    print(f"results written to {a.out}")
    return 0 if syn["accepted"] else 1


if __name__ == "__main__":
    raise SystemExit(main())
