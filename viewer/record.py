"""Rerun viewing of proof traces: the run drawn the way the paper's proof talks about it.

:class:`TraceViewer` consumes trace records one at a time (header first) and logs them
to a :class:`rerun.RecordingStream`.  The same object serves a trace file (feed it the
records of :func:`traces.io.read_trace`) and a live run (pass its :meth:`observe` to
:class:`traces.io.TraceWriter` as an observer).  What is drawn:

* ``cspace/…`` the configuration space, one unit per lattice step: the faint true
  obstacles (when the trace holds the world), the known forbidden set (the union of
  the Q(q^i) that PI must avoid, Algorithm 1 STEP 3) growing, each sensor ball
  Y(q^n) (STEP 1), the targets of B_T coloured by state (Procedure1 / Procedure2),
  every planned path L(q^n, q^T) as its own line (STEP 3), the trajectory and the
  path-changing points q^n with the blocked next point (STEP 4 case 2);
* ``workspace/…`` for planar arms: obstacles, the object, the arm posed at every move;
  for spatial (``urdf``) arms the same in 3-D: the collision bodies (capsules, spheres,
  boxes) posed with the verifier's kinematics, the tool point's trail and a ghost of the
  arm at each path-changing point (:mod:`viewer.spatial`);
* ``events`` a text log of the events, ``stats/…`` time series of |known Q|, N_BT,
  moves, plans, path changes, and ``joints/…`` per-joint series;
* ``verify/…`` and ``cspace/violations`` when a verifier report is marked.

Two timelines: ``event`` (the trace's ``seq``; the header is 0) and ``move`` (moves
made so far).  docs/viewer.md describes every entity and colour.
"""

from __future__ import annotations

import json
import math
import re
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np
import numpy.typing as npt
import rerun as rr
import rerun.blueprint as rrb
import rerun.blueprint.encodings as rrbe

from graspcert.traces.io import VERSION, BadLine, Record, scan_trace
from graspcert.viewer import style as S
from graspcert.viewer.slices import KnownByPlane, Plane, SliceTruth, parse_slice, slice_budget
from graspcert.viewer.spatial import (
    Primitives,
    Scene,
    SceneError,
    is_spatial,
    read_scene,
    spread_joints,
)
from graspcert.viewer.truth import GroundTruth, rebuild, surface

APP_ID = "graspcert"
EVENT = "event"
MOVE = "move"
JOINT_WINDOW = 100  # the joints plot shows this many moves (or events) up to the time cursor
RUN_ROWS = 400  # at most this many prefix rows per run of moves (cspace/run)
I64 = 2**63  # coordinates, counts and seq must fit in int64 (what numpy and Rerun take)

FloatArray = npt.NDArray[np.float32]
IntArray = npt.NDArray[np.int64]
Point = tuple[int, ...]
Corner = Literal["LeftTop", "RightTop"]


class ViewError(ValueError):
    """A trace the viewer cannot draw at all (no usable header); the message is one line."""


def _short(value: Any, width: int = 40) -> str:
    """A JSON value as short text, for messages and the event log."""
    try:
        text = json.dumps(value, separators=(",", ":"))
    except (TypeError, ValueError, RecursionError):
        text = repr(value)
    return text if len(text) <= width else text[: width - 1] + "…"


def _int(x: Any, what: str, lo: int = -I64 + 1) -> int:
    """A JSON integer (not a bool, not a float) in [lo, 2^63)."""
    if type(x) is not int:
        raise TypeError(f"{what} is not an integer: {_short(x)}")
    if not lo <= x < I64:
        raise ValueError(f"{what} is out of range: {_short(x)}")
    return x


def _int_list(raw: Any, what: str, n: int | None = None) -> tuple[int, ...]:
    if not isinstance(raw, list | tuple) or (n is not None and len(raw) != n):
        size = "" if n is None else f"{n} "
        raise ValueError(f"{what}: a list of {size}integers expected, got {_short(raw)}")
    return tuple(_int(x, what) for x in raw)


@dataclass(frozen=True)
class HeaderShape:
    """What the viewer needs from a header: the lattice sizes, q0 and B_T (and, for a
    spatial arm, its 3-D scene)."""

    sizes: tuple[int, ...]
    q0: tuple[int, ...]
    targets: list[tuple[int, ...]]
    scene: Scene | None = None


def check_header(h: Record) -> HeaderShape:
    """The header's lattice, q0 and targets; :class:`ViewError` (one line) if unusable.

    A ``urdf`` header must also give a drawable arm (docs/spatial.md, "The header"): a
    URDF text the verifier's reader parses, a chain of one joint per lattice axis, and
    well-formed obstacles and object; otherwise the header cannot be drawn.
    """
    version = h.get("version")
    if type(version) is not int or version != VERSION:
        raise ViewError(f"trace format version {_short(version)} is not one this viewer "
                        f"reads (version {VERSION})")
    try:
        sc = h.get("scenario")
        space = sc.get("space") if isinstance(sc, dict) else None
        if not isinstance(space, dict):
            raise ValueError("scenario.space is missing")
        sizes = _int_list(space.get("points"), "scenario.space.points")
        if not sizes or any(p < 1 for p in sizes):
            raise ValueError(f"scenario.space.points: {_short(list(sizes))} is not a lattice")
        q0 = _int_list(h.get("q0"), "q0", len(sizes))
        raw_targets = h.get("targets")
        if not isinstance(raw_targets, list):
            raise ValueError(f"targets: a list of points expected, got {_short(raw_targets)}")
        targets = [_int_list(t, "targets", len(sizes)) for t in raw_targets]
    except (TypeError, ValueError) as e:
        raise ViewError(f"the header cannot be drawn: {e}") from None
    scene = None
    if is_spatial(h):
        try:
            scene = read_scene(h, sizes)
        except SceneError as e:
            raise ViewError(f"the header cannot be drawn: the urdf arm: {e}") from None
    return HeaderShape(sizes, q0, targets, scene)


def parse_joints(text: str, n: int) -> tuple[int, ...]:
    """``"0,1,2"`` -> (0, 1, 2): two or three distinct joints of an n-joint space."""
    try:
        joints = tuple(int(x) for x in text.split(","))
    except ValueError:
        raise ViewError(f"--joints {text}: expected joint numbers like 0,1,2") from None
    if len(set(joints)) != len(joints):
        raise ViewError(f"--joints {text}: a joint is named twice")
    if not 2 <= len(joints) <= 3 and not (n == 1 and joints == (0,)):
        raise ViewError(f"--joints {text}: give two or three joints")
    bad = [j for j in joints if not 0 <= j < n]
    if bad:
        raise ViewError(f"--joints {text}: joint {bad[0]} does not exist (the space has {n})")
    return joints


def default_joints(n: int, shape: HeaderShape | None = None) -> tuple[int, ...]:
    """All joints up to three; of a bigger space the first three, or for a spatial arm
    the three along which q0 and B_T spread the most (:func:`viewer.spatial.spread_joints`)."""
    if n > 3 and shape is not None and shape.scene is not None:
        return spread_joints(shape.q0, shape.targets)
    return tuple(range(min(n, 3)))


def default_slice(n: int, joints: Sequence[int]) -> tuple[int, int] | None:
    """The slice's joints: none for a space of up to two joints (the full view is the
    slice), else the first two of the projection's joints."""
    if n < 3:
        return None
    return joints[0], joints[1]


def check_slice(text: str, n: int) -> tuple[int, int]:
    """``--slice I,J``: two distinct joints of a space of at least three (ViewError)."""
    if n < 3:
        raise ViewError(f"--slice {text}: the space has {n} joints, so configuration space "
                        "is drawn whole (a slice needs at least 3)")
    try:
        return parse_slice(text, n)
    except ValueError as e:
        raise ViewError(str(e)) from None


def _num_text(x: float) -> str:
    return f"{x:.3g}".replace("-", "\u2212")


def joint_labels(h: Record, n: int, scene: Scene | None) -> list[str]:
    """One axis label per joint: its number and, where the header says, its name, the
    range a1..a2 of the box X (inequality (1)) and the unit."""
    def table(raw: Any) -> dict[str, Any]:
        return raw if isinstance(raw, dict) else {}

    sc = table(h.get("scenario"))
    robot, space = table(sc.get("robot")), table(sc.get("space"))
    kind = robot.get("kind")
    out = []
    for j in range(n):
        label = f"joint {j}"
        unit = " rad" if kind == "planar-arm" else ""
        if scene is not None and j < len(scene.arm.joints):
            joint = scene.arm.joints[j]
            label += f" {joint.name}"
            unit = " m" if joint.kind == "prismatic" else " rad"
        try:
            lo, hi = float(space["lower"][j]), float(space["upper"][j])
            if math.isfinite(lo) and math.isfinite(hi):
                label += f": {_num_text(lo)} \u2026 {_num_text(hi)}{unit}"
        except (KeyError, TypeError, ValueError, IndexError, OverflowError):
            pass
        out.append(label)
    return out


