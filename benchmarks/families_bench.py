"""The scene families of campaigns (campaigns/families.py): CPU per run and outcome mix.

    python benchmarks/families_bench.py                     # 20 scenes per family, seed 1
    python benchmarks/families_bench.py --count 50 --seed 7
    python benchmarks/families_bench.py --family spatial-shelf --params '{"arm": "panda"}'

For each family, scenes ``generate(family, seed, i, params)`` for i in [0, count) are
generated, loaded with ``parse``, run by the reference (``graspcert.api.run``, the
default options) into a temporary trace and checked by the verifier
(``graspcert.verifier.check``, with ground truth).  CPU seconds (``time.process_time``,
one process, nothing in parallel) are taken for each stage separately, after one
untimed scene per family that pays the imports (yourdfpy: about 0.6 s).  The table goes
to stdout in Markdown (docs/campaigns-families.md quotes it); exit status 1 if any run
was not ACCEPTED.
"""

from __future__ import annotations

import argparse
import json
import shlex
import statistics
import sys
import tempfile
import time
from collections import Counter
from pathlib import Path

from graspcert import api, verifier
from graspcert.campaigns.families import FAMILIES, generate
from graspcert.reference.scenario import parse


def bench(family: str, seed: int, count: int, params: dict[str, object] | None,
          folder: Path) -> tuple[str, bool]:
    gen: list[float] = []
    load: list[float] = []
    run: list[float] = []
    check: list[float] = []
    changes: list[int] = []
    claims: Counter[str] = Counter()
    verdicts: Counter[str] = Counter()
    parse(generate(family, seed, count, params))  # warm-up: imports (yourdfpy), not timed
    for i in range(count):
        t = time.process_time()
        data = generate(family, seed, i, params)
        t1 = time.process_time()
        sc = parse(data)
        t2 = time.process_time()
        trace = folder / f"{data['name']}.jsonl"
        result = api.run(sc, trace)
        t3 = time.process_time()
        report = verifier.check(trace)
        t4 = time.process_time()
        gen.append(t1 - t)
        load.append(t2 - t1)
        run.append(t3 - t2)
        check.append(t4 - t3)
        changes.append(result.counts.path_changes)
        claims[result.claim] += 1
        verdicts[report.status] += 1
        trace.unlink()

    def stat(xs: list[float]) -> str:
        return f"{statistics.mean(xs):.3f} / {statistics.median(xs):.3f} / {max(xs):.3f}"

    label = family if not params else f"{family} {json.dumps(params, sort_keys=True)}"
    total = [a + b + c + d for a, b, c, d in zip(gen, load, run, check, strict=True)]
    row = (f"| {label} | {count} | {claims['grasped']} / {claims['cannot-grasp']} | "
           f"{verdicts['ACCEPTED']} | {stat(gen)} | {stat(load)} | {stat(run)} | "
           f"{stat(check)} | {stat(total)} | {int(statistics.median(changes))} / "
           f"{max(changes)} |")
    return row, verdicts["ACCEPTED"] == count


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--count", type=int, default=20, help="scenes per family (20)")
    ap.add_argument("--seed", type=int, default=1, help="the families' seed (1)")
    ap.add_argument("--family", action="append", choices=list(FAMILIES),
                    help="a family (repeatable; default all)")
    ap.add_argument("--params", type=json.loads, default=None,
                    help="parameters as a JSON object (applied to every family given)")
    args = ap.parse_args(argv)
    print(f"`{shlex.join(['python', 'benchmarks/families_bench.py', *sys.argv[1:]])}`")
    print()
    print("| family | runs | grasped / cannot | ACCEPTED | generate CPU s | parse CPU s | "
          "run CPU s | verify CPU s | total CPU s | path changes |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    ok = True
    with tempfile.TemporaryDirectory() as tmp:
        for fam in args.family or list(FAMILIES):
            row, good = bench(fam, args.seed, args.count, args.params, Path(tmp))
            ok = ok and good
            print(row, flush=True)
    print()
    print("CPU columns: mean / median / max per scene; path changes: median / max.")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
