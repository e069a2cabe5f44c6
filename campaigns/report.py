"""A campaign's report: ``summary.md`` and ``plots/*.png`` from its rows (issue 9).

:func:`write_report` takes the rows the driver collected (one mapping per run, the
columns of ``results.csv``, described in docs/campaigns.md) and writes

* ``summary.md``: the counts per outcome and claim, a table of medians and extremes per
  grid cell, the check of the theorem's bound (path changes at most the distinct known
  forbidden points), the breadth-first exploration against the Algorithm, the runs that
  did not end ok, and links to the plots;
* ``plots/*.png``: moves against the omniscient shortest path, path changes against the
  known forbidden points, the breadth-first ratio, and each of them against every grid
  key.

Statistics are over the runs whose outcome is ``ok`` (produced, and the trace ACCEPTED
by the verifier): a rejected trace proves nothing, so its counts are not mixed in.
Ratios are taken run by run and only where the denominator is positive: moves /
omniscient on runs with an omniscient shortest path of at least one move, breadth-first
/ moves on runs where the Algorithm moved.

Everything is a function of the rows: no clock, no randomness (the horizontal spread of
the strip plots comes from a checksum of the run id), PNG metadata without dates or
versions, so the same rows give the same bytes.  The report owns ``out/plots/``: PNG
files there that this report did not write (a previous report's) are removed.
matplotlib (the ``campaign`` extra) is imported only when there is something to plot,
with the Agg backend and figures made without pyplot, so no window ever opens.

docs/campaigns-report.md is the reader's account; the theorem's bound is the proof's
argument in docs/model.md ("Why the run terminates") and invariant ``distinct`` of
docs/invariants.md.
"""

from __future__ import annotations

import itertools
import json
import math
import re
import statistics
import zlib
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure
    from matplotlib.typing import RcKeyType

OUTCOMES = ("ok", "rejected", "crashed", "timeout")
CLAIMS = ("grasped", "cannot-grasp")
LIST_AT_MOST = 10  # lines of a list in summary.md before "and N more"
IDS_AT_MOST = 5  # run ids on one line
DASH = "—"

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

Value = None | bool | int | float | str  # a grid value, hashable


@dataclass(frozen=True)
class Run:
    """One row, read: the fields the report uses, numbers as float or None."""

    run: str
    scenario: str
    outcome: str
    claim: str | None
    invariant: str | None
    error: str | None
    trace: str | None
    cell: tuple[Value, ...]  # the grid values, in the order of the grid keys
    moves: float | None
    path_changes: float | None
    known_forbidden: float | None
    omniscient: float | None
    breadth_first: float | None
    cpu_s: float | None

    @property
    def ok(self) -> bool:
        return self.outcome == "ok"

    @property
    def moves_ratio(self) -> float | None:
        """Moves / the omniscient shortest path, where that path has a move."""
        return _ratio(self.moves, self.omniscient)

    @property
    def bf_ratio(self) -> float | None:
        """Breadth-first moves / the Algorithm's moves, where the Algorithm moved."""
        return _ratio(self.breadth_first, self.moves)

    @property
    def bound_ratio(self) -> float | None:
        """Path changes / known forbidden points, where some point is known."""
        return _ratio(self.path_changes, self.known_forbidden)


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


def write_report(rows: Sequence[Mapping[str, object]], grid_keys: Sequence[str],
                 out: Path, title: str, *, plots: bool = True) -> None:
    """Write ``out/summary.md`` and ``out/plots/*.png`` for a campaign's rows.

    ``rows`` are the campaign's rows (docs/campaigns.md, "results.csv"): ``run``,
    ``scenario``, ``outcome``, ``claim``, ``invariant``, ``error``, ``trace``, the
    counts ``moves``, ``path_changes``, ``known_forbidden``, ``omniscient``,
    ``breadth_first``, ``cpu_s``, and one value per grid key (the dotted key).  A missing
    key or None is a blank; a number may also come as its decimal text (a row read back
    from results.csv).  ``grid_keys`` name the grid's keys in the spec's order (none: one
    cell, "all").  ``title`` heads the summary and the plots.  With ``plots`` False
    (matplotlib is not installed) only the summary is written.
    """
    keys = list(dict.fromkeys(grid_keys))
    runs = [read_row(i, row, keys) for i, row in enumerate(rows)]
    out.mkdir(parents=True, exist_ok=True)
    drawn = write_plots(runs, keys, out / "plots", title) if plots else []
    (out / "summary.md").write_text(summary(runs, keys, title, drawn), encoding="utf-8")


