"""The producer and the verifier judge every urdf-world configuration the same way.

Each side decides the geometry of docs/spatial.md exactly with its own code (float64
with margins, then balls or intervals, then exact trigonometric sums with rational
cores), so on every lattice point of a scene both answers must be identical, neither
side may stay undecided, and the grasp sets must agree: the producer's
``grasp_targets`` equals the verifier's ``grasp_walk``.  The scenes are random small
chains (``graspcert.campaigns.chains.spatial_chain``, exact touches included) and random
configurations of the built-in scenes.  The last tests pin the one known limit: an
exact touch whose cores are irrational is undecided on both sides alike.
"""

from __future__ import annotations

import itertools
from fractions import Fraction
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from graspcert import cli
from graspcert.campaigns.toml_out import dumps
from graspcert.reference.exact_trig import UndecidedSign
from graspcert.reference.lattice import Lattice as RefLattice
from graspcert.reference.spatial import ObstacleBox, SpatialArmWorld
from graspcert.reference.spatial_exact import ExactField, rational
from graspcert.reference.spatial_geometry import NotRational
from graspcert.reference.spatial_poses import Poses, compose
from graspcert.reference.urdf import loads_urdf
from graspcert.verifier import world as vw
from graspcert.verifier.lattice import Lattice as VerLattice
from graspcert.verifier.world.urdf import SpatialWorld
from graspcert.verifier.world.urdf_grasps import grasp_walk
from graspcert.verifier.world.urdf_reader import parse_urdf
from tests.support.agree import agree, load_chain, verifier_world
from tests.support.strategies import spatial_chains
from tests.support.traces import builtin
from tests.support.urdf_text import joint, link, robot

SCENARIOS = Path(__file__).resolve().parent.parent / "scenarios"
BUILTIN_SAMPLES = 3000  # random configurations per built-in scene


def _decimal(q: Fraction) -> float | None:
    """q as a header number, if a float's shortest form stands for it exactly."""
    return float(q) if Fraction(repr(float(q))) == q else None


@st.composite
def touching_chains(draw: Any) -> dict[str, Any]:
    """A random chain with 5 points per joint (so every joint takes the value 0), the
    start at the upper corner, and one more obstacle sphere that touches an arm sphere
    exactly at q = 0, when that sphere's centre is a rational decimal there (the
    producer's exact poses tell): a touch the rational step must decide."""
    chain = draw(spatial_chains())
    sc = chain["scenario"]
    n = len(sc["space"]["points"])
    sc["space"]["points"] = [5] * n
    sc["start"]["q"] = list(sc["space"]["upper"])
    steps = [(hi - lo) / 4 for lo, hi in zip(sc["space"]["lower"], sc["space"]["upper"],
                                             strict=True)]
    full = sc["space"]["adjacency"] == "full"
    reach = sum(x * x for x in steps) ** 0.5 if full else max(steps)
    sc["sensor"]["radius"] = round(reach * 1.01, 6)
    arm = loads_urdf(chain["urdf"], "base", "tool")
    poses = Poses(ExactField(), arm.steps, [Fraction(0)] * n)
    found = []
    for p, prim in enumerate(arm.primitives):
        if prim.shape != "sphere":
            continue
        _, centre = compose(poses.pose(arm.primitive_links[p]),
                            poses.origin(arm.primitive_exact_origins[p]))
        try:
            c = [rational(x) for x in centre]
        except NotRational:
            continue
        found.append((c, Fraction(repr(prim.size[0]))))
    if found:
        c, r = draw(st.sampled_from(found))
        other = Fraction(draw(st.integers(2, 6)), 100)
        axis, sign = draw(st.integers(0, 2)), draw(st.sampled_from((-1, 1)))
        c[axis] += sign * (r + other)
        xyz = [_decimal(x) for x in c]
        if all(x is not None for x in xyz):
            sc["obstacles"].append({"sphere": {"center": xyz, "radius": float(other)}})
    return chain


