"""The count plots show the present: read back from the recording, at every event.

For each example trace, the .rrd's blueprint gives each count plot's series, its x axis
(from where to where around the time cursor) and its y axis; the recording gives each
series' points.  With the cursor put on every event in turn, each plot must hold the
cursor inside its x range (not on the edge), show nothing after it, have a point of
each series at the cursor whose value is the trace's count there (counted here, from
the records, not by the viewer's code), on a y axis that holds that value clear of its
edges.  That is what a person reads off the plot at that moment.
"""

from __future__ import annotations

import itertools
from collections import defaultdict
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pyarrow as pa
import pytest
from rerun.chunk import RrdReader

from graspcert.traces.io import read_all
from graspcert.viewer.record import save_rrd
from tests.support import EXAMPLES

TRACES = ["two-link-detour", "sealed-start", "ur5-self-collision", "four-joint-maze",
          "ur5-enclosed", "walled-target", "three-link-clutter"]
KEYS = ("known_q", "moves", "plans", "path_changes", "n_bt")

pytestmark = pytest.mark.usefixtures("no_display")


def expected_counts(records: list[dict[str, Any]]) -> dict[int, dict[str, int]]:
    """The counts after each event, from the trace's own records."""
    header = records[0]
    per_call = (header["scenario"].get("options") or {}).get("memory") == "per-call"
    known: set[tuple[int, ...]] = set()
    now = {"known_q": 0, "moves": 0, "plans": 0, "path_changes": 0,
           "n_bt": len(header["targets"])}
    out = {0: dict(now)}
    for r in records[1:]:
        kind = r["type"]
        if kind == "algorithm1" and per_call:
            known = set()
        elif kind == "sense":
            known |= {tuple(p) for p in r["forbidden"]}
        elif kind == "plan":
            now["plans"] += 1
        elif kind == "moves":
            now["moves"] += len(r["points"])
        elif kind == "blocked":
            now["path_changes"] += 1
        if "n_bt" in r:
            now["n_bt"] = r["n_bt"]
        now["known_q"] = len(known)
        out[r["seq"]] = dict(now)
    return out


@dataclass(frozen=True)
class Bound:
    kind: str  # "Absolute", "CursorRelative" or "Infinite"
    value: int

    def at(self, cursor: int) -> float:
        if self.kind == "Infinite":
            return float("inf")
        return self.value + (cursor if self.kind == "CursorRelative" else 0)


@dataclass(frozen=True)
class Plot:
    name: str
    keys: list[str]
    x: tuple[Bound, Bound]  # the x axis' view range
    visible_end: Bound  # where the data drawn ends, on the event timeline
    y: tuple[float, float]


def _bound(union: pa.Array, i: int) -> Bound:
    code = union.type_codes[i].as_py()
    name = union.type.field(union.type.type_codes.index(code)).name
    value = union[i].value
    return Bound(name, 0 if value is None else int(value.as_py()))


def _one(batch: pa.RecordBatch, column: str) -> Any:
    """The last row's value of a blueprint column (a list of one item)."""
    return batch.column(column).to_pylist()[-1][0]


def read_plots(rrd: Path) -> list[Plot]:
    """The time series views of ``stats/`` in the recording's blueprint."""
    reader = RrdReader(rrd)
    stores = reader.blueprints()
    assert len(stores) == 1, "one layout, sent once, sized to the whole run"
    parts: dict[str, dict[str, Any]] = defaultdict(dict)
    for ch in reader.stream(store=stores[0]).to_chunks():
        path = ch.entity_path
        if not path.startswith("/view/"):
            continue
        view, _, part = path[len("/view/"):].partition("/")
        batch = ch.to_record_batch()
        if part == "":
            parts[view]["class"] = _one(batch, "ViewBlueprint:class_identifier")
            parts[view]["name"] = _one(batch, "ViewBlueprint:display_name")
            parts[view]["origin"] = _one(batch, "ViewBlueprint:space_origin")
        elif part == "ViewContents":
            parts[view]["keys"] = batch.column("ViewContents:query").to_pylist()[-1]
        elif part == "ScalarAxis":
            parts[view]["y"] = tuple(_one(batch, "ScalarAxis:range"))
        elif part == "TimeAxis":
            cell = batch.column("TimeAxis:view_range")
            rng = (cell.chunk(0) if isinstance(cell, pa.ChunkedArray) else cell).values
            parts[view]["x"] = (_bound(rng.field("start"), len(rng) - 1),
                                _bound(rng.field("end"), len(rng) - 1))
        elif part == "VisibleTimeRanges":
            cell = batch.column("VisibleTimeRanges:ranges")
            lst = (cell.chunk(0) if isinstance(cell, pa.ChunkedArray) else cell).values
            for i in range(len(lst)):
                if lst.field("timeline")[i].as_py() == "event":
                    parts[view]["visible_end"] = _bound(lst.field("range").field("end"), i)
    plots = []
    for p in parts.values():
        if p.get("class") == "TimeSeries" and p.get("origin") == "stats":
            plots.append(Plot(p["name"], [k.removeprefix("/stats/") for k in p["keys"]],
                              p["x"], p["visible_end"], p["y"]))
    return plots


def read_series(rrd: Path) -> dict[str, dict[int, float]]:
    """Each count's points on the event timeline: event -> value (one point per event)."""
    out: dict[str, dict[int, float]] = defaultdict(dict)
    for ch in RrdReader(rrd).stream().to_chunks():
        if not ch.entity_path.startswith("/stats/"):
            continue
        batch = ch.to_record_batch()
        if "Scalars:scalars" not in batch.schema.names:
            continue
        key = ch.entity_path.removeprefix("/stats/")
        for seq, value in zip(batch.column("event").to_pylist(),
                              batch.column("Scalars:scalars").to_pylist(), strict=True):
            if value is None:
                continue
            assert seq not in out[key], f"{key}: two points at event {seq}"
            out[key][seq] = value[0]
    return out


