"""``plots/*.png``: the figures of a campaign's report, drawn with matplotlib.

:func:`plan_plots` decides which plots have data (moves against the omniscient shortest
path, path changes against the known forbidden points, the breadth-first ratio, and each
of them against every grid key); :func:`write_plots` draws them into ``plots/`` and
removes the PNG files there that were not drawn now.  matplotlib (the ``campaign``
extra) is imported only when some plot has data, on purpose: a campaign without
matplotlib still writes its summary.  The Agg backend, figures made without pyplot (no
window ever opens), PNG metadata without dates or versions and a horizontal spread from
a checksum of the run id: the same rows give the same bytes.
"""

from __future__ import annotations

import re
import statistics
import zlib
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from graspcert.campaigns.report.rows import CLAIMS, Run, Value, number, order, plural, show

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure
    from matplotlib.typing import RcKeyType

# Okabe–Ito colours: told apart by colour-blind readers too
BLUE, ORANGE, VERMILLION, GREEN, GREY, BLACK = (
    "#0072B2", "#E69F00", "#D55E00", "#009E73", "#7f7f7f", "#000000")
CLAIM_COLOURS = {"grasped": BLUE, "cannot-grasp": ORANGE}
PNG_METADATA = {"Software": "graspcert campaign report"}  # no version, no date
DPI = 110
ONE_PANEL = (7.8, 4.8)  # inches
TWO_PANELS = (12.0, 4.6)
RC: dict[RcKeyType, Any] = {  # over matplotlib's defaults (not the user's matplotlibrc)
    "font.size": 10, "axes.titlesize": 10, "axes.labelsize": 10, "legend.fontsize": 9,
    "axes.grid": True, "grid.alpha": 0.3, "grid.linewidth": 0.6}

MOVES = "Algorithm's moves (lattice steps)"
OMNISCIENT = "omniscient shortest path (lattice steps)"
PATH_CHANGES = "path changes (stops at a blocked point)"
KNOWN = "distinct known forbidden points (lattice points)"
MOVES_RATIO = "moves / omniscient shortest path (ratio)"
BOUND_RATIO = "path changes / known forbidden points (ratio)"
BF_RATIO = "breadth-first moves / Algorithm's moves (ratio)"
LONG_TAIL = 10.0  # largest / median at or above this: a log axis (:func:`long_tail`)


@dataclass(frozen=True)
class Plot:
    """A plot written: its file name under plots/, what it shows (a link text) and the
    grid key it is drawn against (None: the overall plots)."""

    file: str
    caption: str
    key: str | None = None


@dataclass(frozen=True)
class Axis:
    """How a grid key's values sit on a horizontal axis: numbers where they are, other
    values as categories in a fixed order."""

    key: str
    numeric: bool
    position: Mapping[Value, float]
    ticks: Sequence[tuple[float, str]]  # categories only
    spread: float  # half-width of a strip


def plot_stems(keys: Sequence[str]) -> dict[str, str]:
    """A file-name part for each grid key, safe on any file system and distinct.

    Letters, digits, ``.``, ``_`` and ``-`` are kept (``sensor.radius`` stays as it is),
    any other run of characters becomes one ``-``; no leading dot or dash; at most 60
    characters; an empty result is ``key``; a name taken by an earlier key gets ``-2``,
    ``-3``, ... (case-insensitive, for case-folding file systems)."""
    stems: dict[str, str] = {}
    taken: set[str] = set()
    for key in keys:
        base = re.sub(r"[^A-Za-z0-9._-]+", "-", key).strip(".-")[:60].rstrip(".-") or "key"
        stem, n = base, 1
        while stem.lower() in taken:
            n += 1
            stem = f"{base}-{n}"
        taken.add(stem.lower())
        stems[key] = stem
    return stems


Draw = Callable[["Figure"], None]


