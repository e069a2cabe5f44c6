"""The slice through the robot, drawn: every ``slice/…`` entity (docs/viewer.md, "The slice").

For a space of three joints or more.  :mod:`graspcert.viewer.slices` says which plane a point
lies in and what is true there; this module draws it: the box, axes and colour key, the
plane the robot is in (its true obstacles, its known forbidden points, the line saying
where the held joints are), and projected on it the robot, the plan, the trajectory,
the path-changing points, B_T, q0, q^T, the grasp and the violations.  Each method is
called by the handler of the event that changes what it draws (:mod:`graspcert.viewer.events`).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import rerun as rr

from graspcert.viewer import style as S
from graspcert.viewer.draw import MOVE, FloatArray, Frame, box_2d, margins, target_classes
from graspcert.viewer.fields import IntArray, Point
from graspcert.viewer.run import Run
from graspcert.viewer.slices import Key, KnownByPlane, Plane, SliceTruth, slice_budget


class SliceView:
    """The slice over joints ``plane.axes`` through the robot's current configuration."""

    def __init__(self, frame: Frame, run: Run, plane: Plane) -> None:
        self.frame, self.run, self.plane = frame, run, plane
        self.known = KnownByPlane(plane)  # the run's known set, indexed by plane
        truth = frame.truth
        self.truth = SliceTruth(plane, truth, slice_budget(truth)) if truth is not None else None
        self.key: Key | None = None  # the plane the robot is in
        self.note = False  # the log said the slice's truth stops (budget spent)

    def xy(self, pts: Sequence[Point] | IntArray) -> FloatArray:
        return self.plane.xy(pts)

    def static(self, q0: Point, truth_note: str) -> None:
        """The slice's box, axes and key, and its first plane: the one through q0."""
        f, plane = self.frame, self.plane
        (a, b), (w, hgt) = plane.axes, plane.shape
        f.rec.log("slice/bounds", rr.LineStrips2D([box_2d(w, hgt)], colors=S.BOUNDS,
                                                  radii=S.R_BOUNDS, draw_order=S.D_BOUNDS),
                  static=True)
        f.axes_2d("slice/axes", a, b, w, hgt)
        f.legend("slice/legend", w, hgt, S.SLICE_LEGEND)
        f.rec.log("slice/targets", target_classes(), static=True)
        f.square("slice/start", self.xy([q0]), False, color=S.START, half=S.R_START,
                 label="start q0", draw_order=S.D_START)
        self.targets()
        if f.truth is None:
            f.text("slice: no true obstacles drawn (" + truth_note + ")")
        self.enter(plane.key(q0))

    def enter(self, key: Key) -> None:
        """The robot entered the plane ``key``: its true obstacles and known points."""
        f, plane = self.frame, self.plane
        self.key = key
        where = (f"joint {plane.others[0]} = {key[0]}" if len(key) == 1 else
                 f"joints {','.join(map(str, plane.others))} = {','.join(map(str, key))}")
        w, hgt = plane.shape
        gap, u = margins(w, hgt)
        f.rec.log("slice/where", rr.Points2D(
            [[w / 2, -gap - 0.2 * u]], radii=0.0, colors=S.AXIS,
            labels=[f"slice through the robot: {where}"], show_labels=True,
            draw_order=S.D_BOUNDS))
        grid = self.truth.grid(key) if self.truth is not None else None
        if grid is not None:
            img = np.empty((hgt, w, 4), dtype=np.uint8)
            img[:] = S.FREE
            img[grid.T[::-1, :]] = S.TRUTH
            f.rec.log("slice/truth", rr.Image(img, draw_order=S.D_TRUTH))
        elif self.truth is not None:
            f.rec.log("slice/truth", rr.Clear(recursive=False))
            if not self.note:
                self.note = True
                f.text(f"slice: the true obstacles are drawn for at most "
                       f"{self.truth.budget:,} lattice points of the planes visited; "
                       "from here on the slice shows the known points only", level="WARN")
        self.log_known()

    def log_known(self) -> None:
        """The known forbidden points of the current plane (exact, not a projection)."""
        if self.key is None:
            return
        pts = self.known.lattice_points(self.key)
        self.frame.rec.log("slice/known", rr.Points2D(self.xy(pts), colors=S.KNOWN,
                                                      radii=S.R_KNOWN_SLICE,
                                                      draw_order=S.D_KNOWN))

    def targets(self) -> None:
        """B_T by state, projected."""
        run = self.run
        cls = [run.status[t] for t in run.targets]
        radii = [S.R_TARGET_GRASPED if c == S.GRASPED else S.R_TARGET_SLICE for c in cls]
        self.frame.rec.log("slice/targets", rr.Points2D(
            self.xy(np.asarray(run.targets, dtype=np.int64)), class_ids=cls, radii=radii,
            show_labels=False, draw_order=S.D_TARGET))

    # ------------------------------------------------------------------ per event

    def target(self, q_t: Point) -> None:
        self.frame.ring("slice/target", self.xy([q_t]), False, color=S.CURRENT_TARGET,
                        radius=S.R_CURRENT_TARGET, label="q^T", draw_order=S.D_CURRENT_TARGET)

    def sensed(self, new: Sequence[Point]) -> None:
        """A sensor call: the new known points, and the path-changing points projected."""
        self.known.add(new)
        self.log_known()
        self.frame.rec.log("slice/path_changes", rr.Points2D(
            self.xy(self.run.centres), colors=S.PATH_CHANGE_SLICE,
            radii=S.R_PATH_CHANGE_SLICE,
            draw_order=S.D_PATH_CHANGE))

    def plan(self, path: IntArray, color: S.Rgba) -> None:
        """The current plan, projected."""
        self.frame.rec.log("slice/plan", rr.LineStrips2D(
            [self.xy(path)], colors=color, radii=S.R_PLAN_SLICE, draw_order=S.D_PLAN))

    def no_plan(self) -> None:
        """An unreachable plan: no current plan."""
        self.frame.rec.log("slice/plan", rr.Clear(recursive=False))

    def robot(self, arr: IntArray, times: list[rr.TimeColumn]) -> None:
        """The robot at each move of a batch, always in its own plane."""
        m = len(arr)
        self.frame.rec.send_columns("slice/robot", indexes=times, columns=rr.Points2D.columns(
            positions=self.xy(arr), colors=[S.ROBOT] * m, radii=[S.R_ROBOT] * m,
            draw_order=[S.D_ROBOT] * m))

    def follow(self, pts: Sequence[Point], numbers: Sequence[int]) -> None:
        """A batch of moves: each plane entered, on the ``move`` timeline at its move."""
        keys = self.plane.keys(np.asarray(pts, dtype=np.int64))
        for i, key in enumerate(map(tuple, keys.tolist())):
            if key != self.key:
                self.frame.rec.set_time(MOVE, sequence=numbers[i])
                self.enter(key)

    def trajectory(self) -> None:
        self.frame.rec.log("slice/trajectory", rr.LineStrips2D(
            [self.xy(self.run.trajectory)], colors=S.TRAJECTORY_SLICE,
            radii=S.R_TRAJECTORY_SLICE, draw_order=S.D_TRAJECTORY))

    def grasp(self, g: Point) -> None:
        self.frame.rec.log("slice/target", rr.Clear(recursive=False))
        self.frame.ring("slice/grasp", self.xy([g]), False, color=S.GRASP,
                        radius=S.R_GRASP, label="grasped", draw_order=S.D_GRASP)
