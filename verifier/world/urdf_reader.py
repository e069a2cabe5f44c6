"""The verifier's own URDF reader and forward kinematics.

Written apart from the producer (which reads URDF with yourdfpy): the standard
library's ``xml.etree`` parses the file, the rules of docs/urdf.md pick the chain and
the body, and NumPy places every collision primitive for a batch of configurations
as a rotation and a translation.  Strict where the producer may be lenient: every
number is a finite decimal, every vector has exactly three, every shape is a
sphere, a box, a cylinder or a closed mesh (its bytes given by the header, read by
:mod:`graspcert.verifier.world.urdf_mesh_read`).

Conventions (the URDF specification's):

* ``<origin xyz rpy>``: translation xyz, then rotation Rz(yaw) · Ry(pitch) · Rx(roll)
  (roll, pitch, yaw about the fixed axes x, y, z); missing parts are 0.
* ``<axis xyz>``: default 1 0 0, made a unit vector; a revolute or continuous joint
  turns about it by its value (right hand), a prismatic joint slides along it.
* A child link's frame is its parent's · the joint's origin · the joint's motion.
* ``<box size>`` are full side lengths, the box centred on its frame;
  ``<cylinder radius length>`` stands along its frame's z axis, centred;
  ``<mesh filename scale>``'s vertices are in its frame (docs/spatial.md, "Meshes").
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from collections.abc import Mapping
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path

import numpy as np
import numpy.typing as npt

from graspcert.verifier.world.common import Floats
from graspcert.verifier.world.urdf_mesh_read import MeshRefused, MeshShape, float_above, read_mesh
from graspcert.verifier.world.urdf_numbers import (
    accurate_floats,
    angle_bits,
    rpy_matrix,
    unit_axis,
)

Q3 = tuple[Fraction, Fraction, Fraction]

MOVING = ("revolute", "continuous", "prismatic")
JUDGED = Fraction(10) ** 300  # a joint's value rule through <mimic> is refused beyond
TYPES = (*MOVING, "fixed", "floating", "planar")


class UrdfRefused(ValueError):
    """The verifier does not take this URDF (or this request on it); one line."""


@dataclass(frozen=True)
class ArmJoint:
    name: str
    kind: str
    axis: tuple[float, float, float]
    limits: tuple[float, float] | None  # None: continuous


@dataclass(frozen=True)
class Body:
    """One collision primitive: shape, sizes (sphere r; box x y z; cylinder r, length;
    mesh: the full sides of the symmetric box about its frame's origin holding it, each
    rounded up), its link, its place in the link, how many chain joints precede its
    link, and a mesh's :class:`MeshShape`."""

    link: str
    index: int
    shape: str
    size: tuple[float, ...]
    after: int
    mesh: MeshShape | None = None


@dataclass(frozen=True)
class ExactLink:
    """One link of the arm as exact decimals (docs/spatial.md, "Which sets meet"):
    its frame is its parent's (index ``parent``, -1 for base) · Trans(xyz) · Rz Ry Rx
    (rpy) · the motion, a turn about (``moves`` "turn") or a slide along ("slide") the
    raw, unnormalised ``axis`` by ``bias + gain * q[source]`` (``source`` -1: a
    constant; "no": no motion)."""

    parent: int
    xyz: Q3
    rpy: Q3
    moves: str
    axis: Q3
    source: int
    gain: Fraction
    bias: Fraction


@dataclass(frozen=True)
class ExactBody:
    """One collision primitive as exact decimals: the link it rides on (index ``at``),
    its origin in that link, and its sizes (as :attr:`Body.size`, a mesh's exactly)."""

    at: int
    xyz: Q3
    rpy: Q3
    size: tuple[Fraction, ...]
    mesh: MeshShape | None = None


@dataclass(frozen=True)
class _Elem:
    """A parsed joint: the raw facts of the file."""

    name: str
    kind: str
    parent: str
    child: str
    rot: Floats  # origin rotation (3, 3)
    pos: Floats  # origin translation (3,)
    axis: Floats  # unit (3,)
    limits: tuple[float, float] | None
    mimic: tuple[str, Fraction, Fraction] | None  # (master, multiplier, offset)
    xyz_q: Q3  # the exact decimals of the origin and of the raw axis
    rpy_q: Q3
    axis_q: Q3


# --- numbers and small rotations --------------------------------------------------