# ----- reading rows


def read_row(i: int, row: Mapping[str, object], keys: Sequence[str]) -> Run:
    """The ``i``-th row (from 0) as a :class:`Run`."""
    return Run(
        run=_text(row.get("run")) or f"row {i + 1}",
        scenario=_text(row.get("scenario")) or DASH,
        outcome=_text(row.get("outcome")) or "unknown",
        claim=_text(row.get("claim")),
        invariant=_text(row.get("invariant")),
        error=_text(row.get("error")),
        trace=_text(row.get("trace")),
        cell=tuple(grid_value(row.get(k)) for k in keys),
        moves=_number(row.get("moves")),
        path_changes=_number(row.get("path_changes")),
        known_forbidden=_number(row.get("known_forbidden")),
        omniscient=_number(row.get("omniscient")),
        breadth_first=_number(row.get("breadth_first")),
        cpu_s=_number(row.get("cpu_s")),
    )


def grid_value(v: object) -> Value:
    """A grid value as a hashable cell component: scalars as they are (NaN and blank text
    as None), anything else (a list, a table) as its JSON text."""
    if v is None or isinstance(v, bool | int | str):
        return None if v == "" else v
    if isinstance(v, float):
        return None if math.isnan(v) else v
    return json.dumps(v, sort_keys=True, default=str)


def _text(v: object) -> str | None:
    if v is None or v == "":
        return None
    return " ".join(str(v).split())  # one line


def _number(v: object) -> float | None:
    if isinstance(v, bool) or v is None:
        return None
    if isinstance(v, int | float):
        f = float(v)
    elif isinstance(v, str):
        try:
            f = float(v)
        except ValueError:
            return None
    else:
        return None
    return f if math.isfinite(f) else None


def _ratio(a: float | None, b: float | None) -> float | None:
    return None if a is None or b is None or b <= 0 else a / b


# ----- formatting


def show(v: Value) -> str:
    """A grid value as the summary and the plots write it (TOML spelling)."""
    if v is None:
        return DASH
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return repr(v)
    return str(v)


def order(v: Value) -> tuple[int, float, str]:
    """Sort key of grid values: numbers by value, then booleans, text, blanks last."""
    if v is None:
        return (3, 0.0, "")
    if isinstance(v, bool):
        return (1, 0.0, show(v))
    if isinstance(v, int | float):
        return (0, float(v), "")
    return (2, 0.0, v)


def number(v: float) -> str:
    """A statistic for the table: integers as integers, else three significant digits
    (no exponent above 100)."""
    if v.is_integer() and abs(v) < 1e15:
        return str(int(v))
    if abs(v) >= 100:
        return f"{v:.0f}"
    return f"{v:.3g}"


def stats(values: Sequence[float]) -> str:
    """``median (min–max)``; a single value when all are equal; a dash when none."""
    if not values:
        return DASH
    lo, hi = min(values), max(values)
    if lo == hi:
        return number(lo)
    return f"{number(statistics.median(values))} ({number(lo)}–{number(hi)})"


def _md(s: str) -> str:
    """Text safe inside a Markdown table cell."""
    return s.replace("\\", "\\\\").replace("|", "\\|")


def _code(s: str) -> str:
    return "`" + s.replace("`", "'") + "`"


def _plural(n: int, one: str, many: str | None = None) -> str:
    return f"{n} {one if n == 1 else (many or one + 's')}"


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


