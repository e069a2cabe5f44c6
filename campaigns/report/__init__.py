"""A campaign's report: ``summary.md`` and ``plots/*.png`` from its rows.

:func:`write_report` takes the rows the driver collected (one mapping per run, the
columns of ``results.csv``, described in docs/campaigns.md) and writes

* ``summary.md``: the counts per outcome and claim, a table of medians and extremes per
  grid cell, the check of the theorem's bound (path changes at most the distinct known
  forbidden points), the breadth-first exploration against the Algorithm, the runs that
  did not end ok, and links to the plots;
* ``plots/*.png``: moves against the omniscient shortest path, path changes against the
  known forbidden points, the breadth-first ratio, and each of them against every grid
  key (:mod:`.plots`); box plots of the counts and of the baselines' ratios per grid
  cell, the claims and outcomes per cell, and runs paired across a grid key's values
  (:mod:`.cells`).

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

Four modules: :mod:`.rows` reads the rows (and writes their values, for the
others), :mod:`.summary` makes summary.md, :mod:`.plots` and :mod:`.cells` draw the
figures.
docs/campaigns-report.md is the reader's account; the theorem's bound is the proof's
argument in docs/model.md ("Why the run terminates") and invariant ``distinct`` of
docs/invariants.md.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

from graspcert.campaigns.report.plots import write_plots
from graspcert.campaigns.report.rows import read_row
from graspcert.campaigns.report.summary import summary_text

__all__ = ["write_report"]


def write_report(rows: Sequence[Mapping[str, object]], grid_keys: Sequence[str],
                 out: Path, title: str, *, plots: bool = True,
                 partial_of: int | None = None) -> None:
    """Write ``out/summary.md`` and ``out/plots/*.png`` for a campaign's rows.

    ``rows`` are the campaign's rows (docs/campaigns.md, "results.csv"): ``run``,
    ``scenario``, ``outcome``, ``claim``, ``invariant``, ``error``, ``trace``, the
    counts ``moves``, ``path_changes``, ``known_forbidden``, ``omniscient``,
    ``breadth_first``, ``cpu_s``, and one value per grid key (the dotted key).  A missing
    key or None is a blank; a number may also come as its decimal text (a row read back
    from results.csv).  ``grid_keys`` name the grid's keys in the spec's order (none: one
    cell, "all").  ``title`` heads the summary and the plots.  With ``plots`` False
    (matplotlib is not installed) only the summary is written.  ``partial_of``: the
    campaign was interrupted after these rows of that many runs; the summary says so.
    """
    keys = list(dict.fromkeys(grid_keys))
    runs = [read_row(i, row, keys) for i, row in enumerate(rows)]
    out.mkdir(parents=True, exist_ok=True)
    drawn = write_plots(runs, keys, out / "plots", title) if plots else []
    (out / "summary.md").write_text(summary_text(runs, keys, title, drawn, partial_of),
                                    encoding="utf-8")