def write_plots(runs: Sequence[Run], keys: Sequence[str], folder: Path,
                title: str) -> list[Plot]:
    """Draw the plots that have data into ``folder`` and remove the PNG files there that
    were not drawn now; matplotlib is imported only when some plot has data."""
    from graspcert.campaigns.report.cells import plan_cell_plots  # it draws with this module

    todo = [*plan_plots(runs, keys, title), *plan_cell_plots(runs, keys, title)]
    if todo:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.style
        from matplotlib.figure import Figure

        folder.mkdir(parents=True, exist_ok=True)
        with matplotlib.style.context("default"), matplotlib.rc_context(RC):
            for plot, size, draw in todo:
                fig = Figure(figsize=size, dpi=DPI, layout="constrained")
                draw(fig)
                fig.savefig(folder / plot.file, format="png", dpi=DPI,
                            metadata=PNG_METADATA)
    if folder.is_dir():
        drawn = {p.file for p, _, _ in todo}
        for old in sorted(folder.glob("*.png")):
            if old.name not in drawn:
                old.unlink()
        if not any(folder.iterdir()):
            folder.rmdir()
    return [p for p, _, _ in todo]


def plan_plots(runs: Sequence[Run], keys: Sequence[str],
               title: str) -> list[tuple[Plot, tuple[float, float], Draw]]:
    """The plots that have data: (file and caption, size, how to draw it)."""
    ok = [r for r in runs if r.ok]
    todo: list[tuple[Plot, tuple[float, float], Draw]] = []
    vs_omni = [r for r in ok if r.moves is not None and r.omniscient is not None]
    if vs_omni:
        todo.append((Plot("moves-vs-omniscient.png", "moves vs omniscient"), ONE_PANEL,
                     lambda fig: _moves_vs_omniscient(fig, vs_omni, title)))
    vs_known = [r for r in ok if r.path_changes is not None and r.known_forbidden is not None]
    if vs_known:
        todo.append((Plot("path-changes-vs-known-forbidden.png",
                          "path changes vs known forbidden (the bound)"), ONE_PANEL,
                     lambda fig: _path_changes_vs_known(fig, vs_known, title)))
    with_bf = [r for r in ok if r.bf_ratio is not None]
    if with_bf:
        todo.append((Plot("breadth-first-ratio.png", "breadth-first / Algorithm moves"),
                     ONE_PANEL,
                     lambda fig: _bf_vs_moves(fig, with_bf, title)))
    stems = plot_stems(keys)
    for i, key in enumerate(keys):
        axis = make_axis(key, [r.cell[i] for r in ok])
        if axis is None:
            continue
        on = [r for r in ok if r.cell[i] in axis.position]
        stem = stems[key]
        moves = [r for r in on if r.moves is not None]
        if moves:
            todo.append(_by_key(f"moves-by-{stem}.png", "moves", key, i, axis, moves,
                                title, _moves_by))
        changes = [r for r in on if r.path_changes is not None]
        if changes:
            todo.append(_by_key(f"path-changes-by-{stem}.png", "path changes", key, i,
                                axis, changes, title, _path_changes_by))
        bf = [r for r in on if r.bf_ratio is not None]
        if bf:
            todo.append((Plot(f"breadth-first-ratio-by-{stem}.png",
                              "breadth-first / Algorithm moves", key), ONE_PANEL,
                         _drawer(_bf_by, i, axis, bf, title)))
    return todo


def _by_key(file: str, caption: str, key: str, i: int, axis: Axis, runs: list[Run],
            title: str, draw: Callable[[Figure, int, Axis, list[Run], str], None],
            ) -> tuple[Plot, tuple[float, float], Draw]:
    return Plot(file, caption, key), TWO_PANELS, _drawer(draw, i, axis, runs, title)


def _drawer(draw: Callable[[Figure, int, Axis, list[Run], str], None], i: int, axis: Axis,
            runs: list[Run], title: str) -> Draw:
    return lambda fig: draw(fig, i, axis, runs, title)


def make_axis(key: str, values: Sequence[Value]) -> Axis | None:
    """The axis of a grid key for the ok runs' values: one evenly spaced category per
    value, in :func:`order` (numbers by value); ``numeric`` when every value present is a
    number (blanks are then left out, and the medians are joined by a line).  Each
    value's runs spread less than half the way to the next value, so a run is never
    read as another value's.  None when there is nothing to place."""
    distinct = sorted(set(values), key=order)
    present = [v for v in distinct if v is not None]
    numeric = bool(present) and all(isinstance(v, int | float) and not isinstance(v, bool)
                                    for v in present)
    if numeric:
        distinct = [v for v in distinct if v is not None]
    if not distinct:
        return None
    pos = {v: float(j) for j, v in enumerate(distinct)}
    return Axis(key, numeric, pos, [(p, show(v)) for v, p in pos.items()], 0.3)


