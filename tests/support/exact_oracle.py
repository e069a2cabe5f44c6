"""A slow exact oracle for the three world kinds, written for the tests only.

It shares no code with the producer (``reference/``) or the verifier (``verifier/``):
it reads no URDF (the tests build the URDF text from a :class:`Chain` they describe,
so the oracle works from that description), and it decides every sign with its own
outward-rounded interval arithmetic on :mod:`mpmath.libmp.libmpi`, from the exact
decimals, at doubling precision until the sign is clear.

The model is the one of docs/spatial.md and docs/model.md:

* every number stands for the decimal of its float's shortest repr
  (``Fraction(repr(float(text)))``);
* a joint value is ``lower + k·step`` exactly, ``step = (upper − lower)/(points − 1)``;
* URDF poses: child = parent · origin · motion; origin rotation Rz(y)·Ry(p)·Rx(r);
  the axis divided by its exact length; a revolute or continuous joint turns about
  it by the value (Rodrigues), a prismatic one slides along it;
* a URDF sphere is its centre grown by its radius, a URDF box is the box; obstacle
  boxes are axis-aligned or posed (a quaternion's rotation, by the unit-quaternion
  formula on q/|q|), obstacle spheres balls; touching counts as meeting;
* a planar arm: joint i's absolute angle is the sum of the first i values, P_i =
  P_{i−1} + l_i (cos θ_i, sin θ_i), links are closed segments.

Signs are three-valued here: True / False, or None while the interval holds 0 and
has not shrunk to the point 0.  A verdict that stays None at :data:`MAX_PREC` bits is
an exact touch the oracle cannot decide; the tests then draw another example.
"""

from __future__ import annotations

import functools
import itertools
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Any

from mpmath.libmp import from_int, libmpi, mpf_sign

START_PREC = 200
MAX_PREC = 12800

Tri = bool | None


def dec(text: str | float) -> Fraction:
    """The decimal a number of a file stands for: its float's shortest form."""
    return Fraction(repr(float(text)))


# --------------------------------------------------------------------- intervals


_ZERO = (from_int(0), from_int(0))
_ONE = (from_int(1), from_int(1))


class Iv:
    """A closed interval [a, b] of raw mpf values, rounded outward at ``prec`` bits."""

    __slots__ = ("prec", "v")

    def __init__(self, v: tuple[object, object], prec: int) -> None:
        self.v = v
        self.prec = prec

    @staticmethod
    def of(q: Fraction | int, prec: int) -> Iv:
        q = Fraction(q)
        num = from_int(q.numerator)
        if q.denominator == 1:
            return Iv((num, num), prec)
        den = from_int(q.denominator)
        return Iv(libmpi.mpi_div((num, num), (den, den), prec), prec)

    def _o(self, o: Iv | Fraction | int) -> Iv:
        return o if isinstance(o, Iv) else Iv.of(o, self.prec)

    def __add__(self, o: Iv | Fraction | int) -> Iv:
        o = self._o(o)
        if o.v == _ZERO:  # exact shortcuts: most rotations here are sparse
            return self
        if self.v == _ZERO:
            return o
        return Iv(libmpi.mpi_add(self.v, o.v, self.prec), self.prec)

    __radd__ = __add__

    def __sub__(self, o: Iv | Fraction | int) -> Iv:
        return Iv(libmpi.mpi_sub(self.v, self._o(o).v, self.prec), self.prec)

    def __rsub__(self, o: Iv | Fraction | int) -> Iv:
        return self._o(o) - self

    def __neg__(self) -> Iv:
        return Iv(libmpi.mpi_neg(self.v), self.prec)

    def __mul__(self, o: Iv | Fraction | int) -> Iv:
        o = self._o(o)
        if o.v == _ZERO or self.v == _ZERO:
            return o if o.v == _ZERO else self
        if o.v == _ONE:
            return self
        if self.v == _ONE:
            return o
        return Iv(libmpi.mpi_mul(self.v, o.v, self.prec), self.prec)

    __rmul__ = __mul__

    def __truediv__(self, o: Iv | Fraction | int) -> Iv:
        return Iv(libmpi.mpi_div(self.v, self._o(o).v, self.prec), self.prec)

    def sq(self) -> Iv:
        return Iv(libmpi.mpi_square(self.v, self.prec), self.prec)

    def sqrt(self) -> Iv:
        return Iv(libmpi.mpi_sqrt(self.v, self.prec), self.prec)

    def cos_sin(self) -> tuple[Iv, Iv]:
        c, s = libmpi.mpi_cos_sin(self.v, self.prec)
        return Iv(c, self.prec), Iv(s, self.prec)

    def pos(self) -> Iv:
        """max(self, 0)."""
        a, b = self.v
        if mpf_sign(b) <= 0:
            return Iv.of(0, self.prec)
        if mpf_sign(a) >= 0:
            return self
        return Iv((from_int(0), b), self.prec)

    def absv(self) -> Iv:
        return Iv(libmpi.mpi_abs(self.v, self.prec), self.prec)

    def sign(self) -> int | None:
        a, b = self.v
        if mpf_sign(a) > 0:
            return 1
        if mpf_sign(b) < 0:
            return -1
        if mpf_sign(a) == 0 and mpf_sign(b) == 0:
            return 0  # the point 0: the true value is 0
        return None

    def le0(self) -> Tri:
        """self ≤ 0, if the interval tells."""
        a, b = self.v
        if mpf_sign(b) <= 0:
            return True
        if mpf_sign(a) > 0:
            return False
        return None

    def mid(self) -> Fraction:
        """The midpoint, as an exact Fraction (for placing obstacles, not deciding)."""
        return (_frac(self.v[0]) + _frac(self.v[1])) / 2


