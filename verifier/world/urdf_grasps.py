"""B_T of an object target in a ``urdf`` world, without a full scan (docs/spatial.md,
"B_T without a full scan"; invariant 11, ``grasp-missing``): the pruned walk over joint
prefixes, the verifier's own (the producer walks with its own code).
"""

from __future__ import annotations

import numpy as np

from graspcert.verifier.lattice import Lattice
from graspcert.verifier.world.common import TINY, Floats, IntRows, to_float
from graspcert.verifier.world.urdf import SpatialWorld, Vec3
from graspcert.verifier.world.urdf_reader import turns

WALK_CHUNK = 1 << 15  # candidate points per block of the grasp walk


def _balls(chain: list[tuple[Floats, Floats, str, Floats, Floats, Floats, Floats]],
           values: list[Floats], m: float) -> tuple[list[Floats], list[float]]:
    """The balls of the walk, from the tip back (docs/spatial.md, "B_T without a full
    scan"): per chain joint j, ``ahead[j]``, the point the walk looks at from joint j's
    child frame (the centre of joint j+1's ball; the tool point for the last joint;
    ``ahead[n]``: c_0 in joint 0's parent frame),
    and ``radius[j]`` = ρ_j (``radius[n]`` = 0): for every value of joints j … n−1 the
    tool point lies within ρ_j of the centre c_j of joint j's ball, in joint j's frame
    (before its motion).

    With x the point ahead of joint j and Y(v) its place in joint j's frame after the
    motion by each lattice value v (a turn about the unit axis, or a slide along it),
    c_j is the mean of the Y(v) and

        ρ_j = (max_v |Y(v) − c_j| + ρ_{j+1})·(1 + 2⁻³⁰) + m + TINY.

    Why: the tool point is M_j(v)·G_j·τ with τ within ρ_{j+1} of c_{j+1} (induction;
    the exact motions are rigid), so within ρ_{j+1} of the exact Y(v), and the float
    Y(v) is within the float error of a point of the arm formed through these
    factors (verifier.world.urdf_bound, facts 4 and 7: below the world's bound E,
    summed over all j too; |c_j| ≤ max |Y(v)|, a mean) of the exact one; ``m`` (the
    grasp margin, at least 4 E) covers it at every joint, the factor 1 + 2⁻³⁰ the
    rounding of the norms and sums, TINY underflow.  A value that is inf or NaN
    makes ρ_j NaN, which drops nothing."""
    n = len(chain)
    ahead: list[Floats] = [np.zeros(3)] * n
    radius = [0.0] * (n + 1)
    x = chain[n - 1][6]
    with np.errstate(all="ignore"):
        for j in range(n - 1, -1, -1):
            o_rot, o_pos, moves, u, _, _, _ = chain[j]
            ahead[j] = x
            if moves == "turn":
                y = turns(u, values[j]) @ x
            else:
                y = x[None, :] + values[j][:, None] * u[None, :]
            c = np.mean(y, axis=0)
            far = float(np.max(np.linalg.norm(y - c, axis=1)))
            radius[j] = (far + radius[j + 1]) * (1.0 + 2.0 ** -30) + m + TINY
            x = o_rot @ c + o_pos  # c_j in joint j's parent frame
            if j > 0:
                x = chain[j - 1][4] @ x + chain[j - 1][5]
    return [*ahead, x], radius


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


def _steps(chain: list[tuple[Floats, Floats, str, Floats, Floats, Floats, Floats]],
           values: list[Floats]) -> list[tuple[Floats, Floats]]:
    """Per chain joint j < n-1 and lattice value v: joint j+1's frame in joint j's frame
    (before its motion), the motion by v, then G_j, then joint j+1's origin: rotations
    (points, 3, 3) and translations (points, 3), built once for all prefixes.  A
    prefix's frame F then steps to F·step(v): a product of the chain's factors in
    another order, which fact 4 of verifier.world.urdf_bound allows (its bound holds
    for any order); a translation meets at most three matrix-vector products on the way
    (G_j, the motion, F), each a product of fact 4 too (a float matrix-vector product
    is the exact product by a matrix within γ3 of it, relative, entrywise: less than
    fact 4's G), within the products that bound counts per point."""
    out = []
    for j in range(len(chain) - 1):
        _, _, moves, u, g_rot, g_pos, _ = chain[j]
        o_rot, o_pos = chain[j + 1][0], chain[j + 1][1]
        k_rot, k_pos = g_rot @ o_rot, g_rot @ o_pos + g_pos  # joint j+1 in j's child
        if moves == "turn":
            t = turns(u, values[j])
            out.append((t @ k_rot, t @ k_pos))
        else:
            out.append((np.broadcast_to(k_rot, (len(values[j]), 3, 3)),
                        k_pos[None, :] + values[j][:, None] * u[None, :]))
    return out


