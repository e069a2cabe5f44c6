"""Spatial arms from URDF: the producer's loader, a URDF file made into an arm.

The URDF is read with yourdfpy (a URDF library: its parser follows the URDF
specification for ``<origin>``, ``<axis>``, ``<limit>``, ``<mimic>`` and the
geometry elements; it loads no mesh: a collision mesh's file is fetched by its URI
through the caller's source, ``reference.uris`` from the URDF's folder by default, and
read exactly by ``reference.meshes``; visual meshes are never read).  On top of its
parse this module applies the project's chain rules (docs/urdf.md) and builds the
:class:`UrdfArm` of ``reference/urdf_arm.py``, which computes, with NumPy, every
collision primitive's pose for a batch of configurations (its names are re-exported here).

* The arm's joints are the actuated joints (revolute, continuous, prismatic) on the
  path from ``base`` to ``tip``, in chain order; fixed joints on the path are folded
  into the links round them; a mimic joint on the path is refused.
* The arm's body is every link of the tree below ``base`` (``base`` included): links
  on fixed joints move with their parent; a link below another actuated joint (a
  finger) has that joint held at ``fixed_joints[name]`` if given, else at its mimic
  rule (``multiplier * value(master) + offset``), else at 0.
* A link's body is its ``<collision>`` elements, each a sphere, a box (``size`` the
  full side lengths, centred on its frame) or a cylinder (``radius``, ``length``
  along its frame's z axis, centred) or a closed mesh (an open one is refused, naming
  the link and the URI; docs/spatial.md, "Meshes: which set a mesh stands for").
* ``rpy`` is roll, pitch, yaw about the fixed x, y, z axes (R = Rz(y) Ry(p) Rx(r));
  ``<axis>`` defaults to 1 0 0 and is normalised; a joint's child frame is
  parent · origin · motion(value).
* The float constants of the kinematics come from the decimals the numbers stand for
  (docs/spatial.md, "Which sets meet"): each unit axis and each constant rotation is
  computed in arb and rounded, so it is within about an ulp of the exact one whatever
  the magnitudes (an axis ``0 1e154 1e154``, an rpy of 1e10 + 0.3); translations are
  the floats of the decimals.  A ``<mimic>`` rule composed to a multiplier or offset
  beyond 1e300 in magnitude is refused.

The verifier has its own parser and kinematics (``verifier/world/urdf_reader.py``); the two are
compared in ``tests/test_urdf_agree.py``.
"""

from __future__ import annotations

import io
import math
from collections.abc import Mapping
from fractions import Fraction
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from graspcert.reference.lattice import nearest_float
from graspcert.reference.meshes import Mesh, MeshError
from graspcert.reference.urdf_arm import (
    ChainJoint,
    Exact3,
    ExactOrigin,
    FloatArray,
    LinkStep,
    Primitive,
    Shape,
    UrdfArm,
    step_motions,
)
from graspcert.reference.urdf_check import check_structure
from graspcert.reference.urdf_meshes import MeshSource, closed_mesh, files_near, mesh_element

__all__ = [
    "ACTUATED",
    "BUILTIN_ARMS",
    "BUILTIN_COVER_PAIRS",
    "CONST_BITS",
    "KNOWN_TYPES",
    "MIMIC_LIMIT",
    "ChainJoint",
    "Exact3",
    "ExactOrigin",
    "LinkStep",
    "MeshSource",
    "Primitive",
    "Shape",
    "URDFError",
    "UrdfArm",
    "builtin_arm",
    "builtin_path",
    "files_near",
    "load_urdf",
    "loads_urdf",
    "rotation_matrix",
    "step_motions",
    "unit_axis",
]

ACTUATED = ("revolute", "continuous", "prismatic")
KNOWN_TYPES = (*ACTUATED, "fixed", "floating", "planar")

# name -> (file in reference/robots/, base link, tip link)
BUILTIN_ARMS: dict[str, tuple[str, str, str]] = {
    "ur5": ("ur5.urdf", "base_link", "tool0"),
    "panda": ("panda.urdf", "panda_link0", "panda_hand_tcp"),
}

# name -> the link pairs of the built-in's collision covers that meet at every
# configuration by construction (like the disabled pairs of an SRDF): a scenario using
# the built-in always allows them, in addition to its own ``allowed_pairs``
BUILTIN_COVER_PAIRS: dict[str, tuple[tuple[str, str], ...]] = {
    "ur5": (("base_link", "upper_arm_link"), ("forearm_link", "wrist_2_link")),
    "panda": (("panda_link0", "panda_link2"), ("panda_link2", "panda_link4"),
              ("panda_link3", "panda_link5"), ("panda_link5", "panda_link7"),
              ("panda_hand", "panda_link7"), ("panda_leftfinger", "panda_link7"),
              ("panda_link7", "panda_rightfinger"), ("panda_leftfinger", "panda_rightfinger")),
}


