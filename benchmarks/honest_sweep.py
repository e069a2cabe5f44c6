"""The honest sweep: random honest scenes through the reference and the verifier.

    python benchmarks/honest_sweep.py                         # 1300 scenes from seed 0
    python benchmarks/honest_sweep.py --count 200 --seed 5000
    python benchmarks/honest_sweep.py --save-failures /tmp/rejected

Every trace the reference writes is honest, so the verifier must ACCEPT every one; a
REJECTED honest run is a false rejection (before the exact planar-arm geometry,
typically ground truth that float geometry could not decide; now only a sign left
undecided at the precision cap could cause one, and none is expected). For each seed S
in [--seed, --seed + --count) the scene is ``graspcert.campaigns.scenes.honest_scene(S)``
(fixed per seed; a draw the loader refuses, such as a forbidden start, is drawn again from
the seed's stream, and the seed is counted as redrawn): it is loaded, run with
``graspcert.run`` to a temporary trace and checked with ``verifier.check``. The tally is
per family (cspace n joints; planar arm links x joint limits x self-collision): scenes,
redrawn, runs, claims, ACCEPTED and REJECTED, CPU seconds (``time.process_time``) of the
runs and of the checks; and for the rejections each (invariant, check) pair with its
count and the first seed that shows it. ``--save-failures DIR`` writes ``sweep-S.toml``
(``graspcert run`` reads it), ``sweep-S.json`` and ``sweep-S.report.json`` (the
verifier's verdict) for each rejected seed.

Results go to ``benchmarks/results/honest-sweep.md`` (``--out``) with the command and
the machine. Exit status 0 when every run was ACCEPTED, 1 when any honest run was
REJECTED (or the reference or the verifier raised).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import re
import shlex
import subprocess
import sys
import tempfile
import time
import traceback
from collections import Counter, defaultdict
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import graspcert  # noqa: E402
from graspcert import verifier  # noqa: E402
from graspcert.campaigns.scenes import family, honest_draws  # noqa: E402
from graspcert.campaigns.toml_out import dumps  # noqa: E402
from graspcert.reference.scenario import parse  # noqa: E402

Pair = tuple[str, str]


@dataclass
class Tally:
    scenes: int = 0
    redrawn: int = 0  # seeds whose first draw the loader refused
    runs: int = 0
    grasped: int = 0
    cannot: int = 0
    accepted: int = 0
    rejected: int = 0
    errors: int = 0
    run_s: float = 0.0
    verify_s: float = 0.0
    exact_producer: int = 0  # planar-arm configurations the producer decided on its exact path
    exact_verifier: int = 0  # ... and the verifier (its note's count)
    undecided: int = 0  # configurations the verifier left undecided at its precision cap
    rejected_by_claim: Counter[str] = field(default_factory=Counter)


@dataclass
class Sweep:
    families: dict[str, Tally] = field(default_factory=lambda: defaultdict(Tally))
    redraw_reasons: Counter[str] = field(default_factory=Counter)  # per refused draw
    # (family, pair) -> [count, first seed]
    pairs: dict[tuple[str, Pair], list[int]] = field(default_factory=dict)
    rejected_seeds: list[int] = field(default_factory=list)
    errors: list[tuple[int, str]] = field(default_factory=list)

    def total(self) -> Tally:
        t = Tally()
        for f in self.families.values():
            for k in ("scenes", "redrawn", "runs", "grasped", "cannot", "accepted", "rejected",
                      "errors", "run_s", "verify_s", "exact_producer", "exact_verifier",
                      "undecided"):
                setattr(t, k, getattr(t, k) + getattr(f, k))
            t.rejected_by_claim.update(f.rejected_by_claim)
        return t


EXACT_NOTE = re.compile(r"interval arithmetic \((\d+) configurations; (\d+) undecided")


def _exact_counts(report: verifier.Report) -> tuple[int, int]:
    """(decided on the exact path, undecided) from the verifier's planar-arm note."""
    for note in report.notes:
        m = EXACT_NOTE.search(note)
        if m:
            return int(m.group(1)), int(m.group(2))
    return 0, 0


def _pairs(report: verifier.Report) -> list[Pair]:
    return sorted({(v.invariant, v.check or "-") for v in report.violations})


def _save(dir_: Path, seed: int, spec: dict[str, Any], report: verifier.Report | None,
          error: str | None) -> None:
    dir_.mkdir(parents=True, exist_ok=True)
    (dir_ / f"sweep-{seed}.toml").write_text(dumps(spec), "utf-8")
    (dir_ / f"sweep-{seed}.json").write_text(json.dumps(spec, indent=1) + "\n", "utf-8")
    verdict = report.as_dict() if report is not None else {"error": error}
    (dir_ / f"sweep-{seed}.report.json").write_text(json.dumps(verdict, indent=1) + "\n",
                                                    "utf-8")