def _jitter(run: str) -> float:
    """A fixed spread in [-1, 1) from the run id (the same run sits at the same place in
    every report)."""
    return zlib.crc32(run.encode()) / 2**31 - 1.0


def suptitle(fig: Figure, title: str, what: str, n: int, one: str = "ok run",
              many: str | None = None) -> None:
    fig.suptitle(f"{title}: {what} ({plural(n, one, many)})")


def _scatter(ax: Axes, xs: Sequence[float], ys: Sequence[float], colour: str, label: str,
             marker: str = "o", size: float | None = None, alpha: float | None = None) -> None:
    """Points sized and faded for their number: a few stand out, 2,000 stay readable."""
    if xs:
        n = len(xs)
        auto_size, auto_alpha = (30.0, 0.8) if n < 50 else (16.0, 0.5) if n < 500 else (10.0, 0.35)
        ax.scatter(xs, ys, s=size or auto_size, c=colour, alpha=alpha or auto_alpha,
                   marker=marker, label=label, linewidths=1.0 if marker in "x+" else 0.0)


def _by_claim(ax: Axes, runs: Sequence[Run], x: Callable[[Run], float],
              y: Callable[[Run], float]) -> None:
    """One scatter per claim (grasped, cannot-grasp, others), each labelled with its
    number of runs."""
    claims = [*CLAIMS, *sorted({r.claim or "no claim" for r in runs} - set(CLAIMS))]
    for claim in claims:
        mine = [r for r in runs if (r.claim or "no claim") == claim]
        if mine:
            _scatter(ax, [x(r) for r in mine], [y(r) for r in mine],
                     CLAIM_COLOURS.get(claim, GREEN), f"{claim} ({len(mine)})")


def _diagonal(ax: Axes, xs: Sequence[float], ys: Sequence[float], label: str) -> None:
    """The line y = x over the data's horizontal range; the vertical range stays the
    data's (a loose bound then leaves the top instead of squashing the points)."""
    right, top = max(max(xs), 1.0) * 1.08, max(max(ys), 1.0) * 1.08
    ax.plot([0.0, right], [0.0, right], color=BLACK, linewidth=1.0, linestyle="--",
            label=label)
    ax.set_xlim(-0.02 * right, right)
    ax.set_ylim(-0.02 * top, top)


def legend_below(fig: Figure) -> None:
    """One legend for the figure, below the axes (outside the data and clear of the
    title), markers opaque and larger."""
    handles: dict[str, Any] = {}
    for ax in fig.axes:
        for h, label in zip(*ax.get_legend_handles_labels(), strict=True):
            handles.setdefault(label, h)
    if handles:
        legend = fig.legend(list(handles.values()), list(handles), loc="outside lower center",
                            ncols=min(len(handles), 4), markerscale=1.6, frameon=False)
        for shown in legend.legend_handles:
            if shown is not None:
                shown.set_alpha(1.0)


def _moves_vs_omniscient(fig: Figure, runs: Sequence[Run], title: str) -> None:
    ax = fig.subplots()
    _by_claim(ax, runs, lambda r: r.omniscient or 0.0, lambda r: r.moves or 0.0)
    _diagonal(ax, [r.omniscient or 0.0 for r in runs], [r.moves or 0.0 for r in runs],
              "y = x: the omniscient path")
    ax.set_xlabel(OMNISCIENT)
    ax.set_ylabel(MOVES)
    suptitle(fig, title, "moves against the omniscient shortest path", len(runs))
    legend_below(fig)


