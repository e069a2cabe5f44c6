"""Regenerate docs/images/detour.png: the `two-link-detour` built-in, seen in Rerun.

Runs the scenario, converts its proof trace into a Rerun recording (the compact
layout: side and time panels folded), renders it in a headless Rerun viewer (no
GPU or display needed: Debian's ``mesa-vulkan-drivers`` is enough) and writes a
palette PNG under 300 KB::

    python scripts/screenshot.py [--out docs/images/detour.png] [--seq N]
    python scripts/screenshot.py --scenario panda-shelf    # docs/images/panda-shelf.png
    python scripts/screenshot.py --trace run.jsonl --out run.png [--joints 0,1,3] [--slice 0,2]
    python scripts/screenshot.py --scenario four-joint-maze --at early,middle,last

``--scenario`` runs another built-in (the image is then docs/images/<name>.png),
``--trace`` draws an existing trace instead of running one, ``--joints`` picks the
configuration-space projection as ``graspcert view --joints`` does.  ``--slice`` picks
the slice through the robot (``graspcert view --slice``).  ``--seq`` picks the event
to show (default: the last, the grasp); ``--at early,middle,last`` writes one image
per moment instead (the first moves, the moves that reach half of all moves, the last
event), named ``<out>-early.png`` and so on, from one viewer session.  Exit 1 with one line when
the headless viewer cannot start; exit 2 with one line for a trace that cannot be
drawn.
"""

from __future__ import annotations

import argparse
import io
import os
import sys
import tempfile
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from PIL import Image  # noqa: E402

import graspcert  # noqa: E402
from graspcert.traces.io import TraceError, read_all  # noqa: E402
from graspcert.viewer.record import (  # noqa: E402
    EVENT,
    RecordingError,
    ViewError,
    check_slice,
    save_rrd,
)
from graspcert.viewer.record import parse_joints as joints_of  # noqa: E402
from graspcert.viewer.sinks import HeadlessUnavailable, HeadlessViewer  # noqa: E402

SIZE = (1600, 900)
TOP_BAR = 38  # the viewer's menu bar, cropped away
MAX_BYTES = 300_000
NOTIFICATIONS_FADE = 6.0  # seconds after start-up the viewer's notifications are gone


DEFAULT = "two-link-detour"


def moments(records: list[dict[str, Any]]) -> dict[str, int]:
    """The events ``--at`` names: early (the first moves), middle (the moves event where
    half the moves are made), last (the last record)."""
    moves = [(int(r["seq"]), len(r.get("points") or [])) for r in records
             if r.get("type") == "moves"]
    last = int(records[-1]["seq"])
    if not moves:
        return {"early": last, "middle": last, "last": last}
    total, done, middle = sum(k for _, k in moves), 0, moves[-1][0]
    for seq, k in moves:
        done += k
        if 2 * done >= total:
            middle = seq
            break
    return {"early": moves[0][0], "middle": middle, "last": last}


def render(out: Path, seq: int | None = None, *, scenario: str = DEFAULT,
           trace: Path | None = None, joints: str | None = None, slice_: str | None = None,
           at: Sequence[str] = ()) -> list[tuple[Path, int]]:
    """Write the screenshot of a built-in's run (or of ``trace``): one PNG at ``seq``
    (default the last event), or with ``at`` one per named moment, ``out`` suffixed
    ``-early`` and so on.  Returns each file written and its size in bytes."""
    os.environ.setdefault("CI", "1")  # no analytics from the viewer
    with tempfile.TemporaryDirectory(prefix="graspcert-shot-") as tmp:
        if trace is None:
            trace = Path(tmp) / f"{scenario}.jsonl"
            graspcert.run(graspcert.load_scenario(scenario), trace)
        records = read_all(trace)
        n = len(records[0].get("q0") or [])
        rrd = Path(tmp) / "shot.rrd"
        save_rrd(trace, rrd, compact=True, joints=joints_of(joints, n) if joints else None,
                 slice_joints=check_slice(slice_, n) if slice_ else None)
        named = moments(records)
        shots = ([(out.with_name(f"{out.stem}-{m}{out.suffix}"), named[m]) for m in at] if at
                 else [(out, named["last"] if seq is None else seq)])
        started = time.monotonic()
        pngs = []
        with HeadlessViewer(SIZE) as hv:
            hv.open(rrd)
            time.sleep(max(0.0, NOTIFICATIONS_FADE - (time.monotonic() - started)))
            for _, s in shots:
                pngs.append(hv.shot(EVENT, s))
    written = []
    for (path, _), png in zip(shots, pngs, strict=True):
        img = Image.open(io.BytesIO(png)).convert("RGB")
        img = img.crop((0, TOP_BAR, img.width, img.height))
        buf = io.BytesIO()
        img.quantize(colors=256, method=Image.Quantize.MEDIANCUT).save(buf, "PNG", optimize=True)
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_bytes(buf.getvalue())
        written.append((path, len(buf.getvalue())))
    return written


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0] if __doc__ else None)
    p.add_argument("--out", type=Path, default=None,
                   help="the PNG (default: docs/images/detour.png, or <scenario>.png there)")
    p.add_argument("--seq", type=int, default=None, help="event to show (default: the last)")
    p.add_argument("--at", default=None, metavar="early,middle,last",
                   help="instead of --seq: one PNG per moment named, OUT-early.png and so on")
    p.add_argument("--scenario", default=DEFAULT, help=f"a built-in scenario (default {DEFAULT})")
    p.add_argument("--trace", type=Path, default=None, help="draw this trace instead of a run")
    p.add_argument("--joints", default=None, help="joints of the configuration-space view")
    p.add_argument("--slice", default=None, help="the two joints of the slice (3 joints or more)")
    a = p.parse_args(argv)
    at = tuple(a.at.split(",")) if a.at else ()
    if any(m not in ("early", "middle", "last") for m in at):
        p.error(f"--at {a.at}: name early, middle or last")
    if at and a.seq is not None:
        p.error("--at and --seq exclude each other")
    if a.out is None:
        if a.trace is not None:
            p.error("--trace needs --out")
        name = "detour" if a.scenario == DEFAULT else a.scenario
        a.out = ROOT / "docs" / "images" / f"{name}.png"
    try:
        written = render(a.out, a.seq, scenario=a.scenario, trace=a.trace, joints=a.joints,
                         slice_=a.slice, at=at)
    except HeadlessUnavailable as e:
        print(f"screenshot: the headless Rerun viewer cannot start: {e}", file=sys.stderr)
        return 1
    except (TraceError, ViewError, RecordingError, KeyError, ValueError) as e:
        print(f"screenshot: {' '.join(str(e).split())[:200]}", file=sys.stderr)
        return 2
    code = 0
    for path, size in written:
        print(f"wrote {path} ({size / 1000:.0f} KB)")
        if size > MAX_BYTES:
            print(f"screenshot: {path} is over {MAX_BYTES // 1000} KB", file=sys.stderr)
            code = 1
    return code


if __name__ == "__main__":
    raise SystemExit(main())
