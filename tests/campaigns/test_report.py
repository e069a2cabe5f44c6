"""campaigns/report/: summary.md and the plots from a campaign's rows
(docs/campaigns-report.md).

The rows are made by hand here; the numbers the summary must show are worked out in
the comments beside them.
"""

from __future__ import annotations

import re
import struct
import zlib
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import pytest
from hypothesis import given
from hypothesis import strategies as st

from graspcert.campaigns.report import write_report
from graspcert.campaigns.report.plots import plot_stems
from graspcert.campaigns.report.rows import number, stats

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
CELLS = {"cells-counts.png", "cells-outcomes.png", "cells-baselines.png"}  # per grid cell
RADIUS = "sensor.radius"


def row(run: str, outcome: str | None = "ok", claim: str | None = "grasped", **values: Any,
        ) -> dict[str, Any]:
    """A row as the driver makes it: every column present, None where blank."""
    base: dict[str, Any] = {
        "run": run, "scenario": f"scene-{run}", "source": "family:cspace-clutter",
        "family": "cspace-clutter", "seed": 1, "index": 0, "outcome": outcome,
        "claim": claim, "verdict": "ACCEPTED" if outcome == "ok" else None,
        "invariant": None, "error": None, "moves": None, "path_changes": None,
        "sensor_calls": None, "plans": None, "known_forbidden": None, "targets": 1,
        "cpu_s": None, "trace_bytes": None, "omniscient": None, "breadth_first": None,
        "trace": f"traces/{run}.jsonl.gz"}
    base.update(values)
    return base


def hand_rows() -> list[dict[str, Any]]:
    def counts(moves: int, pc: int, kf: int, omni: int | None, bf: int | None,
               cpu: float) -> dict[str, Any]:
        return {"moves": moves, "path_changes": pc, "known_forbidden": kf,
                "omniscient": omni, "breadth_first": bf, "cpu_s": cpu}

    return [
        # radius 0.1: three ok runs and a rejected one (whose counts must not count)
        row("a", **{RADIUS: 0.1}, **counts(10, 2, 5, 5, 40, 0.5)),
        row("b", **{RADIUS: 0.1}, **counts(6, 1, 3, 6, 12, 0.25)),
        row("c", claim="cannot-grasp", **{RADIUS: 0.1}, **counts(20, 4, 10, None, 30, 1.0)),
        row("d", outcome="rejected", invariant="distinct.finite", **{RADIUS: 0.1},
            **counts(99, 99, 1, 3, 1, 9.0)),
        # radius 0.2: one ok run without a breadth-first number, one crash
        row("e", **{RADIUS: 0.2}, **counts(8, 0, 0, 4, None, 0.125)),
        row("f", outcome="crashed", claim=None, error="worker died", **{RADIUS: 0.2}),
    ]


def table(text: str, first: str) -> list[str]:
    """The cells of the Markdown table row whose first cell is ``first``."""
    for line in text.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if line.startswith("|") and cells[0] == first:
            return cells
    raise AssertionError(f"no table row {first!r} in\n{text}")


def linked_plots(text: str) -> list[str]:
    return re.findall(r"\]\(plots/([^)]+)\)", text)


def png_size(path: Path) -> tuple[int, int]:
    """Width and height from a PNG's IHDR chunk, after checking the signature and the
    chunk's CRC; also that no chunk carries a time or a matplotlib version."""
    data = path.read_bytes()
    assert data[:8] == PNG_SIGNATURE
    length, kind = struct.unpack(">I4s", data[8:16])
    assert kind == b"IHDR" and length == 13
    body = data[12:29]
    assert struct.unpack(">I", data[29:33])[0] == zlib.crc32(body)
    assert b"tIME" not in data and b"Matplotlib version" not in data
    assert data.endswith(b"IEND\xaeB`\x82")
    width, height = struct.unpack(">II", data[16:24])
    return width, height


def report(tmp_path: Path, rows: Sequence[Mapping[str, object]], keys: Sequence[str],
           name: str = "out") -> tuple[str, Path]:
    out = tmp_path / name
    write_report(rows, keys, out, "hand-made")
    return (out / "summary.md").read_text(encoding="utf-8"), out


