"""The report's figures per grid cell and per pair of runs (docs/campaigns-report.md).

A grid cell is one combination of grid values; every run of a cell ran the same
options on its own scene.  :func:`plan_cell_plots` plans

* ``cells-counts.png``: box plots per cell of the moves, path changes, sensor calls and
  CPU seconds of the ok runs (a log axis where the tail is long);
* ``cells-outcomes.png``: the share of each cell's runs per claim and outcome, as
  stacked bars;
* ``cells-baselines.png``: box plots per cell of moves / omniscient and breadth-first /
  moves, with the line at 1;
* ``paired-KEY.png``: for a grid key of two to four values, the runs that differ only
  in that key (the same scene, the other grid values equal) paired: each value's moves,
  path changes and sensor calls against the first value's, with the median ratio.

Plotting follows :mod:`.plots`: Agg figures made by the caller, fixed colours, no
randomness; the functions here only draw on the figure they are given.
"""

from __future__ import annotations

import statistics
import textwrap
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING

from graspcert.campaigns.report.plots import (
    BLACK,
    BLUE,
    GREEN,
    GREY,
    ORANGE,
    VERMILLION,
    Draw,
    Plot,
    legend_below,
    log_if_positive,
    long_tail,
    plot_stems,
    suptitle,
)
from graspcert.campaigns.report.rows import Run, Value, number, order, plural, show

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

Get = Callable[[Run], float | None]

COUNTS: tuple[tuple[str, Get], ...] = (
    ("moves (lattice steps)", lambda r: r.moves),
    ("path changes", lambda r: r.path_changes),
    ("sensor calls", lambda r: r.sensor_calls),
    ("CPU seconds of the run", lambda r: r.cpu_s),
)
PAIRED: tuple[tuple[str, Get], ...] = COUNTS[:3]
# a claim or outcome, its colour: ok runs by claim first, then the runs that are not ok
SHARES: tuple[tuple[str, str], ...] = (
    ("grasped", BLUE), ("cannot-grasp", ORANGE), ("ok, no claim", GREEN),
    ("rejected", VERMILLION), ("crashed", BLACK), ("timeout", GREY))
MAX_PAIRED_VALUES = 4


def plan_cell_plots(runs: Sequence[Run], keys: Sequence[str],
                    title: str) -> list[tuple[Plot, tuple[float, float], Draw]]:
    """The per-cell and paired plots that have data: (file and caption, size, drawer)."""
    ok = [r for r in runs if r.ok]
    if not ok:  # as for every plot: none without an ok run (summary.md says so)
        return []
    cells = sorted({r.cell for r in runs}, key=lambda c: [order(v) for v in c])
    labels = {c: cell_label(keys, c) for c in cells}
    width = max(8.0, min(20.0, 2.0 + 3.0 * len(cells)))  # two panels side by side
    todo: list[tuple[Plot, tuple[float, float], Draw]] = []
    if any(get(r) is not None for r in ok for _, get in COUNTS):
        todo.append((Plot("cells-counts.png", "counts per grid cell"), (width, 7.6),
                     lambda fig: _counts(fig, ok, cells, labels, title)))
    todo.append((Plot("cells-outcomes.png", "claims and outcomes per grid cell"),
                 (8.4, 1.6 + 0.5 * len(cells)),
                 lambda fig: _outcomes(fig, runs, cells, labels, title)))
    if any(r.moves_ratio is not None or r.bf_ratio is not None for r in ok):
        todo.append((Plot("cells-baselines.png", "baselines' ratios per grid cell"),
                     (width, 4.8), lambda fig: _baselines(fig, ok, cells, labels, title)))
    stems = plot_stems(keys)
    for i, key in enumerate(keys):
        values = sorted({r.cell[i] for r in ok}, key=order)
        if not 2 <= len(values) <= MAX_PAIRED_VALUES:
            continue
        pairs = {v: paired(ok, i, values[0], v) for v in values[1:]}
        if any(pairs.values()):
            todo.append((Plot(f"paired-{stems[key]}.png", f"paired by {key}", key),
                         (11.0, 0.6 + 3.4 * len(pairs)),
                         _paired_drawer(key, values[0], pairs, title)))
    return todo


