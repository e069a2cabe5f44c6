"""B_T of an object target in a ``urdf`` world, without a full scan (docs/spatial.md,
"B_T without a full scan"; invariant 11, ``grasp-missing``): the pruned walk over joint
prefixes, the verifier's own (the producer walks with its own code).
"""

from __future__ import annotations

import math

import numpy as np

from graspcert.verifier.lattice import Lattice
from graspcert.verifier.world.common import Floats, IntRows, to_float
from graspcert.verifier.world.urdf import SpatialWorld, Vec3
from graspcert.verifier.world.urdf_reader import turns

WALK_CHUNK = 1 << 15  # candidate points per block of the grasp walk




def _reaches(world: SpatialWorld) -> list[float]:
    """R_k per chain joint k (0-based: joints 0..k-1 fixed): the lengths of every
    translation from joint k's frame to the tool point, plus the largest |value| of
    every prismatic joint from k on (docs/spatial.md), rounded up."""
    arm, lat = world.arm, world.lattice
    out = [0.0] * lat.n
    acc = float(np.linalg.norm(world.tool))
    slides = 0.0
    path = arm.path
    for pos in range(len(path) - 1, 0, -1):
        ex = arm.exact_links[path[pos]]
        if ex.source >= 0:
            j = ex.source
            if ex.moves == "slide":
                slides += max(abs(lat.lower[j]), abs(lat.upper[j]))
            out[j] = (acc + slides) * (1 + 1e-12)
        acc += math.hypot(*(float(x) for x in ex.xyz))
    return out


def _compose(a: tuple[Floats, Floats], rot: Floats, pos: Floats) -> tuple[Floats, Floats]:
    """The frame a · (rot, pos), one frame (3, 3), (3,)."""
    return a[0] @ rot, a[0] @ pos + a[1]


def _chain(world: SpatialWorld) -> tuple[tuple[Floats, Floats], list[tuple[Floats, Floats, str,
                                                                        Floats, Floats,
                                                                        Floats, Floats]]]:
    """The path from base to the tool point as constants between chain joints.

    Returns the frame of joint 0's parent in the base frame, and per chain joint j:
    its origin (rotation, translation), motion and unit axis, the fixed frame G from
    its child to joint j+1's parent, and ``nxt``: the point the walk looks at next
    (joint j+1's origin, or for the last joint the tool point) in j's child frame."""
    arm = world.arm
    frame = (np.eye(3), np.zeros(3))
    head: tuple[Floats, Floats] | None = None
    joints: list[tuple[Floats, Floats, str, Floats]] = []
    fixed: list[tuple[Floats, Floats]] = []
    for i in arm.path[1:]:
        rot, pos, moves, axis = arm.motion(i)
        if arm.exact_links[i].source < 0:
            frame = _compose(frame, rot, pos)
            continue
        if head is None:
            head = frame
        else:
            fixed.append(frame)
        joints.append((rot, pos, moves, axis))
        frame = (np.eye(3), np.zeros(3))
    fixed.append(frame)
    assert head is not None  # the chain has an actuated joint (verifier.world.urdf_reader)
    out = []
    for j, (rot, pos, moves, axis) in enumerate(joints):
        g = fixed[j]
        later = joints[j + 1][1] if j + 1 < len(joints) else world.tool
        out.append((rot, pos, moves, axis, g[0], g[1], g[0] @ later + g[1]))
    return head, out


def _child(rot: Floats, pos: Floats, moves: str, u: Floats,
           v: Floats) -> tuple[Floats, Floats]:
    """The child frames of joint frames (rot, pos) moved by values v."""
    if moves == "turn":
        return rot @ turns(u, v), pos
    return rot, pos + v[:, None] * (rot @ u)