class URDFError(ValueError):
    """A URDF (or a request on it) that the arm model cannot take; one line."""


def _dec(x: float) -> Fraction:
    """The decimal a URDF number stands for: its float's shortest round-trip form
    (docs/spatial.md, "Which sets meet")."""
    return Fraction(repr(float(x)))


# a constant's arb ball is narrowed below 2^-CONST_BITS before it is rounded to float64
CONST_BITS = 80
MIMIC_LIMIT = Fraction(10) ** 300  # |multiplier|, |offset| of a composed <mimic> rule


def _arb_float(x: Any) -> float:
    """The float64 nearest to the midpoint of an arb ball (exactly: via its mantissa
    and exponent)."""
    man, exp = x.mid().man_exp()
    return nearest_float(Fraction(int(man)) * Fraction(2) ** int(exp))


def _accurate(build: Any, magnitude: Fraction) -> list[float]:
    """Entries computed in arb by ``build()`` (a list of balls), at a precision that
    grows with ``magnitude`` (the largest |angle|) until every ball's radius is below
    2^-CONST_BITS, then rounded to float64: each entry is within u·|x| + 2^-CONST_BITS
    + 2^-1075 of the exact value (u = 2^-53), whatever the angle
    (docs/spatial.md, "Which sets meet")."""
    from flint import arb, ctx

    bits = max(0, abs(magnitude).numerator.bit_length() - abs(magnitude).denominator.bit_length()
               + 1)
    prec = 128 + bits
    bound = arb(2) ** -CONST_BITS
    while True:
        with ctx.workprec(prec):
            vals = build()
            if all(v.rad() < bound for v in vals):
                return [_arb_float(v) for v in vals]
        prec *= 2


def rotation_matrix(rpy: tuple[Fraction, Fraction, Fraction]) -> FloatArray:
    """R = Rz(yaw) · Ry(pitch) · Rx(roll) of the exact decimal angles, each entry
    within u·|x| + 2^-80 + 2^-1075 of the exact one (:func:`_accurate`), for any
    finite angle: the float angle of 1e10 + 0.3 is 7.6e-7 off the decimal, the matrix
    built here is not."""
    if not any(rpy):
        return np.eye(3)
    from flint import arb

    def cos_sin(q: Fraction) -> tuple[Any, Any]:
        if q == 0:
            return arb(1), arb(0)
        s, c = (arb(q.numerator) / arb(q.denominator)).sin_cos()
        return c, s

    def build() -> list[Any]:
        (cr, sr), (cp, sp), (cy, sy) = (cos_sin(q) for q in rpy)
        return [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr,
                sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr,
                -sp, cp * sr, cp * cr]

    return np.array(_accurate(build, max(abs(q) for q in rpy))).reshape(3, 3)


def unit_axis(raw: tuple[Fraction, Fraction, Fraction], what: str) -> FloatArray:
    """The exact unit axis raw/|raw| rounded to float64, each entry within u·|x| +
    2^-80 + 2^-1075 of the exact one.  The decimals are first divided by their largest
    magnitude (exactly, in Fractions), so nothing overflows or underflows on the way
    (``0 1e154 1e154`` is (0, 1, 1)/√2; squares of 3e-162 would be subnormal); the zero
    axis is refused."""
    big = max(abs(v) for v in raw)
    if big == 0:
        raise URDFError(f"{what} is the zero vector")
    b = [v / big for v in raw]
    if sum(1 for v in b if v) == 1:  # an axis along a coordinate: exactly ±1
        return np.array([float(v) for v in b])
    from flint import arb

    def build() -> list[Any]:
        xs = [arb(v.numerator) / arb(v.denominator) for v in b]
        inv = 1 / (xs[0] * xs[0] + xs[1] * xs[1] + xs[2] * xs[2]).sqrt()
        return [x * inv for x in xs]

    return np.array(_accurate(build, Fraction(1)))

def builtin_path(name: str) -> Path:
    """The URDF file of a built-in arm (``BUILTIN_ARMS``)."""
    if name not in BUILTIN_ARMS:
        raise URDFError(f"unknown built-in arm {name!r} (known: {', '.join(BUILTIN_ARMS)})")
    return Path(str(resources.files("graspcert.reference") / "robots" / BUILTIN_ARMS[name][0]))


