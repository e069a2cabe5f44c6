"""Regenerate the campaign figures of docs/campaigns-report.md.

Runs the campaign ``docs/campaigns/figures.toml`` (96 runs: 24 planar-clutter scenes ×
two sensor radii × both target orders, both baselines; about a minute on two cores)
into a temporary folder, checks that every run ended ok, and copies the report's
figures named in FIGURES to ``docs/images/campaign-<name>.png``, each cut to a palette
PNG under 300 KB::

    python scripts/campaign_figures.py [--out docs/images] [--jobs 2]

Exit 1 with one line when a run did not end ok or a figure is missing.
"""

from __future__ import annotations

import argparse
import io
import subprocess
import sys
import tempfile
from pathlib import Path

from PIL import Image

ROOT = Path(__file__).resolve().parent.parent
SPEC = ROOT / "docs" / "campaigns" / "figures.toml"
FIGURES = ("cells-counts", "cells-outcomes", "cells-baselines",
           "paired-options.target_order", "moves-by-sensor.radius")
MAX_BYTES = 300_000


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0] if __doc__ else None)
    p.add_argument("--out", type=Path, default=ROOT / "docs" / "images")
    p.add_argument("--jobs", type=int, default=2, help="worker processes (default 2)")
    a = p.parse_args(argv)
    with tempfile.TemporaryDirectory(prefix="graspcert-figures-") as tmp:
        folder = Path(tmp) / "figures"
        done = subprocess.run(
            [sys.executable, "-m", "graspcert", "campaign", str(SPEC), "-o", str(folder),
             "--jobs", str(a.jobs)],
            capture_output=True, text=True, check=False)
        if done.returncode != 0:
            last = (done.stderr.strip().splitlines() or ["no message"])[-1]
            print(f"campaign_figures: the campaign ended with {done.returncode}: {last}",
                  file=sys.stderr)
            return 1
        code = 0
        for name in FIGURES:
            src = folder / "plots" / f"{name}.png"
            if not src.is_file():
                print(f"campaign_figures: the report has no {src.name}", file=sys.stderr)
                code = 1
                continue
            img = Image.open(src).convert("RGB")
            buf = io.BytesIO()
            img.quantize(colors=256, method=Image.Quantize.MEDIANCUT).save(
                buf, "PNG", optimize=True)
            dest = a.out / f"campaign-{name}.png"
            dest.parent.mkdir(parents=True, exist_ok=True)
            dest.write_bytes(buf.getvalue())
            print(f"wrote {dest} ({len(buf.getvalue()) / 1000:.0f} KB)")
            if len(buf.getvalue()) > MAX_BYTES:
                print(f"campaign_figures: {dest} is over {MAX_BYTES // 1000} KB",
                      file=sys.stderr)
                code = 1
        summary = (folder / "summary.md").read_text(encoding="utf-8")
        print(summary.splitlines()[2] if len(summary.splitlines()) > 2 else summary)
    return code


if __name__ == "__main__":
    raise SystemExit(main())
