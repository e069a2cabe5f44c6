"""Helpers for the verifier tests: produce traces with the reference, edit them, check them.

The tests may use the producer (that is what they test the verifier against); the
verifier itself may not (tests/test_architecture.py).
"""

from __future__ import annotations

import copy
import json
from collections.abc import Iterable
from pathlib import Path
from typing import Any

from hypothesis import strategies as st

import graspcert
import verifier
from reference.scenario import Scenario, parse

Record = dict[str, Any]


def produce(sc: Scenario, path: Path) -> list[Record]:
    """Run the reference on a scenario; return the trace's records."""
    graspcert.run(sc, path)
    return read(path)


def read(path: Path) -> list[Record]:
    return [json.loads(line) for line in path.read_text("utf-8").splitlines()]


def lines(records: Iterable[Record]) -> list[str]:
    return [json.dumps(r, separators=(",", ":")) for r in records]


def verify(records: Iterable[Record], world: bool = True) -> verifier.Report:
    return verifier.check_lines(lines(records), world=world)


def invariants(report: verifier.Report) -> set[str]:
    return {v.invariant for v in report.violations}


def renumber(records: list[Record]) -> list[Record]:
    """Give the events seq 1, 2, 3, ... again (after an insertion or deletion)."""
    out = [records[0]]
    for i, r in enumerate(records[1:], start=1):
        out.append({**r, "seq": i})
    return out


def clone(records: list[Record]) -> list[Record]:
    return copy.deepcopy(records)


# ------------------------------------------------------------------------ replaying a trace


def replay(records: list[Record]) -> list[dict[str, Any]]:
    """For each record: the state *before* it (robot, B_T, q^T, known set, plan).

    A plain re-reading of a trace that is known to be valid, so the mutation tests can
    pick meaningful corruptions; it checks nothing.
    """
    hdr = records[0]
    memory = hdr["scenario"]["options"]["memory"]
    pos = tuple(hdr["q0"])
    bt = [tuple(t) for t in hdr["targets"]]
    known: set[tuple[int, ...]] = set()
    learned: set[tuple[int, ...]] = set()
    q_t = None
    plan: list[tuple[int, ...]] | None = None
    out = []
    for r in records:
        out.append({"robot": pos, "B_T": list(bt), "q_T": q_t, "known": set(known),
                    "learned": set(learned), "plan": plan})
        t = r.get("type")
        if t == "select":
            q_t = tuple(r["target"])
        elif t == "algorithm1" and memory == "per-call":
            known = set()
        elif t == "sense":
            pts = {tuple(p) for p in r["forbidden"]}
            known |= pts
            learned |= pts
        elif t in ("procedure1", "procedure2"):
            gone = {tuple(p) for p in (r["removed"] if t == "procedure1" else [r["removed"]])}
            bt = [p for p in bt if p not in gone]
        elif t == "plan":
            plan = [tuple(p) for p in r["path"]] if r["result"] == "path" else None
        elif t == "moves":
            pos = tuple(r["points"][-1])
    return out


def ball(records: list[Record], at: list[int]) -> list[list[int]]:
    """Y(at) from the header's stencil, clipped to X."""
    hdr = records[0]
    dims = hdr["scenario"]["space"]["points"]
    out = []
    for d in hdr["stencil"]:
        p = [a + b for a, b in zip(at, d, strict=True)]
        if all(0 <= k < m for k, m in zip(p, dims, strict=True)):
            out.append(p)
    return sorted(out)


# ------------------------------------------------------------------------ random worlds