def builtin_arm(name: str, fixed_joints: Mapping[str, float] | None = None) -> UrdfArm:
    """A built-in arm, from its base to its tool frame."""
    path = builtin_path(name)
    _, base, tip = BUILTIN_ARMS[name]
    return load_urdf(path, base, tip, fixed_joints)


def load_urdf(path: str | Path, base: str, tip: str,
              fixed_joints: Mapping[str, float] | None = None) -> UrdfArm:
    """Read a URDF file and build the arm from ``base`` to ``tip``; its meshes are
    found from the file's folder."""
    p = Path(path)
    try:
        data = p.read_bytes()
    except OSError as exc:
        raise URDFError(f"{p}: cannot read ({exc.strerror or exc})") from None
    return loads_urdf(data, base, tip, fixed_joints, where=str(p), meshes=files_near(p.parent))


def loads_urdf(text: str | bytes, base: str, tip: str,
               fixed_joints: Mapping[str, float] | None = None, *,
               where: str = "URDF", meshes: MeshSource | None = None) -> UrdfArm:
    """Build the arm from a URDF document given as text; ``meshes`` gives the bytes of
    a collision mesh's file by its URI (None: a body link with a mesh is refused)."""
    data = text.encode("utf-8") if isinstance(text, str) else text
    check_structure(data, where)
    robot = _parse(data, where)
    return _build(robot, base, tip, dict(fixed_joints or {}), where, _exact_origins(data),
                  meshes)


_Origins = tuple[dict[str, ExactOrigin], dict[tuple[str, int], ExactOrigin]]


def _exact_origins(data: bytes) -> _Origins:
    """The decimals of every joint's and every collision element's ``<origin>``.

    yourdfpy keeps an origin only as a float matrix, from which ``rpy`` cannot be
    recovered exactly; so the same elements are read again, the way yourdfpy reads
    them (lxml, ``findall`` in document order, numbers split on whitespace and
    converted by ``float``).  ``_build`` checks that both readings agree.
    """
    from lxml import etree  # type: ignore[import-untyped]  # comes with yourdfpy

    root = etree.parse(io.BytesIO(data), parser=etree.XMLParser(remove_blank_text=True))
    robot = root.getroot()

    def origin(el: Any) -> ExactOrigin | None:
        """The decimals, or None for a number that is not finite (``1e400``, ``nan``:
        ``_build`` refuses such an origin in the body, from yourdfpy's matrix, as
        before; elsewhere in the tree it does not matter)."""
        if el is None:
            return ExactOrigin()

        def three(key: str) -> Exact3 | None:
            vals = [float(t) for t in el.get(key, default="0 0 0").split()]
            if len(vals) != 3:
                raise URDFError(f"<origin {key}>: expected 3 numbers")
            if not all(math.isfinite(v) for v in vals):
                return None
            return (_dec(vals[0]), _dec(vals[1]), _dec(vals[2]))

        xyz, rpy = three("xyz"), three("rpy")
        return None if xyz is None or rpy is None else ExactOrigin(xyz, rpy)

    joints: dict[str, ExactOrigin] = {}
    for j in robot.findall("joint"):
        got = origin(j.find("origin"))
        if got is not None:
            joints[j.get("name")] = got
    colls: dict[tuple[str, int], ExactOrigin] = {}
    for lk in robot.findall("link"):
        for i, c in enumerate(lk.findall("collision")):
            got = origin(c.find("origin"))
            if got is not None:
                colls[(lk.get("name"), i)] = got
    return joints, colls


def _origin_checked(m: Any, ex: ExactOrigin, what: str) -> FloatArray:
    """The origin the decimals ``ex`` give, after checking that yourdfpy read the same
    numbers: its float matrix (built from the float angles) is compared with the one
    the float angles of ``ex`` give, like with like.  What is returned is built from
    the decimals instead: the rotation accurate to about an ulp (:func:`rotation_matrix`;
    yourdfpy's is off by |angle|·u, 7.6e-7 for an angle of 1e10), the translation the
    floats of the decimals."""
    a = _origin(m, what)
    want = np.eye(4)
    want[:3, :3] = _rpy_matrix(tuple(float(v) for v in ex.rpy))
    want[:3, 3] = [float(v) for v in ex.xyz]
    if not np.allclose(a, want, rtol=0.0, atol=1e-9 * (1.0 + float(np.max(np.abs(want))))):
        raise URDFError(f"{what}: <origin> reads differently twice (xyz/rpy unclear)")
    out = np.eye(4)
    out[:3, :3] = rotation_matrix(ex.rpy)
    out[:3, 3] = want[:3, 3]
    return out