def grasp_walk(world: SpatialWorld, lattice: Lattice, obj: Vec3, tol: float,
               tally: dict[str, int] | None = None) -> tuple[IntRows, IntRows]:
    """B_T by the pruned prefix walk (docs/spatial.md, "B_T without a full scan").

    Returns the flat row-major codes, increasing, of the configurations whose tool
    point is within ``tol`` of ``obj`` exactly, and of those possibly within it (the
    same plus any undecided).  With joints 0..j-1 fixed, joint j's frame F is fixed,
    and the tool point lies within ρ_j of F·c_j for every value of the joints from j
    on (:func:`_balls`); the prefix is dropped when |P - obj| > ρ_j + tol + the grasp
    margin, P the float F·c_j (the margin: P's float error, below E as for any point
    the walk forms, verifier.world.urdf_bound fact 7, |c_j| being at most the reach
    from joint j, and the distance's rounding).  The walk computes P for every value
    of the previous joint at once, as A + B cos v + C sin v (Rodrigues' formula on the
    constant vector to P, ``ahead``; a slide: A + v B), and builds full frames only for
    the prefixes that survive; the last joint yields the tool points, judged as
    :meth:`SpatialWorld.grasp_verdicts` judges them.  Blocks of at most WALK_CHUNK
    candidates are walked depth first (each joint gathers the prefixes offered to it
    into such blocks before expanding them), so memory stays bounded and the codes
    come out in lexicographic order.  ``tally``, if given, counts the (prefix,
    value) candidates measured before the last joint (``candidates``) and the full
    configurations judged (``full``), for benchmarks.
    """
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
    ahead, radius = _balls(chain, values, m)
    with np.errstate(all="ignore"):
        steps = _steps(chain, values)
    sure: list[IntRows] = []
    maybe: list[IntRows] = []

    def finish(gaps: Floats, codes: IntRows) -> None:
        if tally is not None:
            tally["full"] = tally.get("full", 0) + len(codes)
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
        if len(parts) == 1:
            rot, pos, codes = parts[0]
        else:
            rot = np.concatenate([p[0] for p in parts])
            pos = np.concatenate([p[1] for p in parts])
            codes = np.concatenate([p[2] for p in parts])
        block = max(1, WALK_CHUNK // lattice.points[j])
        for lo in range(0, len(codes), block):
            walk(j, rot[lo:lo + block], pos[lo:lo + block], codes[lo:lo + block])

    def walk(j: int, jr: Floats, jp: Floats, codes: IntRows) -> None:
        """Rows: joint j's frames (before its motion); P_j was kept by the caller.
        The gaps |P - obj| are formed per coordinate, P - obj as (A - obj) + B cos v +
        C sin v: the same float operations as before the subtraction, in another
        order, so the same few-ulp rounding of numbers below 4 S (plus |obj|), far
        inside the margin's ROUNDING term; the norm is sqrt(x² + y² + z²) as
        np.linalg.norm forms it."""
        u, nxt = chain[j][3], ahead[j]
        turn = chain[j][2] == "turn"
        if turn:
            along = u * float(u @ nxt)
            a = jp + jr @ along - target
            b = jr @ (nxt - along)
            c = jr @ np.cross(u, nxt)
        else:
            a = jp + jr @ nxt - target
            b = jr @ u
        gaps = np.zeros((len(codes), lattice.points[j]))  # (rows, points)
        for i in range(3):  # in place: (b_i cos v + a_i) + c_i sin v, squared, summed
            x = np.multiply.outer(b[:, i], trig[j][0] if turn else values[j])
            x += a[:, i, None]
            if turn:
                x += np.multiply.outer(c[:, i], trig[j][1])
            x *= x
            gaps += x
        np.sqrt(gaps, out=gaps)
        count = lattice.points[j]
        if j == n - 1:
            sub = codes[:, None] * count + np.arange(count, dtype=np.int64)[None, :]
            finish(gaps.ravel(), sub.ravel())
            return
        if tally is not None:
            tally["candidates"] = tally.get("candidates", 0) + gaps.size
        r, k = np.nonzero(~(gaps > radius[j + 1] + tol + m))  # NaN: kept
        if len(r) == 0:
            return
        s_rot, s_pos = steps[j]
        f = jr[r]
        offer(j + 1, f @ s_rot[k], jp[r] + (f @ s_pos[k][:, :, None])[:, :, 0],
              codes[r] * count + k)

    with np.errstate(all="ignore"):  # inf or NaN: kept
        p0 = head[1] + head[0] @ ahead[n]
        out_of_reach = bool(np.linalg.norm(p0 - target) > radius[0] + tol + m)
    if out_of_reach and np.isfinite(p0).all():
        empty = np.zeros(0, dtype=np.int64)
        return empty, empty
    o_rot, o_pos = chain[0][0], chain[0][1]
    with np.errstate(all="ignore"):  # a step beyond float64: inf, which settles nothing
        offer(0, (head[0] @ o_rot)[None, :, :], (head[1] + head[0] @ o_pos)[None, :],
              np.zeros(1, dtype=np.int64))
        for j in range(n):  # shallow first: a flush feeds the joints below it
            flush(j)
    empty = np.zeros(0, dtype=np.int64)
    return (np.concatenate(sure) if sure else empty, np.concatenate(maybe) if maybe else empty)
