"""The frame a trace is drawn in, and the drawing primitives every part of the picture shares.

A :class:`Frame` is fixed when the header arrives: the recording, the projection of
configuration space on the drawn joints (:class:`Projection`), the axis labels, the
ground truth (:mod:`graspcert.viewer.truth`; None without one) and a spatial arm's scene
(:mod:`graspcert.viewer.spatial`; None unless the header is a ``urdf`` arm).  Its methods log
points, lines, rings, squares, labelled axes and colour keys in 2-D or 3-D as the
projection says, and the arm posed at lattice points.  The functions at the end turn
the arm's collision primitives into Rerun archetypes.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt
import rerun as rr

from graspcert.viewer import style as S
from graspcert.viewer.fields import IntArray, Point
from graspcert.viewer.spatial import Primitives, Scene
from graspcert.viewer.truth import GroundTruth

EVENT = "event"  # the timeline of the trace's seq (the header is 0)
MOVE = "move"  # the timeline of the moves made so far

FloatArray = npt.NDArray[np.float32]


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


def key_side(width: int, height: int) -> int:
    """The length a 2-D view's key and its left margin are laid out on: the box's longer
    side (the key is some 16 lines of that length, whatever the box's shape)."""
    return max(width, height)


def key_bottom(width: int, height: int, lines: int) -> float:
    """Where a key of ``lines`` lines ends, below the top of the box."""
    return (lines + 0.5) * key_side(width, height) / 16


def margins(width: int, height: int) -> tuple[float, float]:
    """A 2-D view's gap between the box and its axis arrows, and about one line of text,
    both in lattice steps (a box is drawn some 20 lines tall, whatever its size)."""
    gap = max(0.6, 0.03 * max(width, height))
    return gap, max(gap, 0.055 * max(width, height))


def ws(xy: npt.ArrayLike) -> FloatArray:
    """Workspace (x, y) -> 2-D view coordinates (the view's y axis points down)."""
    a = np.asarray(xy, dtype=np.float32).copy()
    a[..., 1] *= -1.0
    return a


def box_2d(width: int, height: int) -> FloatArray:
    """The outline of a 2-D view's box, as one closed strip."""
    return np.array([[0, 0], [width, 0], [width, height], [0, height], [0, 0]],
                    dtype=np.float32)


def target_classes() -> rr.AnnotationContext:
    """Class ids of the target states (colour and label), for cspace/ and slice/ targets."""
    return rr.AnnotationContext([rr.AnnotationInfo(id=i, label=label, color=color)
                                 for i, label, color in S.TARGET_CLASSES])


RECENT_LINES = 14  # the event panel shows this many log lines, the cursor's first


class Recent:
    """The last lines of the event log up to the time cursor (``events_recent``).

    Rerun's text log view lists every line, those after the cursor too; this text
    document, logged anew after each record, holds only the lines up to that record,
    newest first (the panel's top line is the cursor's event), so the panel never shows
    the future.  Event numbers are printed in full.
    """

    def __init__(self, keep: int = RECENT_LINES) -> None:
        self.lines: deque[str] = deque(maxlen=keep)
        self.pending: list[tuple[str, str]] = []  # (level, text) of the record being drawn

    def flush(self, rec: rr.RecordingStream, seq: int) -> None:
        """Tag the record's lines with its event number and log the panel's text."""
        if not self.pending:
            return
        for level, text in self.pending:
            self.lines.append(f"#{seq:<4} {'WARN ' if level == 'WARN' else '     '}{text}")
        self.pending.clear()
        rec.log("events_recent", rr.TextDocument("\n".join(reversed(self.lines)),
                                                  media_type=rr.MediaType.TEXT))


@dataclass(frozen=True)
class Frame:
    """What a trace's picture is drawn with, fixed at its header (see the module doc)."""

    rec: rr.RecordingStream
    proj: Projection
    labels: Sequence[str]  # one axis label per joint
    truth: GroundTruth | None
    scene: Scene | None
    recent: Recent = field(default_factory=Recent)

    @property
    def n(self) -> int:
        return len(self.proj.sizes)

    # ------------------------------------------------------------------ time and text

    def at(self, seq: int, move: int) -> None:
        self.rec.set_time(EVENT, sequence=seq)
        self.rec.set_time(MOVE, sequence=move)

    def text(self, text: str, level: str = "INFO") -> None:
        """A line of the event log (``events``), and of the panel up to the cursor."""
        self.rec.log("events", rr.TextLog(text, level=level))
        self.recent.pending.append((level, text))

    def counts(self, values: dict[str, int]) -> None:
        """Every count at the current event, changed or not: each curve reaches the time
        cursor, so a plot ending there shows the value at the cursor."""
        for key, value in values.items():
            self.rec.log(f"stats/{key}", rr.Scalars(value))

    # ------------------------------------------------------------------ configuration space

    def points(self, path: str, xy: FloatArray, *, color: S.Rgba, radius: float,
               draw_order: float, labels: Sequence[str] | None = None) -> None:
        if self.proj.is3d:
            self.rec.log(path, rr.Points3D(xy, colors=color, radii=radius * S.SCALE_3D,
                                           labels=labels,
                                           show_labels=False))
        else:
            self.rec.log(path, rr.Points2D(xy, colors=color, radii=radius, labels=labels,
                                           show_labels=False, draw_order=draw_order))

    def strips(self, path: str, strips: Sequence[FloatArray], *,
               color: S.Rgba | Sequence[S.Rgba], radius: float, draw_order: float,
               labels: Sequence[str] | None = None) -> None:
        if self.proj.is3d:
            self.rec.log(path, rr.LineStrips3D(strips, colors=color, radii=radius,
                                               labels=labels, show_labels=False))
        else:
            self.rec.log(path, rr.LineStrips2D(strips, colors=color, radii=radius, labels=labels,
                                               show_labels=False, draw_order=draw_order))

    def proj_set(self, s: set[tuple[float, ...]]) -> FloatArray:
        """A set of projected points as sorted rows."""
        if not s:
            return np.zeros((0, len(self.proj.axes)), dtype=np.float32)
        return np.array(sorted(s), dtype=np.float32)

    def square(self, path: str, xy: FloatArray, is3d: bool, *, color: S.Rgba, half: float,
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

    def ring(self, path: str, xy: FloatArray, is3d: bool, *, color: S.Rgba, radius: float,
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

    def axes_2d(self, path: str, x: int, y: int, width: int, height: int) -> None:
        """Labelled arrows along the bottom (joint x) and the left side (joint y)."""
        gap, u = margins(width, height)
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

    def axes_3d(self, path: str, axes: Sequence[int], ext: Sequence[int]) -> None:
        """Labelled arrows along three edges of the box, one per drawn joint."""
        vec = np.diag(np.asarray(ext, dtype=np.float32))
        self.rec.log(path, rr.Arrows3D(
            origins=np.full((3, 3), -0.5, dtype=np.float32), vectors=vec,
            labels=[self.labels[a] for a in axes], show_labels=True, colors=S.AXIS,
            radii=0.03), static=True)

    def legend(self, path: str, width: int, height: int,
               entries: Sequence[tuple[str, S.Rgba]]) -> None:
        """A colour key right of a 2-D view's box, each meaning written in its own colour,
        laid out on the box's longer side (:func:`key_side`): a wide, low box keeps its
        key clear of its data and its lines apart."""
        side = key_side(width, height)
        x, step = width + S.LEGEND_X * side, side / 16
        xy = np.array([[x, (i + 0.5) * step] for i in range(len(entries))], dtype=np.float32)
        self.rec.log(path, rr.Points2D(xy, radii=0.0, colors=[c for _, c in entries],
                                       labels=[t for t, _ in entries], show_labels=True,
                                       draw_order=S.D_BOUNDS), static=True)

    # ------------------------------------------------------------------ the spatial arm

    def poses(self, path: str, pts: Sequence[Point], color: S.Rgba,
              labels: Sequence[str] | None = None) -> None:
        """The arm posed at each of ``pts`` (wireframe), all in one row per primitive kind."""
        if self.scene is None:
            return
        prims = self.scene.primitives(np.asarray(pts, dtype=np.int64).reshape(-1, self.n))
        for kind, arch in wireframes(prims, color, self.scene.mesh_triangles()):
            self.rec.log(f"{path}/{kind}", arch)
        if labels is not None:
            self.rec.log(f"{path}/tool", rr.Points3D(
                self.scene.tool_points(pts), colors=color, radii=S.R_TOOL, labels=labels,
                show_labels=False))


def per_kind(sc: Scene, kind: str) -> int:
    """How many primitives of a kind (capsules, spheres, boxes, meshes) one pose of the arm
    has."""
    shape = {"capsules": "cylinder", "spheres": "sphere", "boxes": "box", "meshes": "mesh"}[kind]
    return sum(b.shape == shape for b in sc.arm.bodies)


def columns(p: Primitives) -> list[tuple[str, rr.ComponentColumnList]]:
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
    if per["meshes"]:  # the triangles are static (static.py); the vertices move
        out.append(("meshes", rr.Mesh3D.columns(vertex_positions=p.mesh_vertices
                                                ).partition([per["meshes"]] * m)))
    return out


def wireframes(p: Primitives, color: S.Rgba, triangles: IntArray | None = None
               ) -> list[tuple[str, rr.AsComponents]]:
    """Primitives of any number of poses as faint wireframes, one archetype per kind
    (meshes, given one pose's ``triangles``, as meshes of that colour)."""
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
    if len(p.mesh_vertices) and triangles is not None and len(triangles):
        per = p.per["meshes"]
        tris = np.concatenate([triangles + k * per for k in range(p.poses)])
        out.append(("meshes", rr.Mesh3D(vertex_positions=p.mesh_vertices,
                                        triangle_indices=tris, albedo_factor=color)))
    return out