@dataclass(frozen=True)
class Projection:
    """Lattice points -> display coordinates.

    2-D: x = k[a0] + 1/2 and y = (extent - 1 - k[a1]) + 1/2, so that a point sits in
    the middle of its pixel of the truth image and joint a1 grows upwards.
    3-D: (k[a0], k[a1], k[a2]).  An axis of None (a 1-joint space) is constant.
    """

    sizes: tuple[int, ...]
    axes: tuple[int | None, ...]

    @property
    def is3d(self) -> bool:
        return len(self.axes) == 3

    @property
    def full(self) -> bool:
        """The display shows every joint (so the true obstacles can be drawn)."""
        return sorted(a for a in self.axes if a is not None) == list(range(len(self.sizes)))

    def extent(self, i: int) -> int:
        a = self.axes[i]
        return 1 if a is None else self.sizes[a]

    def __call__(self, pts: IntArray) -> FloatArray:
        pts = np.asarray(pts, dtype=np.int64).reshape(-1, len(self.sizes))
        out = np.zeros((len(pts), len(self.axes)), dtype=np.float32)
        for i, a in enumerate(self.axes):
            if a is not None:
                out[:, i] = pts[:, a]
        if not self.is3d:
            out[:, 1] = self.extent(1) - 1 - out[:, 1]
            out += 0.5
        return out


def _margins(width: int, height: int) -> tuple[float, float]:
    """A 2-D view's gap between the box and its axis arrows, and about one line of text,
    both in lattice steps (a box is drawn some 20 lines tall, whatever its size)."""
    gap = max(0.6, 0.03 * max(width, height))
    return gap, max(gap, 0.055 * max(width, height))


def _ws(xy: npt.ArrayLike) -> FloatArray:
    """Workspace (x, y) -> 2-D view coordinates (the view's y axis points down)."""
    a = np.asarray(xy, dtype=np.float32).copy()
    a[..., 1] *= -1.0
    return a


def _fmt(p: Sequence[int] | None) -> str:
    return "None" if p is None else "[" + ",".join(str(int(x)) for x in p) + "]"


