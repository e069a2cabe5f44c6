"""Failure reasons in a campaign's rows and summary are cut at a word (issue 22: a
reason read "...; use a" where the scenario said "use at least 0.6")."""

from __future__ import annotations

from hypothesis import given
from hypothesis import strategies as st

from graspcert.campaigns.text import clip

_words = st.lists(st.text("abcdefghij0123456789.;:", min_size=1, max_size=12), max_size=30)


@given(_words, st.integers(5, 80))
def test_a_cut_reason_ends_at_a_word(words: list[str], limit: int) -> None:
    line = " ".join(words)
    out = clip(line, limit)
    assert len(out) <= limit
    if len(line) <= limit:
        assert out == line
        return
    assert out.endswith("…")
    head = out[:-1]
    assert line.startswith(head)
    window = line[:limit - 1]
    if window.rfind(" ") > len(window) // 2:  # a space to cut at: never mid-word
        assert line[len(head)] in " ,;:"


def test_white_space_becomes_single_spaces() -> None:
    assert clip("a\n  b\tc", 100) == "a b c"


def test_the_scenario_message_of_issue_22() -> None:
    why = ("sensor.radius: 0.25 is less than one lattice move (the ball must hold the "
           "blocked next point); use at least 0.6")
    assert clip(why, 100) == ("sensor.radius: 0.25 is less than one lattice move (the ball "
                              "must hold the blocked next point); use…")
    assert clip(why, 200) == why