# ----- summary.md


def summary(runs: Sequence[Run], keys: Sequence[str], title: str,
            plots: Sequence[Plot]) -> str:
    """The text of summary.md (Markdown, one screen for a campaign of modest grid)."""
    ok = [r for r in runs if r.ok]
    lines = [f"# {title}", ""]
    cells = sorted({r.cell for r in runs}, key=lambda c: [order(v) for v in c])
    grid = (f"{_plural(len(cells), 'grid cell')} ({' × '.join(keys)})" if keys
            else "no grid")
    lines += [f"{_plural(len(runs), 'run')}, {grid}. Statistics are over the "
              f"{_plural(len(ok), 'ok run')} (trace ACCEPTED by the verifier); "
              f"cells read median (min–max).", ""]
    if not runs:
        return "\n".join([*lines, "No runs.", ""])
    lines += _outcome_table(runs)
    lines += ["", "## Per grid cell", ""]
    lines += _cell_table(runs, keys, cells)
    lines += _extremes(ok)
    lines += ["", "## The theorem's bound: path changes ≤ known forbidden points", ""]
    lines += _bound(ok)
    lines += ["", "## Against the baselines", ""]
    lines += _baselines(ok)
    failed = [r for r in runs if not r.ok]
    if failed:
        lines += ["", "## Runs not ok", ""]
        lines += _failures(failed)
    lines += ["", "## Plots", ""]
    if plots:
        lines += _plot_lines(plots, keys)
    elif not ok:
        lines.append("No run ended ok (trace ACCEPTED), so there is nothing to plot.")
    else:
        lines.append("No plots: no ok run has the counts to plot.")
    return "\n".join([*lines, ""])


def _outcome_table(runs: Sequence[Run]) -> list[str]:
    outcomes = [*OUTCOMES, *sorted({r.outcome for r in runs} - set(OUTCOMES))]
    claims = [*CLAIMS, *sorted({r.claim for r in runs if r.claim} - set(CLAIMS))]
    head = ["outcome", "runs", *claims, "no claim"]
    lines = ["| " + " | ".join(head) + " |", "|---" + "|--:" * (len(head) - 1) + "|"]
    for o in [*outcomes, "all"]:
        mine = [r for r in runs if o in ("all", r.outcome)]
        counts = [len(mine), *(sum(r.claim == c for r in mine) for c in claims),
                  sum(r.claim is None for r in mine)]
        name = f"**{o}**" if o == "all" else _md(o)
        lines.append("| " + " | ".join([name, *map(str, counts)]) + " |")
    return lines


# the table's columns: (heading, value of a run, the Extremes line's phrase, unit)
METRICS: tuple[tuple[str, Callable[[Run], float | None], str, str], ...] = (
    ("moves", lambda r: r.moves, "most moves", ""),
    ("path changes", lambda r: r.path_changes, "most path changes", ""),
    ("moves / omniscient", lambda r: r.moves_ratio, "largest moves / omniscient", ""),
    ("breadth-first / moves", lambda r: r.bf_ratio, "largest breadth-first / moves", ""),
    ("CPU s", lambda r: r.cpu_s, "most CPU", " s"),
)


def _values(runs: Iterable[Run], get: Callable[[Run], float | None]) -> list[float]:
    return [v for v in map(get, runs) if v is not None]


def _cell_table(runs: Sequence[Run], keys: Sequence[str],
                cells: Sequence[tuple[Value, ...]]) -> list[str]:
    head = [*(_md(k) for k in keys or ["cell"]), "runs", "ok", *(m[0] for m in METRICS)]
    lines = ["| " + " | ".join(head) + " |",
             "|" + "---|" * max(len(keys), 1) + "--:|" * (len(head) - max(len(keys), 1))]
    for cell in cells:
        mine = [r for r in runs if r.cell == cell]
        ok = [r for r in mine if r.ok]
        names = [_md(show(v)) for v in cell] or ["all"]
        lines.append("| " + " | ".join([*names, str(len(mine)), str(len(ok)),
                                        *(stats(_values(ok, m[1])) for m in METRICS)])
                     + " |")
    return lines


