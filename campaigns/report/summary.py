"""``summary.md``: a campaign's rows as Markdown tables and lines.

The counts per outcome and claim, a table of medians and extremes per grid cell, the
check of the theorem's bound (path changes at most the distinct known forbidden points),
the baselines against the Algorithm, the runs that did not end ok, and the links to the
plots (:mod:`.plots`).  Statistics are over the ok runs only.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence

from graspcert.campaigns.report.plots import Plot
from graspcert.campaigns.report.rows import CLAIMS, Run, Value, number, order, plural, show, stats
from graspcert.campaigns.text import clip

OUTCOMES = ("ok", "rejected", "crashed", "timeout")
LIST_AT_MOST = 10  # lines of a list in summary.md before "and N more"
IDS_AT_MOST = 5  # run ids on one line


def _md(s: str) -> str:
    """Text safe inside a Markdown table cell."""
    return s.replace("\\", "\\\\").replace("|", "\\|")


def _code(s: str) -> str:
    return "`" + s.replace("`", "'") + "`"


def summary_text(runs: Sequence[Run], keys: Sequence[str], title: str,
                 plots: Sequence[Plot], partial_of: int | None = None) -> str:
    """The text of summary.md (Markdown, one screen for a campaign of modest grid);
    ``partial_of``: the campaign was interrupted with that many runs in its spec."""
    ok = [r for r in runs if r.ok]
    lines = [f"# {title}", ""]
    if partial_of is not None:
        lines += [f"**Partial: the campaign was interrupted.** {len(runs)} of "
                  f"{plural(partial_of, 'run')} were made, {partial_of - len(runs)} not; "
                  "the tables below are over the runs made, and the plots are not drawn. "
                  "`graspcert campaign SPEC -o DIR --resume` makes the rest (the runs "
                  "kept are not made again) and the whole report.", ""]
    cells = sorted({r.cell for r in runs}, key=lambda c: [order(v) for v in c])
    grid = (f"{plural(len(cells), 'grid cell')} ({' × '.join(keys)})" if keys
            else "no grid")
    lines += [f"{plural(len(runs), 'run')}, {grid}. Statistics are over the "
              f"{plural(len(ok), 'ok run')} (trace ACCEPTED by the verifier); "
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
    elif partial_of is not None:
        lines.append("Not drawn: the campaign was interrupted (`--resume` draws them).")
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
    lines = [f"Holds on {len(have) - len(above)} of {plural(len(have), 'ok run')} with "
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
        lines += ["", f"{plural(len(ok) - len(have), 'ok run')} without path changes or "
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
                     f"{plural(len(ratios), 'run')} with both; the Algorithm travelled the "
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
                     f"{plural(len(both), 'run')} with both; breadth-first travelled "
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
               else (clip(r.error, 160) if r.error else "no reason given"))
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