def _frac(m: Any) -> Fraction:
    """A raw mpf (sign, mantissa, exponent, bit count) as a Fraction, exactly."""
    sign, man, exp = int(m[0]), int(m[1]), int(m[2])
    v = Fraction(man) * (Fraction(2) ** exp)
    return -v if sign else v


def any3(values: Iterable[Tri]) -> Tri:
    """Kleene OR."""
    out: Tri = False
    for v in values:
        if v is True:
            return True
        if v is None:
            out = None
    return out


def all3(values: Iterable[Tri]) -> Tri:
    """Kleene AND."""
    out: Tri = True
    for v in values:
        if v is False:
            return False
        if v is None:
            out = None
    return out


def decide(test: Callable[[int], Tri], start: int = START_PREC, cap: int = MAX_PREC) -> Tri:
    """Run a three-valued test at doubling precision until it answers."""
    prec = start
    while prec <= cap:
        v = test(prec)
        if v is not None:
            return v
        prec *= 2
    return None


# --------------------------------------------------------------------- 3-D algebra

V3 = list[Iv]
M3 = list[list[Iv]]


def mat_mul(a: M3, b: M3) -> M3:
    return [[a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j] for j in range(3)]
            for i in range(3)]


def mat_vec(a: M3, v: V3) -> V3:
    return [a[i][0] * v[0] + a[i][1] * v[1] + a[i][2] * v[2] for i in range(3)]


def mat_t_vec(a: M3, v: V3) -> V3:
    return [a[0][i] * v[0] + a[1][i] * v[1] + a[2][i] * v[2] for i in range(3)]


def eye(prec: int) -> M3:
    one, zero = Iv.of(1, prec), Iv.of(0, prec)
    return [[one, zero, zero], [zero, one, zero], [zero, zero, one]]


@functools.lru_cache(maxsize=1024)
def rpy_matrix(r: Fraction, p: Fraction, y: Fraction, prec: int) -> M3:
    """Rz(y) · Ry(p) · Rx(r), each written out and multiplied (the intervals are never
    changed in place, so a cached matrix can be shared)."""
    one, zero = Iv.of(1, prec), Iv.of(0, prec)
    cr, sr = Iv.of(r, prec).cos_sin()
    cp, sp = Iv.of(p, prec).cos_sin()
    cy, sy = Iv.of(y, prec).cos_sin()
    rx = [[one, zero, zero], [zero, cr, -sr], [zero, sr, cr]]
    ry = [[cp, zero, sp], [zero, one, zero], [-sp, zero, cp]]
    rz = [[cy, -sy, zero], [sy, cy, zero], [zero, zero, one]]
    return mat_mul(rz, mat_mul(ry, rx))


