"""The exact path's kinematics: poses and cores rebuilt from the decimals.

Steps 2 and 3 of ``reference/spatial.py`` (docs/spatial.md, "Deciding exactly")
judge a pair on its two cores rebuilt, in the frame of the pair's root link, in arb
balls (:class:`graspcert.reference.spatial_geometry.Field`) or symbolically
(:class:`graspcert.reference.spatial_exact.ExactField`): :class:`Poses` places the links,
:func:`rational_core` turns a symbolic core into Fractions where it is rational.
"""

from __future__ import annotations

from fractions import Fraction

from graspcert.reference import spatial_float as sf
from graspcert.reference import spatial_geometry as sg
from graspcert.reference.spatial_exact import ExactField, rational
from graspcert.reference.urdf_arm import ExactOrigin, LinkStep


class Poses:
    """Link poses of one configuration in a :class:`graspcert.reference.spatial_geometry.Field`
    (arb) or a :class:`graspcert.reference.spatial_exact.ExactField`, computed on demand from
    the decimals; ``root`` is the link taken as the frame (``PairTest.root``).  A joint
    whose value is exactly 0 (and a fixed joint) is the identity."""

    def __init__(self, f: sg.Field | ExactField, steps: tuple[LinkStep, ...],
                 values: list[Fraction], root: int = 0) -> None:
        self.f, self.steps, self.values, self.root = f, steps, values, root
        self.memo: dict[int, tuple[sg.Mat, sg.Vec]] = {}

    def identity(self) -> tuple[sg.Mat, sg.Vec]:
        o, z = self.f.one, self.f.zero
        return ((o, z, z), (z, o, z), (z, z, o)), (z, z, z)

    def origin(self, ex: ExactOrigin) -> tuple[sg.Mat, sg.Vec]:
        f = self.f
        t = (f.num(ex.xyz[0]), f.num(ex.xyz[1]), f.num(ex.xyz[2]))
        r, _ = self.identity()
        o, z = f.one, f.zero
        if any(ex.rpy):
            cr, sr = f.cos_sin(ex.rpy[0])
            cp, sp = f.cos_sin(ex.rpy[1])
            cy, sy = f.cos_sin(ex.rpy[2])
            rx = ((o, z, z), (z, cr, -sr), (z, sr, cr))
            ry = ((cp, z, sp), (z, o, z), (-sp, z, cp))
            rz = ((cy, -sy, z), (sy, cy, z), (z, z, o))
            r = sg.mmul(rz, sg.mmul(ry, rx))
        return r, t

    def motion(self, s: LinkStep) -> tuple[sg.Mat, sg.Vec]:
        f = self.f
        ident = self.identity()
        value = s.offset_q + (s.scale_q * self.values[s.column] if s.column >= 0 else 0)
        if s.motion == "none" or value == 0:
            return ident
        a = tuple(f.num(v) for v in s.axis_raw)
        inv = f.inv_sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2])
        x, y, z = (a[0] * inv, a[1] * inv, a[2] * inv)
        if s.motion == "slide":
            v = f.num(value)
            return ident[0], (v * x, v * y, v * z)
        c, sn = f.cos_sin(value)
        zero = f.zero
        k = ((zero, -z, y), (z, zero, -x), (-y, x, zero))
        k2 = sg.mmul(k, k)
        one_c = f.one - c
        r = tuple(tuple(ident[0][i][j] + sn * k[i][j] + one_c * k2[i][j] for j in range(3))
                  for i in range(3))
        return r, ident[1]  # type: ignore[return-value]

    def pose(self, li: int) -> tuple[sg.Mat, sg.Vec]:
        got = self.memo.get(li)
        if got is not None:
            return got
        s = self.steps[li]
        if li == self.root or s.parent < 0:
            out = self.identity()
        else:
            out = compose(compose(self.pose(s.parent), self.origin(s.exact)), self.motion(s))
        self.memo[li] = out
        return out


def compose(a: tuple[sg.Mat, sg.Vec], b: tuple[sg.Mat, sg.Vec]) -> tuple[sg.Mat, sg.Vec]:
    """The pose ``a · b`` of two (rotation, translation) pairs."""
    return sg.mmul(a[0], b[0]), sg.vadd(sg.mvec(a[0], b[1]), a[1])


def rational_core(c: sg.Core) -> sg.Core:
    """An exactly built core in Fractions, or :class:`NotRational`.  What must be
    rational is what describes the set: a point's centre; a segment's two ends (its
    frame's other axes are not part of it and are dropped: a zero axis never
    separates); a box's centre and three axes.  Half sizes are decimals already."""
    def vec(v: sg.Vec) -> sg.Vec:
        return (rational(v[0]), rational(v[1]), rational(v[2]))

    zero = Fraction(0)
    half = vec(c.half)
    if c.kind == sf.POINT:
        ident = ((Fraction(1), zero, zero), (zero, Fraction(1), zero), (zero, zero, Fraction(1)))
        return sg.Core(c.kind, vec(c.centre), ident, half)
    if c.kind == sf.SEGMENT:
        z = sg.column(c.axes, 2)
        centre, reach = vec(c.centre), vec(sg.vscale(c.half[2], z))
        h = half[2]
        unit = sg.vscale(1 / h, reach) if h else (zero, zero, zero)
        return sg.Core(c.kind, centre, ((zero, zero, unit[0]), (zero, zero, unit[1]),
                                        (zero, zero, unit[2])), half)
    axes = c.axes
    return sg.Core(c.kind, vec(c.centre), (vec(axes[0]), vec(axes[1]), vec(axes[2])), half)

