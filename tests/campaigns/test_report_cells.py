"""The report's figures per grid cell and per pair (campaigns/report/cells.py), read back
from the matplotlib figures they draw: boxes and medians per cell, outcome shares, log
axes where tails are long, categorical grid values, labels that do not overlap, and
the pairing of runs that differ in one grid key only."""

from __future__ import annotations

import itertools
import statistics
from pathlib import Path
from typing import Any

import matplotlib
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from graspcert.campaigns.report import write_report
from graspcert.campaigns.report.cells import cell_label, paired, plan_cell_plots
from graspcert.campaigns.report.plots import RC, make_axis, plan_plots
from graspcert.campaigns.report.rows import Run, read_row
from tests.campaigns.test_report import linked_plots, row

KEYS = ["sensor.radius", "options.target_order"]


def grid_rows() -> list[dict[str, Any]]:
    """Six scenes under 2 radii x 2 orders, moves with a long tail, one rejected run and
    one scene met twice in a cell (so it pairs nowhere there)."""
    rows = []
    for scene, radius, order in itertools.product(range(6), (0.25, 0.5), ("first", "nearest")):
        moves = (3 + scene) * (2 if order == "nearest" else 1) * (40 if scene == 5 else 1)
        rows.append(row(f"s{scene}-{radius}-{order}", scenario=f"scene-{scene}",
                        moves=moves, path_changes=scene % 3, sensor_calls=1 + scene,
                        known_forbidden=4, omniscient=3 + scene, breadth_first=10 * moves,
                        cpu_s=0.01 * (1 + scene), **{KEYS[0]: radius, KEYS[1]: order}))
    rows[0]["outcome"] = "rejected"  # scene 0, 0.25, first
    rows.append(row("again", scenario="scene-1", moves=9, **{KEYS[0]: 0.5, KEYS[1]: "first"}))
    return rows


def runs_of(rows: list[dict[str, Any]]) -> list[Run]:
    return [read_row(i, r, KEYS) for i, r in enumerate(rows)]


def drawn(name: str, runs: list[Run]) -> Figure:
    plans = {p.file: (size, draw) for p, size, draw in
             [*plan_plots(runs, KEYS, "t"), *plan_cell_plots(runs, KEYS, "t")]}
    size, draw = plans[name]
    with matplotlib.rc_context(RC):
        fig = Figure(figsize=size, dpi=80, layout="constrained")
        FigureCanvasAgg(fig)
        draw(fig)
        fig.canvas.draw()
    return fig


def test_boxes_per_cell_hold_each_cells_median() -> None:
    runs = runs_of(grid_rows())
    fig = drawn("cells-counts.png", runs)
    moves_ax = fig.axes[0]
    cells = [(0.25, "first"), (0.25, "nearest"), (0.5, "first"), (0.5, "nearest")]
    ok = [r for r in runs if r.ok]
    labels = [t.get_text() for t in moves_ax.get_xticklabels()]
    counts = [sum(r.cell == c for r in ok) for c in cells]
    assert labels == [f"{cell_label(KEYS, c)}\n({n})" for c, n in zip(cells, counts, strict=True)]
    assert counts == [5, 6, 7, 6]  # the rejected run is out; "again" is in
    medians = [float(t.get_text()) for t in moves_ax.texts]
    assert medians == [statistics.median(r.moves for r in ok if r.cell == c and r.moves)
                       for c in cells]
    assert moves_ax.get_yscale() == "log"  # scene 5's moves are 40 times the rest
    assert fig.axes[1].get_yscale() == "linear"  # path changes 0..2: no long tail


def test_log_axis_keeps_zero_counts() -> None:
    rows = grid_rows()
    for r in rows:
        scene = int(r["scenario"].removeprefix("scene-"))
        r["path_changes"] = 500 if scene == 5 else 1 if scene >= 2 else 0
    fig = drawn("cells-counts.png", runs_of(rows))
    ax = fig.axes[1]
    assert ax.get_yscale() == "symlog" and ax.get_ylim()[0] == 0.0