def cell_label(keys: Sequence[str], cell: tuple[Value, ...]) -> str:
    """A cell's tick label: one line per grid key, the key's last dotted part and its
    value (``radius 0.25``), so labels stack instead of running into each other."""
    if not keys:
        return "all"
    return "\n".join(textwrap.shorten(f"{k.rsplit('.', 1)[-1].replace('_', ' ')} {show(v)}",
                                      20, placeholder="…")
                     for k, v in zip(keys, cell, strict=True))


def paired(ok: Sequence[Run], i: int, base: Value, other: Value) -> list[tuple[Run, Run]]:
    """The ok runs at ``base`` and at ``other`` of grid key ``i`` that ran the same scene
    with the other grid values equal; a world met twice at one value is not paired."""
    def key(r: Run) -> tuple[object, ...]:
        return (r.scene, r.cell[:i] + r.cell[i + 1:])
    at: dict[Value, dict[tuple[object, ...], Run | None]] = {base: {}, other: {}}
    for r in ok:
        if r.cell[i] in at:
            mine = at[r.cell[i]]
            mine[key(r)] = None if key(r) in mine else r
    out = []
    for k, a in at[base].items():
        b = at[other].get(k)
        if a is not None and b is not None:
            out.append((a, b))
    return out


def _values(runs: Sequence[Run], get: Get) -> list[float]:
    return [v for r in runs if (v := get(r)) is not None]


def _boxes(ax: Axes, runs: Sequence[Run], cells: Sequence[tuple[Value, ...]],
           labels: dict[tuple[Value, ...], str], get: Get, colour: str,
           ratio: bool = False) -> list[float]:
    """One box per cell (median, quartiles, whiskers to 1.5 IQR, outliers as rings),
    each cell's number of runs under its label and its median above its box."""
    data = [[v for r in runs if r.cell == c and (v := get(r)) is not None] for c in cells]
    at = [j for j, d in enumerate(data) if d]
    if at:
        box = ax.boxplot([data[j] for j in at], positions=at, widths=0.55,
                         patch_artist=True, showfliers=True,
                         medianprops={"color": BLACK, "linewidth": 1.4},
                         flierprops={"marker": "o", "markersize": 3, "alpha": 0.5})
        for patch in box["boxes"]:
            patch.set(facecolor=colour, alpha=0.35, edgecolor=colour)
        for j in at:
            med = statistics.median(data[j])
            ax.annotate(number(med), (j, med), xytext=(0, 3), textcoords="offset points",
                        ha="center", va="bottom", fontsize=8,
                        bbox={"boxstyle": "round,pad=0.12", "fc": "white", "ec": "none",
                              "alpha": 0.8})
    ax.set_xticks(range(len(cells)),
                  [f"{labels[c]}\n({len(d)})" for c, d in zip(cells, data, strict=True)],
                  fontsize=8)
    ax.set_xlim(-0.6, len(cells) - 0.4)
    ax.grid(False, axis="x")
    values = [v for d in data for v in d]
    if ratio:
        log_if_positive(ax, values)
    else:
        long_tail(ax, values)
    return values


def _counts(fig: Figure, ok: Sequence[Run], cells: Sequence[tuple[Value, ...]],
            labels: dict[tuple[Value, ...], str], title: str) -> None:
    axes = fig.subplots(2, 2).ravel()
    for ax, (name, get), colour in zip(axes, COUNTS, (BLUE, VERMILLION, GREEN, GREY),
                                       strict=True):
        if _boxes(ax, ok, cells, labels, get, colour):
            ax.set_ylabel(name)
        else:
            ax.text(0.5, 0.5, f"no {name} in these runs", ha="center", va="center",
                    transform=ax.transAxes)
    suptitle(fig, title, "counts per grid cell, its runs under its label", len(ok))


