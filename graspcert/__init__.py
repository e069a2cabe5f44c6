"""graspcert: a proof-producing grasping algorithm and its independent checker.

Everything installs under this one name: the producer ``graspcert.reference``, the
trace contract ``graspcert.traces``, the independent verifier ``graspcert.verifier``,
the viewer ``graspcert.viewer``, the built-in scenarios ``graspcert.scenarios`` and
the command line ``graspcert.cli``.  The small Python API::

    import graspcert
    sc = graspcert.load_scenario("two-link-detour")   # a built-in name or a path
    result = graspcert.run(sc, "detour.jsonl")        # writes the proof trace
    for record in graspcert.read_trace("detour.jsonl"):
        print(record["type"])

    from graspcert import verifier
    report = verifier.check("detour.jsonl")

``__all__`` lists the public names; docs/api.md documents them, with examples that
``tests/test_api_doc.py`` runs.  The API is loaded on first use, so that importing
``graspcert.verifier`` (the trusted checker) loads no producer code.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from graspcert.api import (
        Counts,
        Options,
        RunResult,
        Scenario,
        ScenarioError,
        edit_scenario,
        load_scenario,
        read_trace,
        run,
        scenario_from_dict,
    )
    from graspcert.reference import __version__

__all__ = [
    "Counts",
    "Options",
    "RunResult",
    "Scenario",
    "ScenarioError",
    "__version__",
    "edit_scenario",
    "load_scenario",
    "read_trace",
    "run",
    "scenario_from_dict",
]


def __getattr__(name: str) -> Any:
    """The API's names, imported when first asked for (PEP 562)."""
    if name == "__version__":
        from graspcert.reference import __version__ as version

        return version
    if name in __all__:
        from graspcert import api

        return getattr(api, name)
    raise AttributeError(f"module 'graspcert' has no attribute {name!r}")