def _numbers(text: str | None, count: int, what: str) -> tuple[float, ...]:
    if text is None:
        raise UrdfRefused(f"{what}: missing")
    parts = text.split()
    if len(parts) != count:
        raise UrdfRefused(f"{what}: expected {count} numbers, got {text!r}")
    out: list[float] = []
    for t in parts:
        try:
            v = float(t)
        except ValueError:
            raise UrdfRefused(f"{what}: {t!r} is not a number") from None
        if not math.isfinite(v):
            raise UrdfRefused(f"{what}: {t!r} is not finite")
        out.append(v)
    return tuple(out)


def _exact(v: float) -> Fraction:
    """The decimal a number of the file stands for: its float's shortest form."""
    return Fraction(repr(v))


def _q3(v: tuple[float, ...]) -> Q3:
    return (_exact(v[0]), _exact(v[1]), _exact(v[2]))


def float_rotation(rpy: Q3) -> Floats:
    """Rz(yaw) Ry(pitch) Rx(roll) of the exact angles as float64, each entry within
    2^-52 of the exact one whatever the angles' size (a float cosine of the float
    angle would carry the angle's own rounding, ulps of a large angle)."""
    if not any(rpy):
        return np.eye(3)
    flat = accurate_floats(lambda prec: [x for row in rpy_matrix(rpy, prec) for x in row],
                           angle_bits(rpy))
    return np.array(flat).reshape(3, 3)


def float_unit(axis: Q3) -> Floats:
    """The axis divided by its exact length, as float64 (each component within 2^-52):
    no float square is formed, so no axis overflows or underflows (an axis of
    1e154 1e154 is (1, 1)/sqrt(2) as any other)."""
    return np.array(accurate_floats(lambda prec: unit_axis(axis, prec), 64))


def _placement(el: ET.Element | None, what: str) -> tuple[Floats, Floats, Q3, Q3]:
    """An origin: rotation and translation in float64, and xyz and rpy exactly."""
    if el is None:
        zero = (Fraction(0), Fraction(0), Fraction(0))
        return np.eye(3), np.zeros(3), zero, zero
    xyz = _numbers(el.get("xyz", "0 0 0"), 3, f"{what}: <origin xyz>")
    rpy = _q3(_numbers(el.get("rpy", "0 0 0"), 3, f"{what}: <origin rpy>"))
    return float_rotation(rpy), np.array(xyz), _q3(xyz), rpy


def turns(axis: Floats, angles: Floats) -> Floats:
    """Rotations about a unit axis by each angle: c I + s [u]x + (1 - c) u u^T."""
    ux, uy, uz = (float(v) for v in axis)
    c, s = np.cos(angles), np.sin(angles)
    v = 1.0 - c
    r = np.empty((angles.shape[0], 3, 3))
    r[:, 0, 0] = c + ux * ux * v
    r[:, 0, 1] = ux * uy * v - uz * s
    r[:, 0, 2] = ux * uz * v + uy * s
    r[:, 1, 0] = uy * ux * v + uz * s
    r[:, 1, 1] = c + uy * uy * v
    r[:, 1, 2] = uy * uz * v - ux * s
    r[:, 2, 0] = uz * ux * v - uy * s
    r[:, 2, 1] = uz * uy * v + ux * s
    r[:, 2, 2] = c + uz * uz * v
    return r


# --- reading the file -------------------------------------------------------------