@st.composite
def cspace_worlds(draw: Any) -> dict[str, Any]:
    """Small random cspace scenarios (n = 2..3) as TOML-shaped mappings.

    Obstacle faces fall on quarter steps, so many of them lie exactly on lattice values:
    the cases where an inexact evaluation would disagree with the exact one.
    """
    n = draw(st.integers(2, 3))
    top = 11 if n == 2 else 6
    points = [draw(st.integers(3, top)) for _ in range(n)]
    scale = draw(st.sampled_from([1.0, 0.1, 0.3, 0.25]))
    lower = [draw(st.sampled_from([0.0, -1.0, -0.7, 0.2])) for _ in range(n)]
    upper = [round(lo + (p - 1) * scale, 10) for lo, p in zip(lower, points, strict=True)]
    adjacency = draw(st.sampled_from(["axis", "full"]))

    def coord(i: int) -> float:
        quarter: int = draw(st.integers(-1, 4 * (points[i] - 1) + 1))
        return float(round(lower[i] + quarter * scale / 4, 10))

    obstacles: list[dict[str, Any]] = []
    for _ in range(draw(st.integers(0, 6))):
        if draw(st.booleans()):
            a = [coord(i) for i in range(n)]
            b = [coord(i) for i in range(n)]
            obstacles.append({"box": {"lower": [min(x, y) for x, y in zip(a, b, strict=True)],
                                      "upper": [max(x, y) for x, y in zip(a, b, strict=True)]}})
        else:
            obstacles.append({"ball": {"center": [coord(i) for i in range(n)],
                                       "radius": draw(st.integers(1, 8)) * scale / 4}})
    move = scale * (n**0.5 if adjacency == "full" else 1.0)
    radius = round(move * draw(st.sampled_from([1.0, 1.5, 2.0, 2.5])), 10) + 1e-9
    start = [draw(st.integers(0, p - 1)) for p in points]
    targets = draw(st.lists(st.tuples(*(st.integers(0, p - 1) for p in points)),
                            min_size=1, max_size=4, unique=True))
    return {
        "name": "random-cspace",
        "space": {"lower": lower, "upper": upper, "points": points, "adjacency": adjacency},
        "robot": {"kind": "cspace"},
        "obstacles": obstacles,
        "sensor": {"radius": radius},
        "start": {"q": [round(lower[i] + start[i] * scale, 10) for i in range(n)]},
        "targets": {"configurations": [[round(lower[i] + t[i] * scale, 10) for i in range(n)]
                                       for t in targets]},
        "options": {"memory": draw(st.sampled_from(["persistent", "per-call"])),
                    "target_order": draw(st.sampled_from(["first", "nearest"]))},
    }


@st.composite
def arm_worlds(draw: Any) -> dict[str, Any]:
    """Small random planar arms (2 links) among circles and triangles."""
    points = draw(st.integers(13, 21))
    lim = draw(st.sampled_from([3.0, 2.5]))
    links = [draw(st.sampled_from([0.5, 0.8, 1.0])) for _ in range(2)]
    obstacles: list[dict[str, Any]] = []
    for _ in range(draw(st.integers(0, 3))):
        cx, cy = draw(st.integers(-15, 15)) / 10, draw(st.integers(-15, 15)) / 10
        if draw(st.booleans()):
            obstacles.append({"circle": {"center": [cx, cy],
                                         "radius": draw(st.integers(1, 4)) / 10}})
        else:
            w = draw(st.integers(1, 5)) / 10
            obstacles.append({"polygon": [[cx, cy], [cx + w, cy], [cx + w / 2, cy + w]]})
    step = 2 * lim / (points - 1)
    start = [draw(st.integers(0, points - 1)) for _ in range(2)]
    targets = draw(st.lists(st.tuples(st.integers(0, points - 1), st.integers(0, points - 1)),
                            min_size=1, max_size=3, unique=True))
    return {
        "name": "random-arm",
        "space": {"lower": [-lim] * 2, "upper": [lim] * 2, "points": [points] * 2},
        "robot": {"kind": "planar-arm", "links": links, "self_collision": True},
        "obstacles": obstacles,
        "sensor": {"radius": step * 1.5},
        "start": {"q": [-lim + k * step for k in start]},
        "targets": {"configurations": [[-lim + k * step for k in t] for t in targets]},
    }


def scenario(spec: dict[str, Any]) -> Scenario:
    return parse(spec)