def test_summary_numbers(tmp_path: Path) -> None:
    text, _ = report(tmp_path, hand_rows(), [RADIUS])
    assert text.startswith("# hand-made\n")
    assert "6 runs, 2 grid cells (sensor.radius)" in text
    assert "over the 4 ok runs" in text
    # outcome | runs | grasped | cannot-grasp | no claim
    assert table(text, "ok") == ["ok", "4", "3", "1", "0"]
    assert table(text, "rejected") == ["rejected", "1", "1", "0", "0"]
    assert table(text, "crashed") == ["crashed", "1", "0", "0", "1"]
    assert table(text, "timeout") == ["timeout", "0", "0", "0", "0"]
    assert table(text, "**all**") == ["**all**", "6", "4", "1", "1"]
    # cell 0.1, ok runs a, b, c: moves 10, 6, 20; path changes 2, 1, 4;
    # moves / omniscient 10/5 = 2 and 6/6 = 1 (c has none); breadth-first / moves
    # 40/10 = 4, 12/6 = 2, 30/20 = 1.5; CPU 0.5, 0.25, 1.0
    assert table(text, "0.1") == ["0.1", "4", "3", "10 (6–20)", "2 (1–4)", "1.5 (1–2)",
                                  "2 (1.5–4)", "0.5 (0.25–1)"]
    # cell 0.2, ok run e: moves 8, 0 path changes, 8/4 = 2, no breadth-first, CPU 0.125
    assert table(text, "0.2") == ["0.2", "2", "1", "8", "0", "2", "—", "0.125"]
    # the theorem's bound: a 2 <= 5, b 1 <= 3, c 4 <= 10, e 0 <= 0 (d is not ok)
    assert "Holds on 4 of 4 ok runs with both counts." in text
    # ratios 2, 1, 2; b travelled the omniscient path
    assert "Moves / omniscient shortest path: 2 (1–2) over 3 runs" in text
    assert "the shortest path on 1." in text
    # 4, 2, 1.5; 82 breadth-first moves against 36: 2.28
    assert "Algorithm's moves: 2 (1.5–4) over 3 runs with both" in text
    assert "farther on 3, as far on 0, less on 0; 82 moves in all against 36 (2.28×)" in text
    # the extremes name the runs: c has the most moves and path changes, a the largest
    # ratios
    assert "most moves [`c`](traces/c.jsonl.gz) (20)" in text
    assert "largest breadth-first / moves [`a`](traces/a.jsonl.gz) (4)" in text
    # the runs not ok, with their reasons
    assert "- rejected, invariant `distinct.finite` (1): [`d`](traces/d.jsonl.gz)" in text
    assert "- crashed, worker died (1): [`f`](traces/f.jsonl.gz)" in text


def test_plots_exist_are_png_and_linked(tmp_path: Path) -> None:
    text, out = report(tmp_path, hand_rows(), [RADIUS])
    expected = {"moves-vs-omniscient.png", "path-changes-vs-known-forbidden.png",
                "breadth-first-ratio.png", "moves-by-sensor.radius.png",
                "path-changes-by-sensor.radius.png", "breadth-first-ratio-by-sensor.radius.png",
                *CELLS}
    assert {p.name for p in (out / "plots").iterdir()} == expected
    assert set(linked_plots(text)) == expected
    for name in expected:
        width, height = png_size(out / "plots" / name)
        assert width >= 600 and height >= 250  # the outcome bars of two cells are low


def test_determinism(tmp_path: Path) -> None:
    rows = hand_rows()
    keys = [RADIUS, "options.target_order"]
    for i, r in enumerate(rows):
        r["options.target_order"] = ["first", "nearest"][i % 2]
    _, one = report(tmp_path, rows, keys, "one")
    _, two = report(tmp_path, rows, keys, "two")
    files = sorted(p.relative_to(one) for p in one.rglob("*") if p.is_file())
    assert files == sorted(p.relative_to(two) for p in two.rglob("*") if p.is_file())
    assert len(files) == 1 + 3 + 2 * 3 + len(CELLS)  # no pairs: every run its own scene
    for f in files:
        assert (one / f).read_bytes() == (two / f).read_bytes(), f