@settings(max_examples=40, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.filter_too_much, HealthCheck.too_slow])
@given(st.one_of(spatial_chains(), touching_chains()))
def test_random_chains_agree_on_every_lattice_point(chain: dict[str, Any]) -> None:
    sc = load_chain(chain)
    lat = sc.lattice
    rows = np.array(list(itertools.product(*(range(p) for p in lat.points))), dtype=np.int64)
    agree(sc, rows)
    world, vlat = verifier_world(sc)
    tg = sc.spec["targets"]
    obj = (float(tg["object"][0]), float(tg["object"][1]), float(tg["object"][2]))
    tol = float(tg["tolerance"])
    assert isinstance(sc.world, SpatialArmWorld)
    grasps = sc.world.grasps(rows, obj, tol)
    verdict = world.grasp_verdicts(rows, obj, tol)
    assert not (verdict == 2).any()
    assert (grasps == (verdict == 1)).all()
    sure, maybe = grasp_walk(world, vlat, obj, tol)
    assert (sure == maybe).all()
    decoded = [tuple(int(v) for v in np.unravel_index(int(c), lat.points)) for c in sure]
    assert sc.world.grasp_targets(obj, tol) == decoded
    assert decoded == [tuple(int(v) for v in r) for r in rows[grasps]]


@pytest.mark.parametrize("name", ["panda-shelf", "ur5-enclosed", "ur5-self-collision"])
def test_builtin_scenes_agree_on_random_configurations(name: str) -> None:
    sc = builtin(name)
    rng = np.random.default_rng(len(name))
    pts = np.array(sc.lattice.points)
    rows = rng.integers(0, pts, size=(BUILTIN_SAMPLES, len(pts)), dtype=np.int64)
    # and the start's axis neighbours: the run's first sensor calls
    q0 = np.array(sc.q0, dtype=np.int64)
    near = [q0 + d * e for e in np.eye(len(pts), dtype=np.int64) for d in (-1, 1)]
    rows = np.concatenate([rows, [r for r in near if ((r >= 0) & (r < pts)).all()]])
    agree(sc, rows)


def test_builtin_grasp_sets_agree() -> None:
    """panda-shelf has an object: B_T by both walks."""
    sc = builtin("panda-shelf")
    world, vlat = verifier_world(sc)
    tg = sc.spec["targets"]
    obj = (float(tg["object"][0]), float(tg["object"][1]), float(tg["object"][2]))
    tol = float(tg["tolerance"])
    assert isinstance(sc.world, SpatialArmWorld)
    sure, maybe = grasp_walk(world, vlat, obj, tol)
    assert (sure == maybe).all() and len(sure)
    decoded = [tuple(int(v) for v in np.unravel_index(int(c), sc.lattice.points))
               for c in sure]
    assert sc.world.grasp_targets(obj, tol) == decoded


# --- rational cores from irrational poses, and the known limit -------------------------

def _one_joint(rpy: str, prim_rpy: str, z: float) -> str:
    """A base with a sphere (origin rpy ``prim_rpy``) and one revolute joint about x
    carrying a sphere at (0, 0, z)."""
    base = link("base", f'<collision><origin xyz="0 0 0" rpy="{prim_rpy}"/><geometry>'
                        '<sphere radius="0.02"/></geometry></collision>')
    j = joint("j1", "revolute", "base", "l1", f'<origin xyz="0 0 0" rpy="{rpy}"/>'
                                               '<axis xyz="1 0 0"/>', (-1.0, 1.0))
    l1 = link("l1", f'<collision><origin xyz="0 0 {z:g}"/><geometry><sphere radius="0.03"/>'
                    '</geometry></collision>')
    return robot(base + j + l1)


def _worlds(text: str, lower: float, upper: float, points: int,
            box: tuple[tuple[float, ...], tuple[float, ...]] | None = None,
            spheres: tuple[tuple[tuple[float, float, float], float], ...] = ()
            ) -> tuple[SpatialArmWorld, SpatialWorld]:
    from graspcert.reference.spatial import ObstacleSphere

    boxes = () if box is None else (box,)
    prod = SpatialArmWorld(
        RefLattice((lower,), (upper,), (points,)), loads_urdf(text, "base", "l1"),
        boxes=tuple(ObstacleBox(lo, hi) for lo, hi in boxes),  # type: ignore[arg-type]
        spheres=tuple(ObstacleSphere(c, r) for c, r in spheres), self_collision=False)
    ver = SpatialWorld(parse_urdf(text, "base", "l1"),
                       VerLattice((lower,), (upper,), (points,), "axis"), tool=(0.0, 0.0, 0.0),
                       boxes=list(boxes), spheres=list(spheres),  # type: ignore[arg-type]
                       self_collision=False, allowed_pairs=())
    return prod, ver


