"""One handler per event type: read the record, apply it to the run, draw what changed.

Each handler reads the fields it draws (:mod:`graspcert.viewer.fields`; a field it cannot read
raises, and :meth:`graspcert.viewer.record.TraceViewer.observe` skips the event with a WARN
line), applies the event to the run's state (:class:`graspcert.viewer.run.Run`), then logs the
entities the event changes (docs/viewer.md, "What the recording holds") and one line of
the event log naming the paper's step.  The robot, the arm and the joint series of a
whole ``moves`` event go out in one ``send_columns`` call each.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
import numpy.typing as npt
import rerun as rr

from graspcert.traces.io import Record
from graspcert.viewer import style as S
from graspcert.viewer.draw import EVENT, MOVE, FloatArray, Frame, columns, ws
from graspcert.viewer.fields import (
    IntArray,
    Point,
    as_points,
    fmt,
    int_list,
    integer,
    points,
    short,
)
from graspcert.viewer.run import Run
from graspcert.viewer.slice_view import SliceView

RUN_ROWS = 400  # at most this many prefix rows per run of moves (cspace/run)

Handler = Callable[[Record], None]


class Events:
    """The handlers of one trace, drawing into ``frame`` from ``run`` (and the slice)."""

    def __init__(self, frame: Frame, run: Run, sliced: SliceView | None,
                 half_sizes: FloatArray) -> None:
        self.f, self.run, self.slice = frame, run, sliced
        self.half_sizes = half_sizes  # the sensor ball's, per display axis
        # the run's known and sensed sets as drawn (projected), kept as the run goes
        self.known_proj: set[tuple[float, ...]] = set()
        self.learned_proj: set[tuple[float, ...]] = set()
        self.tool_trail: list[npt.NDArray[np.float64]] = []  # tool points, per batch of moves
        self.handlers: dict[str, Handler] = {
            "select": self.select, "algorithm1": self.algorithm1, "sense": self.sense,
            "procedure1": self.procedure1, "plan": self.plan, "procedure2": self.procedure2,
            "moves": self.moves, "blocked": self.blocked, "end": self.end}

    def _pt(self, raw: Any, what: str = "point") -> Point:
        """One lattice point: a list of n JSON integers in int64."""
        return int_list(raw, what, self.f.n)

    def _pts(self, raw: Any, what: str = "points") -> IntArray:
        return points(raw, self.f.n, what)

    def _n_bt(self, r: Record) -> int:
        return integer(r["n_bt"], "n_bt", lo=0)

    def start(self, q0: Point) -> None:
        """At the header: B_T, q0 and the robot standing there."""
        f = self.f
        self.log_targets()
        f.square("cspace/start", f.proj(np.asarray([q0])), f.proj.is3d,
                 color=S.START, half=S.R_START, label="start q0", draw_order=S.D_START)
        self._log_robot_moves([q0], [0])

    # ------------------------------------------------------------------ the Algorithm

    def select(self, r: Record) -> None:
        """The Algorithm takes q^T from B_T (STEP 1, or STEP 2 for the next target)."""
        f = self.f
        q_t, n_bt = self._pt(r["target"], "target"), self._n_bt(r)
        self.run.select(n_bt)
        f.ring("cspace/target", f.proj(np.asarray([q_t])), f.proj.is3d,
               color=S.CURRENT_TARGET, radius=S.R_CURRENT_TARGET, label="q^T",
               draw_order=S.D_CURRENT_TARGET)
        if self.slice is not None:
            self.slice.target(q_t)
        poses = f.truth.arm_joints(np.asarray([q_t])) if f.truth is not None else None
        if poses is not None:
            f.rec.log("workspace/target_arm", rr.LineStrips2D(
                [ws(poses[0])], colors=S.ARM_TARGET, radii=0.025, draw_order=15.0))
        f.poses("workspace/target_arm", [q_t], S.TARGET_ARM_3D)
        f.text(f"select: q^T := B_T[{short(r.get('index'))}] = {fmt(q_t)}, "
               f"N_BT = {self.run.n_bt} "
               "(the Algorithm, STEP 1)")

    def algorithm1(self, r: Record) -> None:
        """Algorithm STEP 1 calls Algorithm 1(q^c, q^T); n := 0."""
        start, target = self._pt(r["from"], "from"), self._pt(r["target"], "target")
        if self.run.call():  # per-call memory: the known set starts empty
            self.known_proj = set()
            if self.slice is not None:
                self.slice.known.clear()
        self.f.text(f"Algorithm 1 call {short(r.get('call'))} from q^c = {fmt(start)} "
                    f"towards q^T = {fmt(target)}")

    # ------------------------------------------------------------------ Algorithm 1

    def sense(self, r: Record) -> None:
        """Algorithm 1 STEP 1: SS reports Q(q^n) at the path-changing point q^n."""
        f, run = self.f, self.run
        at = self._pt(r["at"], "at")
        q = self._pts(r["forbidden"], "forbidden")
        new = as_points(q)
        qp = f.proj(q)
        proj_new = [tuple(float(x) for x in p) for p in qp.tolist()]
        run.sense(at, new)
        self.known_proj.update(proj_new)
        self.learned_proj.update(proj_new)
        f.points("cspace/known", f.proj_set(self.known_proj), color=S.KNOWN,
                 radius=S.R_KNOWN_3D / S.SCALE_3D if f.proj.is3d else S.R_KNOWN,
                 draw_order=S.D_KNOWN)
        if self.slice is not None:
            self.slice.sensed(new)
        if run.memory == "per-call":
            f.points("cspace/forgotten", f.proj_set(self.learned_proj - self.known_proj),
                     color=S.FORGOTTEN, radius=S.R_KNOWN, draw_order=S.D_FORGOTTEN)
        f.points("cspace/sensed", qp, color=S.SENSED, radius=S.R_SENSED,
                 draw_order=S.D_SENSED)
        self._log_balls()
        f.points("cspace/path_changes", f.proj(np.asarray(run.centres)),
                 color=S.PATH_CHANGE, draw_order=S.D_PATH_CHANGE,
                 radius=S.R_PATH_CHANGE_3D / S.SCALE_3D if f.proj.is3d
                 else S.R_PATH_CHANGE,
                 labels=[f"q^n at {fmt(c)}" for c in run.centres])
        f.text(f"sense at q^n = {fmt(at)}: |Q(q^n)| = {len(new)}, |known Q| = "
               f"{len(run.known)} (Algorithm 1 STEP 1)")

    def _log_balls(self) -> None:
        """The sensor balls Y(q^n): the latest bright, the earlier ones faint."""
        f = self.f
        centres = f.proj(np.asarray(self.run.centres))
        half = np.broadcast_to(self.half_sizes, centres.shape)
        if f.proj.is3d:
            f.rec.log("cspace/sensor/balls", rr.Ellipsoids3D(
                centers=centres[:-1], half_sizes=half[:-1], colors=S.BALL_PAST,
                line_radii=0.02, fill_mode="MajorWireframe"))
            f.rec.log("cspace/sensor/current", rr.Ellipsoids3D(
                centers=centres[-1:], half_sizes=half[-1:], colors=S.BALL_NOW,
                line_radii=0.05, fill_mode="MajorWireframe"))
        else:
            f.rec.log("cspace/sensor/balls", rr.Ellipses2D(
                centers=centres[:-1], half_sizes=half[:-1], colors=S.BALL_PAST,
                line_radii=S.R_BALL_LINE, draw_order=S.D_BALL_PAST))
            f.rec.log("cspace/sensor/current", rr.Ellipses2D(
                centers=centres[-1:], half_sizes=half[-1:], colors=S.BALL_NOW,
                line_radii=S.R_BALL_LINE * 2, draw_order=S.D_BALL_NOW))

    def procedure1(self, r: Record) -> None:
        """Algorithm 1 STEP 2: Procedure1 drops the targets that lie in Q(q^n)."""
        removed = as_points(self._pts(r["removed"], "removed"))
        n_bt = self._n_bt(r)
        self.run.prune(removed, n_bt)
        if removed:
            self.log_targets()
        what = ", ".join(fmt(t) for t in removed[:6]) + (" …" if len(removed) > 6 else "")
        self.f.text(f"Procedure1: {len(removed)} targets pruned"
                    f"{': ' + what if removed else ''}; "
                    f"N_BT = {self.run.n_bt} (Algorithm 1 STEP 2)")

    def plan(self, r: Record) -> None:
        """Algorithm 1 STEP 3: PI plans L(q^n, q^T) around the known forbidden set."""
        f = self.f
        a, b = fmt(self._pt(r["from"], "from")), fmt(self._pt(r["to"], "to"))
        result = r["result"]
        if result == "path":
            path = self._pts(r["path"], "path")
            if len(path) == 0:
                raise ValueError("an empty path")
        elif result == "unreachable":
            cert = r["certificate"]
            if not isinstance(cert, dict):
                raise TypeError(f"certificate: an object expected, got {short(cert)}")
            pts = self._pts(cert["points"], "certificate.points")
        else:
            raise ValueError(f"result {short(result)} is neither path nor unreachable")
        k = self.run.plan()
        if result == "path":
            color = S.PLAN_PALETTE[(k - 1) % len(S.PLAN_PALETTE)]
            f.strips(f"cspace/plans/{k:04d}", [f.proj(path)], color=color,
                     radius=S.R_PLAN, draw_order=S.D_PLAN,
                     labels=[f"plan {k}: L({a}, {b})"])
            if f.proj.is3d:  # the current plan, on its own (older plans start hidden)
                f.strips("cspace/plan", [f.proj(path)], color=color,
                         radius=S.R_PLAN_NOW, draw_order=S.D_PLAN)
            if self.slice is not None:
                self.slice.plan(path, color)
            f.text(f"PI: plan {k}, a path of {len(path) - 1} moves from q^n = {a} to "
                   f"q^T = {b} avoiding {len(self.run.known)} known forbidden points "
                   "(Algorithm 1 STEP 3, result 1)")
        else:
            xy = np.unique(f.proj(pts), axis=0)
            f.points(f"cspace/certificates/{k:04d}", xy, color=S.CERTIFICATE,
                     radius=S.R_CERTIFICATE, draw_order=S.D_CERTIFICATE)
            if f.proj.is3d:
                f.rec.log("cspace/plan", rr.Clear(recursive=False))
            if self.slice is not None:
                self.slice.no_plan()
            f.text(f"PI: plan {k}, q^T = {b} unreachable from {a}: a closed set of "
                   f"{len(pts)} points holding the {short(cert.get('contains'))} "
                   "(Algorithm 1 STEP 3, result 2)", level="WARN")

    def procedure2(self, r: Record) -> None:
        """Algorithm 1 STEP 3 result 2: Procedure2 drops q^T, proved unreachable."""
        t, n_bt = self._pt(r["removed"], "removed"), self._n_bt(r)
        self.run.drop(t, n_bt)
        self.log_targets()
        self.f.text(f"Procedure2: q^T = {fmt(t)} dropped; N_BT = {self.run.n_bt}")

    def moves(self, r: Record) -> None:
        """Algorithm 1 STEP 4: the robot follows L(q^n, q^T), one lattice step per move."""
        f, run = self.f, self.run
        pts = as_points(self._pts(r["points"]))
        run_start = len(run.trajectory) - 1
        numbers = run.move(pts)
        self._log_robot_moves(pts, numbers)
        self._log_run(run_start, numbers)
        if self.slice is not None:
            self.slice.follow(pts, numbers)
        f.rec.set_time(MOVE, sequence=run.moves)
        if self.slice is not None:
            self.slice.trajectory()
        f.strips("cspace/trajectory", [f.proj(np.asarray(run.trajectory))],
                 color=S.TRAJECTORY,
                 radius=S.R_TRAJECTORY_3D if f.proj.is3d else S.R_TRAJECTORY,
                 draw_order=S.D_TRAJECTORY)
        if f.truth is not None and f.truth.arm is not None:
            tips = f.truth.arm_joints(np.asarray(run.trajectory))
            if tips is not None:
                f.rec.log("workspace/tip_trail", rr.LineStrips2D(
                    [ws(tips[:, -1, :])], colors=S.TIP_TRAIL, radii=0.008, draw_order=10.0))
        if f.scene is not None:
            f.rec.log("workspace/tool_trail", rr.LineStrips3D(
                [np.concatenate(self.tool_trail)], colors=S.TIP_TRAIL, radii=S.R_TOOL_TRAIL))
        f.text(f"moves: {len(pts)} along the path to {fmt(pts[-1])} "
               f"(Algorithm 1 STEP 4; {run.moves} moves in all)")

    def _log_robot_moves(self, pts: Sequence[Point], numbers: Sequence[int]) -> None:
        """The robot (and arm, and joint series) at each move, batched into one call each."""
        f = self.f
        arr = np.asarray(pts, dtype=np.int64)
        times = [rr.TimeColumn(MOVE, sequence=numbers),
                 rr.TimeColumn(EVENT, sequence=[self.run.seq] * len(numbers))]
        xy = f.proj(arr)
        if f.proj.is3d:
            cols = rr.Points3D.columns(positions=xy, colors=[S.ROBOT] * len(xy),
                                       radii=[S.R_ROBOT * S.SCALE_3D] * len(xy))
        else:
            cols = rr.Points2D.columns(positions=xy, colors=[S.ROBOT] * len(xy),
                                       radii=[S.R_ROBOT] * len(xy),
                                       draw_order=[S.D_ROBOT] * len(xy))
        f.rec.send_columns("cspace/robot", indexes=times, columns=cols)
        if self.slice is not None:
            self.slice.robot(arr, times)
        for j in range(f.n):
            f.rec.send_columns(f"joints/q{j}", indexes=times,
                               columns=rr.Scalars.columns(scalars=arr[:, j].astype(float)))
        poses = f.truth.arm_joints(arr) if f.truth is not None else None
        if poses is not None:
            m, k = poses.shape[0], poses.shape[1]
            strips = [ws(p) for p in poses]
            f.rec.send_columns("workspace/arm", indexes=times, columns=rr.LineStrips2D.columns(
                strips=strips, colors=[S.ARM] * m, radii=[0.035] * m, draw_order=[25.0] * m))
            f.rec.send_columns("workspace/joints", indexes=times, columns=rr.Points2D.columns(
                positions=ws(poses.reshape(-1, 2)), colors=[S.ARM_JOINT] * (m * k),
                radii=[0.045] * (m * k), draw_order=[26.0] * (m * k)).partition([k] * m))
        if f.scene is not None:
            prims = f.scene.primitives(arr)
            for kind, cols3 in columns(prims):
                f.rec.send_columns(f"workspace/arm/{kind}", indexes=times, columns=cols3)
            tool = f.scene.tool_points(arr)
            self.tool_trail.append(tool)
            f.rec.send_columns("workspace/tool", indexes=times,
                               columns=rr.Points3D.columns(positions=tool))

    def _log_run(self, run_start: int, numbers: Sequence[int]) -> None:
        """cspace/run: the current run of moves, grown move by move (on the move timeline)."""
        f = self.f
        k = len(numbers)
        stride = max(1, math.ceil(k / RUN_ROWS))
        idx = list(range(stride - 1, k, stride))
        if idx[-1] != k - 1:
            idx.append(k - 1)
        run = f.proj(np.asarray(self.run.trajectory[run_start:]))
        strips = [run[: i + 2] for i in idx]
        times = [rr.TimeColumn(MOVE, sequence=[numbers[i] for i in idx]),
                 rr.TimeColumn(EVENT, sequence=[self.run.seq] * len(idx))]
        m = len(idx)
        if f.proj.is3d:
            cols = rr.LineStrips3D.columns(strips=strips, colors=[S.TRAJECTORY] * m,
                                           radii=[S.R_TRAJECTORY_3D] * m)
        else:
            cols = rr.LineStrips2D.columns(strips=strips, colors=[S.TRAJECTORY] * m,
                                           radii=[S.R_TRAJECTORY] * m,
                                           draw_order=[S.D_TRAJECTORY] * m)
        f.rec.send_columns("cspace/run", indexes=times, columns=cols)

    def blocked(self, r: Record) -> None:
        """Algorithm 1 STEP 4 case 2: the next point is forbidden; n := n + 1, q^n := q*."""
        f, run = self.f, self.run
        at, nxt = self._pt(r["at"], "at"), self._pt(r["next"], "next")
        run.block(at, nxt)
        origins = f.proj(np.asarray([a for a, _ in run.stops]))
        vectors = f.proj(np.asarray([b for _, b in run.stops])) - origins
        if f.proj.is3d:
            f.rec.log("cspace/blocked", rr.Arrows3D(origins=origins, vectors=vectors,
                                                    colors=S.BLOCKED, radii=0.08))
        else:
            f.rec.log("cspace/blocked", rr.Arrows2D(origins=origins, vectors=vectors,
                                                    colors=S.BLOCKED, radii=0.12,
                                                    draw_order=S.D_BLOCKED))
        # each ghost its own entity, logged once: the rows grow with the stops, not their square
        f.poses(f"workspace/ghosts/{run.path_changes:04d}", [at], S.GHOST_3D,
                labels=[f"q^n at {fmt(at)}"])
        old = run.path_changes - S.GHOSTS_SHOWN  # the latest few only: they do not pile up
        if f.scene is not None and old >= 1:
            f.rec.log(f"workspace/ghosts/{old:04d}", rr.Clear(recursive=True))
        f.text(f"blocked at {fmt(at)}: the next path point {fmt(nxt)} is forbidden; "
               f"path-changing point q^n := {fmt(at)} (Algorithm 1 STEP 4, case 2)",
               level="WARN")

    def end(self, r: Record) -> None:
        """The final claim: grasped at q^T, or cannot grasp (B_T empty)."""
        f = self.f
        claim = r["claim"]
        if not isinstance(claim, str):
            raise TypeError(f"claim: a string expected, got {short(claim)}")
        totals = r.get("totals")
        summary = ""
        if isinstance(totals, dict):
            summary = "; " + ", ".join(f"{k.replace('_', ' ')[:40]} {short(v, 20)}"
                                       for k, v in list(totals.items())[:12])
        g = self._pt(r["grasp"], "grasp") if claim == "grasped" and r.get("grasp") is not None \
            else None
        self.run.end(g)
        if g is not None:
            self.log_targets()
            f.rec.log("cspace/target", rr.Clear(recursive=False))  # the grasp ring replaces it
            f.ring("cspace/grasp", f.proj(np.asarray([g])), f.proj.is3d,
                   color=S.GRASP, radius=S.R_GRASP, label="grasped", draw_order=S.D_GRASP)
            if self.slice is not None:
                self.slice.grasp(g)
            f.text(f"end: grasped at {fmt(g)}{summary}")
        else:
            f.text(f"end: {claim[:40]}: every target of B_T was pruned or proved "
                   f"unreachable{summary}", level="WARN")

    def log_targets(self) -> None:
        """B_T coloured by state (class ids), in configuration space and on the slice."""
        f, run = self.f, self.run
        pts = np.asarray(run.targets, dtype=np.int64)
        cls = [run.status[t] for t in run.targets]
        radii = [S.R_TARGET_GRASPED if c == S.GRASPED else S.R_TARGET for c in cls]
        xy = f.proj(pts)
        labels = [f"{fmt(t)} {S.STATE_NAMES[c]}" for t, c in zip(run.targets, cls, strict=True)]
        if f.proj.is3d:
            f.rec.log("cspace/targets", rr.Points3D(xy, class_ids=cls,
                                                    radii=[r * S.SCALE_3D for r in radii],
                                                    labels=labels, show_labels=False))
        else:
            f.rec.log("cspace/targets", rr.Points2D(xy, class_ids=cls, radii=radii,
                                                    labels=labels, show_labels=False,
                                                    draw_order=S.D_TARGET))
        if self.slice is not None:
            self.slice.targets()
