"""The kernel runs, per event, only the checks its type can fail (``kernel.FOR_TYPE``),
and the per-event memo of the lattice helpers never goes stale.

Skipping a check is sound only if that check would have yielded nothing: replaying
every example trace, and forgeries of them, every check left out for an event's type
is run anyway and must stay silent.  The centres of the sensor calls grow during a
run; the test of "stays-allowed" must see the newest one on a lattice too large for
the byte per point.
"""

from __future__ import annotations

import json

import pytest

from graspcert.verifier import kernel
from graspcert.verifier.lattice import Ball, Centres, Codes, Lattice
from graspcert.verifier.records import EVENT_TYPES, type_event
from graspcert.verifier.world.spec import type_header_and_world
from tests.support import EXAMPLES
from tests.support.traces import Record, clone, example, renumber

NAMES = sorted(p.stem for p in EXAMPLES.glob("*.jsonl"))


def test_every_event_type_has_its_checks() -> None:
    assert set(kernel.FOR_TYPE) == set(EVENT_TYPES)
    for t, checks in kernel.FOR_TYPE.items():
        assert checks[:2] == (kernel.check_format, kernel.check_bounds), t
        assert list(checks) == [c for c in kernel.CHECKS if c in checks], t  # in order
    used = {c for checks in kernel.FOR_TYPE.values() for c in checks}
    assert used == set(kernel.CHECKS)


def silent_skipped(records: list[Record]) -> int:
    """Replay the kernel over the records; assert every skipped check is silent; return
    how many (event, skipped check) pairs were run."""
    hdr, _, _ = type_header_and_world(json.loads(json.dumps(records[0])))
    assert hdr is not None
    st = kernel.start(hdr)
    ran = 0
    for rec in records[1:]:
        ev = type_event(json.loads(json.dumps(rec)), st.lat.n)
        list(kernel.check(st, ev))
        for c in kernel.CHECKS:
            if c not in kernel.FOR_TYPE[ev["type"]]:
                assert list(c(st, ev)) == [], (c.__name__, ev["seq"], ev["type"])
                ran += 1
        kernel.advance(st, ev)
    return ran


@pytest.mark.parametrize("name", NAMES)
def test_skipped_checks_are_silent_on_the_examples(name: str) -> None:
    assert silent_skipped(example(name)) > 0


@pytest.mark.parametrize("name", ["two-link-detour", "walled-target", "four-joint-maze"])
def test_skipped_checks_are_silent_on_forgeries(name: str) -> None:
    """Out of turn events, events with every field of another type's checks broken: a
    skipped check still finds nothing, because it only ever looks at its own types."""
    recs = example(name)
    forged = clone(recs)
    for r in forged[1:]:
        if r["type"] == "sense":
            r["forbidden"] = sorted({*map(tuple, r["forbidden"]), tuple(r["at"])})
            r["forbidden"] = [list(p) for p in r["forbidden"]]
        elif r["type"] == "moves":
            r["points"] = list(reversed(r["points"]))
        elif r["type"] == "blocked":
            r["at"], r["next"] = r["next"], r["at"]
    shuffled = renumber([forged[0], *forged[2:], forged[1]])
    assert silent_skipped(renumber(forged)) > 0
    assert silent_skipped(shuffled) > 0


def test_covering_sees_the_newest_centre() -> None:
    """Without a byte per point (6 x 2^24 points), the centres are compared one by one:
    a point inside only the newest ball is found, however the earlier questions went."""
    tall = 1 << 24
    lat = Lattice((0.0, 0.0), (5.0, float(tall - 1)), (6, tall), "axis")
    ball = Ball.of(lat, 1.0)
    stencil = [(-1, 0), (0, -1), (0, 0), (0, 1), (1, 0)]
    codes = Codes(lat, stencil)
    centres = Centres(lat, ball, codes, frozenset(stencil))
    assert centres.marks is None
    for y in range(12):
        codes.next_event()
        # a point no ball holds yet: asked, and answered "none" with the centres so far
        assert centres.covering([(5, 100 + y)]) is None
        codes.next_event()
        centres.add((0, 3 * y), y + 1, [])
        codes.next_event()
        assert centres.covering([(1, 3 * y)]) == ((1, 3 * y), (0, 3 * y))


@pytest.mark.parametrize("tall", [6, 1 << 24])
def test_lost_finds_every_earlier_forbidden_point_of_the_ball(tall: int) -> None:
    """Invariant 4 (a), ``stays-forbidden``: the points some earlier call reported
    forbidden that lie in Y(c) and are missing from Q(c), with a byte per point (6 x 6)
    and without (6 x 2^24: the learned codes kept sorted)."""
    lat = Lattice((0.0, 0.0), (5.0, float(tall - 1)), (6, tall), "axis")
    ball = Ball.of(lat, 1.0)
    stencil = [(-1, 0), (0, -1), (0, 0), (0, 1), (1, 0)]
    codes = Codes(lat, stencil)
    centres = Centres(lat, ball, codes, frozenset(stencil))
    assert (centres.marks is None) == (tall > 6)
    for c, q in (((1, 1), [(1, 2), (2, 1)]), ((4, 4), [(4, 5)]), ((2, 3), [(1, 3)])):
        codes.next_event()
        centres.add(c, 1, q)
    code = codes.code
    for at, q, want in (((2, 2), [], [(1, 2), (2, 1)]), ((2, 2), [(1, 2)], [(2, 1)]),
                        ((2, 2), [(1, 2), (2, 1)], []), ((4, 5), [], [(4, 5)]),
                        ((0, 0), [], [])):
        codes.next_event()
        got = centres.lost(codes.ball_codes(at), codes.said(at, q))
        assert got.tolist() == sorted(map(code, want)), (at, q)
