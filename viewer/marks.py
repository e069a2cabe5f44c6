"""A verifier report drawn on the recording (``--verify``; docs/viewer.md, "--verify").

The verdict at event 0 (``verify/summary``); for each violation, on its event (the last
event when it names none), an ERROR line naming the invariant, the check, the point,
the message and the context (``verify/violations``), and a red marker at its point:
a dot and a ring in configuration space (``cspace/violations``) and projected on the
slice (``slice/violations``), the arm posed there in the workspace.  The report is read
as loosely as the trace: any attribute may be missing or of any type.
"""

from __future__ import annotations

import json
from typing import Any

import numpy as np
import rerun as rr

from graspcert.viewer import style as S
from graspcert.viewer.draw import FloatArray, Frame, ws
from graspcert.viewer.fields import I64, Point, fmt, int_list
from graspcert.viewer.run import Run
from graspcert.viewer.slice_view import SliceView


def mark_report(f: Frame, run: Run, sliced: SliceView | None, report: Any) -> None:
    """Mark a verifier report: a red marker at each violation's point, on its event,
    and a text entry naming the invariant (``verify/violations``)."""
    violations = list(getattr(report, "violations", []))
    accepted = bool(getattr(report, "accepted", not violations))
    last = run.seq
    f.at(0, run.move_at(0))
    if accepted and not violations:
        f.rec.log("verify/summary", rr.TextLog("verifier: ACCEPTED, no violation",
                                               level="INFO"))
    else:
        names = sorted({str(getattr(v, "invariant", "?")) for v in violations})
        f.rec.log("verify/summary", rr.TextLog(
            f"verifier: REJECTED, {len(violations)} violation"
            f"{'' if len(violations) == 1 else 's'} ({', '.join(names)})",
            level="ERROR"))

    def when(v: Any) -> int:
        s = getattr(v, "seq", None)
        return s if type(s) is int and 0 <= s < I64 else last

    marks: list[tuple[Point, str]] = []
    for v in sorted(violations, key=when):
        seq = when(v)
        f.at(seq, run.move_at(seq))
        inv = str(getattr(v, "invariant", "?"))
        point = getattr(v, "point", None)
        where = ""
        try:
            p = int_list(point, "point", f.n) if point is not None else None
        except (TypeError, ValueError):
            p = None
        if p is not None:
            where = f" at {fmt(p)}"
            marks.append((p, inv))
            _log_marks(f, sliced, marks)
        check = getattr(v, "check", None)
        ctx = getattr(v, "context", None)
        ctx_text = ""
        if ctx:
            ctx_text = " | context " + json.dumps(ctx, default=str, separators=(",", ":"))
            ctx_text = ctx_text if len(ctx_text) <= 400 else ctx_text[:399] + "…"
        f.rec.log("verify/violations", rr.TextLog(
            f"VIOLATION {inv}{f' ({check})' if check else ''}{where}: "
            f"{getattr(v, 'message', '')}{ctx_text}", level="ERROR"))


def _log_marks(f: Frame, sliced: SliceView | None, marks: list[tuple[Point, str]]) -> None:
    """Every mark so far, at once (each entity holds all of them)."""
    arr = np.asarray([p for p, _ in marks], dtype=np.int64)
    labels = [inv for _, inv in marks]
    xy = f.proj(arr)
    if f.proj.is3d:
        f.rec.log("cspace/violations", rr.Points3D(xy, colors=S.VIOLATION,
                                                   radii=S.R_VIOLATION, labels=labels))
    else:
        _marks_2d(f, "cspace/violations", xy, labels)
    if sliced is not None:  # projected on the slice, like the path they are on
        _marks_2d(f, "slice/violations", sliced.xy(arr), labels)
    f.poses("workspace/violations", [p for p, _ in marks], S.VIOLATION, labels)
    poses = f.truth.arm_joints(arr) if f.truth is not None else None
    if poses is not None:
        f.rec.log("workspace/violations", rr.LineStrips2D(
            [ws(p) for p in poses], colors=S.VIOLATION, radii=0.03, labels=labels,
            draw_order=40.0))


def _marks_2d(f: Frame, path: str, xy: FloatArray, labels: list[str]) -> None:
    """A dot at each point and a ring round it, so what is there stays visible."""
    rings = np.full((len(xy), 2), S.R_VIOLATION_RING, dtype=np.float32)
    f.rec.log(path,
              rr.Points2D(xy, colors=S.VIOLATION, radii=S.R_VIOLATION, labels=labels,
                          draw_order=S.D_VIOLATION),
              rr.Ellipses2D(centers=xy, half_sizes=rings, colors=S.VIOLATION,
                            line_radii=0.18, draw_order=S.D_VIOLATION))
