"""Regenerate docs/images/detour.png: the `two-link-detour` built-in, seen in Rerun.

Runs the scenario, converts its proof trace into a Rerun recording (the compact
layout: side and time panels folded), renders it in a headless Rerun viewer (no
GPU or display needed: Debian's ``mesa-vulkan-drivers`` is enough) and writes a
palette PNG under 300 KB::

    python scripts/screenshot.py [--out docs/images/detour.png] [--seq N]

``--seq`` picks the event to show (default: the last, the grasp).  Exit 1 with one
line when the headless viewer cannot start.
"""

from __future__ import annotations

import argparse
import io
import os
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from PIL import Image  # noqa: E402

import graspcert  # noqa: E402
from graspcert.traces.io import read_all  # noqa: E402
from graspcert.viewer.record import EVENT, save_rrd  # noqa: E402
from graspcert.viewer.sinks import HeadlessUnavailable, HeadlessViewer  # noqa: E402

SIZE = (1600, 900)
TOP_BAR = 38  # the viewer's menu bar, cropped away
MAX_BYTES = 300_000
NOTIFICATIONS_FADE = 6.0  # seconds after start-up the viewer's notifications are gone


def render(out: Path, seq: int | None = None) -> int:
    """Write the screenshot; returns its size in bytes."""
    os.environ.setdefault("CI", "1")  # no analytics from the viewer
    with tempfile.TemporaryDirectory(prefix="graspcert-shot-") as tmp:
        trace = Path(tmp) / "two-link-detour.jsonl"
        graspcert.run(graspcert.load_scenario("two-link-detour"), trace)
        rrd = Path(tmp) / "two-link-detour.rrd"
        save_rrd(trace, rrd, compact=True)
        last = int(read_all(trace)[-1]["seq"])
        started = time.monotonic()
        with HeadlessViewer(SIZE) as hv:
            hv.open(rrd)
            time.sleep(max(0.0, NOTIFICATIONS_FADE - (time.monotonic() - started)))
            png = hv.shot(EVENT, last if seq is None else seq)
    img = Image.open(io.BytesIO(png)).convert("RGB")
    img = img.crop((0, TOP_BAR, img.width, img.height))
    buf = io.BytesIO()
    img.quantize(colors=256, method=Image.Quantize.MEDIANCUT).save(buf, "PNG", optimize=True)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_bytes(buf.getvalue())
    return len(buf.getvalue())


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0] if __doc__ else None)
    p.add_argument("--out", type=Path, default=ROOT / "docs" / "images" / "detour.png")
    p.add_argument("--seq", type=int, default=None, help="event to show (default: the last)")
    a = p.parse_args(argv)
    try:
        size = render(a.out, a.seq)
    except HeadlessUnavailable as e:
        print(f"screenshot: the headless Rerun viewer cannot start: {e}", file=sys.stderr)
        return 1
    print(f"wrote {a.out} ({size / 1000:.0f} KB)")
    if size > MAX_BYTES:
        print(f"screenshot: {a.out} is over {MAX_BYTES // 1000} KB", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
