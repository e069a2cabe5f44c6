"""Point lists typed by packing (verifier/fields.py ``points``): a long list is packed into
int64 rows, and its items are then known to be integers without a type test of each
when the line holds neither ``true`` nor ``false``.  Every other value must still be
refused, naming the field, and the packed rows must be the points.
"""

from __future__ import annotations

import json
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from graspcert.verifier import fields as F
from tests.support.traces import builtin, clone, invariants, produce, verify

# a JSON value that may stand where a coordinate goes
ITEMS = st.one_of(st.integers(-5, 5), st.integers(-2**70, 2**70), st.booleans(),
                  st.floats(allow_nan=False, allow_infinity=False), st.text(max_size=2),
                  st.none())


@settings(max_examples=300, deadline=None)
@given(st.integers(1, 4).flatmap(lambda n: st.tuples(st.just(n), st.lists(
    st.lists(st.one_of(st.integers(-40, 40), ITEMS), min_size=n, max_size=n), max_size=40))))
def test_points_agree_with_a_test_of_each_item(case: tuple[int, list[list[Any]]]) -> None:
    n, v = case
    v = json.loads(json.dumps(v))  # as the decoder gives it
    text = json.dumps(v)
    bools = "true" in text or "false" in text
    want_ok = all(type(x) is int for p in v for x in p)
    try:
        got = F.points(v, n, "k", bools=bools)
    except F.FormatError as e:
        assert not want_ok, e
        assert str(e).startswith("k[") and "integers" in str(e)
        return
    assert want_ok
    assert list(got) == [tuple(p) for p in v]
    if got.rows is not None:
        assert len(v) >= F.PACK_FROM
        assert not got.rows.flags.writeable
        assert got.rows.tolist() == v
    elif len(v) >= F.PACK_FROM:  # only a coordinate beyond int64 keeps rows from a long list
        assert any(not -2**63 <= x < 2**63 for p in v for x in p)


@pytest.mark.parametrize("bad", [True, False, 1.0, "1", None, [1]])
def test_a_non_integer_in_a_long_list_is_refused_either_way(bad: Any) -> None:
    v = [[i, i + 1] for i in range(F.PACK_FROM + 3)]
    v[F.PACK_FROM + 1][1] = bad
    for bools in (True, False) if type(bad) is not bool else (True,):
        with pytest.raises(F.FormatError, match=rf"k\[{F.PACK_FROM + 1}\]: expected a point"):
            F.points(v, 2, "k", bools=bools)


@pytest.fixture(scope="module")
def six(tmp_path_factory: pytest.TempPathFactory) -> list[dict[str, Any]]:
    """six-joint-giga's trace: a stencil of over a thousand offsets, long sensed sets."""
    return produce(builtin("six-joint-giga"), tmp_path_factory.mktemp("six") / "t.jsonl")


def _long_sense(records: list[dict[str, Any]]) -> int:
    return next(i for i, r in enumerate(records)
                if r["type"] == "sense" and len(r["forbidden"]) >= F.PACK_FROM)


@pytest.mark.parametrize("bad", [True, 1.0, "2", None])
def test_a_forged_coordinate_in_a_long_sensed_set_is_a_format_violation(
        six: list[dict[str, Any]], bad: Any) -> None:
    records = clone(six)
    i = _long_sense(records)
    records[i]["forbidden"][F.PACK_FROM][2] = bad
    report = verify(records)
    assert not report.accepted
    assert "format" in invariants(report)
    assert any(v.seq == records[i]["seq"] and "sense.forbidden" in v.message
               for v in report.violations)


@pytest.mark.parametrize("bad", [True, 0.0])
def test_a_forged_offset_in_the_stencil_is_a_format_violation(
        six: list[dict[str, Any]], bad: Any) -> None:
    records = clone(six)
    records[0]["stencil"][F.PACK_FROM][0] = bad
    report = verify(records)
    assert not report.accepted
    assert any("header.stencil" in v.message and "integers" in v.message
               for v in report.violations)


def test_the_words_true_and_false_in_a_string_keep_an_honest_run_accepted(
        six: list[dict[str, Any]]) -> None:
    records = clone(six)
    records[0]["scenario"]["description"] = "true or false: the stencil is typed item by item"
    report = verify(records)
    assert report.accepted, report.violations[:2]


def test_packed_rows_are_the_points(six: list[dict[str, Any]]) -> None:
    packed = 0
    for r in six[1:]:
        for key in ("forbidden", "path", "points"):
            if key in r and len(r[key]) >= F.PACK_FROM:
                got = F.points(r[key], 6, key, bools=False)
                assert got.rows is not None
                assert np.array_equal(got.rows, np.array(r[key], dtype=np.int64))
                packed += 1
    assert packed >= 5