def test_outcome_bars_are_the_cells_shares() -> None:
    rows = grid_rows()
    rows[1]["claim"] = "cannot-grasp"  # 0.25 nearest: 1 of 6
    runs = runs_of(rows)
    ax = drawn("cells-outcomes.png", runs).axes[0]
    widths: dict[str, list[float]] = {}
    for bars in ax.containers:
        widths[bars.get_label().split(" (")[0]] = [b.get_width() for b in bars]
    # one bar per cell, in the cells' order (drawn top to bottom)
    assert widths["rejected"] == pytest.approx([100 / 6, 0, 0, 0])
    assert widths["cannot-grasp"] == pytest.approx([0, 100 / 6, 0, 0])
    assert widths["grasped"] == pytest.approx([500 / 6, 500 / 6, 100, 100])


def test_grid_values_are_categories_evenly_spaced() -> None:
    axis = make_axis("sensor.radius", [0.25, 1.0, 0.5, 0.25, None])
    assert axis is not None and axis.numeric
    assert dict(axis.position) == {0.25: 0.0, 0.5: 1.0, 1.0: 2.0}
    assert [s for _, s in axis.ticks] == ["0.25", "0.5", "1.0"]
    assert axis.spread < 0.5  # a value's runs never reach halfway to the next value
    fig = drawn("moves-by-sensor.radius.png", runs_of(grid_rows()))
    ax = fig.axes[0]
    assert [t.get_text() for t in ax.get_xticklabels()] == ["0.25", "0.5"]
    xs = [x for coll in ax.collections for x, _ in coll.get_offsets()]
    assert xs and all(min(abs(x - 0), abs(x - 1)) <= 0.3 for x in xs)


@pytest.mark.parametrize("name", ["cells-counts.png", "cells-baselines.png",
                                  "moves-by-options.target_order.png"])
def test_tick_labels_do_not_overlap(name: str) -> None:
    fig = drawn(name, runs_of(grid_rows()))
    canvas = fig.canvas
    assert isinstance(canvas, FigureCanvasAgg)
    renderer = canvas.get_renderer()
    for ax in fig.axes:
        boxes = [t.get_window_extent(renderer) for t in ax.get_xticklabels() if t.get_text()]
        for a, b in itertools.pairwise(boxes):
            assert a.x1 <= b.x0, (name, a, b)


def test_pairs_are_the_same_scene_with_the_other_values_equal() -> None:
    runs = runs_of(grid_rows())
    got = {(a.run, b.run) for a, b in paired([r for r in runs if r.ok], 1, "first", "nearest")}
    # 0.25: scenes 1..5 (scene 0's "first" was rejected); 0.5: scenes 0, 2..5 (scene 1
    # is met twice at "first", so it pairs with nothing there)
    want = {(f"s{s}-0.25-first", f"s{s}-0.25-nearest") for s in range(1, 6)}
    want |= {(f"s{s}-0.5-first", f"s{s}-0.5-nearest") for s in (0, 2, 3, 4, 5)}
    assert got == want


def test_paired_plot_shows_the_median_ratio(tmp_path: Path) -> None:
    runs = runs_of(grid_rows())
    fig = drawn("paired-options.target_order.png", runs)
    # moves at "nearest" are twice those at "first" on every scene
    assert fig.axes[0].get_title() == "median ratio 2 (10 pairs)"
    write_report(grid_rows(), KEYS, tmp_path, "t")
    text = (tmp_path / "summary.md").read_text(encoding="utf-8")
    assert "paired-options.target_order.png" in linked_plots(text)
    assert "paired-sensor.radius.png" in linked_plots(text)


def test_the_docs_figures_come_from_the_script() -> None:
    """docs/campaigns-report.md shows exactly the figures scripts/campaign_figures.py
    writes, and each is there."""
    import re

    from tests.support import ROOT

    text = (ROOT / "docs" / "campaigns-report.md").read_text(encoding="utf-8")
    shown = re.findall(r"\(images/campaign-([^)]+)\.png\)", text)
    script = (ROOT / "scripts" / "campaign_figures.py").read_text(encoding="utf-8")
    named = re.search(r"FIGURES = \(([^)]*)\)", script)
    assert named is not None
    assert shown == re.findall(r'"([^"]+)"', named.group(1))
    for name in shown:
        assert (ROOT / "docs" / "images" / f"campaign-{name}.png").is_file(), name