def _path_changes_vs_known(fig: Figure, runs: Sequence[Run], title: str) -> None:
    ax = fig.subplots()
    within = [r for r in runs if (r.path_changes or 0.0) <= (r.known_forbidden or 0.0)]
    above = [r for r in runs if (r.path_changes or 0.0) > (r.known_forbidden or 0.0)]
    _by_claim(ax, within, lambda r: r.known_forbidden or 0.0, lambda r: r.path_changes or 0.0)
    _scatter(ax, [r.known_forbidden or 0.0 for r in above], [r.path_changes or 0.0 for r in above],
             VERMILLION, f"above the bound ({len(above)})", marker="x", size=30, alpha=0.9)
    _diagonal(ax, [r.known_forbidden or 0.0 for r in runs],
              [r.path_changes or 0.0 for r in runs], "y = x: the theorem's bound")
    ax.set_xlabel(KNOWN)
    ax.set_ylabel(PATH_CHANGES)
    suptitle(fig, title, "path changes against the known forbidden points", len(runs))
    legend_below(fig)


def long_tail(ax: Axes, values: Sequence[float], *, axis: str = "y") -> None:
    """A log axis where the tail is long (largest at least ten times the median): a log
    scale when every value is positive, else one linear up to 1 (counts of 0 stay)."""
    positive = [v for v in values if v > 0]
    if not positive or max(positive) < LONG_TAIL * statistics.median(positive):
        return
    from matplotlib.ticker import FuncFormatter

    setter = ax.set_yscale if axis == "y" else ax.set_xscale
    if len(positive) == len(values):
        setter("log")
    else:
        setter("symlog", linthresh=1.0)
        if axis == "y":
            ax.set_ylim(bottom=0.0)
        else:
            ax.set_xlim(left=0.0)
    fmt = FuncFormatter(lambda v, _: f"{v:g}")
    (ax.yaxis if axis == "y" else ax.xaxis).set_major_formatter(fmt)


def log_if_positive(ax: Axes, values: Iterable[float]) -> None:
    """A log scale for a ratio axis when every value is positive (breadth-first ratios
    span orders of magnitude), its ticks written as plain numbers (0.5, 1, 10)."""
    if all(v > 0 for v in values):
        from matplotlib.ticker import FuncFormatter

        ax.set_yscale("log")
        ax.yaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))


def _bf_vs_moves(fig: Figure, runs: Sequence[Run], title: str) -> None:
    ax = fig.subplots()
    _by_claim(ax, runs, lambda r: r.moves or 0.0, lambda r: r.bf_ratio or 0.0)
    ax.axhline(1.0, color=BLACK, linewidth=1.0, linestyle="--", label="1: as far as the Algorithm")
    log_if_positive(ax, (r.bf_ratio or 0.0 for r in runs))
    ax.set_xlabel(MOVES)
    ax.set_ylabel(BF_RATIO)
    suptitle(fig, title, "breadth-first exploration against the Algorithm", len(runs))
    legend_below(fig)


def _setup_x(ax: Axes, axis: Axis) -> None:
    """The grid key's axis, and a linear vertical axis from zero (counts and ratios are
    not negative; a few close values are not blown up)."""
    if ax.get_yscale() == "linear":
        top = max(ax.get_ylim()[1], 1.0)
        ax.set_ylim(-0.04 * top, top)
    ax.set_xlabel(f"{axis.key} (grid value)")
    names = [s for _, s in axis.ticks]
    crowded = max(map(len, names)) > 16 or sum(map(len, names)) > 48
    ax.set_xticks([p for p, _ in axis.ticks], names, rotation=30 if crowded else 0,
                  ha="right" if crowded else "center")
    ax.set_xlim(-0.6, len(axis.ticks) - 0.4)
    ax.grid(False, axis="x")


def _strip(ax: Axes, i: int, axis: Axis, runs: Sequence[Run], get: Callable[[Run], float | None],
           colour: str, label: str, medians: str | None = "median") -> None:
    """Each run at its grid value (spread sideways by its id) and the median per value."""
    have = [(r, v) for r in runs if (v := get(r)) is not None]
    xs = [axis.position[r.cell[i]] + axis.spread * _jitter(r.run) for r, _ in have]
    _scatter(ax, xs, [v for _, v in have], colour, f"{label} ({len(have)})")
    if medians is not None:
        _medians(ax, i, axis, have, BLACK, medians)


