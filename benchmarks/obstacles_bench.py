"""Benchmark many obstacles: CPU seconds of load + run (producer) and of verification.

    python benchmarks/obstacles_bench.py                      # all kinds and sizes
    python benchmarks/obstacles_bench.py --sizes 10 1000 --kinds circle

Per kind of obstacle (cspace boxes, cspace balls, planar-arm circles, planar-arm
polygons) and per count (10, 100, 1,000, 10,000, 20,000 by default), a random scene
with a fixed seed is written as a TOML file; the table gives the CPU seconds
(``time.process_time``) of loading that file, of the run writing its trace, and of
the verifier checking the trace with ground truth, side by side, with the verdict.
The obstacles are small and spread over a region larger than the robot can reach,
and none touches the start, so the run senses and moves as in an ordinary scene.
``--write FILE`` also writes the table with the command to FILE;
``benchmarks/results/obstacles.md`` holds the table before and after the broad phase.
"""

from __future__ import annotations

import argparse
import json
import math
import platform
import random
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from graspcert import verifier  # noqa: E402
from graspcert.api import run  # noqa: E402
from graspcert.reference.scenario import load  # noqa: E402

KINDS = ("box", "ball", "circle", "polygon")
SIZES = (10, 100, 1_000, 10_000, 20_000)


def _toml_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(float(v)) if isinstance(v, float) else str(v)
    if isinstance(v, str):
        return json.dumps(v)
    return "[" + ", ".join(_toml_value(x) for x in v) + "]"


def _toml(spec: dict[str, Any], obstacles: list[tuple[str, Any]]) -> str:
    """A scenario as TOML text (only the shapes this benchmark writes)."""
    lines = [f"name = {_toml_value(spec['name'])}"]
    for table in ("space", "robot", "sensor", "start", "targets"):
        lines.append(f"[{table}]")
        lines += [f"{k} = {_toml_value(v)}" for k, v in spec[table].items()]
    for shape, body in obstacles:
        lines.append("[[obstacles]]")
        if shape == "polygon":
            lines.append(f"polygon = {_toml_value(body)}")
        else:
            inner = ", ".join(f"{k} = {_toml_value(v)}" for k, v in body.items())
            lines.append(f"{shape} = {{ {inner} }}")
    return "\n".join(lines) + "\n"


def _cspace(kind: str, count: int, rng: random.Random) -> str:
    """A 2-joint lattice of 61 x 61 points on [0, 6]^2; start (0, 0), target (6, 6)."""
    size = 0.4 * math.sqrt(10 / count)  # the obstacles cover about the same share
    obstacles: list[tuple[str, Any]] = []
    while len(obstacles) < count:
        c = (rng.uniform(-1.0, 7.0), rng.uniform(-1.0, 7.0))
        if min(math.dist(c, (0.0, 0.0)), math.dist(c, (6.0, 6.0))) < 2 * size + 0.3:
            continue
        if kind == "box":
            lo = [round(x - size / 2, 6) for x in c]
            hi = [round(x + size / 2, 6) for x in c]
            obstacles.append(("box", {"lower": lo, "upper": hi}))
        else:
            obstacles.append(("ball", {"center": [round(x, 6) for x in c],
                                       "radius": round(size / 2, 6)}))
    spec = {"name": f"bench-{kind}-{count}",
            "space": {"lower": [0.0, 0.0], "upper": [6.0, 6.0], "points": [61, 61],
                      "adjacency": "axis"},
            "robot": {"kind": "cspace"}, "sensor": {"radius": 1.5},
            "start": {"q": [0.0, 0.0]}, "targets": {"configurations": [[6.0, 6.0]]}}
    return _toml(spec, obstacles)


def _near_start_arm(c: tuple[float, float], reach: float) -> bool:
    """Within ``reach`` of the straight start arm, the segment (0, 0)-(2, 0)."""
    x = min(max(c[0], 0.0), 2.0)
    return math.dist(c, (x, 0.0)) < reach