def _read_joint(el: ET.Element) -> _Elem:
    name = el.get("name")
    if not name:
        raise UrdfRefused("a <joint> without a name")
    what = f"joint {name!r}"
    kind = el.get("type")
    if kind not in TYPES:
        raise UrdfRefused(f"{what}: unknown type {kind!r}")
    ends: list[str] = []
    for tag in ("parent", "child"):
        sub = el.find(tag)
        link = sub.get("link") if sub is not None else None
        if not link:
            raise UrdfRefused(f"{what}: needs <{tag} link=...>")
        ends.append(link)
    rot, pos, xyz_q, rpy_q = _placement(el.find("origin"), what)
    ax = el.find("axis")
    raw = _q3(_numbers(ax.get("xyz", "1 0 0") if ax is not None else "1 0 0", 3,
                       f"{what}: <axis xyz>"))
    if kind in MOVING and not any(raw):
        raise UrdfRefused(f"{what}: <axis> is the zero vector")
    axis = float_unit(raw) if any(raw) else np.array([1.0, 0.0, 0.0])
    limits: tuple[float, float] | None = None
    if kind in ("revolute", "prismatic"):
        lim = el.find("limit")
        if lim is None:
            raise UrdfRefused(f"{what}: a {kind} joint needs a <limit>")
        lo = _numbers(lim.get("lower", "0"), 1, f"{what}: <limit lower>")[0]
        hi = _numbers(lim.get("upper", "0"), 1, f"{what}: <limit upper>")[0]
        if lo > hi:
            raise UrdfRefused(f"{what}: <limit> lower {lo} is above upper {hi}")
        limits = (lo, hi)
    mimic: tuple[str, Fraction, Fraction] | None = None
    mi = el.find("mimic")
    if mi is not None:
        master = mi.get("joint")
        if not master:
            raise UrdfRefused(f"{what}: <mimic> needs a joint")
        mult = _numbers(mi.get("multiplier", "1"), 1, f"{what}: <mimic multiplier>")[0]
        off = _numbers(mi.get("offset", "0"), 1, f"{what}: <mimic offset>")[0]
        mimic = (master, _exact(mult), _exact(off))
    return _Elem(name, kind, ends[0], ends[1], rot, pos, axis, limits, mimic, xyz_q, rpy_q,
                 raw)


MeshCache = dict[tuple[str, Q3], MeshShape]


def _read_mesh(link: str, g: ET.Element, meshes: Mapping[str, bytes],
               cache: MeshCache) -> MeshShape:
    """A ``<mesh filename scale>`` element's closed mesh, from the header's bytes."""
    uri = g.get("filename") or ""
    scale = _q3(_numbers(g.get("scale", "1 1 1"), 3, f"link {link!r}: <mesh> scale"))
    if uri not in meshes:
        raise UrdfRefused(f"link {link!r}: mesh {uri!r} has no entry in scenario.robot.meshes")
    key = (uri, scale)
    if key not in cache:
        try:
            cache[key] = read_mesh(meshes[uri], uri, scale)
        except MeshRefused as exc:
            raise UrdfRefused(f"link {link!r}: {exc}") from None
    return cache[key]


def _read_collision(link: str, el: ET.Element, meshes: Mapping[str, bytes], cache: MeshCache
                    ) -> tuple[str, tuple[float, ...], Floats, Floats, Q3, Q3, MeshShape | None]:
    geo = el.find("geometry")
    shapes = list(geo) if geo is not None else []
    if len(shapes) != 1:
        raise UrdfRefused(f"link {link!r}: a <collision> needs one geometry element")
    g = shapes[0]
    what = f"link {link!r}: <{g.tag}>"
    mesh: MeshShape | None = None
    if g.tag == "mesh":
        mesh = _read_mesh(link, g, meshes, cache)
        size = tuple(2 * float_above(h) for h in mesh.half)
    elif g.tag == "sphere":
        size = _numbers(g.get("radius"), 1, f"{what} radius")
    elif g.tag == "box":
        size = _numbers(g.get("size"), 3, f"{what} size")
    elif g.tag == "cylinder":
        size = (_numbers(g.get("radius"), 1, f"{what} radius")[0],
                _numbers(g.get("length"), 1, f"{what} length")[0])
    else:
        raise UrdfRefused(f"{what}: not a sphere, box, cylinder or mesh")
    if mesh is None and min(size) <= 0.0:
        raise UrdfRefused(f"{what}: sizes must be positive")
    rot, pos, xyz_q, rpy_q = _placement(el.find("origin"), f"link {link!r}: <collision>")
    return g.tag, size, rot, pos, xyz_q, rpy_q, mesh


@dataclass(frozen=True)
class _Link:
    parent: int  # index in the arm's link order; -1 for base
    rot: Floats
    pos: Floats
    moves: str  # "no", "turn", "slide"
    axis: Floats
    source: int  # chain column driving the value; -1 for a constant
    gain: float
    bias: float