@pytest.mark.parametrize("name", TRACES)
def test_every_count_plot_shows_the_value_at_the_cursor(name: str, tmp_path: Path) -> None:
    trace = EXAMPLES / f"{name}.jsonl"
    records = read_all(trace)
    want = expected_counts(records)
    rrd = tmp_path / "t.rrd"
    save_rrd(trace, rrd)
    plots = read_plots(rrd)
    series = read_series(rrd)
    assert sorted(k for p in plots for k in p.keys) == sorted(KEYS)
    last = max(want)
    assert want[last]["moves"] == records[-1]["totals"]["moves"]
    for cursor in sorted(want):
        for p in plots:
            lo, hi = p.x[0].at(cursor), p.x[1].at(cursor)
            assert lo <= 0 and cursor + 1 <= hi, (p.name, cursor, lo, hi)
            # the plot draws nothing after the cursor
            assert p.visible_end.at(cursor) == cursor, (p.name, cursor)
            y_lo, y_hi = p.y
            room = 0.02 * (y_hi - y_lo)
            for key in p.keys:
                value = series[key].get(cursor)
                assert value == want[cursor][key], (name, p.name, key, cursor, value)
                assert y_lo + room <= value <= y_hi - room, (p.name, key, cursor, p.y)


def test_a_long_trace_fills_its_plots(tmp_path: Path) -> None:
    """On a trace of hundreds of events the x axis starts at event 0 and the empty part
    after the cursor is a small share of the plot, at the end of the run."""
    trace = EXAMPLES / "four-joint-maze.jsonl"
    last = read_all(trace)[-1]["seq"]
    assert last > 500
    rrd = tmp_path / "t.rrd"
    save_rrd(trace, rrd)
    for p in read_plots(rrd):
        lo, hi = p.x[0].at(last), p.x[1].at(last)
        assert -0.1 * last <= lo <= 0
        assert (hi - last) / (hi - lo) <= 0.1, p.name


@pytest.mark.parametrize("name", ["two-link-detour", "four-joint-maze"])
def test_the_event_panel_ends_at_the_cursor(name: str, tmp_path: Path) -> None:
    """The panel's text at each event starts with that event's own line and holds no
    line of a later event; event numbers are printed whole."""
    trace = EXAMPLES / f"{name}.jsonl"
    records = read_all(trace)
    rrd = tmp_path / "t.rrd"
    save_rrd(trace, rrd)
    texts: dict[int, str] = {}
    for ch in RrdReader(rrd).stream().to_chunks():
        if ch.entity_path == "/events_recent":
            batch = ch.to_record_batch()
            for seq, text in zip(batch.column("event").to_pylist(),
                                 batch.column("TextDocument:text").to_pylist(), strict=True):
                if text is not None:
                    texts[seq] = text[0]
    assert sorted(texts) == [r["seq"] if i else 0 for i, r in enumerate(records)]
    for seq, text in texts.items():
        numbers = [int(line.split()[0][1:]) for line in text.splitlines()
                   if line.startswith("#")]
        assert numbers[0] == seq and max(numbers) == seq, (seq, numbers[:3])
        assert numbers == sorted(numbers, reverse=True)


def _cspace_key_and_bounds(rrd: Path) -> tuple[list[list[float]], dict[str, list[float]]]:
    reader = RrdReader(rrd)
    bounds = None
    for ch in reader.stream(store=reader.blueprints()[0]).to_chunks():
        if ch.entity_path.endswith("/VisualBounds2D"):  # a cspace robot's only 2-D view
            assert bounds is None
            bounds = ch.to_record_batch().column("VisualBounds2D:range").to_pylist()[-1][0]
    key = None
    for ch in reader.stream().to_chunks():
        if ch.entity_path == "/cspace/legend":
            key = ch.to_record_batch().column("Points2D:positions").to_pylist()[0]
    assert bounds is not None and key is not None
    return key, bounds


@pytest.mark.parametrize("points", [[80, 10], [10, 80], [30, 30], [200, 3]])
def test_the_colour_key_stays_clear_of_the_box_and_in_view(points: list[int],
                                                          tmp_path: Path) -> None:
    """Issue 22: in a wide, low box the key sat on the data and its lines ran into each
    other.  Now the key is right of the box, inside the view's bounds, its lines apart
    by at least a fortieth of the view's height, for any shape of box."""
    import graspcert

    w, h = points
    sc = graspcert.scenario_from_dict({
        "name": "shape", "space": {"lower": [0.0, 0.0], "upper": [w - 1.0, h - 1.0],
                                   "points": points},
        "robot": {"kind": "cspace"}, "sensor": {"radius": 1.5},
        "start": {"q": [0.0, 0.0]}, "targets": {"configurations": [[w - 1.0, h - 1.0]]}})
    trace = tmp_path / "t.jsonl"
    graspcert.run(sc, trace)
    rrd = tmp_path / "t.rrd"
    save_rrd(trace, rrd)
    key, bounds = _cspace_key_and_bounds(rrd)
    (x0, x1), (y0, y1) = bounds["x_range"], bounds["y_range"]
    for x, y in key:
        assert x > w + 0.15 * max(w, h)  # clear of the box's right side
        assert x0 < x < x1 and y0 < y < y1
    ys = sorted(y for _, y in key)
    assert min(b - a for a, b in itertools.pairwise(ys)) >= (y1 - y0) / 40
    assert x0 <= -0.15 * max(w, h)  # room for the joint's label left of the box