def unit_axis(raw: Sequence[Fraction], prec: int) -> V3:
    """The axis divided by its exact length (the squared length is a Fraction)."""
    m = raw[0] * raw[0] + raw[1] * raw[1] + raw[2] * raw[2]
    n = Iv.of(m, prec).sqrt()
    return [Iv.of(x, prec) / n for x in raw]


def turn(u: V3, angle: Fraction, prec: int) -> M3:
    """Rotation about the unit axis u by angle: c I + s [u]x + (1 − c) u uᵀ."""
    c, s = Iv.of(angle, prec).cos_sin()
    v = 1 - c
    ux, uy, uz = u
    return [[c + ux * ux * v, ux * uy * v - uz * s, ux * uz * v + uy * s],
            [uy * ux * v + uz * s, c + uy * uy * v, uy * uz * v - ux * s],
            [uz * ux * v - uy * s, uz * uy * v + ux * s, c + uz * uz * v]]


Pose = tuple[M3, V3]


def compose(a: Pose, b: Pose) -> Pose:
    return mat_mul(a[0], b[0]), [x + y for x, y in zip(mat_vec(a[0], b[1]), a[1], strict=True)]


# --------------------------------------------------------------------- a URDF chain


@dataclass(frozen=True)
class Prim:
    """A collision element: ``sphere`` (radius), ``box`` (three full sizes) or
    ``cylinder`` (radius, length; not judged by the oracle)."""

    shape: str
    size: tuple[str, ...]
    xyz: tuple[str, str, str] = ("0", "0", "0")
    rpy: tuple[str, str, str] = ("0", "0", "0")

    def xml(self) -> str:
        if self.shape == "sphere":
            geo = f'<sphere radius="{self.size[0]}"/>'
        elif self.shape == "cylinder":  # (radius, length); the sides judge its capsule
            geo = f'<cylinder radius="{self.size[0]}" length="{self.size[1]}"/>'
        else:
            geo = f'<box size="{" ".join(self.size)}"/>'
        return (f'<collision><origin xyz="{" ".join(self.xyz)}" rpy="{" ".join(self.rpy)}"/>'
                f"<geometry>{geo}</geometry></collision>")


@dataclass(frozen=True)
class Joint:
    """A joint of the description; ``mimic`` is (master, multiplier, offset)."""

    name: str
    kind: str  # revolute, continuous, prismatic, fixed
    parent: str
    child: str
    xyz: tuple[str, str, str] = ("0", "0", "0")
    rpy: tuple[str, str, str] = ("0", "0", "0")
    axis: tuple[str, str, str] | None = None  # None: the default 1 0 0
    limits: tuple[str, str] | None = None
    mimic: tuple[str, str, str] | None = None

    def xml(self) -> str:
        inner = f'<origin xyz="{" ".join(self.xyz)}" rpy="{" ".join(self.rpy)}"/>'
        if self.axis is not None:
            inner += f'<axis xyz="{" ".join(self.axis)}"/>'
        if self.limits is not None:
            inner += f'<limit lower="{self.limits[0]}" upper="{self.limits[1]}"/>'
        if self.mimic is not None:
            inner += (f'<mimic joint="{self.mimic[0]}" multiplier="{self.mimic[1]}" '
                      f'offset="{self.mimic[2]}"/>')
        return (f'<joint name="{self.name}" type="{self.kind}"><parent link="{self.parent}"/>'
                f'<child link="{self.child}"/>{inner}</joint>')