def _planar(kind: str, count: int, rng: random.Random) -> str:
    """A 2-link arm (links 1, 1) on a 48 x 48 lattice of [-pi, pi)^2, among obstacles
    spread over [-4, 4]^2 (its reach is 2); start straight along x, target folded."""
    size = 0.1 * math.sqrt(10 / count)
    obstacles: list[tuple[str, Any]] = []
    while len(obstacles) < count:
        c = (rng.uniform(-4.0, 4.0), rng.uniform(-4.0, 4.0))
        if _near_start_arm(c, 2 * size + 0.1) or math.dist(c, (0.0, 0.0)) < 2 * size + 0.1:
            continue
        if kind == "circle":
            obstacles.append(("circle", {"center": [round(x, 6) for x in c],
                                         "radius": round(size, 6)}))
        else:
            a = rng.uniform(0.0, math.pi / 2)
            verts = [[round(c[0] + size * math.cos(a + j * math.pi / 2), 6),
                      round(c[1] + size * math.sin(a + j * math.pi / 2), 6)] for j in range(4)]
            obstacles.append(("polygon", verts))
    step = 2 * math.pi / 48
    spec = {"name": f"bench-{kind}-{count}",
            "space": {"lower": [-math.pi, -math.pi], "upper": [math.pi - step, math.pi - step],
                      "points": [48, 48], "adjacency": "axis"},
            "robot": {"kind": "planar-arm", "links": [1.0, 1.0], "self_collision": True},
            "sensor": {"radius": 1.5 * step}, "start": {"q": [0.0, 0.0]},
            "targets": {"configurations": [[math.pi / 2, math.pi / 2]]}}
    return _toml(spec, obstacles)


def scene_text(kind: str, count: int, seed: int) -> str:
    """The TOML text of one benchmark scene (deterministic in its arguments)."""
    rng = random.Random(f"{seed}-{kind}-{count}")
    return (_cspace if kind in ("box", "ball") else _planar)(kind, count, rng)


def measure(kind: str, count: int, seed: int, folder: Path) -> dict[str, Any]:
    """CPU seconds of load, run and verify for one scene."""
    path = folder / f"{kind}-{count}.toml"
    path.write_text(scene_text(kind, count, seed), encoding="utf-8")
    trace = folder / f"{kind}-{count}.trace.jsonl"
    t0 = time.process_time()
    sc = load(path)
    t1 = time.process_time()
    res = run(sc, trace)
    t2 = time.process_time()
    report = verifier.check(trace, world=True)
    t3 = time.process_time()
    return {"kind": kind, "count": count, "load": t1 - t0, "run": t2 - t1,
            "verify": t3 - t2, "claim": res.claim, "events": res.events,
            "verdict": "ACCEPTED" if report.accepted else "REJECTED"}


def table(rows: list[dict[str, Any]]) -> str:
    out = ["| obstacles | count | load s | run s | load + run s | verify s | claim | "
           "events | verdict |",
           "|---|---:|---:|---:|---:|---:|---|---:|---|"]
    for r in rows:
        out.append(f"| {r['kind']} | {r['count']:,} | {r['load']:.2f} | {r['run']:.2f} | "
                   f"{r['load'] + r['run']:.2f} | {r['verify']:.2f} | {r['claim']} | "
                   f"{r['events']} | {r['verdict']} |")
    return "\n".join(out)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--kinds", nargs="+", choices=KINDS, default=list(KINDS))
    ap.add_argument("--sizes", nargs="+", type=int, default=list(SIZES))
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--write", metavar="FILE", type=Path, help="write the table to FILE")
    a = ap.parse_args()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for kind in a.kinds:
            for count in a.sizes:
                rows.append(measure(kind, count, a.seed, Path(tmp)))
                print(table(rows[-1:]).splitlines()[-1], flush=True)
    text = table(rows)
    print(text)
    if a.write is not None:
        cmd = "python benchmarks/obstacles_bench.py " + " ".join(sys.argv[1:])
        a.write.write_text(f"# Many obstacles: CPU seconds\n\nCommand: `{cmd.strip()}`\n\n"
                       f"Machine: {platform.machine()}, Python {platform.python_version()}\n\n"
                       f"{text}\n", encoding="utf-8")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
