"""The small Python API of graspcert (re-exported by the package, lazily)::

    import graspcert
    sc = graspcert.load_scenario("two-link-detour")   # a built-in name or a path
    result = graspcert.run(sc, "detour.jsonl")        # writes the proof trace
    for record in graspcert.read_trace("detour.jsonl"):
        print(record["type"])
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path

from graspcert import scenarios
from graspcert.reference.algorithm import Run, RunResult
from graspcert.reference.algorithm import run as _run
from graspcert.reference.scenario import Scenario, ScenarioError
from graspcert.reference.scenario import load as _load
from graspcert.traces.io import Observer, TraceWriter, read_trace

__all__ = [
    "RunResult",
    "Scenario",
    "ScenarioError",
    "load_scenario",
    "read_trace",
    "run",
]


def load_scenario(name_or_path: str | Path,
                  on_stage: Callable[[str], None] | None = None) -> Scenario:
    """A built-in scenario by name, or a scenario file by path (``on_stage``, if
    given, is told in words what a long load is doing)."""
    p = Path(name_or_path)
    if not p.exists() and str(name_or_path) in scenarios.names():
        p = scenarios.path(str(name_or_path))
    elif not p.exists():
        raise ScenarioError(
            f"{name_or_path}: no such file or built-in scenario "
            f"(built-ins: {', '.join(scenarios.names())})"
        )
    return _load(p) if on_stage is None else _load(p, on_stage)


def run(
    scenario: Scenario,
    trace_path: str | Path | None = None,
    observers: Sequence[Observer] = (),
    on_progress: Callable[[Run], None] | None = None,
) -> RunResult:
    """Run the Algorithm; stream the proof trace to ``trace_path`` (if given)."""
    with TraceWriter(trace_path, observers) as writer:
        return _run(scenario, writer, on_progress)
