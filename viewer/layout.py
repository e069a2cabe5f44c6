"""The default layout (the Rerun blueprint): the views take the screen, plots and the log
share a strip (docs/viewer.md, "Layout").

Left, the big view: configuration space for up to two joints, the slice through the
robot for more, the 3-D workspace for a spatial arm.  Right, the other views (the
planar workspace, the 3-D configuration space or its projection, the slice for a
spatial arm) above the per-joint series, the counts and the event log.  Every plot ends
at the time cursor.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Literal

import numpy as np
import rerun.blueprint as rrb
import rerun.blueprint.encodings as rrbe

from graspcert.viewer import style as S
from graspcert.viewer.draw import (
    EVENT,
    MOVE,
    RECENT_LINES,
    Frame,
    key_bottom,
    key_side,
    margins,
)
from graspcert.viewer.fields import Point
from graspcert.viewer.slices import Plane
from graspcert.viewer.spatial import Scene

Corner = Literal["LeftTop", "RightTop", "LeftBottom"]
LABEL_CHAR = 0.017  # a label character's width, in lengths of a 2-D view's longer side
COUNT_PLOTS: tuple[tuple[str, tuple[str, ...], Corner], ...] = (  # name, stats/ keys, key corner
    ("|Q|, moves", ("known_q", "moves"), "LeftTop"),
    ("Plans", ("plans", "path_changes"), "LeftTop"),
    ("N_BT", ("n_bt",), "LeftBottom"),  # N_BT falls from its start: the corner stays free
)
JOINT_WINDOW = 100  # the joints plot shows this many moves (or events) up to the time cursor

def blueprint(f: Frame, plane: Plane | None, q0: Point, *, compact: bool,
              peak: Mapping[str, int] | None = None, last: int = 0) -> rrb.Blueprint:
    """The layout for the frame; ``compact`` hides the time panel too (for screenshots).

    ``peak`` (each count's largest value in the run) and ``last`` (the run's last event)
    size the count plots when the run is known whole; without them (a live run's start)
    the plots fit their axes to the data.
    """
    proj = f.proj
    title = "Configuration space (lattice steps)"
    if not proj.full:
        title = f"Configuration space projected on joints {','.join(str(a) for a in proj.axes)}"
    cspace: rrb.View
    if proj.is3d:
        cspace = rrb.Spatial3DView(
            origin="cspace", name=title, background=S.BACKGROUND[:3],
            contents=["+ $origin/**", "- /cspace/plans/**", "- /cspace/sensor/balls"])
    else:
        y_axis = proj.axes[1]
        cspace = _view_2d("cspace", title, proj.extent(0), proj.extent(1),
                          len(S.CSPACE_LEGEND), f.labels[y_axis] if y_axis is not None else "")
    counts = rrb.Horizontal(*(
        _plot(name, keys, corner, peak, last) for name, keys, corner in COUNT_PLOTS))
    recent = rrb.TextDocumentView(
        origin="events_recent",
        name=f"Events up to the cursor, newest first ({RECENT_LINES} lines)")
    full = rrb.TextLogView(
        origin="/", name="All events", contents=["/events", "/verify/**"],
        columns=rrb.TextLogColumns(
            timeline_columns=[rrbe.TimelineColumn(EVENT),
                              rrbe.TimelineColumn(MOVE, visible=False)],
            text_log_columns=[rrbe.TextLogColumn("LogLevel"), rrbe.TextLogColumn("Body"),
                              rrbe.TextLogColumn("EntityPath", visible=False)]))
    log = rrb.Tabs(recent, full, active_tab=0)  # the whole log, the verifier's lines, behind
    views: list[rrb.View] = []  # the smaller views, top right
    t = f.truth
    if t is not None and t.arm is not None:
        reach = t.reach() * 1.08
        bx, by = float(t.base[0]), -float(t.base[1])
        views.append(rrb.Spatial2DView(
            origin="workspace", name="Workspace", background=S.BACKGROUND[:3],
            visual_bounds=rrb.VisualBounds2D(x_range=[bx - reach, bx + reach],
                                             y_range=[by - reach, by + reach])))
    big: rrb.View = cspace
    top: rrb.Container | rrb.View | None = None
    if plane is not None:
        (a, b), (w, hgt) = plane.axes, plane.shape
        sliced = _view_2d("slice", f"Slice through the robot: joints {a},{b}", w, hgt,
                          len(S.SLICE_LEGEND), f.labels[b])
        if f.scene is not None:  # the slice in front, the projection a tab behind
            top = rrb.Tabs(sliced, cspace, active_tab=0)
        else:
            big, views = sliced, [*views, cspace]
    if f.scene is not None:
        big = _workspace_view(f.scene, q0)
    if top is None and views:
        top = views[0] if len(views) == 1 else rrb.Horizontal(*views)
    right: list[rrb.Container | rrb.View] = []
    shares: list[float] = []
    if top is not None:
        right.append(top)
        shares.append(3.6)
    left: rrb.Container | rrb.View = big
    if f.n > 3:
        highest = max(proj.sizes) - 1
        joint_plot = rrb.TimeSeriesView(
            origin="joints", name=f"Joints (lattice index), the last {JOINT_WINDOW}",
            plot_legend=rrb.PlotLegend(corner="RightTop", visible=True),
            axis_y=rrb.ScalarAxis(range=(-0.5, highest * 1.45 + 1), zoom_lock=False),
            time_ranges=_until_cursor(rrb.TimeRangeBoundary.cursor_relative(
                seq=-JOINT_WINDOW)))
        if f.scene is not None:  # under the 3-D workspace, tall enough for 7 keys
            left = rrb.Vertical(big, joint_plot, row_shares=[2.6, 1.4])
        else:
            right.append(joint_plot)
            shares.append(2.0)
    right += [counts, log]
    shares += [1.5, 1.4]
    layout = rrb.Horizontal(left, rrb.Vertical(*right, row_shares=shares),
                            column_shares=[1, 1] if f.scene is not None else [3, 2])
    return rrb.Blueprint(
        layout,
        rrb.BlueprintPanel(state="collapsed"),
        rrb.SelectionPanel(state="collapsed"),
        rrb.TimePanel(timeline=EVENT, state="hidden" if compact else "collapsed"),
    )


def _workspace_view(sc: Scene, q0: Point) -> rrb.Spatial3DView:
    """The spatial arm's workspace, looked at from the side (-y), a little above."""
    lo, hi = sc.bounds(q0)
    centre = (lo + hi) / 2
    size = max(float(np.linalg.norm(hi - lo)), 0.3)
    eye = centre + size * np.array([0.5, -1.1, 0.5])  # near: the scene fills the view
    return rrb.Spatial3DView(
        origin="workspace", name="Workspace (3-D, metres)", background=S.BACKGROUND[:3],
        eye_controls=rrb.EyeControls3D(position=eye.tolist(), look_target=centre.tolist(),
                                       eye_up=[0.0, 0.0, 1.0]))


def _view_2d(origin: str, name: str, width: int, height: int, key_lines: int,
             y_label: str) -> rrb.Spatial2DView:
    """A 2-D view framed on its box, the axis labels below and left, the key right (all
    of it: below the box too when the box is wide and low).  The left margin holds half
    the y axis's label, which is centred over the arrow (its width estimated at
    LABEL_CHAR of the box's longer side per character)."""
    gap, u = margins(width, height)
    side = key_side(width, height)
    left = max(0.2 * side, (len(y_label) + 2) * LABEL_CHAR * side / 2 + 0.03 * side)
    return rrb.Spatial2DView(
        origin=origin, name=name, background=S.BACKGROUND[:3],
        visual_bounds=rrb.VisualBounds2D(
            x_range=[-gap - left, width + (2 * S.LEGEND_X + 0.02) * side],
            y_range=[-gap - 2.6 * u,
                     max(height + gap + 2.2 * u, key_bottom(width, height, key_lines) + u)]))


def _plot(name: str, keys: Sequence[str], corner: Corner, peak: Mapping[str, int] | None,
          last: int) -> rrb.TimeSeriesView:
    """A plot of counts that ends at the time cursor (no future), its key in a corner.

    Its x axis runs from event 0 to a little past the cursor, so a count that changes at
    the cursor's event shows its step inside the plot, not on its edge.  Its y axis runs
    from 0 to above the largest value the run reaches (``peak``), so it holds the value at
    every cursor position; the ticks come from the viewer.
    """
    x_axis = rrb.TimeAxis(view_range=rrb.TimeRange(
        start=rrb.TimeRangeBoundary.absolute(seq=-x_margin(last)),
        end=rrb.TimeRangeBoundary.cursor_relative(seq=x_margin(last))), zoom_lock=False)
    y_axis = (rrb.ScalarAxis(range=(y_floor(top := max(peak[k] for k in keys)), y_top(top)),
                             zoom_lock=False)
              if peak is not None else None)
    return rrb.TimeSeriesView(
        origin="stats", name=name, contents=[f"/stats/{k}" for k in keys],
        plot_legend=rrb.PlotLegend(corner=corner, visible=True),
        axis_x=x_axis, axis_y=y_axis,
        time_ranges=_until_cursor(rrb.TimeRangeBoundary.infinite()))


def x_margin(last: int) -> int:
    """Events shown past the time cursor (empty: nothing after the cursor is drawn)."""
    return max(2, -(-last // 15))


def y_floor(top: int) -> float:
    """The bottom of a count plot: a little under 0, so a count of 0 is not on the edge."""
    return -max(0.5, 0.06 * top)


def y_top(top: int) -> float:
    """The top of a count plot whose largest value is ``top``: room for the key above it."""
    return max(top * 1.35, top + 1.0)


def _until_cursor(start: rrb.TimeRangeBoundary) -> list[rrb.VisibleTimeRange]:
    """A plot's visible range on both timelines: from ``start`` to the time cursor."""
    return [rrb.VisibleTimeRange(timeline, start=start,
                                 end=rrb.TimeRangeBoundary.cursor_relative())
            for timeline in (EVENT, MOVE)]