def _rpy_matrix(rpy: tuple[float, ...]) -> FloatArray:
    """R = Rz(yaw) · Ry(pitch) · Rx(roll)."""
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = (math.cos(r), math.sin(r), math.cos(p), math.sin(p),
                              math.cos(y), math.sin(y))
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


def _parse(data: bytes, where: str) -> Any:
    import logging

    try:
        import yourdfpy  # type: ignore[import-untyped]
    except ImportError:
        raise URDFError(f"{where}: URDF arms need the optional extra: "
                        "pip install 'graspcert[urdf]'") from None

    log = logging.getLogger("yourdfpy")
    level = log.level
    log.setLevel(logging.CRITICAL)  # its recovery notes are not ours to print
    try:
        with np.errstate(all="ignore"):  # an inf or NaN origin: refused below, quietly
            urdf = yourdfpy.URDF.load(io.BytesIO(data), build_scene_graph=False,
                                      build_collision_scene_graph=False, load_meshes=False,
                                      load_collision_meshes=False)
    except Exception as exc:  # yourdfpy raises whatever its parsing meets
        msg = " ".join(str(exc).split()) or type(exc).__name__
        raise URDFError(f"{where}: not a readable URDF ({msg})") from None
    finally:
        log.setLevel(level)
    return urdf.robot


def _finite(values: Any, what: str, count: int) -> FloatArray:
    a = np.asarray(values, dtype=np.float64).reshape(-1)
    if a.shape != (count,) or not np.all(np.isfinite(a)):
        raise URDFError(f"{what}: expected {count} finite numbers")
    return a


def _origin(m: Any, what: str) -> FloatArray:
    if m is None:
        return np.eye(4)
    a = np.asarray(m, dtype=np.float64)
    if a.shape != (4, 4) or not np.all(np.isfinite(a)):
        raise URDFError(f"{what}: <origin> needs finite xyz and rpy (3 numbers each)")
    return a


