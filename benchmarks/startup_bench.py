"""Start-up: what ``graspcert --version`` and a small run cost, old tree against new.

    python benchmarks/startup_bench.py --old REV            # print
    python benchmarks/startup_bench.py --old REV --write    # and write results/startup.md

Each command runs in a child process of its own, as child CPU seconds (user + system,
``resource.getrusage``), the least of ``--repeat`` runs, side by side for the tree at
``REV`` (checked out in a temporary git worktree) and for this checkout.  Both trees
are laid out as installed by ``scripts/tree.py`` and run by this interpreter with
``-S`` and the site-packages folder on ``PYTHONPATH`` (so no editable install decides
which tree is imported); the imports a command makes are counted too.
"""

from __future__ import annotations

import os
import resource
import subprocess
import sys
import sysconfig
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from benchmarks.cpu import machine, old_checkout, old_new_args, publish, tree  # noqa: E402

OUT = ROOT / "benchmarks" / "results" / "startup.md"
COUNT = ("import sys, runpy\nsys.argv = ['graspcert', *sys.argv[1:]]\n"
         "try:\n    runpy.run_module('graspcert', run_name='__main__')\n"
         "except SystemExit:\n    pass\n"
         "print(len(sys.modules), file=sys.stderr)")



def cpu(args: list[str], where: Path, repeat: int) -> tuple[float, int]:
    """The least child CPU of ``repeat`` runs of ``python -S -c COUNT ARGS``, and how
    many modules the run had loaded."""
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(where),
                                                       sysconfig.get_paths()["purelib"],
                                                       sysconfig.get_paths()["platlib"]])}
    best, modules = float("inf"), 0
    with tempfile.TemporaryDirectory() as tmp:
        for _ in range(repeat):
            before = resource.getrusage(resource.RUSAGE_CHILDREN)
            r = subprocess.run([sys.executable, "-S", "-c", COUNT, *args], cwd=tmp, env=env,
                               capture_output=True, text=True, check=False)
            after = resource.getrusage(resource.RUSAGE_CHILDREN)
            if r.returncode != 0:
                raise SystemExit(f"{args}: exit {r.returncode}: {r.stderr.strip()[-300:]}")
            used = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
            best = min(best, used)
            modules = int(r.stderr.strip().splitlines()[-1])
    return best, modules


def main() -> None:
    a = old_new_args(__doc__, OUT, ROOT)
    commands = [["--version"], ["scenarios"], ["run", "two-link-reach", "-o", "t.jsonl", "--force"]]
    with tempfile.TemporaryDirectory() as tmp, old_checkout(ROOT, a.old, Path(tmp)) as old_root:
        trees = {"old": tree(old_root), "new": tree(ROOT)}
        lines = ["# Start-up", "",
                 f"`python benchmarks/startup_bench.py --old {a.old} --write`: child CPU "
                 f"seconds, the least of {a.repeat} runs, the tree at {a.old} against "
                 "this one. " + machine(), "",
                 "| command | old (CPU s) | new (CPU s) | new / old | modules old | "
                 "modules new |", "|---|---|---|---|---|---|"]
        for args in commands:
            (t_old, m_old), (t_new, m_new) = (cpu(args, trees[k], a.repeat)
                                              for k in ("old", "new"))
            lines.append(f"| `graspcert {' '.join(args)}` | {t_old:.3f} | {t_new:.3f} | "
                         f"{t_new / t_old:.2f} | {m_old} | {m_new} |")
    publish(lines, OUT, a.write)


if __name__ == "__main__":
    main()
