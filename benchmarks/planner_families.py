"""PI's planners on campaign family scenes (``python benchmarks/planner_bench.py --families``).

For every set of :data:`FAMILY_SETS` (each family of ``campaigns/families.py`` with its
default parameters, and a few parameter sets that campaigns use), scenes
``generate(family, seed, i, params)`` for i in [0, count) are parsed once (and then the
built-in scenarios, as a set ``built-ins``) and run
(``Run.algorithm``, trace to a temporary file) with every planner of
``options.planner`` (and ``search``, below), in this one process, the planners
alternating run by run so that all see the same conditions.  Per scene and planner:

* ``cpu``: CPU seconds of the whole run (``time.process_time``), the best of
  ``repeat`` runs (:func:`_runs`: of more for runs under 20 ms, of one over 1 s);
* ``pi``: CPU seconds inside ``planner.plan`` in that best run;
* the planners (:data:`VARIANTS`): ``adaptive``, ``astar``, and ``search``, ``adaptive``
  with ``layers_limit = 0``, its search as it was before breadth-first layers on small
  lattices (the code of 6abcb11: old and new side by side);
* ``moves``, ``plans``; ``omniscient``: the omniscient shortest path's moves
  (``benchmarks/run_bench.py``; none when no target is reachable).

The results file has, per set, the sums and the worst ratio of CPU (adaptive / astar),
the moves, and then every scene where ``adaptive``'s whole run is over 1.1 times
``astar``'s, with PI's own share, so that a slower run can be told apart from a
longer trajectory (whose sensing costs more whatever the planner's speed).
"""

from __future__ import annotations

import dataclasses
import math
import platform
import statistics
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import graspcert
from benchmarks.run_bench import omniscient_shortest
from graspcert import scenarios
from graspcert.campaigns.families import generate
from graspcert.reference.algorithm import Run
from graspcert.reference.planner import AdaptivePlanner, make_planner
from graspcert.reference.scenario import Scenario, parse
from graspcert.reference.scenario_fields import ScenarioError
from graspcert.traces.io import TraceWriter

ROOT = Path(__file__).resolve().parent.parent
SLOWER = 1.1  # the goal: adaptive's run at most 10% over astar's
# what is run: (options.planner, layers_limit or None for the default); ``search`` is
# ``adaptive`` as it was before breadth-first layers on small lattices (6abcb11)
VARIANTS = {"adaptive": ("adaptive", None), "astar": ("astar", None),
            "search": ("adaptive", 0)}

# (label, family, seed, params): the families' defaults, full moves, the paper's campaign
FAMILY_SETS: list[tuple[str, str, int, dict[str, object] | None]] = [
    ("cspace-clutter", "cspace-clutter", 1, None),
    ("cspace-clutter full", "cspace-clutter", 1, {"adjacency": "full"}),
    ("planar-clutter", "planar-clutter", 1, None),
    ("planar-clutter full", "planar-clutter", 1, {"adjacency": "full"}),
    ("planar-clutter paper-argument", "planar-clutter", 2026,
     {"min_links": 3, "max_links": 3, "lattice": 20000}),
    ("spatial-shelf", "spatial-shelf", 1, None),
    ("spatial-shelf panda", "spatial-shelf", 1, {"arm": "panda"}),
]


@dataclass
class Figures:
    """One planner on one scene."""

    cpu: float = math.inf
    pi: float = 0.0
    moves: int = 0
    plans: int = 0
    claim: str = ""


@dataclass
class SceneRow:
    name: str
    omniscient: int | None
    label: str = ""  # the set of FAMILY_SETS
    by: dict[str, Figures] = field(default_factory=dict)

    def ratio(self) -> float:
        return self.by["adaptive"].cpu / max(self.by["astar"].cpu, 1e-6)

    def pi_ratio(self) -> float:
        return self.by["adaptive"].pi / max(self.by["astar"].pi, 1e-6)


def _once(sc: Scenario, limit: int | None, trace: Path) -> tuple[float, float, Run, str]:
    """One whole run: (CPU s, CPU s inside PI, the run, its claim)."""
    spent = [0.0]
    t0 = time.process_time()
    with TraceWriter(trace) as w:
        run = Run(sc, w)
        planner = make_planner(sc.options.planner, sc.lattice)
        if limit is not None and isinstance(planner, AdaptivePlanner):
            planner.layers_limit = limit
        inner = planner.plan

        def timed(*args: Any) -> Any:
            t = time.process_time()
            try:
                return inner(*args)
            finally:
                spent[0] += time.process_time() - t

        planner.plan = timed  # type: ignore[method-assign]
        run.planner = planner
        claim = run.algorithm().claim
    return time.process_time() - t0, spent[0], run, claim