@dataclass(frozen=True)
class Chain:
    """Links (name → primitives), joints in file order, base ``base``, tip ``tip``.
    The chain joints are the non-fixed, non-mimic joints on the path base → tip."""

    links: dict[str, tuple[Prim, ...]]
    joints: tuple[Joint, ...]
    base: str = "base"
    tip: str = "l2"

    def urdf(self, name: str = "extreme") -> str:
        body = "".join(f'<link name="{n}">{"".join(p.xml() for p in ps)}</link>'
                       for n, ps in self.links.items())
        body += "".join(j.xml() for j in self.joints)
        return f'<?xml version="1.0"?><robot name="{name}">{body}</robot>'

    def joint_of(self, link: str) -> Joint | None:
        for j in self.joints:
            if j.child == link:
                return j
        return None

    def path(self) -> list[Joint]:
        out: list[Joint] = []
        at = self.tip
        while at != self.base:
            j = self.joint_of(at)
            assert j is not None
            out.insert(0, j)
            at = j.parent
        return out

    def chain_joints(self) -> list[Joint]:
        return [j for j in self.path() if j.kind != "fixed" and j.mimic is None]

    def rules(self) -> dict[str, tuple[int, Fraction, Fraction]]:
        """Each moving joint's value as (column, gain, bias): value = bias + gain·q[column]
        (column −1: the constant bias), composing mimic rules exactly."""
        cols = {j.name: i for i, j in enumerate(self.chain_joints())}
        by_name = {j.name: j for j in self.joints}
        out: dict[str, tuple[int, Fraction, Fraction]] = {}

        def rule(name: str) -> tuple[int, Fraction, Fraction]:
            if name in out:
                return out[name]
            j = by_name[name]
            if name in cols:
                r = (cols[name], Fraction(1), Fraction(0))
            elif j.mimic is not None:
                src, gain, bias = rule(j.mimic[0])
                m, o = dec(j.mimic[1]), dec(j.mimic[2])
                r = (src, m * gain if src >= 0 else Fraction(0), m * bias + o)
            else:
                r = (-1, Fraction(0), Fraction(0))
            out[name] = r
            return r

        for j in self.joints:
            if j.kind != "fixed":
                rule(j.name)
        return out

    def beyond_mimic_range(self, bound: Fraction = Fraction(10) ** 300) -> bool:
        """The one refusal the extreme-numbers work added: a mimic-composed rule whose multiplier or
        offset exceeds 1e300 in magnitude."""
        by_name = {j.name: j for j in self.joints}
        return any(by_name[n].mimic is not None and (abs(g) > bound or abs(b) > bound)
                   for n, (_, g, b) in self.rules().items())

    def adjacent(self) -> set[frozenset[str]]:
        return {frozenset((j.parent, j.child)) for j in self.joints}


_FRAMES: dict[tuple[int, tuple[Fraction, ...], int], tuple[Chain, dict[str, Pose]]] = {}


def link_frames(chain: Chain, values: Sequence[Fraction], prec: int) -> dict[str, Pose]:
    """Every link's pose in the base frame, at one configuration (the last few are
    kept: the forbidden and grasp tests of a point share them)."""
    key = (id(chain), tuple(values), prec)
    got = _FRAMES.get(key)
    if got is not None and got[0] is chain:
        return got[1]
    frames = _link_frames(chain, values, prec)
    if len(_FRAMES) > 256:
        _FRAMES.clear()
    _FRAMES[key] = (chain, frames)
    return frames


def _link_frames(chain: Chain, values: Sequence[Fraction], prec: int) -> dict[str, Pose]:
    rules = chain.rules()
    frames: dict[str, Pose] = {chain.base: (eye(prec), [Iv.of(0, prec)] * 3)}
    todo = list(chain.joints)
    while todo:
        rest = []
        for j in todo:
            if j.parent not in frames:
                rest.append(j)
                continue
            xyz = [Iv.of(dec(x), prec) for x in j.xyz]
            origin: Pose = (rpy_matrix(*(dec(a) for a in j.rpy), prec), xyz)
            pose = compose(frames[j.parent], origin)
            if j.kind != "fixed":
                col, gain, bias = rules[j.name]
                value = bias + (gain * values[col] if col >= 0 else 0)
                if value != 0:
                    raw = [dec(a) for a in (j.axis or ("1", "0", "0"))]
                    u = unit_axis(raw, prec)
                    if j.kind == "prismatic":
                        motion: Pose = (eye(prec), [x * value for x in u])
                    else:
                        motion = (turn(u, value, prec), [Iv.of(0, prec)] * 3)
                    pose = compose(pose, motion)
            frames[j.child] = pose
        assert len(rest) < len(todo), "the description is not a tree below base"
        todo = rest
    return frames


