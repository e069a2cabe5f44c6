"""Instructions the verifier executes against the producer's, per small scene, counted by
valgrind's callgrind: steady to about 3 % from one invocation to the next, where CPU
seconds on this shared machine move by 10 % and more on runs of a few milliseconds.

    python benchmarks/verify_instructions.py            # table on stdout
    python benchmarks/verify_instructions.py --write    # and the results file

For each scene the producer's whole job (``load_scenario`` and the run writing its
trace) and the verifier's check of that trace with ground truth each run in child
processes under ``valgrind --tool=callgrind``, one process calling it once and another
four times after the same imports; (four - one) / 3 is one call's instructions, start-up
and first-call imports cancelling.  A ratio of instructions is not the ratio of CPU
seconds of issue 21 (``benchmarks/verify_bench.py``): the verifier, many NumPy calls on
short arrays, gets less done per cycle than the producer.  It tells whether a change
to either side made it do more or less work, without the machine's noise.  Needs the
``valgrind`` command (Debian package ``valgrind``).
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import benchmarks.cpu  # noqa: E402, F401 - first: one BLAS thread (see there)
import graspcert  # noqa: E402
from benchmarks.cpu import machine, publish  # noqa: E402
from graspcert import scenarios  # noqa: E402

OUT = ROOT / "benchmarks" / "results" / "verify-instructions.md"
SCENES = ("two-link-reach", "sealed-start", "six-joint-giga", "two-link-detour",
          "four-joint-maze")
CALLS = (1, 4)  # calls per child: their difference cancels start-up

CHILD = """
import sys
import graspcert
from graspcert import verifier
side, source, trace, calls = sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4])
for _ in range(calls):
    if side == "run":
        graspcert.run(graspcert.load_scenario(source), trace)
    else:
        verifier.check(trace)
"""


def instructions(side: str, source: str, trace: Path, calls: int) -> int:
    """The instructions callgrind counts in a child that makes ``calls`` calls."""
    res = subprocess.run(
        ["valgrind", "--tool=callgrind", "--callgrind-out-file=/dev/null", sys.executable,
         "-c", CHILD, side, source, str(trace), str(calls)],
        capture_output=True, text=True, env={**os.environ, "PYTHONPATH": str(ROOT)},
        check=True)
    m = re.search(r"Collected : (\d+)", res.stderr)
    if m is None:
        raise SystemExit(f"valgrind printed no instruction count for {side} {source}")
    return int(m.group(1))


def main() -> int:
    ap = argparse.ArgumentParser(description=(__doc__ or "").split("\n", 1)[0])
    ap.add_argument("--scenes", nargs="+", default=list(SCENES), help="built-in scenarios")
    ap.add_argument("--write", action="store_true", help=f"write {OUT.relative_to(ROOT)}")
    a = ap.parse_args()
    unknown = sorted(set(a.scenes) - set(scenarios.names()))
    if unknown:
        print(f"verify_instructions: error: no built-in scenario {unknown[0]!r} (built-ins: "
              f"{', '.join(scenarios.names())})", file=sys.stderr)
        return 2
    if shutil.which("valgrind") is None:
        print("verify_instructions: error: no valgrind command (apt-get install valgrind)",
              file=sys.stderr)
        return 2
    lines = ["# Instructions: verifier against producer", "",
             f"Command: `python benchmarks/verify_instructions.py"
             f"{' --write' if a.write else ''}"
             f"{' --scenes ' + ' '.join(a.scenes) if a.scenes != list(SCENES) else ''}`",
             "", machine(), "",
             "Instructions of one call (valgrind's callgrind; a child calling once and one "
             "calling four times, the difference over three): the producer's whole job, "
             "scenario to trace, and `verifier.check` of that trace with ground truth. "
             "Not CPU seconds: see benchmarks/verify_instructions.py.", "",
             "| scenario | producer (10⁶ instructions) | verifier (10⁶ instructions) "
             "| verifier / producer |",
             "|---|---:|---:|---:|"]
    with tempfile.TemporaryDirectory() as tmp, ThreadPoolExecutor(os.cpu_count() or 1) as pool:
        for name in a.scenes:
            trace = Path(tmp) / f"{name}.jsonl"
            graspcert.run(graspcert.load_scenario(name), trace)
            jobs = {(side, k): pool.submit(
                instructions, side, name, Path(tmp) / f"{name}-{side}.jsonl"
                if side == "run" else trace, k) for side in ("run", "verify") for k in CALLS}
            run, check = ((jobs[side, CALLS[1]].result() - jobs[side, CALLS[0]].result())
                          / (CALLS[1] - CALLS[0]) for side in ("run", "verify"))
            print(f"  {name}: producer {run:,.0f}, verifier {check:,.0f}", flush=True)
            lines.append(f"| {name} | {run / 1e6:.1f} | {check / 1e6:.1f} | "
                         f"{check / run:.2f} |")
    publish(lines, OUT, a.write)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