@dataclass(frozen=True)
class SpatialArm:
    """The arm as the verifier reads it.  q has shape (N, n) (or (n,), N = 1);
    frames come back as rotations (N, ·, 3, 3) and translations (N, ·, 3) in the
    frame of ``base``.

    Besides the float64 kinematics it keeps the file's exact decimals
    (``exact_links`` in the order of ``links``, ``exact_bodies`` in the order of
    ``bodies``), the pairs of links one joint joins (``adjacent``, docs/spatial.md
    rule 2) and ``path``, the indices of the links from ``base`` to ``tip``."""

    robot: str
    base: str
    tip: str
    joints: tuple[ArmJoint, ...]
    links: tuple[str, ...]
    bodies: tuple[Body, ...]
    held: Mapping[str, float]
    exact_links: tuple[ExactLink, ...]
    exact_bodies: tuple[ExactBody, ...]
    adjacent: frozenset[frozenset[str]]
    path: tuple[int, ...]
    _links: tuple[_Link, ...]
    _body_at: tuple[int, ...]
    _body_rot: Floats  # (P, 3, 3)
    _body_pos: Floats  # (P, 3)

    def step(self, i: int, rot: Floats, pos: Floats, value: Floats) -> tuple[Floats, Floats]:
        """Link i's frame from its parent's (rot (K, 3, 3), pos (K, 3)) and its joint's
        value (K,)."""
        lk = self._links[i]
        count = value.shape[0]
        if lk.moves == "turn":
            own = lk.rot @ turns(lk.axis, value)
            off = np.broadcast_to(lk.pos, (count, 3))
        elif lk.moves == "slide":
            own = np.broadcast_to(lk.rot, (count, 3, 3))
            off = lk.pos + value[:, None] * (lk.rot @ lk.axis)
        else:
            own = np.broadcast_to(lk.rot, (count, 3, 3))
            off = np.broadcast_to(lk.pos, (count, 3))
        return rot @ own, pos + (rot @ off[:, :, None])[:, :, 0]

    def motion(self, i: int) -> tuple[Floats, Floats, str, Floats]:
        """Link i's joint in float64: origin rotation and translation, kind of motion
        ("turn", "slide", "no") and unit axis."""
        lk = self._links[i]
        return lk.rot, lk.pos, lk.moves, lk.axis

    def origin(self, i: int, rot: Floats, pos: Floats) -> Floats:
        """Where link i's joint frame sits (its origin's translation), from its
        parent's frame; it does not depend on the joint's own value."""
        out: Floats = pos + rot @ self._links[i].pos
        return out

    def _q(self, q: npt.ArrayLike) -> Floats:
        a = np.array(q, dtype=np.float64, ndmin=2)
        if a.ndim != 2 or a.shape[1] != len(self.joints):
            raise ValueError(f"configurations must have shape (N, {len(self.joints)})")
        return a

    def _frames(self, qa: Floats) -> tuple[list[Floats], list[Floats]]:
        count = qa.shape[0]
        rots: list[Floats] = []
        poss: list[Floats] = []
        eye = np.broadcast_to(np.eye(3), (count, 3, 3))
        zero = np.zeros((count, 3))
        for i, lk in enumerate(self._links):
            if lk.source >= 0:
                value = lk.bias + lk.gain * qa[:, lk.source]
            else:
                value = np.full(count, lk.bias)
            if lk.parent >= 0:
                rot, pos = self.step(i, rots[lk.parent], poss[lk.parent], value)
            else:
                rot, pos = eye, zero
            rots.append(rot)
            poss.append(pos)
        return rots, poss

    def link_frames(self, q: npt.ArrayLike) -> tuple[Floats, Floats]:
        rots, poss = self._frames(self._q(q))
        return np.stack(rots, axis=1), np.stack(poss, axis=1)

    def body_frames(self, q: npt.ArrayLike) -> tuple[Floats, Floats]:
        qa = self._q(q)
        if not self.bodies:
            return np.zeros((qa.shape[0], 0, 3, 3)), np.zeros((qa.shape[0], 0, 3))
        rots, poss = self._frames(qa)
        r = np.stack([rots[i] for i in self._body_at], axis=1)
        p = np.stack([poss[i] for i in self._body_at], axis=1)
        return r @ self._body_rot, p + (r @ self._body_pos[:, :, None])[..., 0]

    def tip_frame(self, q: npt.ArrayLike) -> tuple[Floats, Floats]:
        rots, poss = self._frames(self._q(q))
        i = self.links.index(self.tip)
        return np.array(rots[i]), np.array(poss[i])


def read_urdf(path: str | Path, base: str, tip: str,
              held: Mapping[str, float] | None = None,
              meshes: Mapping[str, bytes] | None = None) -> SpatialArm:
    p = Path(path)
    try:
        text = p.read_bytes()
    except OSError as exc:
        raise UrdfRefused(f"{p}: cannot read ({exc.strerror or exc})") from None
    return parse_urdf(text, base, tip, held, meshes)