def prim_pose(frames: dict[str, Pose], link: str, p: Prim, prec: int) -> Pose:
    xyz = [Iv.of(dec(x), prec) for x in p.xyz]
    return compose(frames[link], (rpy_matrix(*(dec(a) for a in p.rpy), prec), xyz))


@dataclass(frozen=True)
class Scene3:
    """A URDF world: the chain, its lattice, obstacles, self-collision, a grasp."""

    chain: Chain
    lower: tuple[float, ...]
    upper: tuple[float, ...]
    points: tuple[int, ...]
    boxes: tuple[tuple[tuple[float, float, float], tuple[float, float, float]], ...] = ()
    spheres: tuple[tuple[tuple[float, float, float], float], ...] = ()
    self_collision: bool = False
    allowed: frozenset[frozenset[str]] = frozenset()
    tool: tuple[float, float, float] = (0.0, 0.0, 0.0)
    obj: tuple[float, float, float] = (0.0, 0.0, 0.0)
    tol: float = 1.0
    note: str = field(default="", compare=False)
    # boxes at any pose: (full sizes, centre, quaternion w x y z), decimals as written
    posed: tuple[tuple[tuple[str, str, str], tuple[str, str, str],
                       tuple[str, str, str, str]], ...] = ()
    # convex meshes at any pose (tests/support/mesh_oracle.py): vertices, triangles wound
    # outward, position, quaternion w x y z; decimals as written
    meshes: tuple[Any, ...] = ()
    # solid cylinders at any pose (tests/support/cylinder_oracle.py): radius, length,
    # position, quaternion w x y z; decimals as written
    cylinders: tuple[Any, ...] = ()

    def values(self, row: Sequence[int]) -> list[Fraction]:
        out = []
        for lo, hi, n, k in zip(self.lower, self.upper, self.points, row, strict=True):
            a = dec(lo)
            out.append(a + k * (dec(hi) - a) / (n - 1))
        return out

    def rows(self) -> list[tuple[int, ...]]:
        return list(itertools.product(*(range(p) for p in self.points)))

    def bodies(self) -> list[tuple[str, Prim]]:
        return [(name, p) for name, ps in self.chain.links.items() for p in ps]

    def self_pairs(self) -> list[tuple[int, int]]:
        if not self.self_collision:
            return []
        bodies = self.bodies()
        adj = self.chain.adjacent()
        out = []
        for i, j in itertools.combinations(range(len(bodies)), 2):
            la, lb = bodies[i][0], bodies[j][0]
            key = frozenset((la, lb))
            if la != lb and key not in adj and key not in self.allowed:
                out.append((i, j))
        return out


def _ball_vs_aabb(c: V3, r: Fraction, lo: Sequence[float], hi: Sequence[float]) -> Tri:
    """Σ max(lo − x, 0, x − hi)² ≤ r²  (lo ≤ hi, so at most one of the two is positive)."""
    d2 = sum((((Iv.of(dec(a), x.prec) - x).pos() + (x - dec(b)).pos()).sq()
              for x, a, b in zip(c, lo, hi, strict=True)), Iv.of(0, c[0].prec))
    return (d2 - r * r).le0()


def _ball_vs_ball(c1: V3, c2: V3, r: Fraction) -> Tri:
    d2 = sum(((a - b).sq() for a, b in zip(c1, c2, strict=True)), Iv.of(0, c1[0].prec))
    return (d2 - r * r).le0()


def _ball_vs_box(c: V3, r: Fraction, pose: Pose, size: Sequence[str]) -> Tri:
    """A ball against a box of full sizes ``size`` at ``pose``: the centre in the box's
    frame, Σ max(|x| − h, 0)² ≤ r²."""
    rot, t = pose
    local = mat_t_vec(rot, [a - b for a, b in zip(c, t, strict=True)])
    d2 = sum(((x.absv() - dec(s) / 2).pos().sq() for x, s in zip(local, size, strict=True)),
             Iv.of(0, c[0].prec))
    return (d2 - r * r).le0()


