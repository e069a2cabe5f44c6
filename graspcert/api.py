"""The small Python API of graspcert (re-exported by the package, lazily); docs/api.md
documents it with examples that a test runs::

    import graspcert
    sc = graspcert.load_scenario("two-link-detour")   # a built-in name or a path
    sc = sc.with_options(planner="astar")             # the run options
    sc = graspcert.edit_scenario(sc, {"sensor.radius": 0.3})
    result = graspcert.run(sc, "detour.jsonl")        # writes the proof trace
    result.trajectory                                  # lattice points, q0 first
    for record in graspcert.read_trace("detour.jsonl"):
        print(record["type"])
"""

from __future__ import annotations

import copy
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

from graspcert import scenarios
from graspcert.reference.algorithm import Counts, Run, RunResult
from graspcert.reference.algorithm import run as _run
from graspcert.reference.scenario import Options, Scenario, ScenarioError
from graspcert.reference.scenario import load as _load
from graspcert.reference.scenario import parse as _parse
from graspcert.reference.scenario_fields import set_dotted
from graspcert.traces.io import Observer, TraceWriter, read_trace

__all__ = [
    "Counts",
    "Options",
    "RunResult",
    "Scenario",
    "ScenarioError",
    "edit_scenario",
    "load_scenario",
    "read_trace",
    "run",
    "scenario_from_dict",
]


def scenario_from_dict(data: Mapping[str, Any], folder: str | Path | None = None) -> Scenario:
    """A scenario from a mapping with the keys of a scenario file (docs/scenarios.md),
    checked as a file is; ``folder`` is where a relative URDF path is looked for."""
    return _parse(copy.deepcopy(dict(data)), folder=folder)


def edit_scenario(scenario: Scenario, changes: Mapping[str, Any]) -> Scenario:
    """The scenario with dotted keys set (``{"sensor.radius": 0.3, "options.planner":
    "astar"}``, as a campaign's grid sets them), checked again from the start: the
    result is what a file with those values would load as."""
    data = copy.deepcopy(scenario.spec)
    for key, value in changes.items():
        bad = set_dotted(data, key, value)
        if bad is not None:
            raise ScenarioError(f"{key}: {bad} is not a table")
    return _parse(data)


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