def sweep(seeds: range, save: Path | None, progress: bool = True) -> Sweep:
    out = Sweep()
    with tempfile.TemporaryDirectory() as tmp:
        trace = Path(tmp) / "t.jsonl"
        for i, seed in enumerate(seeds):
            if progress and i and i % 100 == 0:
                t = out.total()
                print(f"  {i}/{len(seeds)} scenes, {t.rejected} rejected", file=sys.stderr)
            spec, refused = honest_draws(seed)
            fam = family(spec)
            tally = out.families[fam]
            tally.scenes += 1
            tally.redrawn += bool(refused)
            out.redraw_reasons.update(why.split(":", 1)[0] for why in refused)
            tally.runs += 1
            report: verifier.Report | None = None
            try:
                sc = parse(spec)
                t0 = time.process_time()
                res = graspcert.run(sc, trace)
                t1 = time.process_time()
                report = verifier.check(trace)
                t2 = time.process_time()
            except Exception:  # a crash is a failure too, not a reason to stop the sweep
                tally.errors += 1
                err = traceback.format_exc(limit=3)
                out.errors.append((seed, err.strip().splitlines()[-1]))
                if save is not None:
                    _save(save, seed, spec, None, err)
                continue
            tally.run_s += t1 - t0
            tally.verify_s += t2 - t1
            decided, undecided = _exact_counts(report)
            tally.exact_verifier += decided
            tally.undecided += undecided
            tally.exact_producer += int(getattr(sc.world, "exact_decided", 0))
            if res.claim == "grasped":
                tally.grasped += 1
            else:
                tally.cannot += 1
            if report.accepted:
                tally.accepted += 1
                continue
            tally.rejected += 1
            tally.rejected_by_claim[res.claim] += 1
            out.rejected_seeds.append(seed)
            for pair in _pairs(report):
                entry = out.pairs.setdefault((fam, pair), [0, seed])
                entry[0] += 1
            if save is not None:
                _save(save, seed, spec, report, None)
    return out


# ------------------------------------------------------------------------------ report


def _family_order(name: str) -> tuple[int, str]:
    return (0 if name.startswith("cspace") else 1, name)


def _git() -> str:
    try:
        rev = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT,
                             capture_output=True, text=True, check=True).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"],
                               cwd=ROOT, capture_output=True, text=True, check=True).stdout
    except (OSError, subprocess.CalledProcessError):
        return "unknown"
    return rev + (" (with uncommitted changes)" if dirty.strip() else "")