def quaternion_pose(at: Sequence[str], quat: Sequence[str], prec: int) -> Pose:
    """A posed box's pose: its centre and the quaternion's rotation, by the textbook
    formula for a unit quaternion applied to q / |q| (the rows are rational: |q|²
    divides each entry), as intervals."""
    w, x, y, z = (dec(v) for v in quat)
    n = w * w + x * x + y * y + z * z
    rows = [[1 - 2 * (y * y + z * z) / n, 2 * (x * y - z * w) / n, 2 * (x * z + y * w) / n],
            [2 * (x * y + z * w) / n, 1 - 2 * (x * x + z * z) / n, 2 * (y * z - x * w) / n],
            [2 * (x * z - y * w) / n, 2 * (y * z + x * w) / n, 1 - 2 * (x * x + y * y) / n]]
    return ([[Iv.of(v, prec) for v in row] for row in rows], [Iv.of(dec(v), prec) for v in at])


def _arm_vs_obstacle(pose: Pose, p: Prim, kind: str, ob: Any) -> Tri:
    t = pose[1]
    if kind == "cylinder":
        from tests.support.cylinder_oracle import ball_vs_cylinder
        assert p.shape == "sphere", "box–cylinder pairs are not generated"
        return ball_vs_cylinder(t, dec(p.size[0]), ob)
    if kind == "mesh":
        from tests.support.mesh_oracle import ball_vs_convex_mesh
        assert p.shape == "sphere", "box–mesh pairs are not generated"
        return ball_vs_convex_mesh(t, dec(p.size[0]), ob)
    if kind == "posed":
        size, at, quat = ob
        assert p.shape == "sphere", "box–posed box pairs are not generated"
        return _ball_vs_box(t, dec(p.size[0]), quaternion_pose(at, quat, t[0].prec), size)
    if kind == "box":
        lo, hi = ob
        assert p.shape == "sphere", "box–box pairs are not generated"
        return _ball_vs_aabb(t, dec(p.size[0]), lo, hi)
    c3, r = ob
    prec = t[0].prec
    centre = [Iv.of(dec(x), prec) for x in c3]
    if p.shape == "sphere":
        return _ball_vs_ball(t, centre, dec(p.size[0]) + dec(r))
    return _ball_vs_box(centre, dec(r), pose, p.size)


def _arm_vs_arm(pa: Pose, a: Prim, pb: Pose, b: Prim) -> Tri:
    if a.shape == "sphere" and b.shape == "sphere":
        return _ball_vs_ball(pa[1], pb[1], dec(a.size[0]) + dec(b.size[0]))
    if a.shape == "sphere":
        return _ball_vs_box(pa[1], dec(a.size[0]), pb, b.size)
    assert b.shape == "sphere", "box–box pairs are not generated"
    return _ball_vs_box(pb[1], dec(b.size[0]), pa, a.size)


def forbidden3(scene: Scene3, row: Sequence[int]) -> Tri:
    """Is the configuration forbidden (docs/spatial.md "Which sets meet")?"""
    values = scene.values(row)
    bodies = scene.bodies()
    obstacles = [("box", b) for b in scene.boxes] + [("sphere", s) for s in scene.spheres]
    obstacles += [("posed", b) for b in scene.posed] + [("mesh", m) for m in scene.meshes]
    obstacles += [("cylinder", c) for c in scene.cylinders]
    pairs = scene.self_pairs()

    def test(prec: int) -> Tri:
        frames = link_frames(scene.chain, values, prec)
        poses = [prim_pose(frames, link, p, prec) for link, p in bodies]
        checks: list[Tri] = []
        for (_, p), pose in zip(bodies, poses, strict=True):
            for kind, ob in obstacles:
                checks.append(_arm_vs_obstacle(pose, p, kind, ob))
                if checks[-1] is True:
                    return True
        for i, j in pairs:
            checks.append(_arm_vs_arm(poses[i], bodies[i][1], poses[j], bodies[j][1]))
            if checks[-1] is True:
                return True
        return any3(checks)

    return decide(test)