def _extremes(ok: Sequence[Run]) -> list[str]:
    """The runs at the top of each column, to open their traces."""
    parts = []
    for _, get, name, unit in METRICS:
        have = [r for r in ok if get(r) is not None]
        if have:
            top = max(have, key=lambda r: get(r) or 0.0)  # the first such in row order
            parts.append(f"{name} {_run_link(top)} ({number(get(top) or 0.0)}{unit})")
    return ["", "Extremes: " + "; ".join(parts) + "."] if parts else []


def _run_link(r: Run) -> str:
    """The run id, linked to its trace when it has one (a path relative to DIR)."""
    return f"[{_code(r.run)}]({_url(r.trace)})" if r.trace else _code(r.run)


def _url(path: str) -> str:
    return path.replace(" ", "%20").replace("(", "%28").replace(")", "%29")


def _bound(ok: Sequence[Run]) -> list[str]:
    """Algorithm 1's path-changing points are distinct and each learns a forbidden point
    that was not known (docs/model.md, "Why the run terminates"; invariant distinct)."""
    have = [r for r in ok if r.path_changes is not None and r.known_forbidden is not None]
    if not ok:
        return ["No ok run to check."]
    above = [r for r in have if (r.path_changes or 0.0) > (r.known_forbidden or 0.0)]
    lines = [f"Holds on {len(have) - len(above)} of {_plural(len(have), 'ok run')} with "
             f"both counts" + ("." if not above else f"; not on {len(above)}:")]
    if above:
        lines += ["", *_listed([f"{_run_link(r)} (scenario {_code(r.scenario)}): "
                                f"{number(r.path_changes or 0.0)} path changes, "
                                f"{number(r.known_forbidden or 0.0)} known forbidden"
                                for r in above])]
        lines += ["", "Each of these traces passed the verifier's per-call form of the bound "
                  "(invariant `distinct.finite`), so the excess over the whole run can only "
                  "come from per-call memory (`options.memory = \"per-call\"`): each "
                  "Algorithm 1 call starts with an empty known set and may learn the same "
                  "point again. With persistent memory, the row's counts disagree with its "
                  "trace: look there."]
    if len(have) < len(ok):
        lines += ["", f"{_plural(len(ok) - len(have), 'ok run')} without path changes or "
                  "known forbidden points not counted."]
    return lines


def _baselines(ok: Sequence[Run]) -> list[str]:
    if not ok:
        return ["No ok run to compare."]
    lines = []
    ratios = _values(ok, lambda r: r.moves_ratio)
    if ratios:
        matched = sum(r.moves_ratio is not None and r.moves == r.omniscient for r in ok)
        lines.append(f"- Moves / omniscient shortest path: {stats(ratios)} over "
                     f"{_plural(len(ratios), 'run')} with both; the Algorithm travelled the "
                     f"shortest path on {matched}.")
    else:
        lines.append("- Omniscient shortest path: not in these rows (not asked, not "
                     "reachable or too large).")
    both = [r for r in ok if r.bf_ratio is not None]
    if both:
        bf = sum(r.breadth_first or 0.0 for r in both)
        alg = sum(r.moves or 0.0 for r in both)
        farther = sum((r.breadth_first or 0.0) > (r.moves or 0.0) for r in both)
        less = sum((r.breadth_first or 0.0) < (r.moves or 0.0) for r in both)
        lines.append(f"- Breadth-first exploration / the Algorithm's moves: "
                     f"{stats(_values(both, lambda r: r.bf_ratio))} over "
                     f"{_plural(len(both), 'run')} with both; breadth-first travelled "
                     f"farther on {farther}, as far on {len(both) - farther - less}, less "
                     f"on {less}; {bf:,.0f} moves in all against {alg:,.0f} "
                     f"({number(bf / alg)}×).")
    else:
        lines.append("- Breadth-first exploration: not in these rows (not asked or too "
                     "large), or the Algorithm did not move.")
    return lines