def _build(robot: Any, base: str, tip: str, fixed: dict[str, float], where: str,
           origins: _Origins, meshes: MeshSource | None = None) -> UrdfArm:
    links = {lk.name: lk for lk in robot.links}
    if len(links) != len(robot.links):
        raise URDFError(f"{where}: two links share a name")
    joints = {j.name: j for j in robot.joints}
    if len(joints) != len(robot.joints):
        raise URDFError(f"{where}: two joints share a name")
    parent_joint: dict[str, Any] = {}
    children: dict[str, list[Any]] = {name: [] for name in links}
    for j in robot.joints:
        if j.type not in KNOWN_TYPES:
            raise URDFError(f"joint {j.name!r}: unknown type {j.type!r}")
        for end in (j.parent, j.child):
            if end not in links:
                raise URDFError(f"joint {j.name!r}: no link named {end!r}")
        if j.child in parent_joint:
            raise URDFError(f"link {j.child!r} is the child of two joints "
                            f"({parent_joint[j.child].name!r}, {j.name!r})")
        parent_joint[j.child] = j
        children[j.parent].append(j)
    for end, what in ((base, "base"), (tip, "tip")):
        if end not in links:
            raise URDFError(f"{what}: no link named {end!r} in {where}")

    # the chain: walk up from tip to base
    path: list[Any] = []
    at, seen = tip, {tip}
    while at != base:
        j = parent_joint.get(at)
        if j is None:
            raise URDFError(f"tip {tip!r} is not below base {base!r}")
        path.append(j)
        at = j.parent
        if at in seen:
            raise URDFError(f"the joints above {tip!r} form a cycle")
        seen.add(at)
    path.reverse()
    chain: list[ChainJoint] = []
    column: dict[str, int] = {}
    for j in path:
        if j.type == "fixed":
            continue
        if j.type not in ACTUATED:
            raise URDFError(f"joint {j.name!r} on the chain is {j.type}; only revolute, "
                            "continuous, prismatic and fixed joints are supported")
        if j.mimic is not None:
            raise URDFError(f"joint {j.name!r} on the chain from {base!r} to {tip!r} is a "
                            f"mimic joint (of {j.mimic.joint!r}); mimic joints on the chain "
                            "are not supported")
        column[j.name] = len(chain)
        chain.append(ChainJoint(j.name, j.type, _axis(j), _limits(j)))
    if not chain:
        raise URDFError(f"the chain from {base!r} to {tip!r} has no actuated joint")

    for name, value in fixed.items():
        j = joints.get(name)
        what = f"fixed_joints: {name!r}"
        if j is None:
            raise URDFError(f"{what}: no joint of that name")
        if name in column:
            raise URDFError(f"{what} is a joint of the chain; only joints off the chain "
                            "can be held")
        if j.type not in ACTUATED:
            raise URDFError(f"{what} is a {j.type} joint; only revolute, continuous and "
                            "prismatic joints can be held")
        v = float(value)
        if not math.isfinite(v):
            raise URDFError(f"{what}: expected a finite number, got {value!r}")
        lim = _limits(j)
        if lim is not None and not lim[0] <= v <= lim[1]:
            raise URDFError(f"{what}: {v} is outside the joint's limits [{lim[0]}, {lim[1]}]")

    # an actuated joint's value as offset + scale * q[column] (column -1: a constant),
    # in floats and in the decimals (memo_q: scale, offset)
    memo: dict[str, tuple[int, float, float]] = {}
    memo_q: dict[str, tuple[Fraction, Fraction]] = {}

    def value_of(name: str, stack: tuple[str, ...] = ()) -> tuple[int, float, float]:
        if name in memo:
            return memo[name]
        if name in stack:
            raise URDFError(f"joint {name!r}: its mimic rules form a cycle")
        j = joints.get(name)
        if j is None:
            raise URDFError(f"joint {stack[-1]!r} mimics {name!r}, which is no joint")
        if j.type not in ACTUATED:
            raise URDFError(f"joint {stack[-1]!r} mimics {name!r}, a {j.type} joint")
        if name in column:
            got: tuple[int, float, float] = (column[name], 1.0, 0.0)
            memo_q[name] = (Fraction(1), Fraction(0))
        elif name in fixed:
            got = (-1, 0.0, float(fixed[name]))
            memo_q[name] = (Fraction(0), _dec(float(fixed[name])))
        elif j.mimic is not None:
            what = f"joint {name!r}: <mimic>"
            mult = float(_finite(j.mimic.multiplier if j.mimic.multiplier is not None
                                 else 1.0, what, 1)[0])
            off = float(_finite(j.mimic.offset if j.mimic.offset is not None else 0.0,
                                what, 1)[0])
            col, s, o = value_of(j.mimic.joint, (*stack, name))
            got = (col, mult * s, mult * o + off) if col >= 0 else (-1, 0.0, mult * o + off)
            sq, oq = memo_q[j.mimic.joint]
            mq, fq = _dec(mult), _dec(off)
            memo_q[name] = (mq * sq if col >= 0 else Fraction(0), mq * oq + fq)
            if max(abs(memo_q[name][0]), abs(memo_q[name][1])) > MIMIC_LIMIT:
                raise URDFError(f"joint {name!r}: its value through <mimic> is beyond the "
                                "numbers judged (|multiplier| or |offset| above 1e300)")
        else:
            got = (-1, 0.0, 0.0)
            memo_q[name] = (Fraction(0), Fraction(0))
        memo[name] = got
        return got

    # the body: the tree below base, parents before children (joints in file order)
    order: list[str] = [base]
    index = {base: 0}
    steps: list[LinkStep] = [LinkStep(-1, np.eye(4), "none", np.zeros(3), -1, 0.0, 0.0)]
    joint_origins, coll_origins = origins
    after = {base: 0}
    held: dict[str, float] = {}
    k = 0
    while k < len(order):
        for j in children[order[k]]:
            if j.child in index:
                raise URDFError(f"the joints below {base!r} form a cycle")
            ex = joint_origins.get(j.name, ExactOrigin())
            origin = _origin_checked(j.origin, ex, f"joint {j.name!r}")
            if j.type == "fixed":
                step = LinkStep(index[j.parent], origin, "none", np.zeros(3), -1, 0.0, 0.0, ex)
            elif j.type in ACTUATED:
                col, s, o = value_of(j.name)
                if col < 0 and j.name not in column:
                    held[j.name] = o
                kind = "slide" if j.type == "prismatic" else "rotate"
                sq, oq = memo_q[j.name]
                step = LinkStep(index[j.parent], origin, kind, np.array(_axis(j)), col, s, o,
                             ex, _raw_axis(j), sq, oq)
            else:
                raise URDFError(f"joint {j.name!r} below {base!r} is {j.type}; only "
                                "revolute, continuous, prismatic and fixed joints are "
                                "supported")
            index[j.child] = len(order)
            order.append(j.child)
            steps.append(step)
            after[j.child] = after[j.parent] + (1 if j.name in column else 0)
        k += 1

    prims: list[Primitive] = []
    prim_link: list[int] = []
    prim_origin: list[FloatArray] = []
    prim_exact: list[ExactOrigin] = []
    files: dict[str, bytes] = {}
    read: dict[tuple[str, tuple[float, ...]], Mesh] = {}
    for lk in robot.links:  # file order
        if lk.name not in index:
            continue
        for i, c in enumerate(lk.collisions or ()):
            g = c.geometry
            if g is not None and g.mesh is not None:
                try:
                    uri, scale = mesh_element(g)
                    if meshes is None:
                        raise MeshError(f"mesh {uri!r}: no folder to find it from (the "
                                        "URDF was given as text)")
                    if uri not in files:
                        try:
                            files[uri] = meshes(uri)
                        except (MeshError, URDFError) as e:
                            raise MeshError(f"mesh {e}") from None
                    if (uri, scale) not in read:
                        read[(uri, scale)] = closed_mesh(uri, files[uri], scale)
                except MeshError as e:
                    raise URDFError(f"link {lk.name!r}: {e}") from None
                prims.append(Primitive(lk.name, i, "mesh", scale, after[lk.name], uri,
                                       read[(uri, scale)]))
            else:
                shape, size = _geometry(lk.name, g)
                prims.append(Primitive(lk.name, i, shape, size, after[lk.name]))
            prim_link.append(index[lk.name])
            ex = coll_origins.get((lk.name, i), ExactOrigin())
            prim_exact.append(ex)
            prim_origin.append(_origin_checked(c.origin, ex, f"link {lk.name!r}: <collision>"))
    return UrdfArm(
        robot=str(robot.name), base=base, tip=tip, joints=tuple(chain), links=tuple(order),
        primitives=tuple(prims), held=held, _steps=tuple(steps),
        _prim_link=tuple(prim_link),
        _prim_origin=np.array(prim_origin).reshape(len(prims), 4, 4),
        _prim_exact=tuple(prim_exact), mesh_files=files)


