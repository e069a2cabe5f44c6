"""The static scene, drawn once at the header: what does not change while the run goes on.

Configuration space's box X (inequality (1)), its labelled axes and colour key, and the
true obstacles when the verifier's world evaluates the header and every joint is drawn
(an image of the lattice for two joints, the surface cells of the forbidden set for
three); the styles of the counts' and the joints' time series; and the workspace: for a
planar arm the obstacles, the object, the base and the reach, for a spatial arm the
obstacles, the object and its tolerance ball in 3-D and the style of the arm's bodies.
"""

from __future__ import annotations

import numpy as np
import rerun as rr

from graspcert.viewer import style as S
from graspcert.viewer.draw import Frame, box_2d, per_kind, target_classes, ws
from graspcert.viewer.spatial import Scene
from graspcert.viewer.truth import surface


def draw_static(f: Frame) -> None:
    """Every static entity of the frame (the slice's are :meth:`SliceView.static`)."""
    rec, proj = f.rec, f.proj
    if proj.is3d:
        rec.log("cspace", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
        ext = np.array([proj.extent(i) for i in range(3)], dtype=np.float32)
        rec.log("cspace/bounds", rr.Boxes3D(mins=[-0.5, -0.5, -0.5], sizes=[ext],
                                            colors=S.BOUNDS, radii=0.03), static=True)
        f.axes_3d("cspace/axes", [a for a in proj.axes if a is not None],
                  [proj.extent(i) for i in range(3)])
    else:
        w, hgt = proj.extent(0), proj.extent(1)
        rec.log("cspace/bounds", rr.LineStrips2D([box_2d(w, hgt)], colors=S.BOUNDS,
                                                 radii=S.R_BOUNDS, draw_order=S.D_BOUNDS),
                static=True)
        a0, a1 = proj.axes[0], proj.axes[1]
        if a0 is not None and a1 is not None:
            f.axes_2d("cspace/axes", a0, a1, w, hgt)
        f.legend("cspace/legend", w, hgt, S.CSPACE_LEGEND)
    _truth(f)
    rec.log("cspace/targets", target_classes(), static=True)
    for key, name, color in S.SERIES:
        # counts are step functions: a value holds until the next one, so a plot cut at
        # the time cursor never slopes towards a later value
        rec.log(f"stats/{key}", rr.SeriesLines(names=name, colors=color, widths=2,
                                               interpolation_mode="StepAfter"), static=True)
    for j in range(f.n):
        name = f"q{j}" + (f" {f.scene.arm.joints[j].name}" if f.scene else "")
        rec.log(f"joints/q{j}", rr.SeriesLines(
            names=name, colors=S.JOINT_PALETTE[j % len(S.JOINT_PALETTE)], widths=2,
            interpolation_mode="StepAfter"), static=True)
    if f.scene is not None:
        _workspace_3d(f, f.scene)
    _workspace_2d(f)


def _truth(f: Frame) -> None:
    """The true obstacles of configuration space, when every joint is drawn."""
    if f.truth is None or not f.proj.full:
        return
    axes = [a for a in f.proj.axes if a is not None]
    grid = f.truth.forbidden_grid(axes)
    if grid is None:
        f.text("the lattice is too big to draw the true obstacles")
        return
    if f.proj.is3d:
        cells = surface(grid)
        f.rec.log("cspace/truth", rr.Points3D(cells.astype(np.float32), colors=S.TRUTH_3D,
                                              radii=S.R_TRUTH_3D), static=True)
        return
    if grid.ndim == 1:
        grid = grid[:, None]
    img = np.empty((grid.shape[1], grid.shape[0], 4), dtype=np.uint8)
    img[:] = S.FREE
    img[grid.T[::-1, :]] = S.TRUTH
    f.rec.log("cspace/truth", rr.Image(img, draw_order=S.D_TRUTH), static=True)


def _workspace_2d(f: Frame) -> None:
    """A planar arm's workspace: the reach, the obstacles, the object and the base."""
    t = f.truth
    if t is None or t.arm is None:
        return
    rec = f.rec
    reach = t.reach()
    base = ws(np.array(t.base))
    rec.log("workspace/reach", rr.Ellipses2D(centers=[base], half_sizes=[[reach, reach]],
                                             colors=S.BOUNDS, line_radii=0.006,
                                             draw_order=1.0), static=True)
    circles = t.circles()
    if circles:
        rec.log("workspace/obstacles/circles", rr.Ellipses2D(
            centers=ws([center for center, _ in circles]),
            half_sizes=[[r, r] for _, r in circles],
            colors=S.OBSTACLE, line_radii=0.02, draw_order=5.0), static=True)
    polys = t.polygons()
    if polys:
        strips = [ws(np.array([*p, p[0]])) for p in polys]
        rec.log("workspace/obstacles/polygons", rr.LineStrips2D(
            strips, colors=S.OBSTACLE, radii=0.02, draw_order=5.0), static=True)
    fill = t.obstacle_fill(step=0.03)
    if len(fill):
        rec.log("workspace/obstacles/fill", rr.Points2D(
            ws(fill), colors=S.OBSTACLE_FILL, radii=0.022, draw_order=4.0), static=True)
    obj = t.object()
    if obj is not None:
        (ox, oy), tol = obj
        # a disc under the arm and a ring over it, so a grasped object stays visible
        rec.log("workspace/object", rr.Points2D(ws([[ox, oy]]), colors=S.OBJECT,
                                                radii=max(tol, 0.04), labels=["object"],
                                                show_labels=False, draw_order=20.0),
                rr.Ellipses2D(centers=ws([[ox, oy]]),
                              half_sizes=[[max(tol, 0.04) * 1.6] * 2], colors=S.OBJECT,
                              line_radii=0.012, draw_order=40.0),
                static=True)
    rec.log("workspace/base", rr.Points2D([base], colors=S.ARM_JOINT, radii=0.06,
                                          draw_order=30.0), static=True)


def _workspace_3d(f: Frame, sc: Scene) -> None:
    """The spatial arm's workspace: obstacles (faint), the object and its tolerance
    ball, and the fill and colour of the bodies logged per move."""
    rec = f.rec
    rec.log("workspace", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
    if sc.boxes:
        lo = np.array([b[0] for b in sc.boxes], dtype=np.float32)
        hi = np.array([b[1] for b in sc.boxes], dtype=np.float32)
        rec.log("workspace/obstacles/boxes", rr.Boxes3D(
            mins=lo, sizes=hi - lo, colors=S.OBSTACLE_3D, radii=S.R_WIRE,
            fill_mode="TransparentFillMajorWireframe"), static=True)
    if sc.posed:
        rec.log("workspace/obstacles/posed", rr.Boxes3D(
            centers=[c for c, _, _ in sc.posed], half_sizes=[h for _, h, _ in sc.posed],
            quaternions=[rr.Quaternion(xyzw=q) for _, _, q in sc.posed],
            colors=S.OBSTACLE_3D, radii=S.R_WIRE,
            fill_mode="TransparentFillMajorWireframe"), static=True)
    if sc.cylinders:
        rec.log("workspace/obstacles/cylinders", rr.Cylinders3D(
            centers=[c for c, _, _ in sc.cylinders], radii=[s[0] for _, s, _ in sc.cylinders],
            lengths=[s[1] for _, s, _ in sc.cylinders],
            quaternions=[rr.Quaternion(xyzw=q) for _, _, q in sc.cylinders],
            colors=S.OBSTACLE_3D, line_radii=S.R_WIRE,
            fill_mode="TransparentFillMajorWireframe"), static=True)
    for i, (verts, tris) in enumerate(sc.meshes):
        a, b, c = verts[tris[:, 0]], verts[tris[:, 1]], verts[tris[:, 2]]
        faces = np.cross(b - a, c - a)
        normals = np.zeros_like(verts)
        for k in range(3):  # each vertex: the sum of its faces' normals, for the shading
            np.add.at(normals, tris[:, k], faces)
        normals /= np.maximum(np.linalg.norm(normals, axis=1, keepdims=True), 1e-300)
        rec.log(f"workspace/obstacles/meshes/{i}", rr.Mesh3D(
            vertex_positions=verts.astype(np.float32), triangle_indices=tris,
            vertex_normals=normals.astype(np.float32), albedo_factor=S.OBSTACLE_3D),
            static=True)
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
    if per_kind(sc, "meshes"):  # the collision meshes: triangles here, vertices per move
        rec.log("workspace/arm/meshes", rr.Mesh3D.from_fields(
            triangle_indices=sc.mesh_triangles(), albedo_factor=S.ARM_3D,
            face_rendering="DoubleSided"), static=True)
    rec.log("workspace/tool", rr.Points3D.from_fields(colors=S.TOOL, radii=S.R_TOOL),
            static=True)
