"""The urdf world's broad phase changes no decision (docs/spatial.md, docs/verifier.md).

Each side drops, per group of consecutive rows and per arm primitive, the obstacles
whose box is apart from the box the primitive sweeps over the group (both widened past
the float error); with ``broad_phase=False`` every (primitive, obstacle) pair goes to
the float pass as before.  On every lattice point of small scenes of the built-in
Panda and UR5 and of random chains, among many boxes and spheres (some grazing a
primitive at its extreme point along an axis, just inside, on, or just outside the
primitive's own bounding box), the two must give identical answers, in lattice order
and shuffled, on the producer's side and on the verifier's, and the sides must agree.
Stronger, per row: every pair the float pass does not call apart is among the pairs
the broad phase keeps for the row's group.
"""

from __future__ import annotations

import itertools
import math
import random
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from graspcert.reference.lattice import Lattice as RefLattice
from graspcert.reference.spatial import BROAD_ROWS, ObstacleBox, ObstacleSphere, SpatialArmWorld
from graspcert.reference.urdf import BUILTIN_COVER_PAIRS, UrdfArm, loads_urdf
from graspcert.verifier.lattice import Lattice as VerLattice
from graspcert.verifier.world import urdf as vs
from graspcert.verifier.world.common import joint_values
from graspcert.verifier.world.urdf_reader import parse_urdf
from tests.support.strategies import spatial_chains

ROOT = Path(__file__).resolve().parents[1]
BUILTINS = {"panda": ("panda.urdf", "panda_link0", "panda_hand_tcp"),
            "ur5": ("ur5.urdf", "base_link", "tool0")}

Box = tuple[tuple[float, float, float], tuple[float, float, float]]
Sphere = tuple[tuple[float, float, float], float]