def parse_urdf(text: str | bytes, base: str, tip: str,
               held: Mapping[str, float] | None = None,
               meshes: Mapping[str, bytes] | None = None) -> SpatialArm:
    """The arm from ``base`` to ``tip``; ``held`` gives off-chain joints' values,
    ``meshes`` the bytes of the collision meshes by URI (the header's, decoded)."""
    try:
        root = ET.fromstring(text)
    except ET.ParseError as exc:
        raise UrdfRefused(f"not well-formed XML ({exc})") from None
    if root.tag != "robot":
        raise UrdfRefused(f"the root element is <{root.tag}>, not <robot>")
    link_els: dict[str, ET.Element] = {}
    for el in root.findall("link"):
        name = el.get("name")
        if not name:
            raise UrdfRefused("a <link> without a name")
        if name in link_els:
            raise UrdfRefused(f"two links named {name!r}")
        link_els[name] = el
    joints: dict[str, _Elem] = {}
    up: dict[str, _Elem] = {}  # child link -> its joint
    down: dict[str, list[_Elem]] = {name: [] for name in link_els}
    for el in root.findall("joint"):
        j = _read_joint(el)
        if j.name in joints:
            raise UrdfRefused(f"two joints named {j.name!r}")
        joints[j.name] = j
        for end in (j.parent, j.child):
            if end not in link_els:
                raise UrdfRefused(f"joint {j.name!r}: no link named {end!r}")
        if j.child in up:
            raise UrdfRefused(f"link {j.child!r} is the child of two joints")
        up[j.child] = j
        down[j.parent].append(j)
    for end, role in ((base, "base"), (tip, "tip")):
        if end not in link_els:
            raise UrdfRefused(f"{role}: no link named {end!r}")

    # the chain, from tip up to base
    on_path: list[_Elem] = []
    link, visited = tip, set()
    while link != base:
        if link in visited or link not in up:
            raise UrdfRefused(f"tip {tip!r} is not below base {base!r}")
        visited.add(link)
        on_path.insert(0, up[link])
        link = up[link].parent
    columns: dict[str, int] = {}
    arm_joints: list[ArmJoint] = []
    for j in on_path:
        if j.kind == "fixed":
            continue
        if j.kind not in MOVING:
            raise UrdfRefused(f"joint {j.name!r} on the chain is {j.kind}; only revolute, "
                              "continuous, prismatic and fixed joints are supported")
        if j.mimic is not None:
            raise UrdfRefused(f"joint {j.name!r} on the chain from {base!r} to {tip!r} is "
                              f"a mimic joint (of {j.mimic[0]!r}); mimic joints on the "
                              "chain are not supported")
        columns[j.name] = len(arm_joints)
        ux, uy, uz = (float(v) for v in j.axis)
        arm_joints.append(ArmJoint(j.name, j.kind, (ux, uy, uz), j.limits))
    if not arm_joints:
        raise UrdfRefused(f"the chain from {base!r} to {tip!r} has no actuated joint")

    given = dict(held or {})
    for name, value in given.items():
        tag = f"fixed_joints: {name!r}"
        if name not in joints:
            raise UrdfRefused(f"{tag}: no joint of that name")
        j = joints[name]
        if name in columns:
            raise UrdfRefused(f"{tag} is a joint of the chain; only joints off the chain "
                              "can be held")
        if j.kind not in MOVING:
            raise UrdfRefused(f"{tag} is a {j.kind} joint; only revolute, continuous and "
                              "prismatic joints can be held")
        v = float(value)
        if not math.isfinite(v):
            raise UrdfRefused(f"{tag}: expected a finite number, got {value!r}")
        if j.limits is not None and not j.limits[0] <= v <= j.limits[1]:
            raise UrdfRefused(f"{tag}: {v} is outside the joint's limits "
                              f"[{j.limits[0]}, {j.limits[1]}]")

    # each joint's value: bias + gain * q[source] (source -1: constant), exactly
    rule: dict[str, tuple[int, Fraction, Fraction]] = {}
    one, nil = Fraction(1), Fraction(0)

    def resolve(name: str, via: list[str]) -> tuple[int, Fraction, Fraction]:
        if name in rule:
            return rule[name]
        if name in via:
            raise UrdfRefused(f"joint {name!r}: its mimic rules form a cycle")
        if name not in joints:
            raise UrdfRefused(f"joint {via[-1]!r} mimics {name!r}, which is no joint")
        j = joints[name]
        if j.kind not in MOVING:
            raise UrdfRefused(f"joint {via[-1]!r} mimics {name!r}, a {j.kind} joint")
        if name in columns:
            r = (columns[name], one, nil)
        elif name in given:
            r = (-1, nil, _exact(float(given[name])))
        elif j.mimic is not None:
            master, mult, off = j.mimic
            src, gain, bias = resolve(master, [*via, name])
            r = (src, mult * gain, mult * bias + off) if src >= 0 else \
                (-1, nil, mult * bias + off)
            if abs(r[1]) > JUDGED or abs(r[2]) > JUDGED:
                raise UrdfRefused(f"joint {name!r}: its value through <mimic> is beyond the "
                                  "numbers judged (|multiplier| or |offset| above 1e300)")
        else:
            r = (-1, nil, nil)
        rule[name] = r
        return r

    # the body: breadth first from base, each link's joints in file order
    names = [base]
    where = {base: 0}
    preceding = {base: 0}
    placed = [_Link(-1, np.eye(3), np.zeros(3), "no", np.zeros(3), -1, 0.0, 0.0)]
    zero3 = (nil, nil, nil)
    exact_links = [ExactLink(-1, zero3, zero3, "no", zero3, -1, nil, nil)]
    adjacent: set[frozenset[str]] = set()
    constants: dict[str, float] = {}
    i = 0
    while i < len(names):
        for j in down[names[i]]:
            if j.child in where:
                raise UrdfRefused(f"the joints below {base!r} form a cycle")
            if j.kind == "fixed":
                lk = _Link(where[j.parent], j.rot, j.pos, "no", j.axis, -1, 0.0, 0.0)
                ex = ExactLink(where[j.parent], j.xyz_q, j.rpy_q, "no", j.axis_q, -1, nil, nil)
            elif j.kind in MOVING:
                src, gain, bias = resolve(j.name, [])
                if src < 0:
                    constants[j.name] = float(bias)
                moves = "slide" if j.kind == "prismatic" else "turn"
                lk = _Link(where[j.parent], j.rot, j.pos, moves, j.axis, src, float(gain),
                           float(bias))
                ex = ExactLink(where[j.parent], j.xyz_q, j.rpy_q, moves, j.axis_q, src, gain,
                               bias)
            else:
                raise UrdfRefused(f"joint {j.name!r} below {base!r} is {j.kind}; only "
                                  "revolute, continuous, prismatic and fixed joints are "
                                  "supported")
            where[j.child] = len(names)
            names.append(j.child)
            placed.append(lk)
            exact_links.append(ex)
            adjacent.add(frozenset((j.parent, j.child)))
            preceding[j.child] = preceding[j.parent] + (j.name in columns)
        i += 1

    bodies: list[Body] = []
    exact_bodies: list[ExactBody] = []
    at: list[int] = []
    rots: list[Floats] = []
    poss: list[Floats] = []
    cache: MeshCache = {}
    for name, el in link_els.items():  # file order
        if name not in where:
            continue
        for k, col in enumerate(el.findall("collision")):
            shape, size, rot, pos, xyz_q, rpy_q, mesh = _read_collision(name, col,
                                                                        meshes or {}, cache)
            bodies.append(Body(name, k, shape, size, preceding[name], mesh))
            exact_size = (tuple(2 * h for h in mesh.half) if mesh is not None
                          else tuple(_exact(v) for v in size))
            exact_bodies.append(ExactBody(where[name], xyz_q, rpy_q, exact_size, mesh))
            at.append(where[name])
            rots.append(rot)
            poss.append(pos)
    path = [where[base]] + [where[j.child] for j in on_path]
    return SpatialArm(
        robot=root.get("name", ""), base=base, tip=tip, joints=tuple(arm_joints),
        links=tuple(names), bodies=tuple(bodies), held=constants,
        exact_links=tuple(exact_links), exact_bodies=tuple(exact_bodies),
        adjacent=frozenset(adjacent), path=tuple(path), _links=tuple(placed),
        _body_at=tuple(at), _body_rot=np.array(rots).reshape(-1, 3, 3),
        _body_pos=np.array(poss).reshape(-1, 3))