def test_two_keys_cells_present_only(tmp_path: Path) -> None:
    rows = hand_rows()
    for r, order in zip(rows, ["first", "first", "nearest", "first", "nearest", "nearest"],
                        strict=True):
        r["options.target_order"] = order
    text, out = report(tmp_path, rows, [RADIUS, "options.target_order"])
    # (0.1, first): a, b and the rejected d; (0.1, nearest): c; (0.2, nearest): e and
    # the crashed f; no run has (0.2, first), so that cell is not in the table
    assert "3 grid cells (sensor.radius × options.target_order)" in text
    lines = [line for line in text.splitlines() if line.startswith("| 0.")]
    assert [[c.strip() for c in line.split("|")[1:5]] for line in lines] == [
        ["0.1", "first", "3", "2"], ["0.1", "nearest", "1", "1"], ["0.2", "nearest", "2", "1"]]
    # moves of a, b: 10, 6 -> median 8
    assert [c.strip() for c in lines[0].split("|")][5] == "8 (6–10)"
    assert (out / "plots" / "moves-by-options.target_order.png").is_file()


def test_no_grid_keys_one_cell(tmp_path: Path) -> None:
    text, out = report(tmp_path, hand_rows(), [])
    assert "6 runs, no grid." in text
    # all ok runs a, b, c, e: moves 6, 8, 10, 20; ratios 2, 1, 2; CPU
    # 0.125 0.25 0.5 1 -> median 0.375
    assert table(text, "all") == ["all", "6", "4", "9 (6–20)", "1.5 (0–4)", "2 (1–2)",
                                  "2 (1.5–4)", "0.375 (0.125–1)"]
    assert sorted(p.name for p in (out / "plots").iterdir()) == sorted([
        "breadth-first-ratio.png", "moves-vs-omniscient.png",
        "path-changes-vs-known-forbidden.png", *CELLS])


def test_one_run(tmp_path: Path) -> None:
    rows = [row("solo", moves=3, path_changes=1, known_forbidden=2, omniscient=3,
                breadth_first=9, cpu_s=0.01, **{RADIUS: 0.3})]
    text, out = report(tmp_path, rows, [RADIUS])
    assert table(text, "0.3") == ["0.3", "1", "1", "3", "1", "1", "3", "0.01"]
    assert "Holds on 1 of 1 ok run with both counts." in text
    assert "shortest path on 1." in text
    assert len(list((out / "plots").glob("*.png"))) == 6 + len(CELLS)
    for p in (out / "plots").glob("*.png"):
        png_size(p)


def test_no_baselines(tmp_path: Path) -> None:
    rows = [row(f"r{i}", moves=4 + i, path_changes=i, known_forbidden=2 * i, cpu_s=0.1,
                **{RADIUS: [0.1, 0.2][i % 2]}) for i in range(4)]
    text, out = report(tmp_path, rows, [RADIUS])
    assert "Omniscient shortest path: not in these rows" in text
    assert "Breadth-first exploration: not in these rows" in text
    assert table(text, "0.1")[5:7] == ["—", "—"]  # moves / omniscient, breadth-first
    names = sorted(p.name for p in (out / "plots").iterdir())
    assert names == ["cells-counts.png", "cells-outcomes.png", "moves-by-sensor.radius.png",
                     "path-changes-by-sensor.radius.png",
                     "path-changes-vs-known-forbidden.png"]  # no baselines' plot
    assert sorted(linked_plots(text)) == names


def test_only_failed_runs(tmp_path: Path) -> None:
    rows = [row("x", outcome="crashed", claim=None, error="boom"),
            row("y", outcome="timeout", claim=None, error="over 60 s"),
            row("z", outcome="rejected", invariant="on-plan", moves=5, path_changes=9,
                known_forbidden=1)]
    text, out = report(tmp_path, rows, [RADIUS])
    assert "No run ended ok (trace ACCEPTED), so there is nothing to plot." in text
    assert "No ok run to check." in text and "No ok run to compare." in text
    assert not (out / "plots").exists()
    assert linked_plots(text) == []
    assert table(text, "—")[1:3] == ["3", "0"]  # the cell of the blank grid value
    assert "- timeout, over 60 s (1): [`y`](traces/y.jsonl.gz)" in text