def _axis(j: Any) -> tuple[float, float, float]:
    """The unit axis of a joint, from its decimals (:func:`unit_axis`)."""
    u = unit_axis(_raw_axis(j), f"joint {j.name!r}: <axis>")
    return (float(u[0]), float(u[1]), float(u[2]))


def _raw_axis(j: Any) -> Exact3:
    """The ``<axis>`` decimals as written (default 1 0 0), not normalised."""
    a = _finite(j.axis if j.axis is not None else (1.0, 0.0, 0.0),
                f"joint {j.name!r}: <axis>", 3)
    return (_dec(a[0]), _dec(a[1]), _dec(a[2]))


def _limits(j: Any) -> tuple[float, float] | None:
    if j.type == "continuous":
        return None
    if j.limit is None:
        raise URDFError(f"joint {j.name!r}: a {j.type} joint needs a <limit>")
    what = f"joint {j.name!r}: <limit>"
    lo = float(_finite(j.limit.lower if j.limit.lower is not None else 0.0, what, 1)[0])
    hi = float(_finite(j.limit.upper if j.limit.upper is not None else 0.0, what, 1)[0])
    if lo > hi:
        raise URDFError(f"{what}: lower {lo} is above upper {hi}")
    return (lo, hi)


def _geometry(link: str, g: Any) -> tuple[Shape, tuple[float, ...]]:
    found: list[tuple[Shape, tuple[float, ...]]] = []
    if g is not None and g.sphere is not None:
        found.append(("sphere", (g.sphere.radius,)))
    if g is not None and g.box is not None:
        found.append(("box", tuple(np.asarray(g.box.size, dtype=np.float64).reshape(-1))))
    if g is not None and g.cylinder is not None:
        found.append(("cylinder", (g.cylinder.radius, g.cylinder.length)))
    if len(found) != 1:
        raise URDFError(f"link {link!r}: a <collision> needs one sphere, box, cylinder or mesh")
    shape, raw = found[0]
    size = _finite(raw, f"link {link!r}: <{shape}>", 3 if shape == "box" else len(raw))
    if not np.all(size > 0):
        raise URDFError(f"link {link!r}: <{shape}> sizes must be positive")
    return shape, tuple(float(v) for v in size)