def grasp_walk(world: SpatialWorld, lattice: Lattice, obj: Vec3,
               tol: float) -> tuple[IntRows, IntRows]:
    """B_T by the pruned prefix walk (docs/spatial.md, "B_T without a full scan").

    Returns the flat row-major codes, increasing, of the configurations whose tool
    point is within ``tol`` of ``obj`` exactly, and of those possibly within it (the
    same plus any undecided).  With joints 0..j-1 fixed, the origin P of joint j's
    frame is fixed; a prefix is dropped when |P - obj| > R_j + tol + the grasp margin
    (the float error of P and of the distance).  The walk computes P for every value
    of the previous joint at once, as A + B cos v + C sin v (Rodrigues' formula on the
    constant vector to P; a slide: A + v B), and builds full frames only for the
    prefixes that survive; the last joint yields the tool points, judged as
    :meth:`SpatialWorld.grasp_verdicts` judges them.  Blocks of at most WALK_CHUNK
    candidates are walked depth first (each joint gathers the prefixes offered to it
    into such blocks before expanding them), so memory stays bounded and the codes
    come out in lexicographic order.
    """
    reach = _reaches(world)
    m = world.grasp_margin(obj, tol)
    target = np.array(obj, dtype=np.float64)
    n = lattice.n
    dims = np.array(lattice.points, dtype=np.int64)
    strides = np.ones(n, dtype=np.int64)
    for i in range(n - 2, -1, -1):
        strides[i] = strides[i + 1] * dims[i + 1]
    with np.errstate(all="ignore"):  # a step beyond float64: inf, which settles nothing
        values = [float(lattice.lower[j]) + np.arange(lattice.points[j], dtype=np.float64)
                  * to_float(lattice.steps[j]) for j in range(n)]
        trig = [(np.cos(v), np.sin(v)) for v in values]
    head, chain = _chain(world)
    sure: list[IntRows] = []
    maybe: list[IntRows] = []

    def finish(points: Floats, codes: IntRows) -> None:
        gaps = np.linalg.norm(points - target, axis=1)
        yes = gaps <= tol - m
        near = ~yes & ~(gaps > tol + m)  # NaN: near
        verdict = yes.astype(np.int8)
        if near.any():
            rows = (codes[near][:, None] // strides[None, :]) % dims[None, :]
            verdict[near] = world.grasp_verdicts(rows, obj, tol)
        sure.append(codes[verdict == 1])
        maybe.append(codes[verdict >= 1])

    # prefixes waiting at each joint, in lexicographic order: a joint's rows are
    # gathered into blocks of about WALK_CHUNK candidates before they are expanded, so that
    # the few survivors of many small expansions do not each cost a numpy round
    waiting: list[list[tuple[Floats, Floats, IntRows]]] = [[] for _ in range(n)]
    held = [0] * n

    def offer(j: int, rot: Floats, pos: Floats, codes: IntRows) -> None:
        waiting[j].append((rot, pos, codes))
        held[j] += len(codes)
        if held[j] * lattice.points[j] >= WALK_CHUNK:
            flush(j)

    def flush(j: int) -> None:
        if not waiting[j]:
            return
        parts, waiting[j], held[j] = waiting[j], [], 0
        rot = np.concatenate([p[0] for p in parts])
        pos = np.concatenate([p[1] for p in parts])
        codes = np.concatenate([p[2] for p in parts])
        block = max(1, WALK_CHUNK // lattice.points[j])
        for lo in range(0, len(codes), block):
            walk(j, rot[lo:lo + block], pos[lo:lo + block], codes[lo:lo + block])

    def walk(j: int, rot: Floats, pos: Floats, codes: IntRows) -> None:
        """Rows: the frames of joint j's parent; P_j was kept by the caller."""
        o_rot, o_pos, moves, u, g_rot, g_pos, nxt = chain[j]
        jr = rot @ o_rot  # joint j's frame
        jp = pos + rot @ o_pos
        if moves == "turn":
            along = u * float(u @ nxt)
            a = jp + jr @ along
            b = jr @ (nxt - along)
            c = jr @ np.cross(u, nxt)
            cos, sin = trig[j]
            pts = a[:, None, :] + cos[None, :, None] * b[:, None, :] \
                + sin[None, :, None] * c[:, None, :]
        else:
            a = jp + jr @ nxt
            b = jr @ u
            pts = a[:, None, :] + values[j][None, :, None] * b[:, None, :]
        count = lattice.points[j]
        sub = (codes[:, None] * count + np.arange(count, dtype=np.int64)[None, :])
        if j == n - 1:
            finish(pts.reshape(-1, 3), sub.ravel())
            return
        with np.errstate(invalid="ignore"):
            keep = ~(np.linalg.norm(pts - target, axis=2) > reach[j + 1] + tol + m)
        r, k = np.nonzero(keep)
        if len(r) == 0:
            return
        nr, npos = _child(jr[r], jp[r], moves, u, values[j][k])
        offer(j + 1, nr @ g_rot, npos + nr @ g_pos, sub[r, k])

    p0 = head[1] + head[0] @ chain[0][1]
    if np.linalg.norm(p0 - target) > reach[0] + tol + m and np.isfinite(p0).all():
        empty = np.zeros(0, dtype=np.int64)
        return empty, empty
    offer(0, head[0][None, :, :], head[1][None, :], np.zeros(1, dtype=np.int64))
    for j in range(n):  # shallow first: a flush feeds the joints below it
        flush(j)
    empty = np.zeros(0, dtype=np.int64)
    return (np.concatenate(sure) if sure else empty, np.concatenate(maybe) if maybe else empty)