def _medians(ax: Axes, i: int, axis: Axis, have: Sequence[tuple[Run, float]], colour: str,
             label: str, marker: str = "D", below: bool = False) -> None:
    """Each grid value's median, its value written beside it (``below`` for a second
    series of medians on the same axes, so the two labels do not meet)."""
    at = sorted({axis.position[r.cell[i]] for r, _ in have})
    meds = [statistics.median([v for r, v in have if axis.position[r.cell[i]] == x])
            for x in at]
    ax.plot(at, meds, color=colour, marker=marker, markersize=6, linewidth=1.2 if axis.numeric
            else 0.0, markerfacecolor="white" if marker != "D" else colour, label=label)
    for x, m in zip(at, meds, strict=True):  # the median's value beside its marker
        ax.annotate(number(m), (x, m), xytext=(7, -13 if below else 4),
                    textcoords="offset points",
                    color=colour, fontsize=8,
                    bbox={"boxstyle": "round,pad=0.15", "fc": "white", "ec": "none",
                          "alpha": 0.8})


def _moves_by(fig: Figure, i: int, axis: Axis, runs: list[Run], title: str) -> None:
    left, right = fig.subplots(1, 2)
    _strip(left, i, axis, runs, lambda r: r.moves, BLUE, "Algorithm's moves")
    omni = [(r, r.omniscient) for r in runs if r.omniscient is not None]
    if omni:
        _medians(left, i, axis, omni, GREY, "omniscient path, median", marker="s",
                 below=True)
    long_tail(left, [v for r in runs for v in (r.moves, r.omniscient) if v is not None])
    left.set_ylabel(MOVES)
    _setup_x(left, axis)
    ratios = [r for r in runs if r.moves_ratio is not None]
    if ratios:
        _strip(right, i, axis, ratios, lambda r: r.moves_ratio, GREEN, "moves / omniscient")
        long_tail(right, [r.moves_ratio for r in ratios if r.moves_ratio is not None])
        right.axhline(1.0, color=BLACK, linewidth=1.0, linestyle="--",
                      label="1: the omniscient path")
    else:
        right.text(0.5, 0.5, "no omniscient shortest path in these runs", ha="center",
                   va="center", transform=right.transAxes)
    right.set_ylabel(MOVES_RATIO)
    _setup_x(right, axis)
    suptitle(fig, title, f"moves by {axis.key}", len(runs))
    legend_below(fig)


def _path_changes_by(fig: Figure, i: int, axis: Axis, runs: list[Run], title: str) -> None:
    left, right = fig.subplots(1, 2)
    _strip(left, i, axis, runs, lambda r: r.path_changes, BLUE, "path changes")
    long_tail(left, [r.path_changes for r in runs if r.path_changes is not None])
    left.set_ylabel(PATH_CHANGES)
    _setup_x(left, axis)
    ratios = [r for r in runs if r.bound_ratio is not None]
    if ratios:
        _strip(right, i, axis, ratios, lambda r: r.bound_ratio, GREEN,
               "path changes / known forbidden")
        right.axhline(1.0, color=VERMILLION, linewidth=1.0, linestyle="--",
                      label="1: the theorem's bound")
    else:
        right.text(0.5, 0.5, "no run learned a forbidden point", ha="center", va="center",
                   transform=right.transAxes)
    right.set_ylabel(BOUND_RATIO)
    _setup_x(right, axis)
    suptitle(fig, title, f"path changes by {axis.key}", len(runs))
    legend_below(fig)


def _bf_by(fig: Figure, i: int, axis: Axis, runs: list[Run], title: str) -> None:
    ax = fig.subplots()
    _strip(ax, i, axis, runs, lambda r: r.bf_ratio, BLUE, "breadth-first / moves")
    ax.axhline(1.0, color=BLACK, linewidth=1.0, linestyle="--", label="1: as far as the Algorithm")
    log_if_positive(ax, (r.bf_ratio or 0.0 for r in runs))
    ax.set_ylabel(BF_RATIO)
    _setup_x(ax, axis)
    suptitle(fig, title, f"breadth-first exploration by {axis.key}", len(runs))
    legend_below(fig)