def test_none_values_and_text_numbers(tmp_path: Path) -> None:
    rows: list[dict[str, Any]] = [
        row("a", moves="12", path_changes="", known_forbidden=None, cpu_s="0.5",
            **{RADIUS: 0.1}),
        row("b", moves=None, path_changes=3, known_forbidden=4, omniscient=None,
            breadth_first=7, cpu_s=float("nan"), **{RADIUS: None}),
        {"run": "c", "outcome": "ok", "moves": 4},  # most columns missing
        row("d", claim=None, outcome=None),
        {},
    ]
    text, out = report(tmp_path, rows, [RADIUS])
    assert table(text, "0.1") == ["0.1", "1", "1", "12", "—", "—", "—", "0.5"]
    # b and c have no radius: the blank cell; their moves: 4 (b has none)
    assert table(text, "—")[:5] == ["—", "4", "2", "4", "3"]
    assert "Holds on 1 of 3 ok runs" not in text
    assert "Holds on 1 of 1 ok run with both counts." in text
    assert "2 ok runs without path changes or known forbidden points not counted." in text
    assert table(text, "unknown")[1] == "2"  # d (no outcome) and the empty row
    assert "[`row 5`]" not in text and "`row 5`" in text  # no trace, no link
    for p in (out / "plots").glob("*.png"):
        png_size(p)


def test_bound_not_held_is_named(tmp_path: Path) -> None:
    rows = [row("fine", moves=5, path_changes=1, known_forbidden=1),
            row("loose", moves=5, path_changes=0, known_forbidden=7),
            row("over", moves=9, path_changes=3, known_forbidden=2, scenario="s-over")]
    text, out = report(tmp_path, rows, [])
    assert "Holds on 2 of 3 ok runs with both counts; not on 1:" in text
    assert ("- [`over`](traces/over.jsonl.gz) (scenario `s-over`): 3 path changes, "
            "2 known forbidden") in text
    assert "per-call memory" in text
    assert "`fine`" not in text.split("## The theorem")[1].split("##")[0]
    png_size(out / "plots" / "path-changes-vs-known-forbidden.png")


def test_category_keys_and_stale_plots(tmp_path: Path) -> None:
    keys = ["options.target_order", "flag", "odd key/with:chars"]
    rows = [row(f"r{i}", moves=3 + i, path_changes=1, known_forbidden=2, omniscient=3,
                breadth_first=20 - i, cpu_s=0.1,
                **{"options.target_order": ["first", "nearest"][i % 2], "flag": i % 3 == 0,
                   "odd key/with:chars": [[1, 2], [3]][i % 2]}) for i in range(6)]
    out = tmp_path / "out"
    (out / "plots").mkdir(parents=True)
    (out / "plots" / "moves-by-old.png").write_bytes(PNG_SIGNATURE)
    write_report(rows, keys, out, "categories")
    text = (out / "summary.md").read_text(encoding="utf-8")
    names = {p.name for p in (out / "plots").iterdir()}
    assert "moves-by-old.png" not in names  # a previous report's plot is gone
    assert {"moves-by-flag.png", "moves-by-odd-key-with-chars.png",
            "breadth-first-ratio-by-options.target_order.png"} <= names
    assert len(names) == 3 + 3 * 3 + len(CELLS)
    # booleans in TOML spelling (false before true), lists as their JSON text
    assert "| first | true | [1, 2] |" in text and "| nearest | false | [3] |" in text


def test_stems() -> None:
    assert plot_stems(["sensor.radius", "options.target_order"]) == {
        "sensor.radius": "sensor.radius", "options.target_order": "options.target_order"}
    assert plot_stems(["a b", "a/b", "A-B", "../x", "", "é"]) == {
        "a b": "a-b", "a/b": "a-b-2", "A-B": "A-B-3", "../x": "x", "": "key", "é": "key-2"}
    assert len(plot_stems(["x" * 300])["x" * 300]) == 60


@given(st.lists(st.text(max_size=80), max_size=8, unique=True))
def test_stems_safe_and_distinct(keys: list[str]) -> None:
    stems = plot_stems(keys)
    assert list(stems) == keys
    for s in stems.values():
        assert re.fullmatch(r"[A-Za-z0-9_][A-Za-z0-9._-]{0,63}", s), s
        assert not s.endswith(".")
    assert len({s.lower() for s in stems.values()}) == len(keys)


@pytest.mark.parametrize(("value", "text"), [
    (3.0, "3"), (2.2777, "2.28"), (123.4, "123"), (99.96, "100"), (0.0412, "0.0412"),
    (1234.5, "1234"), (-0.5, "-0.5")])
def test_number(value: float, text: str) -> None:
    assert number(value) == text


def test_stats() -> None:
    assert stats([]) == "—"
    assert stats([7.0, 7.0]) == "7"
    assert stats([1.0, 2.0, 10.0, 4.0]) == "3 (1–10)"
