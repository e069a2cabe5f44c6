"""The viewer's files each hold one idea: none grows past about 600 lines."""

from __future__ import annotations

from tests.support import ROOT

MAX_LINES = 600


def test_no_viewer_module_over_600_lines() -> None:
    files = sorted((ROOT / "viewer").glob("*.py"))
    assert files
    sizes = {f.name: len(f.read_text().splitlines()) for f in files}
    assert {name: n for name, n in sizes.items() if n > MAX_LINES} == {}