def scene(sc: Scenario, repeat: int, folder: Path, omniscient: bool = True) -> SceneRow:
    """Every planner of :data:`VARIANTS` on ``sc``; the omniscient shortest path if
    ``omniscient`` (or, for a built-in, where the run grasps without a URDF arm)."""
    row = SceneRow(sc.name, None)
    by = {v: (sc.with_options(planner=p), lim) for v, (p, lim) in VARIANTS.items()}
    for v in VARIANTS:
        row.by[v] = Figures()
    want = dict.fromkeys(by, 1)  # runs per planner, set after the first round
    for r in range(max(repeat, 40)):
        for p, (one, lim) in by.items():
            if r >= want[p]:
                continue
            cpu, pi, run, claim = _once(one, lim, folder / "t.jsonl")
            f = row.by[p]
            if cpu < f.cpu:
                f.cpu, f.pi = cpu, pi
            f.moves, f.plans = run.counts.moves, run.counts.plans
            f.claim = claim
            if r == 0:
                want[p] = _runs(cpu, repeat)
    if omniscient or (row.by["adaptive"].claim == "grasped"
                      and sc.spec["robot"]["kind"] != "urdf"):
        row.omniscient = omniscient_shortest(sc)
    return row


def _runs(cpu: float, repeat: int) -> int:
    """How many runs a figure is the best of, from the first run's CPU s: ``repeat``;
    as many as fill 0.2 s (at most 40) under 20 ms; one over 1 s (noise of a few per
    cent, where ratios are far from 1)."""
    if cpu > 1.0:
        return 1
    if cpu < 0.02:
        return max(repeat, min(40, math.ceil(0.2 / max(cpu, 1e-4))))
    return repeat


def _summary(label: str, rows: list[SceneRow]) -> tuple[str, str]:
    """The set's row of CPU and its row of moves."""
    def total(v: str, key: str) -> str:
        return f"{sum(getattr(r.by[v], key) for r in rows):.3f}"

    worst = max(rows, key=SceneRow.ratio)
    slower = sum(1 for r in rows if r.ratio() > SLOWER)
    pi = max(rows, key=SceneRow.pi_ratio)
    cpu = (f"| {label} | {len(rows)} | {total('adaptive', 'cpu')} | {total('astar', 'cpu')} | "
           f"{total('search', 'cpu')} | {worst.ratio():.2f} ({worst.name}) | {slower} | "
           f"{total('adaptive', 'pi')} | {total('astar', 'pi')} | {total('search', 'pi')} | "
           f"{pi.pi_ratio():.2f} ({pi.name}) |")
    reach = [r for r in rows if r.omniscient is not None]  # a target is reachable
    om = [r.omniscient for r in reach if r.omniscient is not None]
    ma = [r.by["adaptive"].moves for r in reach]
    mb = [r.by["astar"].moves for r in reach]
    both = [r for r in reach if r.omniscient]
    far = max(both, key=lambda r: r.by["adaptive"].moves / (r.omniscient or 1), default=None)
    far_s = (f"{far.name}: {far.by['adaptive'].moves} / {far.by['astar'].moves} / "
             f"{far.omniscient}" if far else "")
    moves = (f"| {label} | {len(rows)} | {len(reach)} | {sum(ma)} / {sum(mb)} / {sum(om)} | "
             f"{_median(ma)} / {_median(mb)} / {_median(om)} | {far_s} |")
    return cpu, moves


def _median(xs: list[int]) -> str:
    return f"{statistics.median(xs):g}" if xs else ""


def _slow(r: SceneRow) -> str:
    a, b = r.by["adaptive"], r.by["astar"]
    om = "" if r.omniscient is None else str(r.omniscient)
    return (f"| {r.label} | {r.name} | {a.cpu:.4f} | {b.cpu:.4f} | {r.ratio():.2f} | {a.pi:.4f} | "
            f"{b.pi:.4f} | {a.cpu - a.pi:.4f} | {b.cpu - b.pi:.4f} | {a.plans} / {b.plans} | "
            f"{a.moves} / {b.moves} / {om} |")