def _failures(failed: Sequence[Run]) -> list[str]:
    """The runs not ok, one line per outcome and reason (the invariant, else the error),
    a few run ids each."""
    groups: dict[tuple[str, str], list[Run]] = {}
    for r in failed:
        why = (f"invariant {_code(r.invariant)}" if r.invariant
               else (r.error[:100] if r.error else "no reason given"))
        groups.setdefault((r.outcome, why), []).append(r)
    lines = []
    for (outcome, why), mine in list(groups.items())[:LIST_AT_MOST]:
        shown = ", ".join(_run_link(r) for r in mine[:IDS_AT_MOST])
        more = f" and {len(mine) - IDS_AT_MOST} more" if len(mine) > IDS_AT_MOST else ""
        lines.append(f"- {_md(outcome)}, {why} ({len(mine)}): {shown}{more}")
    if len(groups) > LIST_AT_MOST:
        lines.append(f"- and {len(groups) - LIST_AT_MOST} more kinds (results.csv has them all)")
    return lines


def _plot_lines(plots: Sequence[Plot], keys: Sequence[str]) -> list[str]:
    """The plots as links: the overall ones on a line, then one line per grid key."""
    overall = [p for p in plots if p.key is None]
    def links(mine: Sequence[Plot]) -> str:
        return " · ".join(f"[{p.caption}](plots/{p.file})" for p in mine)

    lines = [f"- {links(overall)}"] if overall else []
    for key in keys:
        mine = [p for p in plots if p.key == key]
        if mine:
            lines.append(f"- by {_code(key)}: {links(mine)}")
    return lines


def _listed(items: Sequence[str]) -> list[str]:
    lines = [f"- {s}" for s in items[:LIST_AT_MOST]]
    if len(items) > LIST_AT_MOST:
        lines.append(f"- and {len(items) - LIST_AT_MOST} more (results.csv has them all)")
    return lines


# ----- plots


Draw = Callable[["Figure"], None]


def write_plots(runs: Sequence[Run], keys: Sequence[str], folder: Path,
                title: str) -> list[Plot]:
    """Draw the plots that have data into ``folder`` and remove the PNG files there that
    were not drawn now; matplotlib is imported only when some plot has data."""
    todo = plan_plots(runs, keys, title)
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
    """The axis of a grid key for the ok runs' values: numeric when every value present
    is a number (blanks are then left out), else categories in :func:`order`; None when
    there is nothing to place."""
    distinct = sorted(set(values), key=order)
    present = [v for v in distinct if v is not None]
    if present and all(isinstance(v, int | float) and not isinstance(v, bool)
                       for v in present):
        xs = [float(v) for v in present]
        gaps = [b - a for a, b in itertools.pairwise(xs) if b > a]
        spread = 0.2 * min(gaps) if gaps else 0.05 * max(abs(xs[0]), 1.0)
        return Axis(key, True, dict(zip(present, xs, strict=True)), (), spread)
    if not distinct:
        return None
    pos = {v: float(j) for j, v in enumerate(distinct)}
    return Axis(key, False, pos, [(p, show(v)) for v, p in pos.items()], 0.3)


def _jitter(run: str) -> float:
    """A fixed spread in [-1, 1) from the run id (the same run sits at the same place in
    every report)."""
    return zlib.crc32(run.encode()) / 2**31 - 1.0


def _suptitle(fig: Figure, title: str, what: str, n: int) -> None:
    fig.suptitle(f"{title}: {what} ({_plural(n, 'ok run')})")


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


def _legend(fig: Figure) -> None:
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
    _suptitle(fig, title, "moves against the omniscient shortest path", len(runs))
    _legend(fig)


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
    _suptitle(fig, title, "path changes against the known forbidden points", len(runs))
    _legend(fig)