def render(result: Sweep, command: str, seeds: range, wall: float, note: str) -> str:
    tot = result.total()
    lines = [
        "# Honest sweep",
        "",
        f"Command: `{command}`",
        "",
        f"Machine: {platform.machine()}, {os.cpu_count()} CPUs, Python "
        f"{platform.python_version()}, {platform.system()} {platform.release()}. "
        f"Code: commit {_git()}.",
        "",
    ]
    if note:
        lines += [note, ""]
    lines += [
        f"Seeds {seeds.start} … {seeds.stop - 1}: {tot.scenes} scenes from "
        "`graspcert.campaigns.scenes.honest_scene(seed)` (fixed per seed), each loaded, run "
        "by the reference to a trace and checked by the verifier with ground truth. Every "
        "run is honest, so every trace should be ACCEPTED. Redrawn = seeds whose first draw "
        "the loader refused (a start that meets an obstacle or the arm itself, no grasp "
        "configuration near the object) and that were drawn again from the seed's stream "
        "until it took one. "
        "CPU seconds are `time.process_time()` summed over the runs and over the checks; "
        f"the whole sweep took {wall:.1f} s wall time.",
        "",
        f"**{tot.rejected} of {tot.runs} honest runs REJECTED** "
        f"({tot.rejected_by_claim['grasped']} claiming grasped, "
        f"{tot.rejected_by_claim['cannot-grasp']} claiming cannot grasp)"
        + (f"; {tot.errors} raised an exception" if tot.errors else "") + ".",
        "",
        "## By family",
        "",
        "| family | scenes | redrawn | runs | grasped | cannot grasp | ACCEPTED | REJECTED "
        "| rejected % | run CPU (s) | verify CPU (s) | exact: producer | exact: verifier "
        "| undecided |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    rows = sorted(result.families.items(), key=lambda kv: _family_order(kv[0]))
    for name, t in [*rows, ("**all**", tot)]:
        pct = f"{100 * t.rejected / t.runs:.1f}" if t.runs else "-"
        lines.append(f"| {name} | {t.scenes} | {t.redrawn} | {t.runs} | {t.grasped} | "
                     f"{t.cannot} | {t.accepted} | {t.rejected} | {pct} | {t.run_s:.2f} | "
                     f"{t.verify_s:.2f} | {t.exact_producer} | {t.exact_verifier} | "
                     f"{t.undecided} |")
    lines += ["", "Exact = planar-arm configurations that the float64 pass could not settle "
              "and the exact path (interval arithmetic with a symbolic zero test) decided, in "
              "the producer (its world's `exact_decided`, counted once per evaluation) and in "
              "the verifier (the count in its note); undecided = left open at the verifier's "
              "precision cap (the producer stops the run on one)."]
    lines += ["", "## Rejections by (invariant, check)", ""]
    if not result.pairs:
        lines.append("None: every honest run was ACCEPTED.")
    else:
        by_pair: dict[Pair, list[int]] = {}
        for (_, pair), (n, first) in result.pairs.items():
            e = by_pair.setdefault(pair, [0, first])
            e[0] += n
            e[1] = min(e[1], first)
        lines += ["| invariant | check | rejected runs | first seed |", "|---|---|---:|---:|"]
        for pair, (n, first) in sorted(by_pair.items(), key=lambda kv: (-kv[1][0], kv[0])):
            lines.append(f"| {pair[0]} | {pair[1]} | {n} | {first} |")
        lines += ["", "A rejected run may break more than one check; it is counted under each.",
                  "", "### By family", "",
                  "| family | invariant | check | rejected runs | first seed |",
                  "|---|---|---|---:|---:|"]
        for (fam, pair), (n, first) in sorted(
                result.pairs.items(), key=lambda kv: (_family_order(kv[0][0]), kv[0][1])):
            lines.append(f"| {fam} | {pair[0]} | {pair[1]} | {n} | {first} |")
    if result.errors:
        lines += ["", "## Exceptions", "", "| seed | error |", "|---:|---|"]
        lines += [f"| {s} | `{e}` |" for s, e in result.errors]
    if result.redraw_reasons:
        lines += ["", "## Refused draws by the key the loader names", "",
                  "| key | draws |", "|---|---:|"]
        lines += [f"| {k} | {n} |" for k, n in result.redraw_reasons.most_common()]
    lines += ["", "Reproduce one seed: `python benchmarks/honest_sweep.py --seed S --count 1 "
              "--no-write --save-failures DIR`, then `graspcert run DIR/sweep-S.toml -o t.jsonl && "
              "graspcert-verify t.jsonl`.", ""]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--count", type=int, default=1300,
                    help="scenes, one run each (default 1300)")
    ap.add_argument("--seed", type=int, default=0, help="first seed (default 0)")
    ap.add_argument("--out", type=Path, default=ROOT / "benchmarks" / "results" /
                    "honest-sweep.md", help="results file (default %(default)s)")
    ap.add_argument("--no-write", action="store_true", help="print only; no results file")
    ap.add_argument("--save-failures", type=Path, metavar="DIR",
                    help="write each rejected seed's scenario (TOML, JSON) and verdict here")
    ap.add_argument("--note", default="", help="a paragraph for the results file")
    args = ap.parse_args(argv)
    if args.count < 0 or args.seed < 0:
        ap.error("--count and --seed must be >= 0")
    seeds = range(args.seed, args.seed + args.count)
    start = time.perf_counter()
    result = sweep(seeds, args.save_failures)
    wall = time.perf_counter() - start

    tot = result.total()
    print(f"{tot.scenes} scenes: {tot.redrawn} redrawn, {tot.runs} runs "
          f"({tot.grasped} grasped, {tot.cannot} cannot grasp), {tot.accepted} ACCEPTED, "
          f"{tot.rejected} REJECTED, {tot.errors} errors; CPU run {tot.run_s:.1f} s, "
          f"verify {tot.verify_s:.1f} s; wall {wall:.1f} s")
    for name, t in sorted(result.families.items(), key=lambda kv: _family_order(kv[0])):
        if t.rejected or t.errors:
            print(f"  {name}: {t.rejected} of {t.runs} rejected"
                  + (f", {t.errors} errors" if t.errors else ""))
    for (fam, pair), (n, first) in sorted(result.pairs.items()):
        print(f"    {fam}: {pair[0]}/{pair[1]} x{n} (first seed {first})")
    for seed, err in result.errors:
        print(f"  seed {seed}: {err}")

    if not args.no_write:
        shown = list(argv if argv is not None else sys.argv[1:])
        command = shlex.join(["python", "benchmarks/honest_sweep.py", *shown])
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(render(result, command, seeds, wall, args.note), "utf-8")
        print(f"wrote {args.out}")
    return 1 if tot.rejected or tot.errors else 0


if __name__ == "__main__":
    sys.exit(main())