class Scene:
    """One arm, lattice and obstacle set, as both sides' worlds, broad phase on and off."""

    def __init__(self, text: str, base: str, tip: str, lower: list[float], upper: list[float],
                 points: list[int], boxes: list[Box], spheres: list[Sphere],
                 self_collision: bool, allowed: tuple[tuple[str, str], ...] = (),
                 grazed: tuple[tuple[int, ...], ...] = ()) -> None:
        self.grazed = grazed  # the lattice points some obstacle grazes
        self.arm: UrdfArm = loads_urdf(text, base, tip)
        ver_arm = parse_urdf(text, base, tip)
        ref_lat = RefLattice(tuple(lower), tuple(upper), tuple(points))
        ver_lat = VerLattice(tuple(lower), tuple(upper), tuple(points), "axis")
        self.lattice = ref_lat
        pairs = frozenset(frozenset(p) for p in allowed)
        self.prod = [SpatialArmWorld(ref_lat, self.arm,
                                     boxes=tuple(ObstacleBox(lo, hi) for lo, hi in boxes),
                                     spheres=tuple(ObstacleSphere(c, r) for c, r in spheres),
                                     self_collision=self_collision, allowed_pairs=pairs,
                                     broad_phase=on) for on in (True, False)]
        self.ver = [vs.SpatialWorld(ver_arm, ver_lat, tool=(0.0, 0.0, 0.0), boxes=boxes,
                                    spheres=spheres, self_collision=self_collision,
                                    allowed_pairs=pairs, broad_phase=on)
                    for on in (True, False)]

    def rows(self, shuffle: int | None = None) -> np.ndarray:
        rows = np.array(list(itertools.product(*(range(p) for p in self.lattice.points))),
                        dtype=np.int64)
        if shuffle is not None:
            rows = rows[np.random.default_rng(shuffle).permutation(len(rows))]
        return rows

    def same_decisions(self, shuffle: int | None = None) -> int:
        """Identical answers on and off, both sides, and the sides agree; returns the
        number of forbidden points."""
        rows = self.rows(shuffle)
        new, old = (w.forbidden(rows) for w in self.prod)
        differ = np.flatnonzero(new != old)
        assert not len(differ), f"producer: first {rows[differ[0]].tolist()} differs"
        v_new, v_old = (w.classify(rows) for w in self.ver)
        differ = np.flatnonzero(v_new != v_old)
        assert not len(differ), f"verifier: first {rows[differ[0]].tolist()} differs"
        assert not (v_new == vs.UNSURE).any()
        differ = np.flatnonzero(new != (v_new == vs.FORBIDDEN))
        assert not len(differ), f"the two sides disagree at {rows[differ[0]].tolist()}"
        for row in rows[:: max(1, len(rows) // 7)]:  # the first meeting pair, likewise
            assert self.prod[0].explain(tuple(row)) == self.prod[1].explain(tuple(row))
        for k in self.grazed:  # alone, where the grazed point is the group's extreme
            one = np.array([k], dtype=np.int64)
            assert self.prod[0].forbidden(one)[0] == new[rows.tolist().index(list(k))]
            assert self.ver[0].classify(one)[0] == v_new[rows.tolist().index(list(k))]
        return int(new.sum())

    def kept_covers_open(self, shuffle: int | None = None) -> int:
        """Per group of rows (the BROAD_ROWS chunks, and each grazed point alone): every
        pair the float pass, judging every pair, finds meeting at a row of the group is
        kept by the broad phase there; a pair it leaves open there and the broad phase
        drops is apart at that row, exactly (the float pass's open band is wider than
        the boxes' widening).  Returns how many (row, pair) entries were not apart."""
        rows = self.rows(shuffle)
        prod, ver = self.prod[0], self.ver[0]
        seen = 0
        groups = [rows[s:s + BROAD_ROWS] for s in range(0, len(rows), BROAD_ROWS)]
        groups += [np.array([k], dtype=np.int64) for k in self.grazed]
        for part in groups:
            poses = prod._poses(part)
            every = np.arange(len(prod._tests))
            _, hits, unsure = prod._float_pass(part, prod._moving, every, every=True,
                                               poses=poses)
            kept = np.zeros(len(every), dtype=bool)
            kept[prod._nearby(poses)] = True
            assert not (hits & ~kept).any()
            for r, i in zip(*np.nonzero(unsure & ~kept), strict=True):
                k = tuple(int(v) for v in part[r])
                assert prod._exact_any(prod.exact_values(k), [prod._tests[i]], "") is None
            vals = joint_values(ver.lattice, part)
            status = ver._status(vals, full=True)
            got = ver._near_pairs(*ver.arm.body_frames(vals))
            assert got is not None
            kept = np.zeros(len(ver.pi), dtype=bool)
            kept[got] = True
            assert not ((status == 1) & ~kept).any()
            for r, q in zip(*np.nonzero((status == -1) & ~kept), strict=True):
                assert ver._decide(part[r].tolist(), [int(q)]) == 0
            seen += int((status != 0).sum())
        return seen


def _extreme(arm: UrdfArm, q: np.ndarray, p: int, axis: int, sign: float) -> np.ndarray:
    """The float point of primitive p (at joint values q) farthest along sign·e_axis."""
    pose = arm.primitive_poses(q[None])[0, p]
    prim = arm.primitives[p]
    c, rot = pose[:3, 3], pose[:3, :3]
    e = np.zeros(3)
    e[axis] = sign
    if prim.shape == "sphere":
        return c + prim.size[0] * e
    if prim.shape == "cylinder":
        z = rot[:, 2] * prim.size[1] / 2
        end = c + z if sign * z[axis] >= 0 else c - z
        return end + prim.size[0] * e
    h = np.array(prim.size) / 2
    corner = c + rot @ (np.sign(sign * rot[axis]) * h)
    return corner


def _movers(arm: UrdfArm, li: int) -> int:
    """How many chain joints move link ``li``."""
    count = 0
    while li >= 0:
        step = arm.steps[li]
        count += step.column >= 0
        li = step.parent
    return count


def _bound(arm: UrdfArm, p: int) -> float:
    """The radius of a ball round primitive p's centre that holds it."""
    prim = arm.primitives[p]
    if prim.shape == "sphere":
        return prim.size[0]
    if prim.shape == "cylinder":
        return prim.size[0] + prim.size[1] / 2
    return float(np.linalg.norm(prim.size)) / 2


def _obstacles(rng: random.Random, arm: UrdfArm, lower: list[float], upper: list[float],
               points: list[int], count: int, spread: float,
               graze: float = 1 / 12
               ) -> tuple[list[Box], list[Sphere], tuple[tuple[int, ...], ...]]:
    """``count`` small boxes and spheres scattered within ``spread`` of the base (not
    on the parts fixed to it), and about one in twelve grazing a primitive at a
    random lattice point: resting on its extreme point along an axis, off by a gap
    from -1e-6 to 1e-3, never 0: a float touch there may be an exact touch of
    irrational cores, which neither side can decide (``graspcert.campaigns.chains.spatial_chain``).
    Returns the boxes, the spheres and the lattice points grazed."""
    boxes: list[Box] = []
    spheres: list[Sphere] = []
    grazed: list[tuple[int, ...]] = []
    movers = [_movers(arm, li) for li in arm.primitive_links]
    # grazed: the primitives two joints or more move (the first joint of the built-ins
    # turns its link about the link's own axis, so a touch there is everywhere)
    moving = [p for p, m in enumerate(movers) if m >= 2]
    still = [p for p, m in enumerate(movers) if m <= 1]
    ends = np.array([lower, [(a + b) / 2 for a, b in zip(lower, upper, strict=True)], upper])
    fixed = arm.primitive_poses(ends)[:, still, :3, 3].reshape(-1, 3)
    reach = np.array([_bound(arm, p) for p in still] * 3)

    def on_base(lo: np.ndarray, hi: np.ndarray) -> bool:
        """The obstacle's bounding ball meets that of a primitive fixed to the base or
        moved by one joint only (at three values of it): it might forbid everything."""
        gap = np.linalg.norm(fixed - (lo + hi) / 2, axis=1) - reach
        return bool(len(still)) and bool((gap <= np.linalg.norm(hi - lo) / 2 + 1e-3).any())

    while len(boxes) + len(spheres) < count:
        size = rng.choice((0.005, 0.01, 0.02, 0.05))
        sphere = rng.random() < 0.5
        if moving and rng.random() < graze:
            k = [rng.randrange(p) for p in points]
            q = np.array([lo + i * (hi - lo) / (p - 1) for lo, hi, p, i in
                          zip(lower, upper, points, k, strict=True)])
            axis, sign = rng.randrange(3), rng.choice((-1.0, 1.0))
            x = _extreme(arm, q, rng.choice(moving), axis, sign)
            gap = rng.choice((-1e-6, -1e-12, 1e-12, 1e-9, 1e-6, 1e-3))
            e = np.zeros(3)
            e[axis] = sign
            if sphere:
                c = x + (size + gap) * e
                if on_base(c - size, c + size):
                    continue
                spheres.append(((float(c[0]), float(c[1]), float(c[2])), size))
                grazed.append(tuple(k))
            else:
                near = x + gap * e
                far = x + (gap + 2 * size) * e
                lo = np.minimum(near, far) - size * (1 - np.abs(e))
                hi = np.maximum(near, far) + size * (1 - np.abs(e))
                lo[axis], hi[axis] = (near[axis], far[axis]) if sign > 0 else (far[axis],
                                                                                near[axis])
                if on_base(lo, hi):
                    continue
                boxes.append(((float(lo[0]), float(lo[1]), float(lo[2])),
                              (float(hi[0]), float(hi[1]), float(hi[2]))))
                grazed.append(tuple(k))
            continue
        c = (round(rng.uniform(-spread, spread), 4), round(rng.uniform(-spread, spread), 4),
             round(rng.uniform(-0.3, spread), 4))
        if on_base(np.array(c) - size, np.array(c) + size):
            continue  # not on the base: it would forbid every configuration
        if sphere:
            spheres.append((c, size))
        else:
            boxes.append(((c[0] - size, c[1] - size, c[2] - size),
                          (c[0] + size, c[1] + size, c[2] + size)))
    return boxes, spheres, tuple(grazed)


def _builtin(name: str, seed: int, count: int, points: int) -> Scene:
    file, base, tip = BUILTINS[name]
    text = (ROOT / "reference" / "robots" / file).read_text(encoding="utf-8")
    arm = loads_urdf(text, base, tip)
    rng = random.Random(seed)
    lower, upper = [], []
    for j in arm.joints:
        lo, hi = j.limits if j.limits is not None else (-math.pi, math.pi)
        a, b = sorted((round(rng.uniform(lo, hi), 2), round(rng.uniform(lo, hi), 2)))
        lower.append(a)
        upper.append(b if b > a else a + 0.5)
    pts = [points] * arm.n
    boxes, spheres, grazed = _obstacles(rng, arm, lower, upper, pts, count, 1.6)
    return Scene(text, base, tip, lower, upper, pts, boxes, spheres, self_collision=True,
                 allowed=BUILTIN_COVER_PAIRS[name], grazed=grazed)


@pytest.mark.parametrize("name,seed,points", [("panda", 1, 3), ("panda", 5, 3), ("ur5", 3, 4),
                                              ("ur5", 4, 3)])
def test_builtin_arms_among_many_obstacles(name: str, seed: int, points: int) -> None:
    sc = _builtin(name, seed, 150, points)
    forbidden = sc.same_decisions(shuffle=seed if seed % 2 else None)
    assert 0 < forbidden < np.prod(sc.lattice.points)  # both kinds of answer occur
    assert sc.kept_covers_open(shuffle=seed) > 0


@settings(max_examples=20, deadline=None, suppress_health_check=[HealthCheck.too_slow,
                                                                  HealthCheck.data_too_large])
@given(chain=spatial_chains(), seed=st.integers(0, 2**31), count=st.integers(20, 150),
       shuffle=st.booleans())
def test_random_chains_among_many_obstacles(chain: dict[str, Any], seed: int, count: int,
                                            shuffle: bool) -> None:
    spec = chain["scenario"]
    text = chain["urdf"]
    arm = loads_urdf(text, "base", "tool")
    lower, upper = spec["space"]["lower"], spec["space"]["upper"]
    points = spec["space"]["points"]
    boxes, spheres, grazed = _obstacles(random.Random(seed), arm, lower, upper, points,
                                        count, 0.8)
    sc = Scene(text, "base", "tool", lower, upper, points, boxes, spheres,
               self_collision=spec["robot"]["self_collision"], grazed=grazed)
    sc.same_decisions(shuffle=seed if shuffle else None)
    sc.kept_covers_open()


def _far_panda() -> Scene:
    """The Panda at one configuration among 400 spheres and boxes far from it."""
    file, base, tip = BUILTINS["panda"]
    text = (ROOT / "reference" / "robots" / file).read_text(encoding="utf-8")
    rng = random.Random(7)
    boxes: list[Box] = []
    spheres: list[Sphere] = []
    while len(boxes) + len(spheres) < 400:
        c = (rng.uniform(-3, 3), rng.uniform(-3, 3), rng.uniform(-1, 3))
        if math.dist(c, (0.0, 0.0, 0.333)) < 1.5:
            continue
        if rng.random() < 0.5:
            spheres.append((c, 0.02))
        else:
            boxes.append(((c[0] - 0.02, c[1] - 0.02, c[2] - 0.02),
                          (c[0] + 0.02, c[1] + 0.02, c[2] + 0.02)))
    boxes.append(((0.05, -0.05, 0.5), (0.15, 0.05, 0.6)))  # one at the arm
    return Scene(text, base, tip, [0.0] * 7, [0.2] * 7, [2] * 7, boxes, spheres,
                 self_collision=True, allowed=BUILTIN_COVER_PAIRS["panda"])


def test_the_broad_phase_drops_obstacles() -> None:
    """Not vacuous: at one configuration of the Panda, far from all obstacles but one,
    both sides keep less than a tenth of the (primitive, obstacle) pairs."""
    sc = _far_panda()
    row = np.zeros((1, 7), dtype=np.int64)
    prod = sc.prod[0]
    kept = prod._nearby(prod._poses(row))
    obstacle_tests = prod._moving.obstacle_tests
    assert 0 < int((kept < obstacle_tests).sum()) < obstacle_tests // 10
    ver = sc.ver[0]
    pairs = ver._near_pairs(*ver.arm.body_frames(joint_values(ver.lattice, row)))
    assert pairs is not None
    n_obs = ver.n_arm * ver.n_obstacles
    assert 0 < int((pairs < n_obs).sum()) < n_obs // 10
    assert sc.same_decisions() >= 0


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_a_non_finite_frame_keeps_every_pair(bad: float) -> None:
    """The verifier's broad phase drops nothing when a float frame is not finite (an
    overflowed pose would otherwise make every box look apart, or none)."""
    ver = _far_panda().ver[0]
    vals = joint_values(ver.lattice, np.zeros((2, 7), dtype=np.int64))
    rot, pos = ver.arm.body_frames(vals)
    assert ver._near_pairs(rot, pos) is not None
    for arr in (rot, pos):
        spoilt = arr.copy()
        spoilt.reshape(-1)[5] = bad
        assert (ver._near_pairs(spoilt, pos) if arr is rot
                else ver._near_pairs(rot, spoilt)) is None
    prod = _far_panda().prod[0]
    poses = prod._poses(np.zeros((2, 7), dtype=np.int64))
    poses[1, 3, 0, 3] = bad
    assert len(prod._nearby(poses)) == len(prod._tests)


def test_the_switch_is_off_on_request() -> None:
    sc = _far_panda()
    assert sc.prod[0].broad_phase and not sc.prod[1].broad_phase
    assert sc.ver[0].broad_phase and not sc.ver[1].broad_phase
    row = np.zeros((1, 7), dtype=np.int64)
    assert len(sc.prod[1]._nearby(sc.prod[1]._poses(row))) == len(sc.prod[1]._tests)
    off = sc.ver[1]
    assert off._near_pairs(*off.arm.body_frames(joint_values(off.lattice, row))) is None