def test_a_touch_on_the_turning_axis_is_decided() -> None:
    """A sphere on the axis of a turn (its centre rational, its frame not) touching an
    obstacle sphere, at every joint value; and the base sphere under an irrational
    rpy touching another: both sides decide 'forbidden' exactly."""
    text = _one_joint("0.4 0 0", "0.3 0 0", 0.0)
    # l1's sphere at the origin of a frame turned about x: centre (0, 0, 0) always
    prod, ver = _worlds(text, 0.2, 0.8, 4, spheres=(((0.0, 0.0, 0.06), 0.03),))
    rows = np.arange(4, dtype=np.int64)[:, None]
    assert prod.forbidden(rows).all()
    assert (ver.classify(rows) == vw.FORBIDDEN).all()
    # just apart: 0.0601 > 0.03 + 0.03
    prod, ver = _worlds(text, 0.2, 0.8, 4, spheres=(((0.0, 0.0, 0.0601), 0.03),))
    assert not prod.forbidden(rows).any()
    assert (ver.classify(rows) == vw.FREE).all()
    assert ver.undecided_count == 0


def _plane_touch() -> tuple[str, tuple[tuple[float, ...], tuple[float, ...]]]:
    """A sphere at (0, 0, 0.1) of a frame turned about x by a non-zero angle: its
    centre is (0, −0.1 sin θ, 0.1 cos θ), irrational, and it rests exactly on the face
    x = 0.03 of a box (radius 0.03): the known limit."""
    return (_one_joint("0 0 0", "0 0 0", 0.1),
            ((0.03, -0.5, -0.5), (0.5, 0.5, 0.5)))


def test_known_limit_an_exact_touch_with_irrational_cores_is_undecided() -> None:
    text, box = _plane_touch()
    prod, ver = _worlds(text, 0.5, 0.9, 2, box=box)
    rows = np.array([[0], [1]], dtype=np.int64)
    with pytest.raises(UndecidedSign, match="cores are not rational"):
        prod.forbidden(rows[:1])
    assert (ver.classify(rows) == vw.UNSURE).all()
    assert ver.undecided_count == 2
    # at the joint value 0 the same touch has a rational core: decided, forbidden
    prod, ver = _worlds(text, 0.0, 0.4, 2, box=box)
    assert prod.forbidden(rows[:1]).all()
    assert ver.classify(rows[:1])[0] == vw.FORBIDDEN


def test_known_limit_is_exit_status_3(tmp_path: Path, capsys: pytest.CaptureFixture[str]
                                      ) -> None:
    """The same touch at the start: the producer stops with one line, status 3."""
    text, (lo, hi) = _plane_touch()
    (tmp_path / "arm.urdf").write_text(text, encoding="utf-8")
    spec = {"name": "plane-touch",
            "space": {"lower": [0.5], "upper": [0.9], "points": [3], "adjacency": "axis"},
            "robot": {"kind": "urdf", "urdf": "arm.urdf", "base": "base", "tip": "l1",
                      "self_collision": False},
            "obstacles": [{"box": {"lower": list(lo), "upper": list(hi)}}],
            "sensor": {"radius": 0.3}, "start": {"q": [0.5]},
            "targets": {"configurations": [[0.9]]}}
    path = tmp_path / "scene.toml"
    path.write_text(dumps(spec), encoding="utf-8")
    code = cli.main(["run", str(path), "-o", str(tmp_path / "out.jsonl")])
    err = capsys.readouterr().err
    assert code == 3
    # one line, however long the load takes (stderr is captured: no progress lines)
    assert len(err.strip().splitlines()) == 1 and "cannot be decided" in err
