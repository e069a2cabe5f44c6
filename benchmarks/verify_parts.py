"""Where a check's CPU goes: ``verifier.check`` of a trace against the same pass with parts
left out, CPU seconds, the variants timed in turn within each round, the least kept.

    python benchmarks/verify_parts.py                      # the small built-ins, stdout
    python benchmarks/verify_parts.py six-joint-giga --write   # and the results file

The variants, each a share of the full check:

* ``no truth events``: ground truth's per-event checks left out (its header part stays);
* ``no checks``: the kernel's checks (invariants 1-10) left out as well: what is left is
  reading and typing each line, the header with its checks, and ``kernel.advance``
  (which then makes the rows and codes of a list that the checks would have made);
* ``header``: the first line alone (read, typed, its checks and ground truth's);
* ``read``: every line decoded as strict JSON and typed, nothing checked.

The differences are what those parts cost (issue 21: verifying at most half of
producing).  The traces are made by the reference; scene names are built-ins or the
slab scenes of ``benchmarks/scenes/``.  Results go to
``benchmarks/results/verify-parts.md`` with ``--write``.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import benchmarks.cpu  # noqa: E402, F401 - first: one BLAS thread (see there)
import graspcert  # noqa: E402
from benchmarks.cpu import best_of_each, machine, publish  # noqa: E402
from benchmarks.verify_bench import SLABS, read_only  # noqa: E402
from graspcert import verifier  # noqa: E402
from graspcert.verifier import kernel, truth  # noqa: E402
from graspcert.verifier.checker import Checker  # noqa: E402
from graspcert.verifier.records import type_event  # noqa: E402

OUT = ROOT / "benchmarks" / "results" / "verify-parts.md"
SMALL = ("two-link-reach", "sealed-start", "six-joint-giga", "two-link-detour",
         "slab-one-step")


class Parts(Checker):
    """The checker's pass on an honest trace with the event checks chosen: each event is
    typed and applied (``kernel.advance``); the kernel's checks and ground truth's run
    only when asked for.  For timing only: it keeps no violations of events."""

    def __init__(self, kernel_checks: bool, truth_checks: bool) -> None:
        super().__init__(world=True)
        self.kernel_checks, self.truth_checks = kernel_checks, truth_checks

    def event(self, rec: Any, *, bools: bool = True) -> None:
        st = self.st
        assert st is not None
        ev = type_event(rec, st.lat.n, bools=bools)
        if self.kernel_checks:
            for _ in kernel.check(st, ev):
                pass
        if self.truth_checks and self.truth is not None:
            for _ in truth.check_event(self.truth, st, ev):
                pass
        kernel.advance(st, ev)


def passed(trace: Path, kernel_checks: bool, truth_checks: bool, lines: int = 0) -> None:
    """Feed the trace (its first ``lines`` lines, or all) to :class:`Parts`, the cycle
    collector paused as ``verifier.check`` pauses it."""
    checker = Parts(kernel_checks, truth_checks)
    with verifier.cycles_paused(), open(trace, encoding="utf-8") as f:
        for i, line in enumerate(f):
            if lines and i >= lines:
                break
            checker.feed(line)


def main() -> int:
    ap = argparse.ArgumentParser(description=(__doc__ or "").split("\n", 1)[0])
    ap.add_argument("scenes", nargs="*", help=f"default: {' '.join(SMALL)}")
    ap.add_argument("--repeat", type=int, default=28)
    ap.add_argument("--write", action="store_true", help=f"write {OUT.relative_to(ROOT)}")
    a = ap.parse_args()
    names = a.scenes or list(SMALL)
    args = "".join(f" {n}" for n in a.scenes) + (" --write" if a.write else "") + (
        f" --repeat {a.repeat}" if a.repeat != 28 else "")
    lines = ["# Where a check's CPU goes", "", f"Command: `python benchmarks/verify_parts.py"
             f"{args}`", "", machine(), "",
             "CPU seconds of `verifier.check` with ground truth (full) and the shares of it "
             "that remain with parts left out (benchmarks/verify_parts.py says what each "
             "variant keeps); timed in turn, the least of the rounds.", "",
             "| scenario | full (s) | no truth events | no checks | header | read |",
             "|---|---:|---:|---:|---:|---:|"]
    with tempfile.TemporaryDirectory() as tmp:
        for name in names:
            source = (str(ROOT / "benchmarks" / "scenes" / f"{name}.toml") if name in SLABS
                      else name)
            trace = Path(tmp) / f"{name}.jsonl"
            try:
                graspcert.run(graspcert.load_scenario(source), trace)
            except graspcert.ScenarioError as e:
                print(f"verify_parts.py: {e}", file=sys.stderr)
                return 2
            assert verifier.check(trace).accepted, name
            got = best_of_each({
                "full": lambda t=trace: verifier.check(t),
                "no truth events": lambda t=trace: passed(t, True, False),
                "no checks": lambda t=trace: passed(t, False, False),
                "header": lambda t=trace: passed(t, False, False, lines=1),
                "read": lambda t=trace: read_only(t)}, a.repeat)
            full = got["full"]
            lines.append(f"| {name} | {full:.4f} | " + " | ".join(
                f"{got[k] / full:.2f}" for k in ("no truth events", "no checks", "header",
                                                 "read")) + " |")
            print(lines[-1], flush=True)
    publish(lines, OUT, a.write)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
