"""The verifier's ground truth on the vendor arms' collision meshes, old tree against new.

    python benchmarks/verify_mesh_bench.py --old REV            # print (--repeat 5)
    python benchmarks/verify_mesh_bench.py --old REV --write    # and write results/verify-mesh.md

For each vendor scenario (``panda-vendor-shelf``, ``ur5-vendor-wall``: example-robot-data's
URDF and collision meshes, the ``robots`` extra) one trace is made by this checkout's
producer, then verified by the tree at ``REV`` (checked out in a temporary git
worktree) and by this checkout, each in child processes (``python -S`` with the
tree's installed layout, ``scripts/tree.py``, first on ``PYTHONPATH``), a child of the
old tree and one of the new in turn, ``--repeat`` of each.  A child measures CPU
seconds (``time.process_time``) of ``check(path)``, ``check(path, world=False)`` (no
ground truth) and the B_T walk (``verifier/world/urdf_grasps.py``, timed inside
``check``), once (five times for the UR5, whose world part is small beside the rest);
the table has the least of each.  The world part is the first minus the second, and
the part this benchmark is about (docs/spatial.md, "Meshes", the verifier's
certificates) that minus the walk.  Both trees must accept with the same
notes but for the exact path's counts.
"""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
import sysconfig
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from benchmarks.cpu import machine, old_checkout, old_new_args, publish, tree  # noqa: E402

OUT = ROOT / "benchmarks" / "results" / "verify-mesh.md"
SCENARIOS = {"panda-vendor-shelf": 1, "ur5-vendor-wall": 5}  # runs per --repeat: the UR5's
# world part is a tenth of its verify time, so its minimum needs more runs to settle
CHILD = """
import json, sys, time
import graspcert.verifier as v
import graspcert.verifier.truth as truth
walk = [0.0]
inner = truth.grasp_walk
def timed(*a, **k):
    t = time.process_time()
    try:
        return inner(*a, **k)
    finally:
        walk[0] += time.process_time() - t
truth.grasp_walk = timed
path, repeat = sys.argv[1], int(sys.argv[2])
full = bare = walked = float("inf")
for _ in range(repeat):
    walk[0] = 0.0
    t = time.process_time()
    rep = v.check(path)
    full = min(full, time.process_time() - t)
    walked = min(walked, walk[0])
    t = time.process_time()
    v.check(path, world=False)
    bare = min(bare, time.process_time() - t)
print(json.dumps({"full": full, "bare": bare, "walk": walked, "accepted": rep.accepted,
                  "violations": len(rep.violations), "notes": rep.notes}))
"""



def measure(where: Path, trace: Path, repeat: int) -> dict[str, object]:
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(where),
                                                       sysconfig.get_paths()["purelib"],
                                                       sysconfig.get_paths()["platlib"]])}
    r = subprocess.run([sys.executable, "-S", "-c", CHILD, str(trace), str(repeat)],
                       cwd=trace.parent, env=env, capture_output=True, text=True,
                       check=False)
    if r.returncode != 0:
        raise SystemExit(f"{where}: exit {r.returncode}: {r.stderr.strip()[-400:]}")
    got: dict[str, object] = json.loads(r.stdout.strip().splitlines()[-1])
    return got


def _notes(notes: object) -> list[str]:
    assert isinstance(notes, list)
    return [re.sub(r"exact path decided \d+", "exact path decided N", str(n)) for n in notes]


def main() -> None:
    a = old_new_args(__doc__, OUT, ROOT)
    import graspcert
    with tempfile.TemporaryDirectory() as tmp:
        traces = {}
        for name in SCENARIOS:
            traces[name] = Path(tmp) / f"{name}.jsonl"
            graspcert.run(graspcert.load_scenario(name), str(traces[name]))
        with old_checkout(ROOT, a.old, Path(tmp)) as old_root:
            trees = {"old": tree(old_root), "new": tree(ROOT)}
            lines = ["# Verifying collision meshes", "",
                     f"`python benchmarks/verify_mesh_bench.py --old {a.old} --write`: CPU "
                     f"seconds in a child process per tree, the least of {a.repeat} runs "
                     f"({a.repeat * SCENARIOS['ur5-vendor-wall']} for the UR5), old and "
                     "new in turn, "
                     f"the tree at {a.old} against this one, on a trace of each vendor "
                     "scenario made by this checkout. World = verify minus verify "
                     "--no-world; mesh = world minus the B_T walk (urdf_grasps.py, "
                     "timed on its own). " + machine(), "",
                     "| scenario | tree | verify | --no-world | world | B_T walk | "
                     "world - walk | old / new (world - walk) | accepted |",
                     "|---|---|---|---|---|---|---|---|---|"]
            for name in SCENARIOS:
                got: dict[str, dict[str, object]] = {}
                for _ in range(a.repeat):  # old and new in turn, so that both meet the
                    for k in ("old", "new"):  # same load of a shared machine
                        one = measure(trees[k], traces[name], SCENARIOS[name])
                        seen = got.setdefault(k, one)
                        for x in ("full", "bare", "walk"):
                            seen[x] = min(float(seen[x]), float(one[x]))  # type: ignore[arg-type]
                if _notes(got["old"]["notes"]) != _notes(got["new"]["notes"]) or \
                        got["old"]["accepted"] != got["new"]["accepted"]:
                    raise SystemExit(f"{name}: the trees disagree: {got}")
                rest = {}
                for k in ("old", "new"):
                    g = got[k]
                    full, bare, walk = (float(g[x]) for x in ("full", "bare", "walk"))  # type: ignore[arg-type]
                    rest[k] = full - bare - walk
                    ratio = f"{rest['old'] / rest['new']:.1f}" if k == "new" else ""
                    lines.append(f"| {name} | {k} | {full:.3f} | {bare:.3f} | "
                                 f"{full - bare:.3f} | {walk:.3f} | {rest[k]:.3f} | "
                                 f"{ratio} | {g['accepted']} |")
    publish(lines, OUT, a.write)


if __name__ == "__main__":
    main()