def _builtins() -> list[Scenario]:
    """The built-in scenarios that load here (a vendor's arm may not be installed)."""
    out = []
    for name in scenarios.names():
        try:
            out.append(graspcert.load_scenario(name))
        except ScenarioError:
            print(f"{name}: not loaded (a vendor's package missing?)", flush=True)
    return out


def run_families(count: int, repeat: int, write: bool, argv: list[str]) -> int:
    """Every set of :data:`FAMILY_SETS`, ``count`` scenes each; the results file."""
    head = ("| scenes | n | CPU s adaptive (sum) | CPU s astar (sum) | CPU s search "
            "(sum) | worst CPU ratio adaptive / astar (scene) | scenes over 1.1 | "
            "PI CPU s adaptive | PI CPU s astar | PI CPU s search | worst PI CPU ratio "
            "adaptive / astar (scene) |\n"
            "|---|--:|--:|--:|--:|---|--:|--:|--:|--:|---|")
    mhead = ("| scenes | n | reachable | moves adaptive / astar / omniscient (sums) | "
             "moves (medians) | most moves / omniscient: scene, adaptive / astar / "
             "omniscient |\n|---|--:|--:|--:|--:|---|")
    lines, mlines, slow = [head], [mhead], []
    print(head, flush=True)
    with tempfile.TemporaryDirectory() as d:
        for label, family, seed, params in FAMILY_SETS:
            parse(generate(family, seed, count, params))  # imports (yourdfpy), not timed
            rows = [scene(parse(generate(family, seed, i, params)), repeat, Path(d))
                    for i in range(count)]
            for r in rows:
                if r.by["search"].moves != r.by["adaptive"].moves:
                    print(f"WARNING {r.name}: layers and search moved differently")
            cpu, moves = _summary(label, rows)
            lines.append(cpu)
            mlines.append(moves)
            print(cpu, flush=True)
            slow += [dataclasses.replace(r, label=label) for r in rows if r.ratio() > SLOWER]
        rows = [scene(sc, repeat, Path(d), omniscient=False) for sc in _builtins()]
        cpu, moves = _summary("built-ins", rows)
        lines.append(cpu)
        mlines.append(moves)
        print(cpu, flush=True)
        slow += [dataclasses.replace(r, label="built-ins") for r in rows if r.ratio() > SLOWER]
    lines += ["", *mlines]
    print("\n".join(["", *mlines]), flush=True)
    tail = ["", f"Scenes where `adaptive`'s whole run takes over {SLOWER} times `astar`'s "
            "(CPU s; PI: inside `plan`; rest: sensing, probing, trace):", "",
            "| scenes | scene | adaptive | astar | ratio | PI adaptive | PI astar | "
            "rest adaptive | rest astar | plans adaptive / astar | moves adaptive / astar / "
            "omniscient |",
            "|---|---|--:|--:|--:|--:|--:|--:|--:|--:|--:|"] + [_slow(r) for r in slow]
    print("\n".join(tail), flush=True)
    if write:
        sets = ", ".join(f"`{lab}` ({fam}, seed {seed}{', ' + str(p) if p else ''})"
                         for lab, fam, seed, p in FAMILY_SETS)
        text = (
            "# PI's planners on the campaign families\n\n"
            f"Command: `python benchmarks/planner_bench.py {' '.join(argv)}`  \n"
            f"Machine: {platform.machine()}, Python {platform.python_version()}; CPU seconds "
            f"(`time.process_time`) of the whole run, best of {repeat} (of up to 40 for runs "
            "under 20 ms, of 1 over 1 s), in one process, the planners alternating: "
            "`adaptive` (the default), `astar`, and `search`, `adaptive` with "
            "`layers_limit = 0`: the search as it was before breadth-first layers on "
            "small lattices (6abcb11). PI: CPU s inside `plan`. Scenes "
            f"`generate(family, seed, i, params)`, i < {count}: {sets}. Moves: sums over the "
            "scenes where a target is reachable (`reachable`; the omniscient shortest path from "
            "q0 to the nearest one), medians over the same; the worst scene is the one of "
            "most moves / omniscient for `adaptive`.\n\n"
            + "\n".join(lines + tail) + "\n"
        )
        out = ROOT / "benchmarks" / "results" / "planner-families.md"
        out.write_text(text, encoding="utf-8")
        print(f"wrote {out.relative_to(ROOT)}")
    return 0
