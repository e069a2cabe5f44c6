"""Benchmark many obstacles: CPU seconds of load + run (producer) and of verification.

    python benchmarks/obstacles_bench.py                      # the cspace and planar kinds
    python benchmarks/obstacles_bench.py --sizes 10 1000 --kinds circle
    python benchmarks/obstacles_bench.py --kinds urdf --sizes 2000 20000 --repeats 2

Per kind of obstacle (cspace boxes, cspace balls, planar-arm circles, planar-arm
polygons) and per count (10, 100, 1,000, 10,000, 20,000 by default), a random scene
with a fixed seed is written as a TOML file; the table gives the CPU seconds
(``time.process_time``) of loading that file, of the run writing its trace, and of
the verifier checking the trace with ground truth, side by side, with the verdict.
The obstacles are small and spread over a region larger than the robot can reach,
and none touches the start, so the run senses and moves as in an ordinary scene.
``--write FILE`` also writes the table with the command to FILE;
``benchmarks/results/obstacles.md`` holds the table before and after the broad phase.

``urdf``: the scenario ``scenarios/panda-shelf.toml`` (a Panda reaching into a shelf,
16^7 lattice) with ``count`` more small spheres and boxes (radius or half side 1 to 4
cm) scattered between 0.9 and 3 m from the shoulder, none within 0.35 m of a
primitive's centre at the start; 95 % lie beyond 1.4 m, out of the arm's reach.  Each
scene is measured with the broad phase off (both sides' worlds built with
``broad_phase=False``) and on, alternately, ``--repeats`` times; the table gives the
least CPU seconds of each step.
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
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from graspcert import verifier  # noqa: E402
from graspcert.api import run  # noqa: E402
from graspcert.reference.scenario import load  # noqa: E402

KINDS = ("box", "ball", "circle", "polygon")
SIZES = (10, 100, 1_000, 10_000, 20_000)
URDF_SIZES = (2_000, 20_000)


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


def _urdf(count: int, rng: random.Random) -> str:
    """panda-shelf.toml with ``count`` more small spheres and boxes (module docstring)."""
    import numpy as np

    from graspcert.reference.urdf import builtin_arm

    arm = builtin_arm("panda")
    start = np.array([[0.0, -0.3, 0.0, -1.9, 0.0, 2.8, 0.8]])  # the scenario's q0
    centres = arm.primitive_poses(start)[0, :, :3, 3]
    shoulder = np.array([0.0, 0.0, 0.333])
    lines: list[str] = []
    while len(lines) < count:
        r = rng.uniform(0.9, 1.4) if rng.random() < 0.05 else rng.uniform(1.4, 3.0)
        d = np.array([rng.gauss(0.0, 1.0) for _ in range(3)])
        c = shoulder + r * d / np.linalg.norm(d)
        if np.min(np.linalg.norm(centres - c, axis=1)) < 0.35:
            continue
        size = round(rng.uniform(0.01, 0.04), 3)
        xyz = [round(float(x), 4) for x in c]
        if rng.random() < 0.5:
            lines.append(f"[[obstacles]]\nsphere = {{ center = {_toml_value(xyz)}, "
                         f"radius = {size} }}")
        else:
            lo = _toml_value([round(x - size, 4) for x in xyz])
            hi = _toml_value([round(x + size, 4) for x in xyz])
            lines.append(f"[[obstacles]]\nbox = {{ lower = {lo}, upper = {hi} }}")
    base = (ROOT / "scenarios" / "panda-shelf.toml").read_text(encoding="utf-8")
    return base + "\n" + "\n".join(lines) + "\n"


def scene_text(kind: str, count: int, seed: int) -> str:
    """The TOML text of one benchmark scene (deterministic in its arguments)."""
    rng = random.Random(f"{seed}-{kind}-{count}")
    if kind == "urdf":
        return _urdf(count, rng)
    return (_cspace if kind in ("box", "ball") else _planar)(kind, count, rng)


@contextmanager
def broad_phase(on: bool) -> Iterator[None]:
    """With ``on`` False, the urdf worlds both sides build have the broad phase off."""
    if on:
        yield
        return
    from graspcert.reference import scenario_urdf as rs
    from graspcert.reference.spatial import SpatialArmWorld
    from graspcert.verifier.world import urdf as vs

    class Producer(SpatialArmWorld):
        def __init__(self, *args: Any, **kw: Any) -> None:
            super().__init__(*args, **kw, broad_phase=False)

    class Verifier(vs.SpatialWorld):
        def __init__(self, *args: Any, **kw: Any) -> None:
            super().__init__(*args, **kw, broad_phase=False)

    # the scenario loader and the verifier's world builder look these names up when
    # they build a urdf world
    saved = vars(rs)["SpatialArmWorld"], vars(vs)["SpatialWorld"]
    vars(rs)["SpatialArmWorld"], vars(vs)["SpatialWorld"] = Producer, Verifier
    try:
        yield
    finally:
        vars(rs)["SpatialArmWorld"], vars(vs)["SpatialWorld"] = saved


def measure_urdf(count: int, seed: int, folder: Path, repeats: int) -> list[dict[str, Any]]:
    """Off and on, alternately, ``repeats`` times: the least CPU seconds of each step."""
    path = folder / f"urdf-{count}.toml"
    path.write_text(scene_text("urdf", count, seed), encoding="utf-8")
    load(ROOT / "scenarios" / "panda-shelf.toml")  # untimed: the URDF reader's imports
    best: dict[bool, dict[str, Any]] = {}
    for _ in range(repeats):
        for on in (False, True):
            with broad_phase(on):
                got = measure("urdf", count, seed, folder, write=False)
            got["phase"] = "on" if on else "off"
            old = best.get(on)
            if old is not None:
                for key in ("load", "run", "verify"):
                    got[key] = min(got[key], old[key])
                assert (got["claim"], got["events"], got["verdict"]) == \
                    (old["claim"], old["events"], old["verdict"])
            best[on] = got
            print(f"  urdf {count:,} broad phase {got['phase']}: load {got['load']:.2f} "
                  f"run {got['run']:.2f} verify {got['verify']:.2f}", flush=True)
    return [best[False], best[True]]


def measure(kind: str, count: int, seed: int, folder: Path, write: bool = True
            ) -> dict[str, Any]:
    """CPU seconds of load, run and verify for one scene (written first unless
    ``write`` is False)."""
    path = folder / f"{kind}-{count}.toml"
    if write:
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
    """The rows as a Markdown table; rows with a ``phase`` (urdf) get that column."""
    phase = any("phase" in r for r in rows)
    out = ["| obstacles | count | " + ("broad phase | " if phase else "")
           + "load s | run s | load + run s | verify s | claim | events | verdict |",
           "|---|---:|" + ("---|" if phase else "") + "---:|---:|---:|---:|---|---:|---|"]
    for r in rows:
        out.append(f"| {r['kind']} | {r['count']:,} | "
                   + (f"{r['phase']} | " if phase else "")
                   + f"{r['load']:.2f} | {r['run']:.2f} | {r['load'] + r['run']:.2f} | "
                   f"{r['verify']:.2f} | {r['claim']} | {r['events']} | {r['verdict']} |")
    return "\n".join(out)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--kinds", nargs="+", choices=(*KINDS, "urdf"), default=list(KINDS))
    ap.add_argument("--sizes", nargs="+", type=int, default=None,
                    help=f"default {' '.join(map(str, SIZES))}; urdf alone: "
                         f"{' '.join(map(str, URDF_SIZES))}")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--repeats", type=int, default=2, help="urdf: runs of each, off and on")
    ap.add_argument("--write", metavar="FILE", type=Path, help="write the table to FILE")
    a = ap.parse_args()
    rows = []
    urdf_rows: list[dict[str, Any]] = []
    with tempfile.TemporaryDirectory() as tmp:
        for kind in a.kinds:
            sizes = a.sizes or (URDF_SIZES if kind == "urdf" else SIZES)
            for count in sizes:
                if kind == "urdf":
                    urdf_rows += measure_urdf(count, a.seed, Path(tmp), a.repeats)
                    continue
                rows.append(measure(kind, count, a.seed, Path(tmp)))
                print(table(rows[-1:]).splitlines()[-1], flush=True)
    text = "\n\n".join(([table(rows)] if rows else [])
                        + ([table(urdf_rows)] if urdf_rows else []))
    print(text)
    if a.write is not None:
        cmd = "python benchmarks/obstacles_bench.py " + " ".join(sys.argv[1:])
        a.write.write_text(f"# Many obstacles: CPU seconds\n\nCommand: `{cmd.strip()}`\n\n"
                       f"Machine: {platform.machine()}, Python {platform.python_version()}\n\n"
                       f"{text}\n", encoding="utf-8")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
