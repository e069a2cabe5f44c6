"""The sensor ball's batch tests (verifier/lattice.py ``Ball.holds``; verifier/header.py
``ball_gap``, ``ball_size``) against the plain exact ones: membership one offset at a
time, and the whole ball and its size by enumeration."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from graspcert.verifier import header
from graspcert.verifier.header import ball_gap, ball_size
from graspcert.verifier.lattice import Ball, Lattice

DECIMALS = st.sampled_from([0.1, 0.25, 0.3, 1.0, 0.7853981633974483, 2.0, 1e-5, 3.0])


@st.composite
def balls(draw: st.DrawFn) -> tuple[Lattice, Ball, float]:
    n = draw(st.integers(1, 4))
    pts = tuple(draw(st.integers(2, 6)) for _ in range(n))
    width = [draw(DECIMALS) for _ in range(n)]
    lat = Lattice(tuple(0.0 for _ in range(n)), tuple(width), pts, "axis")
    # radii that land exactly on lattice points (a step, a diagonal) and in between
    step = max(float(s) for s in lat.steps)
    r = draw(st.sampled_from([1.0, 1.5, 2.0, 2.5])) * step
    r = draw(st.sampled_from([r, float(max(lat.steps)), float(sum(lat.steps))]))
    return lat, Ball.of(lat, r), r


def whole(ball: Ball) -> list[tuple[int, ...]]:
    box = [range(-e, e + 1) for e in ball.extent]
    return [d for d in itertools.product(*box) if ball.contains(d)]


@settings(max_examples=150, deadline=None)
@given(balls(), st.data())
def test_gap_finds_every_missing_offset(b: tuple[Lattice, Ball, float],
                                        data: st.DataObject) -> None:
    _, ball, _ = b
    full = whole(ball)
    assert ball_gap(ball, full) is None
    drop = data.draw(st.sampled_from(full))
    rest = [d for d in full if d != drop]
    miss = ball_gap(ball, rest)
    assert miss is not None and miss not in rest and ball.contains(miss)


@settings(max_examples=150, deadline=None)
@given(balls())
def test_size_is_the_count_of_the_ball(b: tuple[Lattice, Ball, float]) -> None:
    """Meeting in the middle counts exactly the offsets enumeration finds; with a half
    too large to list it declines (None) and leaves the question to ball_gap."""
    _, ball, _ = b
    assert ball_size(ball) == len(whole(ball))


def test_size_declines_past_its_limit(monkeypatch: pytest.MonkeyPatch) -> None:
    lat = Lattice((0.0, 0.0, 0.0), (1.0, 1.0, 1.0), (11, 11, 11), "axis")
    ball = Ball.of(lat, 0.25)  # reach 2 on each axis: halves of 5 and 25 points
    assert ball_size(ball) == len(whole(ball))
    monkeypatch.setattr(header, "MAX_HALF", 24)
    assert ball_size(ball) is None


@settings(max_examples=150, deadline=None)
@given(balls())
def test_holds_is_contains(b: tuple[Lattice, Ball, float]) -> None:
    _, ball, _ = b
    box = [range(-e - 1, e + 2) for e in ball.extent]
    offs = list(itertools.product(*box))
    got = ball.holds(np.array(offs, dtype=np.int64)).tolist()
    assert got == [ball.contains(d) for d in offs]


def test_holds_at_extreme_scales() -> None:
    """Steps of 1e-300 and 1e300: the float pass steps aside, the answers stay exact."""
    for w in (1e-300, 1e300):
        lat = Lattice((0.0, 0.0), (w, w), (5, 5), "axis")
        step = float(lat.steps[0])
        for r in (step, step * 2.0, step * 1.5):
            ball = Ball.of(lat, r)
            offs = list(itertools.product(range(-5, 6), repeat=2))
            got = ball.holds(np.array(offs, dtype=np.int64)).tolist()
            assert got == [ball.contains(d) for d in offs]
            full = whole(ball)
            assert ball_gap(ball, full) is None
            assert ball_gap(ball, full[1:]) == full[0]
            assert ball_size(ball) == len(full)
