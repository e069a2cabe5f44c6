"""Fixtures shared by the test rooms (tests/reference/, tests/verifier/, tests/viewer/
and the system tests at the top).

The helpers themselves are plain functions in the support package (``tests.support``:
paths and the subprocess environment; ``tests.support.traces``: producing, editing and
checking traces; ``tests.support.oracle``: the omniscient oracle;
``tests.support.strategies``: hypothesis strategies over the scene generator,
``graspcert.campaigns.scenes``). ``python -m pytest`` from the
repository collects everything under tests/ (``testpaths``); each folder is a package,
so a test module's name may repeat from one room to another.
"""

from __future__ import annotations

import pytest
from hypothesis import HealthCheck, settings

# Hypothesis's two clocks off for every test: no deadline per example and no "too slow"
# health check (a test that sets suppress_health_check names too_slow itself), so that no
# test depends on how fast or how busy the machine is (the tests run on every core at
# once, pyproject.toml).  Its example database stays .hypothesis/ (shared by the xdist
# workers, which it allows).
settings.register_profile("graspcert", deadline=None,
                          suppress_health_check=[HealthCheck.too_slow])
settings.load_profile("graspcert")


@pytest.fixture
def no_display(monkeypatch: pytest.MonkeyPatch) -> None:
    """No display for this test, and CI set: a command that would open a viewer saves a
    recording instead (``graspcert view`` without a display), and nothing is spawned."""
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    monkeypatch.setenv("CI", "1")