def tool_point(scene: Scene3, values: Sequence[Fraction], prec: int) -> V3:
    frames = link_frames(scene.chain, values, prec)
    rot, t = frames[scene.chain.tip]
    tool = [Iv.of(dec(x), prec) for x in scene.tool]
    return [a + b for a, b in zip(mat_vec(rot, tool), t, strict=True)]


def grasps3(scene: Scene3, row: Sequence[int]) -> Tri:
    """|tool point − object| ≤ tolerance?"""
    values = scene.values(row)

    def test(prec: int) -> Tri:
        p = tool_point(scene, values, prec)
        d2 = sum(((x - dec(o)).sq() for x, o in zip(p, scene.obj, strict=True)),
                 Iv.of(0, prec))
        t = dec(scene.tol)
        return (d2 - t * t).le0()

    return decide(test)


def place3(scene: Scene3, row: Sequence[int], prec: int = 400) -> dict[str, tuple[Pose, Prim]]:
    """Every primitive's pose at ``row`` (for placing obstacles near it), keyed
    ``link/index``."""
    frames = link_frames(scene.chain, scene.values(row), prec)
    out = {}
    for link, ps in scene.chain.links.items():
        for i, p in enumerate(ps):
            out[f"{link}/{i}"] = (prim_pose(frames, link, p, prec), p)
    return out


# --------------------------------------------------------------------- planar arm


@dataclass(frozen=True)
class Planar:
    """A planar arm (docs/model.md): links, base, circles, polygons, self-collision."""

    links: tuple[float, ...]
    base: tuple[float, float]
    lower: tuple[float, ...]
    upper: tuple[float, ...]
    points: tuple[int, ...]
    circles: tuple[tuple[tuple[float, float], float], ...] = ()
    polygons: tuple[tuple[tuple[float, float], ...], ...] = ()
    self_collision: bool = False
    obj: tuple[float, float] = (0.0, 0.0)
    tol: float = 1.0

    def values(self, row: Sequence[int]) -> list[Fraction]:
        out = []
        for lo, hi, n, k in zip(self.lower, self.upper, self.points, row, strict=True):
            a = dec(lo)
            out.append(a + k * (dec(hi) - a) / (n - 1))
        return out

    def rows(self) -> list[tuple[int, ...]]:
        return list(itertools.product(*(range(p) for p in self.points)))


P2 = tuple[Iv, Iv]


def planar_joints(arm: Planar, values: Sequence[Fraction], prec: int) -> list[P2]:
    pts: list[P2] = [(Iv.of(dec(arm.base[0]), prec), Iv.of(dec(arm.base[1]), prec))]
    theta = Fraction(0)
    for ln, v in zip(arm.links, values, strict=True):
        theta += v
        c, s = Iv.of(theta, prec).cos_sin()
        length = dec(ln)
        pts.append((pts[-1][0] + c * length, pts[-1][1] + s * length))
    return pts


def _orient(a: P2, b: P2, c: P2) -> int | None:
    return ((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])).sign()


def _segments_meet(a: P2, b: P2, c: P2, d: P2) -> Tri:
    """Closed segments ab and cd share a point.  Decided when no orientation is an
    exact zero of irrational points (then None: the tests draw again), or when the
    orientations are strictly of one sign on a side."""
    o = [_orient(a, b, c), _orient(a, b, d), _orient(c, d, a), _orient(c, d, b)]
    if None in o:
        # one side strictly on one side of the other's line settles "apart"
        if (o[0] is not None and o[1] is not None and o[0] * o[1] > 0) or \
           (o[2] is not None and o[3] is not None and o[2] * o[3] > 0):
            return False
        return None
    o1, o2, o3, o4 = (int(x) for x in o)  # type: ignore[arg-type]
    if o1 == o2 == o3 == o4 == 0:
        return None  # collinear: not generated (the interval cannot tell overlap)
    return o1 * o2 <= 0 and o3 * o4 <= 0


