"""``graspcert campaign SPEC -o DIR``: many verified runs from a spec (docs/campaigns.md).

The campaign machinery (a process pool, Dask, matplotlib for the plots) is imported when
the command runs, not at start-up."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from graspcert.cli.policy import fail


def cmd_campaign(a: argparse.Namespace) -> int:
    """``graspcert campaign SPEC -o DIR``: exit 0 every run verified and ACCEPTED, 1 some
    run crashed, timed out, was invalid or REJECTED, 2 a bad spec or folder, 130
    interrupted (the rows so far are kept; --resume continues)."""
    from graspcert.campaigns import driver
    from graspcert.campaigns.spec import SpecError, load

    try:
        spec = load(a.spec)
        summary = driver.run(spec, Path(a.output), jobs=a.jobs, dask=a.dask,
                             resume=a.resume)
    except (SpecError, driver.CampaignError) as e:
        return fail(str(e))
    parts = [f"{n} {k}" for k, n in sorted(summary.outcomes.items())]
    kept = f"; {summary.skipped} kept from before" if summary.skipped else ""
    note = (" (partial: no plots until --resume finishes it)" if summary.interrupted
            else "" if summary.plots else " (no plots: pip install 'graspcert[campaign]')")
    print(f"campaign {spec.name}: {summary.total} runs: {', '.join(parts) or 'none'}{kept}; "
          f"{summary.out / 'results.csv'}, {summary.out / 'summary.md'}{note}")
    if summary.interrupted:
        print("graspcert: interrupted; continue with --resume", file=sys.stderr)
    return summary.status