def _log_if_positive(ax: Axes, values: Iterable[float]) -> None:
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
    _log_if_positive(ax, (r.bf_ratio or 0.0 for r in runs))
    ax.set_xlabel(MOVES)
    ax.set_ylabel(BF_RATIO)
    _suptitle(fig, title, "breadth-first exploration against the Algorithm", len(runs))
    _legend(fig)


def _setup_x(ax: Axes, axis: Axis) -> None:
    """The grid key's axis, and a linear vertical axis from zero (counts and ratios are
    not negative; a few close values are not blown up)."""
    if ax.get_yscale() == "linear":
        top = max(ax.get_ylim()[1], 1.0)
        ax.set_ylim(-0.04 * top, top)
    ax.set_xlabel(f"{axis.key} (grid value)")
    if not axis.numeric:
        names = [s for _, s in axis.ticks]
        crowded = max(map(len, names)) > 16 or sum(map(len, names)) > 48
        ax.set_xticks([p for p, _ in axis.ticks], names, rotation=30 if crowded else 0)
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
             label: str, marker: str = "D") -> None:
    at = sorted({axis.position[r.cell[i]] for r, _ in have})
    meds = [statistics.median([v for r, v in have if axis.position[r.cell[i]] == x])
            for x in at]
    ax.plot(at, meds, color=colour, marker=marker, markersize=6, linewidth=1.2 if axis.numeric
            else 0.0, markerfacecolor="white" if marker != "D" else colour, label=label)
    for x, m in zip(at, meds, strict=True):  # the median's value beside its marker
        ax.annotate(number(m), (x, m), xytext=(7, 4), textcoords="offset points",
                    color=colour, fontsize=8,
                    bbox={"boxstyle": "round,pad=0.15", "fc": "white", "ec": "none",
                          "alpha": 0.8})


def _moves_by(fig: Figure, i: int, axis: Axis, runs: list[Run], title: str) -> None:
    left, right = fig.subplots(1, 2)
    _strip(left, i, axis, runs, lambda r: r.moves, BLUE, "Algorithm's moves")
    omni = [(r, r.omniscient) for r in runs if r.omniscient is not None]
    if omni:
        _medians(left, i, axis, omni, GREY, "omniscient path, median", marker="s")
    left.set_ylabel(MOVES)
    _setup_x(left, axis)
    ratios = [r for r in runs if r.moves_ratio is not None]
    if ratios:
        _strip(right, i, axis, ratios, lambda r: r.moves_ratio, GREEN, "moves / omniscient")
        right.axhline(1.0, color=BLACK, linewidth=1.0, linestyle="--",
                      label="1: the omniscient path")
    else:
        right.text(0.5, 0.5, "no omniscient shortest path in these runs", ha="center",
                   va="center", transform=right.transAxes)
    right.set_ylabel(MOVES_RATIO)
    _setup_x(right, axis)
    _suptitle(fig, title, f"moves by {axis.key}", len(runs))
    _legend(fig)


def _path_changes_by(fig: Figure, i: int, axis: Axis, runs: list[Run], title: str) -> None:
    left, right = fig.subplots(1, 2)
    _strip(left, i, axis, runs, lambda r: r.path_changes, BLUE, "path changes")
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
    _suptitle(fig, title, f"path changes by {axis.key}", len(runs))
    _legend(fig)


def _bf_by(fig: Figure, i: int, axis: Axis, runs: list[Run], title: str) -> None:
    ax = fig.subplots()
    _strip(ax, i, axis, runs, lambda r: r.bf_ratio, BLUE, "breadth-first / moves")
    ax.axhline(1.0, color=BLACK, linewidth=1.0, linestyle="--", label="1: as far as the Algorithm")
    _log_if_positive(ax, (r.bf_ratio or 0.0 for r in runs))
    ax.set_ylabel(BF_RATIO)
    _setup_x(ax, axis)
    _suptitle(fig, title, f"breadth-first exploration by {axis.key}", len(runs))
    _legend(fig)