def _point_in_polygon(p: tuple[Fraction, Fraction], poly: Sequence[tuple[float, float]]) -> bool:
    """Even–odd rule, exactly, for a rational point strictly off the boundary."""
    x, y = p
    inside = False
    vs = [(dec(a), dec(b)) for a, b in poly]
    for (x1, y1), (x2, y2) in zip(vs, vs[1:] + vs[:1], strict=True):
        if (y1 > y) != (y2 > y) and x < x1 + (y - y1) * (x2 - x1) / (y2 - y1):
            inside = not inside
    return inside


def _disc_meets(a: P2, b: P2, c: P2, r: Fraction) -> Tri:
    """dist(c, segment ab) ≤ r, without a square root: an end within r, or the foot
    inside the segment and the line within r."""
    prec = a[0].prec
    dx, dy = b[0] - a[0], b[1] - a[1]
    ax, ay = c[0] - a[0], c[1] - a[1]
    bx, by = c[0] - b[0], c[1] - b[1]
    r2 = Iv.of(r * r, prec)
    end_a = (ax.sq() + ay.sq() - r2).le0()
    end_b = (bx.sq() + by.sq() - r2).le0()
    # foot strictly inside: (c − a)·(b − a) > 0 and (c − b)·(a − b) > 0
    s1 = (ax * dx + ay * dy).sign()
    s2 = (-(bx * dx + by * dy)).sign()
    inside: Tri = None if s1 is None or s2 is None else (s1 > 0 and s2 > 0)
    cross = ax * dy - ay * dx
    line = (cross.sq() - r2 * (dx.sq() + dy.sq())).le0()
    return any3([end_a, end_b, all3([inside, line])])


def planar_forbidden(arm: Planar, row: Sequence[int]) -> Tri:
    values = arm.values(row)
    base_q = (dec(arm.base[0]), dec(arm.base[1]))
    inside = any(_point_in_polygon(base_q, poly) for poly in arm.polygons)

    def test(prec: int) -> Tri:
        if inside:
            return True
        pts = planar_joints(arm, values, prec)
        segs = list(itertools.pairwise(pts))
        checks: list[Tri] = []
        for (c, r) in arm.circles:
            cc = (Iv.of(dec(c[0]), prec), Iv.of(dec(c[1]), prec))
            checks += [_disc_meets(a, b, cc, dec(r)) for a, b in segs]
        for poly in arm.polygons:
            vs = [(Iv.of(dec(x), prec), Iv.of(dec(y), prec)) for x, y in poly]
            for e, f in zip(vs, vs[1:] + vs[:1], strict=True):
                checks += [_segments_meet(a, b, e, f) for a, b in segs]
        if arm.self_collision:
            for i, j in itertools.combinations(range(len(segs)), 2):
                if j >= i + 2:
                    checks.append(_segments_meet(*segs[i], *segs[j]))
        return any3(checks)

    return decide(test)


def planar_grasps(arm: Planar, row: Sequence[int]) -> Tri:
    values = arm.values(row)

    def test(prec: int) -> Tri:
        tip = planar_joints(arm, values, prec)[-1]
        d2 = (tip[0] - dec(arm.obj[0])).sq() + (tip[1] - dec(arm.obj[1])).sq()
        t = dec(arm.tol)
        return (d2 - t * t).le0()

    return decide(test)


# --------------------------------------------------------------------- cspace


def cspace_forbidden(lower: Sequence[float], upper: Sequence[float], points: Sequence[int],
                     boxes: Sequence[tuple[Sequence[float], Sequence[float]]],
                     balls: Sequence[tuple[Sequence[float], float]],
                     row: Sequence[int]) -> bool:
    """Closed boxes and balls in joint units, in Fractions (no trigonometry)."""
    v = []
    for lo, hi, n, k in zip(lower, upper, points, row, strict=True):
        a = dec(lo)
        v.append(a + k * (dec(hi) - a) / (n - 1))
    for box_lo, box_hi in boxes:
        if all(dec(a) <= x <= dec(b) for x, a, b in zip(v, box_lo, box_hi, strict=True)):
            return True
    for c, r in balls:
        if sum((x - dec(y)) ** 2 for x, y in zip(v, c, strict=True)) <= dec(r) ** 2:
            return True
    return False
