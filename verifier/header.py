"""The header's checks: what the run starts from is what the scenario says.

Invariants 1-3 as they bear on the header line (docs/invariants.md): the adjacency
limit (``format``: ``header-adjacency``), q0 and B_T in X (``bounds``: ``header``),
the stencil is exactly the sensor ball (``sensor``: ``stencil``, ``stencil-moves``),
q0 is the lattice point of ``start.q`` (``header-q0``) and B_T is the list the
scenario's targets spec forms (``header-targets``).  Like the kernel's checks, each
yields :class:`~graspcert.verifier.kernel.Bad` values against the start state and writes
nothing.  Ground truth's header part (q0 free, the object's grasps) is in
:mod:`graspcert.verifier.truth`.
"""

from __future__ import annotations

import bisect
import itertools
import math
from collections.abc import Iterator, Sequence
from typing import TypeVar

import numpy as np

from graspcert.verifier.kernel import Bad, State
from graspcert.verifier.lattice import Ball, IntRows, Lattice, Point, exact
from graspcert.verifier.records import SNAP, Header
from graspcert.verifier.text import fmt

_T = TypeVar("_T")

MAX_TABLE = 1 << 24  # ball_gap: the most points of the reach's box it keeps a byte for
MAX_HALF = 1 << 20  # ball_size: the most points of each half of the reach's box it lists
MAX_FULL_MOVES = 200_000  # full adjacency: the most moves (3^n - 1) the verifier builds

# header faults after which every event check would be measured against the wrong thing
ENDS_SEMANTICS = frozenset({"header-adjacency", "stencil", "stencil-moves"})


def check_header(st: State) -> Iterator[Bad]:
    """The header against X, the sensor ball, ``start.q`` and the targets spec.

    A violation whose check is in ENDS_SEMANTICS makes the header unusable for the
    events: the driver then stops the semantic checks (the header is still checked in
    full).
    """
    hdr, lat = st.hdr, st.lat
    moves = 3**lat.n - 1
    if lat.adjacency == "full" and moves > MAX_FULL_MOVES:
        yield Bad("format", None, f"header: scenario.space.adjacency: full adjacency in "
                  f"{lat.n} joints has 3^{lat.n} - 1 = {moves:,} moves, more than this "
                  f"verifier's limit of {MAX_FULL_MOVES:,} (at most 11 joints)", None,
                  "header-adjacency")
    for label, pts in (("q0", [hdr.q0]), ("targets", list(hdr.targets))):
        for p in pts:
            if not lat.inside(p):
                yield Bad("bounds", None, f"header.{label}: {fmt(p)} is outside X "
                          f"(0 <= k_i < {list(lat.points)})", p, "header")
                break
    yield from check_stencil(st)
    for i, q in enumerate(hdr.start_q):
        if abs(lat.value(i, hdr.q0[i]) - exact(q)) > SNAP * lat.steps[i]:
            yield Bad("format", None, f"header.q0: {fmt(hdr.q0)} is not the lattice point of "
                      f"scenario.start.q (joint {i})", hdr.q0, "header-q0")
            break
    yield from check_header_targets(st)


def check_stencil(st: State) -> Iterator[Bad]:
    """Invariant 3 "sensor", header part: the stencil is exactly the lattice's r-ball.

    Preliminary condition 6 (Y(q) is the r-ball) made exact (``stencil``), and the
    proof's use of the blocked point, which must lie in Y of the stop: every adjacency
    move is in Y (``stencil-moves``).
    """
    hdr, ball = st.hdr, st.ball
    # the kernel's stencil rows keep the offsets with every |d_i| < points_i: all of them?
    rows = st.codes.stencil if len(st.codes.stencil) == len(hdr.stencil) else None
    outside = ([d for d in hdr.stencil if not ball.contains(d)] if rows is None else
               [hdr.stencil[i] for i in np.flatnonzero(~ball.holds(rows)).tolist()])
    if outside:
        yield Bad("sensor", None, f"header.stencil: offset {list(outside[0])} lies outside the "
                  f"ball of radius {hdr.radius:g} within the lattice ({len(outside)} such)",
                  None, "stencil")
        return
    # distinct (a set), all in the ball: the whole ball iff as many as the ball holds
    size = ball_size(ball)
    miss = None if size == len(hdr.stencil) else ball_gap(ball, hdr.stencil, rows)
    if miss is not None:
        yield Bad("sensor", None, f"header.stencil: not the whole ball of radius "
                  f"{hdr.radius:g} ({len(hdr.stencil)} offsets: offset {list(miss)} is "
                  "missing)", None, "stencil")
    n = st.lat.n
    if st.lat.adjacency == "axis":  # the longest moves: each axis's own
        longest = [tuple(d if j == i else 0 for j in range(n))
                   for i in range(n) for d in (-1, 1)]
    else:  # every move lies inside the ball iff the diagonals do (the ball is convex)
        longest = [tuple(1 if j == i else -1 for j in range(n)) for i in range(n)]
        longest += [(1,) * n, (-1,) * n]
    far = [m for m in longest if not ball.contains(m) or m not in st.stencil]
    if far:
        yield Bad("sensor", None, f"header.stencil: the adjacency move {list(far[0])} is not in "
                  "the sensor ball (the blocked next point must be sensed)", None,
                  "stencil-moves")


