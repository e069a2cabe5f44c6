"""Rerun viewing of proof traces: the run drawn the way the paper's proof talks about it.

:class:`TraceViewer` consumes trace records one at a time (header first) and logs them
to a :class:`rerun.RecordingStream`.  The same object serves a trace file (feed it the
records of :func:`graspcert.traces.io.read_trace`, or call :func:`save_rrd`) and a live run (pass
its :meth:`~TraceViewer.observe` to :class:`graspcert.traces.io.TraceWriter` as an observer).
What is drawn:

* ``cspace/…`` the configuration space, one unit per lattice step: the faint true
  obstacles (when the trace holds the world), the known forbidden set (the union of
  the Q(q^i) that PI must avoid, Algorithm 1 STEP 3) growing, each sensor ball
  Y(q^n) (STEP 1), the targets of B_T coloured by state (Procedure1 / Procedure2),
  every planned path L(q^n, q^T) as its own line (STEP 3), the trajectory and the
  path-changing points q^n with the blocked next point (STEP 4 case 2);
* ``slice/…`` for three joints or more, the plane through the robot;
* ``workspace/…`` for planar arms: obstacles, the object, the arm posed at every move;
  for spatial (``urdf``) arms the same in 3-D: the collision bodies (capsules, spheres,
  boxes) posed with the verifier's kinematics, the tool point's trail and a ghost of the
  arm at each path-changing point;
* ``events`` a text log of the events, ``stats/…`` time series of |known Q|, N_BT,
  moves, plans, path changes, and ``joints/…`` per-joint series;
* ``verify/…`` and ``cspace/violations`` when a verifier report is marked.

Two timelines: ``event`` (the trace's ``seq``; the header is 0) and ``move`` (moves
made so far).  docs/viewer.md describes every entity and colour.

This module takes the records in and sets the picture up at the header; the parts are their own
modules: the header and the options (:mod:`graspcert.viewer.header`), the run's state
(:mod:`graspcert.viewer.run`), the frame and its primitives (:mod:`graspcert.viewer.draw`), the
static scene (:mod:`graspcert.viewer.static`), the layout (:mod:`graspcert.viewer.layout`), the
event handlers (:mod:`graspcert.viewer.events`), the slice (:mod:`graspcert.viewer.slice_view`), a
verifier report's marks (:mod:`graspcert.viewer.marks`), where a recording goes
(:mod:`graspcert.viewer.sinks`).  The command line imports the names in ``__all__`` from here.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import rerun as rr
import rerun.blueprint as rrb

from graspcert.traces.io import BadLine, Record, scan_trace
from graspcert.viewer.draw import EVENT, MOVE, FloatArray, Frame, Projection
from graspcert.viewer.events import Events
from graspcert.viewer.fields import short
from graspcert.viewer.header import (
    HeaderShape,
    ViewError,
    ball_radii,
    check_header,
    check_slice,
    drawn_joints,
    header_line,
    joint_labels,
    memory_mode,
    parse_joints,
    slice_pair,
)
from graspcert.viewer.layout import blueprint
from graspcert.viewer.marks import mark_report
from graspcert.viewer.run import Run
from graspcert.viewer.sinks import RecordingError, app_id, new_recording, save_to
from graspcert.viewer.slice_view import SliceView
from graspcert.viewer.slices import Plane
from graspcert.viewer.static import draw_static
from graspcert.viewer.truth import GroundTruth, rebuild

__all__ = ["EVENT", "MOVE", "HeaderShape", "Projection", "RecordingError", "TraceViewer",
           "ViewError", "app_id", "check_header", "check_slice", "new_recording",
           "parse_joints", "save_rrd"]


class TraceViewer:
    """Turns trace records, one at a time, into a Rerun recording.

    ``joints`` picks the joints drawn for a space of more than three (default 0,1,2).
    The ground truth is rebuilt from the header with the verifier's parser and world
    model (:mod:`graspcert.viewer.truth`) when its robot kind is one the verifier evaluates.
    ``header`` is the trace's header when it is known before the records arrive (a
    live run: the record the trace writer writes as line 1): it is checked, and its
    ground truth rebuilt, when the viewer is made, so a header that cannot be drawn
    raises :class:`ViewError` before the run starts.  The header record is still the
    first record to :meth:`observe`; if it differs from ``header``, its own truth is
    rebuilt.  With ``blueprint`` the default layout is sent when the header arrives and
    again at :meth:`finish`, its count plots then sized to the run (without it, call
    :meth:`send_layout` after :meth:`finish`);
    ``compact`` hides the time panel as well as the side panels (for screenshots).
    ``slice_joints`` picks the two joints of the slice through the robot's
    configuration (:mod:`graspcert.viewer.slices`; default: the first two drawn joints), drawn
    for a space of three joints or more.
    """

    def __init__(
        self,
        rec: rr.RecordingStream,
        *,
        joints: Sequence[int] | None = None,
        header: Record | None = None,
        blueprint: bool = True,
        compact: bool = False,
        slice_joints: Sequence[int] | None = None,
    ) -> None:
        self.rec = rec
        self.joints = tuple(joints) if joints is not None else None
        self.slice_joints = tuple(slice_joints) if slice_joints is not None else None
        self._early: tuple[Record, GroundTruth | None, str] | None = None
        if header is not None:
            check_header(header)
            self._early = (header, *rebuild(header))
        self._send_blueprint = blueprint
        self._compact = compact
        self.header: Record | None = None
        self.truth: GroundTruth | None = None
        self.truth_note = ""
        self.proj = Projection((1, 1), (0, None))
        self.half_sizes: FloatArray = np.ones(2, dtype=np.float32)
        self.run: Run | None = None  # the run's state, from the header on
        self._frame: Frame | None = None
        self._slice: SliceView | None = None
        self._events: Events | None = None
        self.truncated = False
        self.problems = 0
        self.warnings: list[str] = []  # the WARN lines of records not drawn (the first 1000)

    @property
    def ended(self) -> bool:
        """The trace's ``end`` record was drawn."""
        return self.run is not None and self.run.ended

    @property
    def seq(self) -> int:
        """The last event drawn (0: the header, or nothing yet)."""
        return self.run.seq if self.run is not None else 0

    # ------------------------------------------------------------------ intake

    def observe(self, record: Record) -> None:
        """Draw one record (the :class:`graspcert.traces.io.TraceWriter` observer signature).

        Only a first record that is not a usable header raises (:class:`ViewError`);
        any later record that cannot be drawn is skipped with a WARN line.
        """
        kind = record.get("type")
        if self.run is None or self._events is None or self._frame is None:
            if kind != "header":
                raise ViewError("the first record is not a header")
            self._header(record)
            return
        seq = self.run.event(record.get("seq"))
        self._at(seq)
        handler = self._events.handlers.get(kind) if isinstance(kind, str) else None
        if kind == "header":
            self._problem(f"a second header record (seq {seq}): not drawn")
        elif handler is None:
            self._problem(f"unknown event type {short(kind)} (seq {seq}): not drawn")
        else:
            try:
                handler(record)
            except Exception as e:  # any JSON value in any field: skip the event, go on
                why = (f"no {short(e.args[0])} field" if isinstance(e, KeyError) and e.args
                       else " ".join(str(e).split())[:100] or e.__class__.__name__)
                self._problem(f"{kind} event not drawn (seq {seq}): malformed ({why})")
        now = self.run.event_done()
        self.rec.set_time(MOVE, sequence=self.run.moves)  # the counts after the event
        self._frame.counts(now)
        self._frame.recent.flush(self.rec, seq)

    __call__ = observe

    def skipped(self, bad: BadLine) -> None:
        """A line of the trace file that is not a record (see
        :func:`graspcert.traces.io.scan_trace`)."""
        if self.run is None:
            raise ViewError(f"line {bad.line}: {bad.reason}")
        self._at(self.seq)
        if bad.fatal:
            self.truncated = True
            self._problem(f"line {bad.line}: {bad.reason}; the trace is truncated there, "
                          f"nothing after event {self.seq} is drawn")
        else:
            self._problem(f"line {bad.line}: {bad.reason}: skipped")
        if self._frame is not None:
            self._frame.recent.flush(self.rec, self.seq)

    def feed(self, records: Iterable[Record | BadLine]) -> TraceViewer:
        for r in records:
            if isinstance(r, BadLine):
                self.skipped(r)
            else:
                self.observe(r)
        return self

    def finish(self) -> None:
        """After the last record: say so in the log when the trace has no ``end``; send
        the layout again, its count plots now sized to the whole run."""
        if self._frame is not None and not self.ended and not self.truncated:
            self._at(self.seq)
            self._frame.text(f"the trace stops after event {self.seq} without an end record: "
                             "the run did not finish (a truncated trace proves nothing)",
                             level="WARN")
            self._frame.recent.flush(self.rec, self.seq)
        if self._send_blueprint and self.run is not None:
            self.send_layout()

    def send_layout(self) -> None:
        """Send the default layout (:meth:`blueprint`) as the active one."""
        self.rec.send_blueprint(self.blueprint(), make_active=True, make_default=True)

    def flush(self) -> None:
        self.rec.flush()

    def mark_report(self, report: Any) -> None:
        """Mark a verifier report (:func:`graspcert.viewer.marks.mark_report`), after the
        records."""
        if self._frame is None or self.run is None:
            raise ViewError("no header drawn: nothing to mark a report on")
        mark_report(self._frame, self.run, self._slice, report)

    def blueprint(self) -> rrb.Blueprint:
        """The default layout of this trace (:func:`graspcert.viewer.layout.blueprint`)."""
        if self._frame is None or self.run is None:
            raise ViewError("no header drawn: no layout yet")
        plane = self._slice.plane if self._slice is not None else None
        return blueprint(self._frame, plane, self.run.trajectory[0], compact=self._compact,
                         peak=self.run.peak if self.seq > 0 else None, last=self.seq)

    # ------------------------------------------------------------------ helpers

    def _at(self, seq: int) -> None:
        move = self.run.move_at(seq) if self.run is not None else 0
        self.rec.set_time(EVENT, sequence=seq)
        self.rec.set_time(MOVE, sequence=move)

    def _problem(self, text: str) -> None:
        self.problems += 1
        if len(self.warnings) < 1000:
            self.warnings.append(text)
        if self._frame is not None:
            self._frame.text(text, level="WARN")
        else:
            self.rec.log("events", rr.TextLog(text, level="WARN"))

    # ------------------------------------------------------------------ header

    def _header(self, h: Record) -> None:
        """Set the picture up from the header, and draw it at event 0."""
        shape = check_header(h)
        n = len(shape.sizes)
        joints = drawn_joints(self.joints, shape)
        pair = slice_pair(self.slice_joints, n, joints)
        axes: tuple[int | None, ...] = (joints[0], None) if len(joints) == 1 else joints
        self.proj = Projection(shape.sizes, axes)
        if self._early is not None and self._early[0] == h:
            _, self.truth, self.truth_note = self._early
        else:
            self.truth, self.truth_note = rebuild(h)
        per_joint = ball_radii(h, n)
        self.half_sizes = np.array([0.5 if a is None else per_joint[a] for a in axes],
                                   dtype=np.float32)
        self.header = h
        f = self._frame = Frame(self.rec, self.proj, joint_labels(h, n, shape.scene),
                                self.truth, shape.scene)
        run = self.run = Run(shape.q0, shape.targets, memory_mode(h))
        sliced = self._slice = (SliceView(f, run, Plane(shape.sizes, pair))
                                if pair is not None else None)
        self._events = Events(f, run, sliced, self.half_sizes)
        if self._send_blueprint:
            self.send_layout()
        self._at(0)
        draw_static(f)
        self._events.start(shape.q0)
        if sliced is not None:
            sliced.static(shape.q0, self.truth_note)
        f.counts(run.counts())
        f.text(header_line(h, shape))
        self._notes(shape, joints)
        f.recent.flush(self.rec, 0)

    def _notes(self, shape: HeaderShape, joints: Sequence[int]) -> None:
        """The event log's lines on what is and is not drawn (truth, projection, arm)."""
        f = self._frame
        assert f is not None
        drawn = ",".join(map(str, joints))
        if self.truth is None:
            f.text(f"no ground truth drawn: {self.truth_note}")
        elif not self.proj.full:
            f.text(f"projection on joints {drawn}: the true obstacles are not drawn")
        if self.truth is None and not self.proj.full:
            f.text(f"configuration space shown on joints {drawn} "
                   "of " + str(len(shape.sizes)) + " (choose others with --joints)")
        if shape.scene is not None:
            arm = shape.scene.arm
            scn = shape.scene
            count = (len(scn.boxes) + len(scn.spheres) + len(scn.posed) + len(scn.meshes)
                     + len(scn.cylinders))
            f.text(f"workspace: {arm.robot or 'the arm'} from {arm.base!r} to {arm.tip!r}, "
                   f"{len(arm.bodies)} collision primitives, {count} obstacles "
                   "(posed with the verifier's kinematics)")


def save_rrd(
    trace: str | Path,
    rrd: str | Path,
    *,
    joints: Sequence[int] | None = None,
    report: Any = None,
    compact: bool = False,
    slice_joints: Sequence[int] | None = None,
) -> TraceViewer:
    """Convert a trace file into an .rrd file (reads the whole trace first).

    Lines that are not records are skipped, and a corrupt tail ends the recording, each with a WARN
    line (:func:`graspcert.traces.io.scan_trace`).  Raises :class:`graspcert.traces.io.TraceError`
    or :class:`ViewError` for a trace with no usable header, and :class:`RecordingError` when the
    file cannot be written; then nothing is written.
    """
    items = list(scan_trace(trace))
    header = items[0]
    assert not isinstance(header, BadLine)
    check_header(header)
    rec = new_recording(app_id(header.get("scenario"), joints, slice_joints))
    save_to(rec, Path(rrd))
    try:
        viewer = TraceViewer(rec, joints=joints, compact=compact, blueprint=False,
                             slice_joints=slice_joints).feed(items)
        viewer.finish()
        viewer.send_layout()  # once, sized to the whole run
        if report is not None:
            viewer.mark_report(report)
        rec.flush()
    finally:
        rec.disconnect()
    return viewer