class TraceViewer:
    """Turns trace records, one at a time, into a Rerun recording.

    ``joints`` picks the joints drawn for a space of more than three (default 0,1,2).
    The ground truth is rebuilt from the header with the verifier's parser and world
    model (:mod:`viewer.truth`) when its robot kind is one the verifier evaluates.
    ``header`` is the trace's header when it is known before the records arrive (a
    live run: the record the trace writer writes as line 1): it is checked, and its
    ground truth rebuilt, when the viewer is made, so a header that cannot be drawn
    raises :class:`ViewError` before the run starts.  The header record is still the
    first record to :meth:`observe`; if it differs from ``header``, its own truth is
    rebuilt.  With ``blueprint`` the default layout is sent when the header arrives;
    ``compact`` hides the time panel as well as the side panels (for screenshots).
    ``slice_joints`` picks the two joints of the slice through the robot's
    configuration (:mod:`viewer.slices`; default: the first two drawn joints), drawn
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
        self.n = 0
        self.seq = 0
        self.moves = 0
        self.move_at_seq: dict[int, int] = {0: 0}
        self.memory = "persistent"
        self.known: set[Point] = set()
        self.known_proj: set[tuple[float, ...]] = set()
        self.learned: set[Point] = set()
        self.learned_proj: set[tuple[float, ...]] = set()
        self.targets: list[Point] = []
        self.state: dict[Point, int] = {}
        self.position: Point = ()
        self.trajectory: list[Point] = []
        self.balls: list[Point] = []
        self.changes: list[Point] = []
        self.blocked: list[tuple[Point, Point]] = []
        self.plans = 0
        self.path_changes = 0
        self.n_bt = 0
        self.q_t: Point | None = None
        self.half_sizes = np.ones(2, dtype=np.float32)
        self.scene: Scene | None = None
        self.tool_trail: list[npt.NDArray[np.float64]] = []  # tool points, per batch of moves
        self.ghosts: list[Point] = []  # the path-changing points q^n of blocked events
        self.labels: list[str] = []  # one axis label per joint
        # the slice through the robot's configuration (viewer.slices), for n >= 3
        self.plane: Plane | None = None
        self.plane_known: KnownByPlane | None = None
        self.plane_truth: SliceTruth | None = None
        self.plane_key: tuple[int, ...] | None = None
        self.plane_note = False  # the log said the slice's truth stops (budget spent)
        self.ended = False
        self.truncated = False
        self.problems = 0
        self.warnings: list[str] = []  # the WARN lines of records not drawn (the first 1000)

    # ------------------------------------------------------------------ intake

    def observe(self, record: Record) -> None:
        """Draw one record (the :class:`traces.io.TraceWriter` observer signature).

        Only a first record that is not a usable header raises (:class:`ViewError`);
        any later record that cannot be drawn is skipped with a WARN line.
        """
        kind = record.get("type")
        if self.header is None:
            if kind != "header":
                raise ViewError("the first record is not a header")
            self._header(record)
            return
        seq = record.get("seq")
        if type(seq) is int and 0 <= seq < I64:
            self.seq = seq
        else:
            self.seq = min(self.seq + 1, I64 - 1)
        self._at(self.seq)
        handler = getattr(self, f"_on_{kind}", None) if isinstance(kind, str) else None
        if kind == "header":
            self._problem(f"a second header record (seq {self.seq}): not drawn")
        elif handler is None:
            self._problem(f"unknown event type {_short(kind)} (seq {self.seq}): not drawn")
        else:
            try:
                handler(record)
            except Exception as e:  # any JSON value in any field: skip the event, go on
                why = (f"no {_short(e.args[0])} field" if isinstance(e, KeyError) and e.args
                       else " ".join(str(e).split())[:100] or e.__class__.__name__)
                self._problem(f"{kind} event not drawn (seq {self.seq}): malformed ({why})")
        self.move_at_seq[self.seq] = self.moves

    __call__ = observe

    def skipped(self, bad: BadLine) -> None:
        """A line of the trace file that is not a record (see :func:`traces.io.scan_trace`)."""
        if self.header is None:
            raise ViewError(f"line {bad.line}: {bad.reason}")
        self._at(self.seq)
        if bad.fatal:
            self.truncated = True
            self._problem(f"line {bad.line}: {bad.reason}; the trace is truncated there, "
                          f"nothing after event {self.seq} is drawn")
        else:
            self._problem(f"line {bad.line}: {bad.reason}: skipped")

    def feed(self, records: Iterable[Record | BadLine]) -> TraceViewer:
        for r in records:
            if isinstance(r, BadLine):
                self.skipped(r)
            else:
                self.observe(r)
        return self

    def finish(self) -> None:
        """After the last record: say so in the log when the trace has no ``end``."""
        if self.header is not None and not self.ended and not self.truncated:
            self._at(self.seq)
            self._text(f"the trace stops after event {self.seq} without an end record: "
                       "the run did not finish (a truncated trace proves nothing)",
                       level="WARN")

    def flush(self) -> None:
        self.rec.flush()

    # ------------------------------------------------------------------ helpers

    def _at(self, seq: int) -> None:
        self.rec.set_time(EVENT, sequence=seq)
        self.rec.set_time(MOVE, sequence=self.move_at_seq.get(seq, self.moves))

    def _problem(self, text: str) -> None:
        self.problems += 1
        if len(self.warnings) < 1000:
            self.warnings.append(text)
        self.rec.log("events", rr.TextLog(text, level="WARN"))

    def _text(self, text: str, level: str = "INFO") -> None:
        self.rec.log("events", rr.TextLog(text, level=level))

    def _scalar(self, key: str, value: float) -> None:
        self.rec.log(f"stats/{key}", rr.Scalars(value))

    def _pts(self, raw: Any, what: str = "points") -> IntArray:
        """A list of lattice points: each a list of n JSON integers in int64."""
        if not isinstance(raw, list):
            raise TypeError(f"{what}: a list of points expected, got {_short(raw)}")
        n = self.n
        for p in raw:
            if not isinstance(p, list) or len(p) != n or any(type(x) is not int for x in p):
                raise ValueError(f"{what}: a point of {n} integers expected, got {_short(p)}")
        try:
            return np.array(raw, dtype=np.int64).reshape(len(raw), n)
        except OverflowError:
            raise ValueError(f"{what}: a coordinate beyond 64 bits") from None

    def _pt(self, raw: Any, what: str = "point") -> Point:
        """One lattice point: a list of n JSON integers in int64."""
        return _int_list(raw, what, self.n)

    def _n_bt(self, r: Record) -> int:
        return _int(r["n_bt"], "n_bt", lo=0)

    def _points(self, path: str, xy: FloatArray, *, color: S.Rgba, radius: float,
                draw_order: float, labels: Sequence[str] | None = None) -> None:
        if self.proj.is3d:
            self.rec.log(path, rr.Points3D(xy, colors=color, radii=radius * S.SCALE_3D,
                                           labels=labels,
                                           show_labels=False))
        else:
            self.rec.log(path, rr.Points2D(xy, colors=color, radii=radius, labels=labels,
                                           show_labels=False, draw_order=draw_order))

    def _strips(self, path: str, strips: Sequence[FloatArray], *, color: S.Rgba | Sequence[S.Rgba],
                radius: float, draw_order: float, labels: Sequence[str] | None = None) -> None:
        if self.proj.is3d:
            self.rec.log(path, rr.LineStrips3D(strips, colors=color, radii=radius,
                                               labels=labels, show_labels=False))
        else:
            self.rec.log(path, rr.LineStrips2D(strips, colors=color, radii=radius, labels=labels,
                                               show_labels=False, draw_order=draw_order))

    def _proj_set(self, s: set[tuple[float, ...]]) -> FloatArray:
        if not s:
            return np.zeros((0, len(self.proj.axes)), dtype=np.float32)
        return np.array(sorted(s), dtype=np.float32)

    def _square(self, path: str, xy: FloatArray, is3d: bool, *, color: S.Rgba, half: float,
                label: str, draw_order: float) -> None:
        """An outlined square (a wireframe cube in 3-D): the start q0."""
        if is3d:
            self.rec.log(path, rr.Boxes3D(centers=xy, half_sizes=[[half * S.SCALE_3D] * 3],
                                          colors=color, radii=0.04, labels=[label],
                                          show_labels=True, fill_mode="MajorWireframe"))
        else:
            self.rec.log(path, rr.Boxes2D(centers=xy, half_sizes=[[half, half]], colors=color,
                                          radii=S.R_MARKER_LINE, labels=[label],
                                          show_labels=True, draw_order=draw_order))

    def _ring(self, path: str, xy: FloatArray, is3d: bool, *, color: S.Rgba, radius: float,
              label: str, draw_order: float) -> None:
        """A ring (a wireframe ball in 3-D): the current target q^T, the grasp.  Its
        radius grows with the lattice, so that it stays visible on a big one."""
        radius *= max(1.0, max(self.proj.sizes) / 40)
        if is3d:
            self.rec.log(path, rr.Ellipsoids3D(
                centers=xy, half_sizes=[[radius * S.SCALE_3D] * 3], colors=color,
                line_radii=0.03, labels=[label], show_labels=True, fill_mode="MajorWireframe"))
        else:
            self.rec.log(path, rr.Ellipses2D(centers=xy, half_sizes=[[radius, radius]],
                                             colors=color, line_radii=S.R_MARKER_LINE,
                                             labels=[label], show_labels=True,
                                             draw_order=draw_order))

    def _axes_2d(self, path: str, x: int, y: int, width: int, height: int) -> None:
        """Labelled arrows along the bottom (joint x) and the left side (joint y)."""
        gap, u = _margins(width, height)
        self.rec.log(path, rr.Arrows2D(
            origins=[[0.0, height + gap], [-gap, float(height)]],
            vectors=[[float(width), 0.0], [0.0, -float(height)]],
            colors=S.AXIS, radii=S.R_AXIS * max(1.0, gap / 0.6), draw_order=S.D_BOUNDS),
            static=True)
        # the names as labels of invisible points: under the x arrow, over the y arrow's tip
        self.rec.log(f"{path}/names", rr.Points2D(
            [[width / 2, height + gap + 0.9 * u], [-gap, -gap - 1.4 * u]], radii=0.0,
            colors=S.AXIS,
            labels=[self.labels[x] + " \u2192", "\u2191 " + self.labels[y]], show_labels=True,
            draw_order=S.D_BOUNDS), static=True)

    def _axes_3d(self, path: str, axes: Sequence[int], ext: Sequence[int]) -> None:
        """Labelled arrows along three edges of the box, one per drawn joint."""
        vec = np.diag(np.asarray(ext, dtype=np.float32))
        self.rec.log(path, rr.Arrows3D(
            origins=np.full((3, 3), -0.5, dtype=np.float32), vectors=vec,
            labels=[self.labels[a] for a in axes], show_labels=True, colors=S.AXIS,
            radii=0.03), static=True)

    def _legend(self, path: str, x: float, height: int, entries: Sequence[tuple[str, S.Rgba]]
                ) -> None:
        """A colour key beside a 2-D view: each meaning written in its own colour."""
        step = height / 16
        xy = np.array([[x, (i + 0.5) * step] for i in range(len(entries))], dtype=np.float32)
        self.rec.log(path, rr.Points2D(xy, radii=0.0, colors=[c for _, c in entries],
                                       labels=[t for t, _ in entries], show_labels=True,
                                       draw_order=S.D_BOUNDS), static=True)

    # ------------------------------------------------------------------ slice

    def _slice_static(self, q0: Point) -> None:
        """The slice's box, axes and key, and its first plane: the one through q0."""
        plane = self.plane
        if plane is None:
            return
        (a, b), (w, hgt) = plane.axes, plane.shape
        box = np.array([[0, 0], [w, 0], [w, hgt], [0, hgt], [0, 0]], dtype=np.float32)
        self.rec.log("slice/bounds", rr.LineStrips2D([box], colors=S.BOUNDS, radii=S.R_BOUNDS,
                                                     draw_order=S.D_BOUNDS), static=True)
        self._axes_2d("slice/axes", a, b, w, hgt)
        self._legend("slice/legend", w + S.LEGEND_X * hgt, hgt, S.SLICE_LEGEND)
        self.rec.log("slice/targets", _target_classes(), static=True)
        self._square("slice/start", plane.xy([q0]), False, color=S.START, half=S.R_START,
                     label="start q0", draw_order=S.D_START)
        self._slice_targets()
        if self.truth is None:
            self._text("slice: no true obstacles drawn (" + self.truth_note + ")")
        self._slice_plane(plane.key(q0))

    def _slice_plane(self, key: tuple[int, ...]) -> None:
        """The robot entered the plane ``key``: its true obstacles and known points."""
        plane = self.plane
        assert plane is not None
        self.plane_key = key
        where = (f"joint {plane.others[0]} = {key[0]}" if len(key) == 1 else
                 f"joints {','.join(map(str, plane.others))} = {','.join(map(str, key))}")
        w, hgt = plane.shape
        gap, u = _margins(w, hgt)
        self.rec.log("slice/where", rr.Points2D(
            [[w / 2, -gap - 0.2 * u]], radii=0.0, colors=S.AXIS,
            labels=[f"slice through the robot: {where}"], show_labels=True,
            draw_order=S.D_BOUNDS))
        grid = self.plane_truth.grid(key) if self.plane_truth is not None else None
        if grid is not None:
            img = np.empty((hgt, w, 4), dtype=np.uint8)
            img[:] = S.FREE
            img[grid.T[::-1, :]] = S.TRUTH
            self.rec.log("slice/truth", rr.Image(img, draw_order=S.D_TRUTH))
        elif self.plane_truth is not None:
            self.rec.log("slice/truth", rr.Clear(recursive=False))
            if not self.plane_note:
                self.plane_note = True
                self._text(f"slice: the true obstacles are drawn for at most "
                           f"{self.plane_truth.budget:,} lattice points of the planes visited; "
                           "from here on the slice shows the known points only", level="WARN")
        self._slice_known()

    def _slice_known(self) -> None:
        """The known forbidden points of the current plane (exact, not a projection)."""
        if self.plane is None or self.plane_known is None or self.plane_key is None:
            return
        pts = self.plane_known.lattice_points(self.plane_key)
        self.rec.log("slice/known", rr.Points2D(self.plane.xy(pts), colors=S.KNOWN,
                                                radii=S.R_KNOWN_SLICE, draw_order=S.D_KNOWN))

    def _slice_targets(self) -> None:
        if self.plane is None:
            return
        cls = [self.state[t] for t in self.targets]
        radii = [S.R_TARGET_GRASPED if c == S.GRASPED else S.R_TARGET_SLICE for c in cls]
        self.rec.log("slice/targets", rr.Points2D(
            self.plane.xy(np.asarray(self.targets, dtype=np.int64)), class_ids=cls, radii=radii,
            show_labels=False, draw_order=S.D_TARGET))

    # ------------------------------------------------------------------ header

    def _header(self, h: Record) -> None:
        shape = check_header(h)
        sizes, q0, targets = shape.sizes, shape.q0, shape.targets
        self.header = h
        self.n = len(sizes)
        self.scene = shape.scene
        joints = self.joints if self.joints is not None else default_joints(self.n, shape)
        if not joints or any(not 0 <= j < self.n for j in joints) or len(joints) > 3:
            raise ViewError(f"joints {joints} cannot be drawn for a space of {self.n} joints")
        axes: tuple[int | None, ...] = (joints[0], None) if len(joints) == 1 else joints
        self.proj = Projection(sizes, axes)
        if self._early is not None and self._early[0] == h:
            _, self.truth, self.truth_note = self._early
        else:
            self.truth, self.truth_note = rebuild(h)
        self.labels = joint_labels(h, self.n, self.scene)
        pair = self.slice_joints if self.slice_joints is not None else default_slice(self.n,
                                                                                   joints)
        if pair is not None:
            if self.n < 3 or len(pair) != 2 or len(set(pair)) != 2 \
                    or any(not 0 <= j < self.n for j in pair):
                raise ViewError(f"slice joints {tuple(pair)} cannot be drawn for a space of "
                                f"{self.n} joints")
            self.plane = Plane(sizes, (pair[0], pair[1]))
            self.plane_known = KnownByPlane(self.plane)
            if self.truth is not None:
                self.plane_truth = SliceTruth(self.plane, self.truth, slice_budget(self.truth))
        opts = h["scenario"].get("options", {})
        self.memory = opts.get("memory", "persistent") if isinstance(opts, dict) else "persistent"
        self.half_sizes = self._ball_half_sizes(h)
        self.targets = targets
        self.state = {t: S.ACTIVE for t in targets}
        self.n_bt = len(targets)
        self.position = q0
        self.trajectory = [q0]
        if self._send_blueprint:
            self.rec.send_blueprint(self.blueprint(), make_active=True, make_default=True)
        self._at(0)
        self._static()
        self._log_targets()
        self._square("cspace/start", self.proj(np.asarray([q0])), self.proj.is3d,
                     color=S.START, half=S.R_START, label="start q0", draw_order=S.D_START)
        self._log_robot_moves([q0], [0])
        self._slice_static(q0)
        self._scalar("n_bt", self.n_bt)
        for key in ("known_q", "moves", "plans", "path_changes"):
            self._scalar(key, 0)
        name = h["scenario"].get("name", "?")
        name = name if isinstance(name, str) else _short(name)
        prod = h.get("producer")
        prod = prod if isinstance(prod, dict) else {}
        by = " ".join(str(prod.get(k, "")) for k in ("name", "version")).strip() or "?"
        self._text(
            f"header: scenario {name[:80]!r} by {by[:80]}; "
            f"{self.n} joints, lattice {'x'.join(map(str, sizes))}; q0 {_fmt(q0)}; "
            f"B_T has {len(targets)} targets (preliminary condition 1)"
        )
        if self.truth is None:
            self._text(f"no ground truth drawn: {self.truth_note}")
        elif not self.proj.full:
            self._text(f"projection on joints {','.join(map(str, joints))}: "
                       "the true obstacles are not drawn")
        if self.truth is None and not self.proj.full:
            self._text(f"configuration space shown on joints {','.join(map(str, joints))} "
                       "of " + str(self.n) + " (choose others with --joints)")
        if self.scene is not None:
            arm = self.scene.arm
            self._text(f"workspace: {arm.robot or 'the arm'} from {arm.base!r} to {arm.tip!r}, "
                       f"{len(arm.bodies)} collision primitives, "
                       f"{len(self.scene.boxes) + len(self.scene.spheres)} obstacles "
                       "(posed with the verifier's kinematics)")

    def _ball_half_sizes(self, h: Record) -> FloatArray:
        """Half sizes of the sensor ball per display axis, in lattice steps."""
        sc = h["scenario"]
        bad = (KeyError, TypeError, ValueError, ZeroDivisionError, OverflowError)

        def usable(xs: Sequence[float]) -> bool:
            return len(xs) == self.n and all(math.isfinite(x) and 0 < x < 1e9 for x in xs)

        per_joint: list[float] = []
        try:
            r = float(sc["sensor"]["radius"])
            sp = sc["space"]
            steps = [(float(u) - float(lo)) / (int(p) - 1)
                     for lo, u, p in zip(sp["lower"], sp["upper"], sp["points"], strict=True)]
            per_joint = [r / s for s in steps]
        except bad:
            pass
        if not usable(per_joint):
            try:
                st = np.asarray(h.get("stencil"), dtype=np.float64).reshape(-1, self.n)
                per_joint = [float(x) for x in np.max(np.abs(st), axis=0) + 0.5]
            except bad:
                per_joint = []
        if not usable(per_joint):
            per_joint = [1.0] * self.n
        return np.array([0.5 if a is None else per_joint[a] for a in self.proj.axes],
                        dtype=np.float32)

    def _static(self) -> None:
        rec, proj = self.rec, self.proj
        if proj.is3d:
            rec.log("cspace", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
            ext = np.array([proj.extent(i) for i in range(3)], dtype=np.float32)
            rec.log("cspace/bounds", rr.Boxes3D(mins=[-0.5, -0.5, -0.5], sizes=[ext],
                                                colors=S.BOUNDS, radii=0.03), static=True)
            self._axes_3d("cspace/axes", [a for a in proj.axes if a is not None],
                          [proj.extent(i) for i in range(3)])
        else:
            w, hgt = proj.extent(0), proj.extent(1)
            box = np.array([[0, 0], [w, 0], [w, hgt], [0, hgt], [0, 0]], dtype=np.float32)
            rec.log("cspace/bounds", rr.LineStrips2D([box], colors=S.BOUNDS, radii=S.R_BOUNDS,
                                                     draw_order=S.D_BOUNDS), static=True)
            a0, a1 = proj.axes[0], proj.axes[1]
            if a0 is not None and a1 is not None:
                self._axes_2d("cspace/axes", a0, a1, w, hgt)
            self._legend("cspace/legend", w + S.LEGEND_X * hgt, hgt, S.CSPACE_LEGEND)
        self._static_truth()
        rec.log("cspace/targets", _target_classes(), static=True)
        for key, name, color in S.SERIES:
            # counts are step functions: a value holds until the next one, so a plot cut at
            # the time cursor never slopes towards a later value
            rec.log(f"stats/{key}", rr.SeriesLines(names=name, colors=color, widths=2,
                                                   interpolation_mode="StepAfter"), static=True)
        for j in range(self.n):
            name = f"q{j}" + (f" {self.scene.arm.joints[j].name}" if self.scene else "")
            rec.log(f"joints/q{j}", rr.SeriesLines(
                names=name, colors=S.JOINT_PALETTE[j % len(S.JOINT_PALETTE)], widths=2,
                interpolation_mode="StepAfter"), static=True)
        self._static_workspace()

    def _static_truth(self) -> None:
        if self.truth is None or not self.proj.full:
            return
        axes = [a for a in self.proj.axes if a is not None]
        grid = self.truth.forbidden_grid(axes)
        if grid is None:
            self._text("the lattice is too big to draw the true obstacles")
            return
        if self.proj.is3d:
            cells = surface(grid)
            self.rec.log("cspace/truth", rr.Points3D(cells.astype(np.float32), colors=S.TRUTH_3D,
                                                     radii=S.R_TRUTH_3D), static=True)
            return
        if grid.ndim == 1:
            grid = grid[:, None]
        img = np.empty((grid.shape[1], grid.shape[0], 4), dtype=np.uint8)
        img[:] = S.FREE
        img[grid.T[::-1, :]] = S.TRUTH
        self.rec.log("cspace/truth", rr.Image(img, draw_order=S.D_TRUTH), static=True)

    def _static_workspace(self) -> None:
        if self.scene is not None:
            self._static_workspace_3d(self.scene)
        t = self.truth
        if t is None or t.arm is None:
            return
        rec = self.rec
        reach = t.reach()
        base = _ws(np.array(t.base))
        rec.log("workspace/reach", rr.Ellipses2D(centers=[base], half_sizes=[[reach, reach]],
                                                 colors=S.BOUNDS, line_radii=0.006,
                                                 draw_order=1.0), static=True)
        circles = t.circles()
        if circles:
            rec.log("workspace/obstacles/circles", rr.Ellipses2D(
                centers=_ws([center for center, _ in circles]),
                half_sizes=[[r, r] for _, r in circles],
                colors=S.OBSTACLE, line_radii=0.02, draw_order=5.0), static=True)
        polys = t.polygons()
        if polys:
            strips = [_ws(np.array([*p, p[0]])) for p in polys]
            rec.log("workspace/obstacles/polygons", rr.LineStrips2D(
                strips, colors=S.OBSTACLE, radii=0.02, draw_order=5.0), static=True)
        fill = t.obstacle_fill(step=0.03)
        if len(fill):
            rec.log("workspace/obstacles/fill", rr.Points2D(
                _ws(fill), colors=S.OBSTACLE_FILL, radii=0.022, draw_order=4.0), static=True)
        obj = t.object()
        if obj is not None:
            (ox, oy), tol = obj
            # a disc under the arm and a ring over it, so a grasped object stays visible
            rec.log("workspace/object", rr.Points2D(_ws([[ox, oy]]), colors=S.OBJECT,
                                                    radii=max(tol, 0.04), labels=["object"],
                                                    show_labels=False, draw_order=20.0),
                    rr.Ellipses2D(centers=_ws([[ox, oy]]),
                                  half_sizes=[[max(tol, 0.04) * 1.6] * 2], colors=S.OBJECT,
                                  line_radii=0.012, draw_order=40.0),
                    static=True)
        rec.log("workspace/base", rr.Points2D([base], colors=S.ARM_JOINT, radii=0.06,
                                              draw_order=30.0), static=True)

    def _static_workspace_3d(self, sc: Scene) -> None:
        """The spatial arm's workspace: obstacles (faint), the object and its tolerance
        ball, and the fill and colour of the bodies logged per move."""
        rec = self.rec
        rec.log("workspace", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
        if sc.boxes:
            lo = np.array([b[0] for b in sc.boxes], dtype=np.float32)
            hi = np.array([b[1] for b in sc.boxes], dtype=np.float32)
            rec.log("workspace/obstacles/boxes", rr.Boxes3D(
                mins=lo, sizes=hi - lo, colors=S.OBSTACLE_3D, radii=S.R_WIRE,
                fill_mode="TransparentFillMajorWireframe"), static=True)
        if sc.spheres:
            rec.log("workspace/obstacles/spheres", rr.Ellipsoids3D(
                centers=[c for c, _ in sc.spheres], half_sizes=[[r] * 3 for _, r in sc.spheres],
                colors=S.OBSTACLE_3D, line_radii=S.R_WIRE,
                fill_mode="TransparentFillMajorWireframe"), static=True)
        if sc.object is not None:
            rec.log("workspace/object", rr.Points3D([sc.object], colors=S.OBJECT,
                                                    radii=S.R_OBJECT, labels=["object"],
                                                    show_labels=False), static=True)
            rec.log("workspace/tolerance", rr.Ellipsoids3D(
                centers=[sc.object], half_sizes=[[sc.tolerance] * 3], colors=S.TOLERANCE_3D,
                line_radii=S.R_WIRE, fill_mode="MajorWireframe"), static=True)
        rec.log("workspace/base", rr.Points3D([[0.0, 0.0, 0.0]], colors=S.ARM_JOINT,
                                              radii=S.R_TOOL), static=True)
        for kind, style in (("capsules", rr.Capsules3D), ("spheres", rr.Ellipsoids3D),
                            ("boxes", rr.Boxes3D)):
            if per_kind(sc, kind):
                rec.log(f"workspace/arm/{kind}", style.from_fields(
                    colors=S.ARM_3D, fill_mode="Solid"), static=True)
        rec.log("workspace/tool", rr.Points3D.from_fields(colors=S.TOOL, radii=S.R_TOOL),
                static=True)

    def _log_poses(self, path: str, pts: Sequence[Point], color: S.Rgba,
                   labels: Sequence[str] | None = None) -> None:
        """The arm posed at each of ``pts`` (wireframe), all in one row per primitive kind."""
        if self.scene is None:
            return
        prims = self.scene.primitives(np.asarray(pts, dtype=np.int64).reshape(-1, self.n))
        for kind, arch in _wireframes(prims, color):
            self.rec.log(f"{path}/{kind}", arch)
        if labels is not None:
            self.rec.log(f"{path}/tool", rr.Points3D(
                self.scene.tool_points(pts), colors=color, radii=S.R_TOOL, labels=labels,
                show_labels=False))

    # ------------------------------------------------------------------ events

    def _on_select(self, r: Record) -> None:
        """The Algorithm takes q^T from B_T (STEP 1, or STEP 2 for the next target)."""
        q_t, n_bt = self._pt(r["target"], "target"), self._n_bt(r)
        self.q_t = q_t
        self.n_bt = n_bt
        self._ring("cspace/target", self.proj(np.asarray([q_t])), self.proj.is3d,
                   color=S.CURRENT_TARGET, radius=S.R_CURRENT_TARGET, label="q^T",
                   draw_order=S.D_CURRENT_TARGET)
        if self.plane is not None:
            self._ring("slice/target", self.plane.xy([q_t]), False, color=S.CURRENT_TARGET,
                       radius=S.R_CURRENT_TARGET, label="q^T", draw_order=S.D_CURRENT_TARGET)
        poses = self.truth.arm_joints(np.asarray([q_t])) if self.truth is not None else None
        if poses is not None:
            self.rec.log("workspace/target_arm", rr.LineStrips2D(
                [_ws(poses[0])], colors=S.ARM_TARGET, radii=0.025, draw_order=15.0))
        self._log_poses("workspace/target_arm", [q_t], S.TARGET_ARM_3D)
        self._scalar("n_bt", self.n_bt)
        self._text(f"select: q^T := B_T[{_short(r.get('index'))}] = {_fmt(q_t)}, "
                   f"N_BT = {self.n_bt} "
                   "(the Algorithm, STEP 1)")

    def _on_algorithm1(self, r: Record) -> None:
        """Algorithm STEP 1 calls Algorithm 1(q^c, q^T); n := 0."""
        start, target = self._pt(r["from"], "from"), self._pt(r["target"], "target")
        if self.memory == "per-call":
            self.known, self.known_proj = set(), set()
            if self.plane_known is not None:
                self.plane_known.clear()
        self._text(f"Algorithm 1 call {_short(r.get('call'))} from q^c = {_fmt(start)} "
                   f"towards q^T = {_fmt(target)}")

    def _on_sense(self, r: Record) -> None:
        """Algorithm 1 STEP 1: SS reports Q(q^n) at the path-changing point q^n."""
        at = self._pt(r["at"], "at")
        q = self._pts(r["forbidden"], "forbidden")
        new = [tuple(int(x) for x in p) for p in q.tolist()]
        qp = self.proj(q)
        proj_new = [tuple(float(x) for x in p) for p in qp.tolist()]
        self.known.update(new)
        self.known_proj.update(proj_new)
        self.learned.update(new)
        self.learned_proj.update(proj_new)
        self.balls.append(at)
        self.changes.append(at)
        self._points("cspace/known", self._proj_set(self.known_proj), color=S.KNOWN,
                     radius=S.R_KNOWN_3D / S.SCALE_3D if self.proj.is3d else S.R_KNOWN,
                     draw_order=S.D_KNOWN)
        if self.plane is not None and self.plane_known is not None:
            self.plane_known.add(new)
            self._slice_known()
            self.rec.log("slice/path_changes", rr.Points2D(
                self.plane.xy(self.changes), colors=S.PATH_CHANGE_SLICE,
                radii=S.R_PATH_CHANGE_SLICE,
                draw_order=S.D_PATH_CHANGE))
        if self.memory == "per-call":
            self._points("cspace/forgotten", self._proj_set(self.learned_proj - self.known_proj),
                         color=S.FORGOTTEN, radius=S.R_KNOWN, draw_order=S.D_FORGOTTEN)
        self._points("cspace/sensed", qp, color=S.SENSED, radius=S.R_SENSED,
                     draw_order=S.D_SENSED)
        self._log_balls()
        self._points("cspace/path_changes", self.proj(np.asarray(self.changes)),
                     color=S.PATH_CHANGE, draw_order=S.D_PATH_CHANGE,
                     radius=S.R_PATH_CHANGE_3D / S.SCALE_3D if self.proj.is3d
                     else S.R_PATH_CHANGE,
                     labels=[f"q^n at {_fmt(c)}" for c in self.changes])
        self._scalar("known_q", len(self.known))
        self._text(f"sense at q^n = {_fmt(at)}: |Q(q^n)| = {len(new)}, |known Q| = "
                   f"{len(self.known)} (Algorithm 1 STEP 1)")

    def _log_balls(self) -> None:
        centres = self.proj(np.asarray(self.balls))
        half = np.broadcast_to(self.half_sizes, centres.shape)
        if self.proj.is3d:
            self.rec.log("cspace/sensor/balls", rr.Ellipsoids3D(
                centers=centres[:-1], half_sizes=half[:-1], colors=S.BALL_PAST,
                line_radii=0.02, fill_mode="MajorWireframe"))
            self.rec.log("cspace/sensor/current", rr.Ellipsoids3D(
                centers=centres[-1:], half_sizes=half[-1:], colors=S.BALL_NOW,
                line_radii=0.05, fill_mode="MajorWireframe"))
        else:
            self.rec.log("cspace/sensor/balls", rr.Ellipses2D(
                centers=centres[:-1], half_sizes=half[:-1], colors=S.BALL_PAST,
                line_radii=S.R_BALL_LINE, draw_order=S.D_BALL_PAST))
            self.rec.log("cspace/sensor/current", rr.Ellipses2D(
                centers=centres[-1:], half_sizes=half[-1:], colors=S.BALL_NOW,
                line_radii=S.R_BALL_LINE * 2, draw_order=S.D_BALL_NOW))

    def _on_procedure1(self, r: Record) -> None:
        """Algorithm 1 STEP 2: Procedure1 drops the targets that lie in Q(q^n)."""
        removed = [tuple(int(x) for x in p) for p in self._pts(r["removed"], "removed").tolist()]
        n_bt = self._n_bt(r)
        for t in removed:
            if t in self.state:
                self.state[t] = S.PRUNED
        self.n_bt = n_bt
        if removed:
            self._log_targets()
        self._scalar("n_bt", self.n_bt)
        what = ", ".join(_fmt(t) for t in removed[:6]) + (" …" if len(removed) > 6 else "")
        self._text(f"Procedure1: {len(removed)} targets pruned{': ' + what if removed else ''}; "
                   f"N_BT = {self.n_bt} (Algorithm 1 STEP 2)")

    def _on_plan(self, r: Record) -> None:
        """Algorithm 1 STEP 3: PI plans L(q^n, q^T) around the known forbidden set."""
        a, b = _fmt(self._pt(r["from"], "from")), _fmt(self._pt(r["to"], "to"))
        result = r["result"]
        if result == "path":
            path = self._pts(r["path"], "path")
            if len(path) == 0:
                raise ValueError("an empty path")
        elif result == "unreachable":
            cert = r["certificate"]
            if not isinstance(cert, dict):
                raise TypeError(f"certificate: an object expected, got {_short(cert)}")
            pts = self._pts(cert["points"], "certificate.points")
        else:
            raise ValueError(f"result {_short(result)} is neither path nor unreachable")
        self.plans += 1
        k = self.plans
        if result == "path":
            color = S.PLAN_PALETTE[(k - 1) % len(S.PLAN_PALETTE)]
            self._strips(f"cspace/plans/{k:04d}", [self.proj(path)], color=color,
                         radius=S.R_PLAN, draw_order=S.D_PLAN,
                         labels=[f"plan {k}: L({a}, {b})"])
            if self.proj.is3d:  # the current plan, on its own (older plans start hidden)
                self._strips("cspace/plan", [self.proj(path)], color=color,
                             radius=S.R_PLAN_NOW, draw_order=S.D_PLAN)
            if self.plane is not None:
                self.rec.log("slice/plan", rr.LineStrips2D(
                    [self.plane.xy(path)], colors=color, radii=S.R_PLAN_SLICE,
                    draw_order=S.D_PLAN))
            self._text(f"PI: plan {k}, a path of {len(path) - 1} moves from q^n = {a} to "
                       f"q^T = {b} avoiding {len(self.known)} known forbidden points "
                       "(Algorithm 1 STEP 3, result 1)")
        else:
            xy = np.unique(self.proj(pts), axis=0)
            self._points(f"cspace/certificates/{k:04d}", xy, color=S.CERTIFICATE,
                         radius=S.R_CERTIFICATE, draw_order=S.D_CERTIFICATE)
            if self.proj.is3d:
                self.rec.log("cspace/plan", rr.Clear(recursive=False))
            if self.plane is not None:
                self.rec.log("slice/plan", rr.Clear(recursive=False))
            self._text(f"PI: plan {k}, q^T = {b} unreachable from {a}: a closed set of "
                       f"{len(pts)} points holding the {_short(cert.get('contains'))} "
                       "(Algorithm 1 STEP 3, result 2)", level="WARN")
        self._scalar("plans", self.plans)

    def _on_procedure2(self, r: Record) -> None:
        """Algorithm 1 STEP 3 result 2: Procedure2 drops q^T, proved unreachable."""
        t, n_bt = self._pt(r["removed"], "removed"), self._n_bt(r)
        if t in self.state:
            self.state[t] = S.DROPPED
        self.n_bt = n_bt
        self._log_targets()
        self._scalar("n_bt", self.n_bt)
        self._text(f"Procedure2: q^T = {_fmt(t)} dropped; N_BT = {self.n_bt}")

    def _on_moves(self, r: Record) -> None:
        """Algorithm 1 STEP 4: the robot follows L(q^n, q^T), one lattice step per move."""
        pts = [tuple(int(x) for x in p) for p in self._pts(r["points"]).tolist()]
        if not pts:
            raise ValueError("no points")
        if self.moves + len(pts) >= I64:
            raise ValueError("more moves than a 64-bit count")
        first = self.moves + 1
        run_start = len(self.trajectory) - 1
        self.trajectory.extend(pts)
        self.moves += len(pts)
        self.position = pts[-1]
        numbers = list(range(first, self.moves + 1))
        self._log_robot_moves(pts, numbers)
        self._log_run(run_start, numbers)
        if self.plane is not None:
            keys = self.plane.keys(np.asarray(pts, dtype=np.int64))
            for i, key in enumerate(map(tuple, keys.tolist())):
                if key != self.plane_key:
                    self.rec.set_time(MOVE, sequence=numbers[i])
                    self._slice_plane(key)
        self.rec.set_time(MOVE, sequence=self.moves)
        if self.plane is not None:
            self.rec.log("slice/trajectory", rr.LineStrips2D(
                [self.plane.xy(self.trajectory)], colors=S.TRAJECTORY_SLICE,
                radii=S.R_TRAJECTORY_SLICE, draw_order=S.D_TRAJECTORY))
        self._strips("cspace/trajectory", [self.proj(np.asarray(self.trajectory))],
                     color=S.TRAJECTORY,
                     radius=S.R_TRAJECTORY_3D if self.proj.is3d else S.R_TRAJECTORY,
                     draw_order=S.D_TRAJECTORY)
        if self.truth is not None and self.truth.arm is not None:
            tips = self.truth.arm_joints(np.asarray(self.trajectory))
            if tips is not None:
                self.rec.log("workspace/tip_trail", rr.LineStrips2D(
                    [_ws(tips[:, -1, :])], colors=S.TIP_TRAIL, radii=0.008, draw_order=10.0))
        if self.scene is not None:
            self.rec.log("workspace/tool_trail", rr.LineStrips3D(
                [np.concatenate(self.tool_trail)], colors=S.TIP_TRAIL, radii=S.R_TOOL_TRAIL))
        self._scalar("moves", self.moves)
        self._text(f"moves: {len(pts)} along the path to {_fmt(pts[-1])} "
                   f"(Algorithm 1 STEP 4; {self.moves} moves in all)")

    def _log_robot_moves(self, pts: Sequence[Point], numbers: Sequence[int]) -> None:
        """The robot (and arm, and joint series) at each move, batched into one call each."""
        arr = np.asarray(pts, dtype=np.int64)
        times = [rr.TimeColumn(MOVE, sequence=numbers),
                 rr.TimeColumn(EVENT, sequence=[self.seq] * len(numbers))]
        xy = self.proj(arr)
        if self.proj.is3d:
            cols = rr.Points3D.columns(positions=xy, colors=[S.ROBOT] * len(xy),
                                       radii=[S.R_ROBOT * S.SCALE_3D] * len(xy))
        else:
            cols = rr.Points2D.columns(positions=xy, colors=[S.ROBOT] * len(xy),
                                       radii=[S.R_ROBOT] * len(xy),
                                       draw_order=[S.D_ROBOT] * len(xy))
        self.rec.send_columns("cspace/robot", indexes=times, columns=cols)
        if self.plane is not None:
            m = len(arr)
            self.rec.send_columns("slice/robot", indexes=times, columns=rr.Points2D.columns(
                positions=self.plane.xy(arr), colors=[S.ROBOT] * m, radii=[S.R_ROBOT] * m,
                draw_order=[S.D_ROBOT] * m))
        for j in range(self.n):
            self.rec.send_columns(f"joints/q{j}", indexes=times,
                                  columns=rr.Scalars.columns(scalars=arr[:, j].astype(float)))
        poses = self.truth.arm_joints(arr) if self.truth is not None else None
        if poses is not None:
            m, k = poses.shape[0], poses.shape[1]
            strips = [_ws(p) for p in poses]
            self.rec.send_columns("workspace/arm", indexes=times, columns=rr.LineStrips2D.columns(
                strips=strips, colors=[S.ARM] * m, radii=[0.035] * m, draw_order=[25.0] * m))
            self.rec.send_columns("workspace/joints", indexes=times, columns=rr.Points2D.columns(
                positions=_ws(poses.reshape(-1, 2)), colors=[S.ARM_JOINT] * (m * k),
                radii=[0.045] * (m * k), draw_order=[26.0] * (m * k)).partition([k] * m))
        if self.scene is not None:
            self._log_arm_moves(arr, times)

    def _log_arm_moves(self, arr: IntArray, times: list[rr.TimeColumn]) -> None:
        """The spatial arm's bodies and tool point at each move (one send_columns each)."""
        assert self.scene is not None
        prims = self.scene.primitives(arr)
        for kind, cols in _columns(prims):
            self.rec.send_columns(f"workspace/arm/{kind}", indexes=times, columns=cols)
        tool = self.scene.tool_points(arr)
        self.tool_trail.append(tool)
        self.rec.send_columns("workspace/tool", indexes=times,
                              columns=rr.Points3D.columns(positions=tool))

    def _log_run(self, run_start: int, numbers: Sequence[int]) -> None:
        """cspace/run: the current run of moves, grown move by move (on the move timeline)."""
        k = len(numbers)
        stride = max(1, math.ceil(k / RUN_ROWS))
        idx = list(range(stride - 1, k, stride))
        if idx[-1] != k - 1:
            idx.append(k - 1)
        run = self.proj(np.asarray(self.trajectory[run_start:]))
        strips = [run[: i + 2] for i in idx]
        times = [rr.TimeColumn(MOVE, sequence=[numbers[i] for i in idx]),
                 rr.TimeColumn(EVENT, sequence=[self.seq] * len(idx))]
        m = len(idx)
        if self.proj.is3d:
            cols = rr.LineStrips3D.columns(strips=strips, colors=[S.TRAJECTORY] * m,
                                           radii=[S.R_TRAJECTORY_3D] * m)
        else:
            cols = rr.LineStrips2D.columns(strips=strips, colors=[S.TRAJECTORY] * m,
                                           radii=[S.R_TRAJECTORY] * m,
                                           draw_order=[S.D_TRAJECTORY] * m)
        self.rec.send_columns("cspace/run", indexes=times, columns=cols)

    def _on_blocked(self, r: Record) -> None:
        """Algorithm 1 STEP 4 case 2: the next point is forbidden; n := n + 1, q^n := q*."""
        at, nxt = self._pt(r["at"], "at"), self._pt(r["next"], "next")
        self.path_changes += 1
        self.blocked.append((at, nxt))
        origins = self.proj(np.asarray([a for a, _ in self.blocked]))
        vectors = self.proj(np.asarray([b for _, b in self.blocked])) - origins
        if self.proj.is3d:
            self.rec.log("cspace/blocked", rr.Arrows3D(origins=origins, vectors=vectors,
                                                       colors=S.BLOCKED, radii=0.08))
        else:
            self.rec.log("cspace/blocked", rr.Arrows2D(origins=origins, vectors=vectors,
                                                       colors=S.BLOCKED, radii=0.12,
                                                       draw_order=S.D_BLOCKED))
        self._scalar("path_changes", self.path_changes)
        self.ghosts.append(at)
        # each ghost its own entity, logged once: the rows grow with the stops, not their square
        self._log_poses(f"workspace/ghosts/{len(self.ghosts):04d}", [at], S.GHOST_3D,
                        labels=[f"q^n at {_fmt(at)}"])
        self._text(f"blocked at {_fmt(at)}: the next path point {_fmt(nxt)} is forbidden; "
                   f"path-changing point q^n := {_fmt(at)} (Algorithm 1 STEP 4, case 2)",
                   level="WARN")

    def _on_end(self, r: Record) -> None:
        """The final claim: grasped at q^T, or cannot grasp (B_T empty)."""
        claim = r["claim"]
        if not isinstance(claim, str):
            raise TypeError(f"claim: a string expected, got {_short(claim)}")
        totals = r.get("totals")
        summary = ""
        if isinstance(totals, dict):
            summary = "; " + ", ".join(f"{k.replace('_', ' ')[:40]} {_short(v, 20)}"
                                       for k, v in list(totals.items())[:12])
        g = self._pt(r["grasp"], "grasp") if claim == "grasped" and r.get("grasp") is not None \
            else None
        self.ended = True
        if g is not None:
            if g in self.state:
                self.state[g] = S.GRASPED
            self._log_targets()
            self.rec.log("cspace/target", rr.Clear(recursive=False))  # the grasp ring replaces it
            self._ring("cspace/grasp", self.proj(np.asarray([g])), self.proj.is3d,
                       color=S.GRASP, radius=S.R_GRASP, label="grasped", draw_order=S.D_GRASP)
            if self.plane is not None:
                self.rec.log("slice/target", rr.Clear(recursive=False))
                self._ring("slice/grasp", self.plane.xy([g]), False, color=S.GRASP,
                           radius=S.R_GRASP, label="grasped", draw_order=S.D_GRASP)
            self._text(f"end: grasped at {_fmt(g)}{summary}")
        else:
            self._text(f"end: {claim[:40]}: every target of B_T was pruned or proved "
                       f"unreachable{summary}", level="WARN")

    def _log_targets(self) -> None:
        pts = np.asarray(self.targets, dtype=np.int64)
        cls = [self.state[t] for t in self.targets]
        radii = [S.R_TARGET_GRASPED if c == S.GRASPED else S.R_TARGET for c in cls]
        xy = self.proj(pts)
        labels = [f"{_fmt(t)} {S.STATE_NAMES[c]}" for t, c in zip(self.targets, cls, strict=True)]
        if self.proj.is3d:
            self.rec.log("cspace/targets", rr.Points3D(xy, class_ids=cls,
                                                       radii=[r * S.SCALE_3D for r in radii],
                                                       labels=labels, show_labels=False))
        else:
            self.rec.log("cspace/targets", rr.Points2D(xy, class_ids=cls, radii=radii,
                                                       labels=labels, show_labels=False,
                                                       draw_order=S.D_TARGET))
        self._slice_targets()

    # ------------------------------------------------------------------ verification

    def mark_report(self, report: Any) -> None:
        """Mark a verifier report: a red marker at each violation's point, on its event,
        and a text entry naming the invariant (``verify/violations``)."""
        violations = list(getattr(report, "violations", []))
        accepted = bool(getattr(report, "accepted", not violations))
        last = self.seq
        self._at(0)
        if accepted and not violations:
            self.rec.log("verify/summary", rr.TextLog("verifier: ACCEPTED, no violation",
                                                      level="INFO"))
        else:
            names = sorted({str(getattr(v, "invariant", "?")) for v in violations})
            self.rec.log("verify/summary", rr.TextLog(
                f"verifier: REJECTED, {len(violations)} violation"
                f"{'' if len(violations) == 1 else 's'} ({', '.join(names)})",
                level="ERROR"))

        def when(v: Any) -> int:
            s = getattr(v, "seq", None)
            return s if type(s) is int and 0 <= s < I64 else last

        marks: list[tuple[Point, str]] = []
        for v in sorted(violations, key=when):
            seq = when(v)
            self._at(seq)
            inv = str(getattr(v, "invariant", "?"))
            point = getattr(v, "point", None)
            where = ""
            try:
                p = self._pt(point) if point is not None else None
            except (TypeError, ValueError):
                p = None
            if p is not None:
                where = f" at {_fmt(p)}"
                marks.append((p, inv))
                self._log_marks(marks)
            check = getattr(v, "check", None)
            ctx = getattr(v, "context", None)
            ctx_text = ""
            if ctx:
                ctx_text = " | context " + json.dumps(ctx, default=str, separators=(",", ":"))
                ctx_text = ctx_text if len(ctx_text) <= 400 else ctx_text[:399] + "…"
            self.rec.log("verify/violations", rr.TextLog(
                f"VIOLATION {inv}{f' ({check})' if check else ''}{where}: "
                f"{getattr(v, 'message', '')}{ctx_text}", level="ERROR"))

    def _log_marks(self, marks: list[tuple[Point, str]]) -> None:
        arr = np.asarray([p for p, _ in marks], dtype=np.int64)
        labels = [inv for _, inv in marks]
        xy = self.proj(arr)
        if self.proj.is3d:
            self.rec.log("cspace/violations", rr.Points3D(xy, colors=S.VIOLATION,
                                                          radii=S.R_VIOLATION, labels=labels))
        else:
            self._marks_2d("cspace/violations", xy, labels)
        if self.plane is not None:  # projected on the slice, like the path they are on
            self._marks_2d("slice/violations", self.plane.xy(arr), labels)
        self._log_poses("workspace/violations", [p for p, _ in marks], S.VIOLATION, labels)
        poses = self.truth.arm_joints(arr) if self.truth is not None else None
        if poses is not None:
            self.rec.log("workspace/violations", rr.LineStrips2D(
                [_ws(p) for p in poses], colors=S.VIOLATION, radii=0.03, labels=labels,
                draw_order=40.0))

    def _marks_2d(self, path: str, xy: FloatArray, labels: list[str]) -> None:
        """A dot at each point and a ring round it, so what is there stays visible."""
        rings = np.full((len(xy), 2), S.R_VIOLATION_RING, dtype=np.float32)
        self.rec.log(path,
                     rr.Points2D(xy, colors=S.VIOLATION, radii=S.R_VIOLATION, labels=labels,
                                 draw_order=S.D_VIOLATION),
                     rr.Ellipses2D(centers=xy, half_sizes=rings, colors=S.VIOLATION,
                                   line_radii=0.18, draw_order=S.D_VIOLATION))

    # ------------------------------------------------------------------ layout

    def _workspace_view(self, sc: Scene) -> rrb.Spatial3DView:
        """The spatial arm's workspace, looked at from the side (-y), a little above."""
        q0 = self.trajectory[0] if self.trajectory else tuple([0] * self.n)
        lo, hi = sc.bounds(q0)
        centre = (lo + hi) / 2
        size = max(float(np.linalg.norm(hi - lo)), 0.3)
        eye = centre + size * np.array([0.7, -1.6, 0.75])
        return rrb.Spatial3DView(
            origin="workspace", name="Workspace (3-D, metres)", background=S.BACKGROUND[:3],
            eye_controls=rrb.EyeControls3D(position=eye.tolist(), look_target=centre.tolist(),
                                           eye_up=[0.0, 0.0, 1.0]))

    def _view_2d(self, origin: str, name: str, width: int, height: int) -> rrb.Spatial2DView:
        """A 2-D view framed on its box, the axis labels below and left, the key right."""
        gap, u = _margins(width, height)
        return rrb.Spatial2DView(
            origin=origin, name=name, background=S.BACKGROUND[:3],
            visual_bounds=rrb.VisualBounds2D(
                x_range=[-gap - 0.2 * height, width + (2 * S.LEGEND_X + 0.02) * height],
                y_range=[-gap - 2.6 * u, height + gap + 2.2 * u]))

    def _plot(self, name: str, contents: list[str], corner: Corner) -> rrb.TimeSeriesView:
        """A time series that ends at the time cursor (no future), its key in a corner."""
        return rrb.TimeSeriesView(
            origin="stats", name=name, contents=contents,
            plot_legend=rrb.PlotLegend(corner=corner, visible=True),
            time_ranges=_until_cursor(rrb.TimeRangeBoundary.infinite()))

    def blueprint(self) -> rrb.Blueprint:
        """The default layout: the views take the screen, plots and the log share a strip.

        Left, the big view: configuration space for up to two joints, the slice through
        the robot for more, the 3-D workspace for a spatial arm.  Right, the other views
        (the planar workspace, the 3-D configuration space or its projection, the slice
        for a spatial arm) above the per-joint series, the counts and the event log.
        """
        proj = self.proj
        title = "Configuration space (lattice steps)"
        if not proj.full:
            title = f"Configuration space projected on joints {','.join(str(a) for a in proj.axes)}"
        cspace: rrb.View
        if proj.is3d:
            cspace = rrb.Spatial3DView(
                origin="cspace", name=title, background=S.BACKGROUND[:3],
                contents=["+ $origin/**", "- /cspace/plans/**", "- /cspace/sensor/balls"])
        else:
            cspace = self._view_2d("cspace", title, proj.extent(0), proj.extent(1))
        counts = rrb.Horizontal(
            self._plot("|Q|, moves", ["/stats/known_q", "/stats/moves"], "LeftTop"),
            self._plot("Plans", ["/stats/plans", "/stats/path_changes"], "LeftTop"),
            self._plot("N_BT", ["/stats/n_bt"], "RightTop"),
        )
        log = rrb.TextLogView(
            origin="/", name="Events", contents=["/events", "/verify/**"],
            columns=rrb.TextLogColumns(
                timeline_columns=[rrbe.TimelineColumn(EVENT),
                                  rrbe.TimelineColumn(MOVE, visible=False)],
                text_log_columns=[rrbe.TextLogColumn("LogLevel"), rrbe.TextLogColumn("Body"),
                                  rrbe.TextLogColumn("EntityPath", visible=False)]))
        views: list[rrb.View] = []  # the smaller views, top right
        t = self.truth
        if t is not None and t.arm is not None:
            reach = t.reach() * 1.08
            bx, by = float(t.base[0]), -float(t.base[1])
            views.append(rrb.Spatial2DView(
                origin="workspace", name="Workspace", background=S.BACKGROUND[:3],
                visual_bounds=rrb.VisualBounds2D(x_range=[bx - reach, bx + reach],
                                                 y_range=[by - reach, by + reach])))
        big: rrb.View = cspace
        top: rrb.Container | rrb.View | None = None
        if self.plane is not None:
            (a, b), (w, hgt) = self.plane.axes, self.plane.shape
            sliced = self._view_2d("slice", f"Slice through the robot: joints {a},{b}", w, hgt)
            if self.scene is not None:  # the slice in front, the projection a tab behind
                top = rrb.Tabs(sliced, cspace, active_tab=0)
            else:
                big, views = sliced, [*views, cspace]
        if self.scene is not None:
            big = self._workspace_view(self.scene)
        if top is None and views:
            top = views[0] if len(views) == 1 else rrb.Horizontal(*views)
        right: list[rrb.Container | rrb.View] = []
        shares: list[float] = []
        if top is not None:
            right.append(top)
            shares.append(3.6)
        left: rrb.Container | rrb.View = big
        if self.n > 3:
            highest = max(self.proj.sizes) - 1
            joint_plot = rrb.TimeSeriesView(
                origin="joints", name=f"Joints (lattice index), the last {JOINT_WINDOW}",
                plot_legend=rrb.PlotLegend(corner="RightTop", visible=True),
                axis_y=rrb.ScalarAxis(range=(-0.5, highest * 1.45 + 1), zoom_lock=False),
                time_ranges=_until_cursor(rrb.TimeRangeBoundary.cursor_relative(
                    seq=-JOINT_WINDOW)))
            if self.scene is not None:  # under the 3-D workspace, tall enough for 7 keys
                left = rrb.Vertical(big, joint_plot, row_shares=[2.6, 1.4])
            else:
                right.append(joint_plot)
                shares.append(2.0)
        right += [counts, log]
        shares += [1.5, 1.4]
        layout = rrb.Horizontal(left, rrb.Vertical(*right, row_shares=shares),
                                column_shares=[1, 1] if self.scene is not None else [3, 2])
        return rrb.Blueprint(
            layout,
            rrb.BlueprintPanel(state="collapsed"),
            rrb.SelectionPanel(state="collapsed"),
            rrb.TimePanel(timeline=EVENT, state="hidden" if self._compact else "collapsed"),
        )


def _target_classes() -> rr.AnnotationContext:
    """Class ids of the target states (colour and label), for cspace/ and slice/ targets."""
    return rr.AnnotationContext([rr.AnnotationInfo(id=i, label=label, color=color)
                                 for i, label, color in S.TARGET_CLASSES])


def _until_cursor(start: rrb.TimeRangeBoundary) -> list[rrb.VisibleTimeRange]:
    """A plot's visible range on both timelines: from ``start`` to the time cursor."""
    return [rrb.VisibleTimeRange(timeline, start=start,
                                 end=rrb.TimeRangeBoundary.cursor_relative())
            for timeline in (EVENT, MOVE)]


def per_kind(sc: Scene, kind: str) -> int:
    """How many primitives of a kind (capsules, spheres, boxes) one pose of the arm has."""
    shape = {"capsules": "cylinder", "spheres": "sphere", "boxes": "box"}[kind]
    return sum(b.shape == shape for b in sc.arm.bodies)


def _columns(p: Primitives) -> list[tuple[str, rr.ComponentColumnList]]:
    """Primitives of M poses as Rerun columns, one row per pose (colour and fill are static)."""
    per, m = p.per, p.poses
    out: list[tuple[str, rr.ComponentColumnList]] = []
    if per["capsules"]:
        out.append(("capsules", rr.Capsules3D.columns(
            lengths=p.caps_length, radii=p.caps_radius, translations=p.caps_start,
            quaternions=p.caps_quat).partition([per["capsules"]] * m)))
    if per["spheres"]:
        out.append(("spheres", rr.Ellipsoids3D.columns(
            centers=p.sph_center, half_sizes=np.repeat(p.sph_radius[:, None], 3, axis=1)
        ).partition([per["spheres"]] * m)))
    if per["boxes"]:
        out.append(("boxes", rr.Boxes3D.columns(
            centers=p.box_center, half_sizes=p.box_half, quaternions=p.box_quat
        ).partition([per["boxes"]] * m)))
    return out


def _wireframes(p: Primitives, color: S.Rgba) -> list[tuple[str, rr.AsComponents]]:
    """Primitives of any number of poses as faint wireframes, one archetype per kind."""
    out: list[tuple[str, rr.AsComponents]] = []
    wire = rr.components.FillMode.MajorWireframe
    if len(p.caps_start):
        out.append(("capsules", rr.Capsules3D(
            lengths=p.caps_length, radii=p.caps_radius, translations=p.caps_start,
            quaternions=p.caps_quat, colors=color, line_radii=S.R_WIRE, fill_mode=wire)))
    if len(p.sph_center):
        out.append(("spheres", rr.Ellipsoids3D(
            centers=p.sph_center, half_sizes=np.repeat(p.sph_radius[:, None], 3, axis=1),
            colors=color, line_radii=S.R_WIRE, fill_mode=wire)))
    if len(p.box_center):
        out.append(("boxes", rr.Boxes3D(
            centers=p.box_center, half_sizes=p.box_half, quaternions=p.box_quat, colors=color,
            radii=S.R_WIRE, fill_mode=wire)))
    return out


def app_id(scenario: Any, joints: Sequence[int] | None = None,
           slice_joints: Sequence[int] | None = None) -> str:
    """The Rerun application id of a trace: ``graspcert <scenario name>`` (+ the joints).

    The viewer keeps one blueprint per application id, so traces that need different
    layouts (2-D or 3-D, with or without a workspace) must not share one.  Only ASCII
    letters, digits, ``-`` and ``_`` are kept, anything else becomes ``-`` (Rerun 0.41
    renames, with a warning, an id holding anything else, even ``.``).
    """
    name = scenario.get("name") if isinstance(scenario, dict) else None
    out = APP_ID
    if isinstance(name, str) and name:
        out += "-" + re.sub(r"[^A-Za-z0-9_-]", "-", name)[:60]
    if joints is not None:
        out += "-joints-" + "-".join(str(j) for j in joints)
    if slice_joints is not None:
        out += "-slice-" + "-".join(str(j) for j in slice_joints)
    return out


def new_recording(app: str = APP_ID, recording_id: str | None = None) -> rr.RecordingStream:
    """A recording stream for one trace; no wall-clock timeline (only event and move)."""
    rec = rr.RecordingStream(app, recording_id=recording_id)
    rec.set_log_time_enabled(False)
    return rec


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

    Lines that are not records are skipped, and a corrupt tail ends the recording,
    each with a WARN line (:func:`traces.io.scan_trace`).  Raises :class:`traces.io.TraceError`
    or :class:`ViewError` for a trace with no usable header, and
    :class:`RecordingError` when the file cannot be written; then nothing is written.
    """
    items = list(scan_trace(trace))
    header = items[0]
    assert not isinstance(header, BadLine)
    check_header(header)
    rec = new_recording(app_id(header.get("scenario"), joints, slice_joints))
    save_to(rec, Path(rrd))
    try:
        viewer = TraceViewer(rec, joints=joints, compact=compact,
                             slice_joints=slice_joints).feed(items)
        viewer.finish()
        if report is not None:
            viewer.mark_report(report)
        rec.flush()
    finally:
        rec.disconnect()
    return viewer


class RecordingError(OSError):
    """An .rrd file that cannot be written; the message is one line naming it."""


def check_rrd_path(path: Path) -> None:
    """:class:`RecordingError` if ``path`` cannot be an .rrd file (a folder, no folder)."""
    if path.is_dir():
        raise RecordingError(f"{path}: is a directory")
    if not path.parent.is_dir():
        raise RecordingError(f"{path}: folder {path.parent} does not exist")


def save_to(rec: rr.RecordingStream, path: Path) -> None:
    """``rec.save(path)``, with a failure as :class:`RecordingError` rather than Rerun's own."""
    check_rrd_path(path)
    try:
        rec.save(path)
    except Exception as e:  # Rerun raises RuntimeError("Failed to create file: ...")
        raise RecordingError(f"{path}: cannot write the recording "
                             f"({' '.join(str(e).split())[:120]})") from None