def ball_size(ball: Ball) -> int | None:
    """The number of offsets in the ball, exactly, by meeting in the middle: the axes
    split in two, the sums of (d_i * scale_i)^2 over each half's box listed, and for
    each sum of the first half the second half's sums within r^2 of it counted (a
    binary search in them, sorted); Python integers throughout.  None when a half's
    box passes MAX_HALF points (then :func:`ball_gap` decides)."""
    reach = ball.reach()
    sides = [2 * r + 1 for r in reach]
    cut = min(range(len(sides) + 1), key=lambda k: max(math.prod(sides[:k]),
                                                       math.prod(sides[k:])))
    if max(math.prod(sides[:cut]), math.prod(sides[cut:])) > MAX_HALF:
        return None
    squares = [[(d * s) ** 2 for d in range(-r, r + 1)]
               for r, s in zip(reach, ball.scale, strict=True)]

    def sums(axes: list[list[int]]) -> list[int]:
        out = [0]
        for q in axes:
            out = [x + y for x in out for y in q]
        return out

    r2, right = ball.radius ** 2, sorted(sums(squares[cut:]))
    return sum(bisect.bisect_right(right, r2 - x) for x in sums(squares[:cut]))


def ball_gap(ball: Ball, offsets: Sequence[Point], rows: IntRows | None = None) -> Point | None:
    """An offset of the ball missing from ``offsets`` (all in the ball), or None when
    they are the whole ball: a local check, no enumeration.

    The ball holds 0 and, with d, every point nearer 0 on an axis; so a set S with 0
    is the whole ball iff every outward neighbour (one axis one step away from 0,
    both ways where d_i = 0) of a point of S that lies in the ball is in S: a ball
    point t is reached from 0 by outward steps through points no farther out than
    t on any axis, all in the ball.  Membership: a byte per point of the reach's box
    (the outward neighbours as that table shifted one step along each axis), or tuples
    where the box passes MAX_TABLE points.
    """
    n = len(ball.scale)
    if (0,) * n not in offsets:
        return (0,) * n
    reach = np.array(ball.reach(), dtype=np.int64)
    d = rows if rows is not None else np.fromiter(
        itertools.chain.from_iterable(offsets), dtype=np.int64,
        count=len(offsets) * n).reshape(-1, n)  # ``offsets`` as rows
    side = (2 * reach + 1).tolist()
    if math.prod(side) <= MAX_TABLE:  # a byte per point of the reach's box: shifted slices
        strides = np.array([math.prod(side[k + 1:]) for k in range(n)], dtype=np.int64)
        flat = np.zeros(math.prod(side), dtype=bool)
        flat[(d + reach) @ strides] = True
        table, seen = flat.reshape(side), np.zeros(side, dtype=bool)
        for k, r in enumerate(reach.tolist()):  # index r + t_k on axis k
            at = (slice(None),) * k
            seen[(*at, slice(r + 1, 2 * r + 1))] |= table[(*at, slice(r, 2 * r))]  # t_k >= 0
            seen[(*at, slice(0, r))] |= table[(*at, slice(1, r + 1))]  # t_k <= 0, outward
        gap = np.flatnonzero(seen & ~table)  # each once, in increasing order
        miss = (gap[:, None] // strides) % side - reach
    else:
        have = set(offsets)
        outward = []  # every outward neighbour not in S, by axis, then sign, then offset
        for k in range(n):
            for sign in (-1, 1):
                # outward on axis k; beyond the reach is beyond the ball
                go = d[(d[:, k] * sign >= 0) & (np.abs(d[:, k] + sign) <= reach[k])]
                go[:, k] += sign
                outward.append(go[np.array([tuple(g) not in have for g in go.tolist()],
                                           dtype=bool)])
        miss = np.concatenate(outward)
    inb = ball.holds(miss)
    if inb.any():
        return tuple(miss[int(np.argmax(inb))].tolist())
    return None


def check_header_targets(st: State) -> Iterator[Bad]:
    """Invariant 1 "format", header part (``header-targets``): B_T is what the spec forms.

    Preliminary condition 1 gives B_T; the header states how (docs/model.md): an
    explicit list of configurations, snapped to the lattice, in order, and with
    ``max_targets = m`` its deterministic subsample (ranks floor(i*N/m)); or, for a
    planar arm, the grasps of an object (each checked by ground truth), at most m of
    them.  No lattice is enumerated here.
    """
    hdr, lat = st.hdr, st.lat
    if hdr.targets_problem is not None:
        yield Bad("format", None, f"header: {hdr.targets_problem}", None, "header-targets")
        return
    m = hdr.max_targets
    if hdr.configurations is not None:
        listed = snapped(hdr, lat)
        bad = [i for i, p in enumerate(listed) if min(p, default=0) < 0]
        if bad:
            yield Bad("format", None, f"header: scenario.targets.configurations[{bad[0]}] is "
                      "not a lattice point (to 10^-6 of a step)", None, "header-targets")
            return
        if len(set(listed)) != len(listed):
            yield Bad("format", None, "header: scenario.targets.configurations lists a "
                      "lattice point twice", None, "header-targets")
            return
        want = listed if m is None else subsample(listed, m)
        if want != list(hdr.targets):
            how = ("the lattice points of scenario.targets.configurations, in order"
                   if m is None else f"the subsample of scenario.targets.configurations "
                   f"at ranks floor(i*N/m), m = max_targets = {m}")
            yield Bad("format", None, f"header.targets: not {how}", None, "header-targets")
        return
    if hdr.kind == "cspace":  # grasps of an object are defined for an arm only
        yield Bad("format", None, "header: scenario.targets.object: only for a planar-arm "
                  "or urdf robot", None, "header-targets")
    if m is not None and len(hdr.targets) > m:
        yield Bad("format", None, f"header.targets: {len(hdr.targets)} targets but "
                  f"scenario.targets.max_targets is {m}", None, "header-targets")
    if list(hdr.targets) != sorted(set(hdr.targets)):
        yield Bad("format", None, "header.targets: the grasps of an object must be listed "
                  "once each, in lattice (lexicographic index) order", None, "header-targets")


def snapped(hdr: Header, lat: Lattice) -> list[Point]:
    """The lattice points of ``targets.configurations`` (-1 where a value is off the lattice)."""
    return [tuple(_snap(lat, q)) for q in hdr.configurations or ()]


def left_out(hdr: Header, lat: Lattice) -> list[Point]:
    """The listed configurations that ``max_targets`` left out of B_T (when they are valid)."""
    if hdr.targets_problem is not None or hdr.configurations is None:
        return []
    listed = snapped(hdr, lat)
    if min((min(p, default=0) for p in listed), default=0) < 0 or len(set(listed)) != len(
            listed):
        return []
    kept = set(listed if hdr.max_targets is None else subsample(listed, hdr.max_targets))
    return [q for q in listed if q not in kept]


def subsample(targets: list[_T], max_targets: int) -> list[_T]:
    """The deterministic subsample of docs/model.md: the ranks floor(i*N/m), i = 0..m-1."""
    total = len(targets)
    if total <= max_targets:
        return targets
    return [targets[(i * total) // max_targets] for i in range(max_targets)]


def _snap(lat: Lattice, q: tuple[float, ...]) -> list[int]:
    """The lattice index of each joint value, or -1 where q is not a lattice value.

    Within 10^-6 of a step, exactly; a float estimate settles the clear cases first.
    """
    out = []
    for i, v in enumerate(q):
        step_f = lat.steps_float[i] if lat.steps_float[i] < 2.0 ** 1000 else math.inf
        # the float estimate only where its rounding is far below 10^-6 of a step (and
        # never with a step that underflows or is beyond float64): else decide exactly
        if 0 < step_f < math.inf and max(abs(v), abs(lat.lower[i])) < 1e6 * step_f:
            kf = (v - lat.lower[i]) / step_f
            kk = round(kf) if abs(kf) < 1e12 else 0
            if abs(kf) < 1e6 and abs(kf - kk) < SNAP_F / 2:
                out.append(int(kk))
                continue
            if abs(kf) < 1e6 and abs(kf - kk) > 2 * SNAP_F:
                out.append(-1)
                continue
        k = (exact(v) - exact(lat.lower[i])) / lat.steps[i]
        kk = round(k)
        out.append(int(kk) if abs(k - kk) <= SNAP else -1)
    return out


SNAP_F = float(SNAP)