def _outcomes(fig: Figure, runs: Sequence[Run], cells: Sequence[tuple[Value, ...]],
              labels: dict[tuple[Value, ...], str], title: str) -> None:
    ax = fig.subplots()
    names = [n for n, _ in SHARES]
    extra = sorted({_share(r) for r in runs} - set(names))
    kinds = [*SHARES, *((n, GREEN) for n in extra)]
    left = [0.0] * len(cells)
    ys = list(range(len(cells)))[::-1]  # the first cell on top
    for name, colour in kinds:
        shares = []
        for c in cells:
            mine = [r for r in runs if r.cell == c]
            shares.append(100.0 * sum(_share(r) == name for r in mine) / max(len(mine), 1))
        if not any(shares):
            continue
        ax.barh(ys, shares, left=left, color=colour, height=0.6,
                label=f"{name} ({sum(_share(r) == name for r in runs)})")
        for y, x0, w in zip(ys, left, shares, strict=True):
            if w >= 9:
                ax.text(x0 + w / 2, y, f"{w:.0f} %", ha="center", va="center",
                        fontsize=8, color="white")
        left = [a + b for a, b in zip(left, shares, strict=True)]
    counts = {c: sum(r.cell == c for r in runs) for c in cells}
    ax.set_yticks(ys, [f"{labels[c]} ({counts[c]})".replace("\n", ", ") for c in cells],
                  fontsize=8)
    ax.set_xlim(0, 100)
    ax.set_xlabel("share of the cell's runs (%)")
    ax.grid(False, axis="y")
    suptitle(fig, title, "claims and outcomes per grid cell", len(runs), "run")
    legend_below(fig)


def _share(r: Run) -> str:
    """What a run counts as in the outcomes bars: its claim when ok, else its outcome."""
    if r.ok:
        return r.claim if r.claim in ("grasped", "cannot-grasp") else "ok, no claim"
    return r.outcome


def _baselines(fig: Figure, ok: Sequence[Run], cells: Sequence[tuple[Value, ...]],
               labels: dict[tuple[Value, ...], str], title: str) -> None:
    left, right = fig.subplots(1, 2)
    for ax, get, name, one in (
            (left, lambda r: r.moves_ratio, "moves / omniscient shortest path",
             "1: the omniscient path"),
            (right, lambda r: r.bf_ratio, "breadth-first moves / Algorithm's moves",
             "1: as far as the Algorithm")):
        if _boxes(ax, ok, cells, labels, get, GREEN, ratio=True):
            ax.axhline(1.0, color=BLACK, linewidth=1.0, linestyle="--", label=one)
            ax.set_ylabel(name)
        else:
            ax.text(0.5, 0.5, f"no {name} in these runs", ha="center", va="center",
                    transform=ax.transAxes)
    suptitle(fig, title, "the baselines against the Algorithm, per grid cell", len(ok))
    legend_below(fig)


def _paired_drawer(key: str, base: Value, pairs: dict[Value, list[tuple[Run, Run]]],
                   title: str) -> Draw:
    return lambda fig: _paired(fig, key, base, pairs, title)


def _paired(fig: Figure, key: str, base: Value, pairs: dict[Value, list[tuple[Run, Run]]],
            title: str) -> None:
    grid = fig.subplots(len(pairs), len(PAIRED), squeeze=False)
    for row, (other, mine) in zip(grid, pairs.items(), strict=True):
        for ax, (name, get) in zip(row, PAIRED, strict=True):
            xy = [(a, b) for ra, rb in mine
                  if (a := get(ra)) is not None and (b := get(rb)) is not None]
            ratios = [b / a for a, b in xy if a > 0]
            if not xy:
                ax.text(0.5, 0.5, "no pairs", ha="center", va="center",
                        transform=ax.transAxes)
                continue
            xs, ys = [a for a, _ in xy], [b for _, b in xy]
            ax.scatter(xs, ys, s=18, c=BLUE, alpha=0.7, linewidths=0.0,
                       label="one scene: its runs at the two values")
            top = max(max(xs), max(ys), 1.0) * 1.15
            ax.plot([0, top], [0, top], color=BLACK, linewidth=1.0, linestyle="--",
                    label="y = x: as many either way")
            long_tail(ax, xs + ys)
            long_tail(ax, xs + ys, axis="x")
            ax.set_xlabel(f"{name}, {key} = {show(base)}", fontsize=9)
            ax.set_ylabel(f"{name}, {key} = {show(other)}", fontsize=9)
            med = number(statistics.median(ratios)) if ratios else "—"
            ax.set_title(f"median ratio {med} ({plural(len(ratios), 'pair')})", fontsize=9)
    suptitle(fig, title, f"paired by {key}: the same scene and other grid values",
              sum(len(m) for m in pairs.values()), "pair of ok runs", "pairs of ok runs")
    legend_below(fig)
