"""One run as the commands make it (``run``, ``run --view``, ``demo``): the proof trace
streamed under the interrupt gate, the stops that are not bad input (Ctrl-C: 130, an
undecided sign: 3, each keeping the trace so far), and its summary, in words or as the
``--json`` object."""

from __future__ import annotations

import json
import sys
from collections.abc import Sequence
from pathlib import Path

from graspcert.api import run
from graspcert.cli.policy import UsageError, json_status
from graspcert.cli.progress import Progress, shown
from graspcert.reference.algorithm import RunResult
from graspcert.reference.exact_trig import UndecidedSign
from graspcert.reference.scenario import Scenario
from graspcert.traces.io import Observer
from graspcert.traces.signals import deferred_interrupts


def summary(sc: Scenario, res: RunResult, trace: Path) -> dict[str, object]:
    """The ``--json`` object of a run that is done."""
    c = res.counts
    return {
        "status": "DONE",
        "exit": 0,
        "scenario": sc.name,
        "claim": res.claim,
        "grasp": None if res.grasp is None else list(res.grasp),
        "moves": c.moves,
        "path_changes": c.path_changes,
        "sensor_calls": c.sensor_calls,
        "plans": c.plans,
        "algorithm1_calls": c.algorithm1_calls,
        "known_forbidden": res.known_forbidden,
        "targets_left": res.targets_left,
        "events": res.events,
        "trace": str(trace),
    }


def print_human(sc: Scenario, res: RunResult, trace: Path) -> None:
    c = res.counts
    if res.grasp is not None:
        vals = sc.lattice.values([list(res.grasp)])[0]  # type: ignore[arg-type]
        q = ", ".join(f"{v:.4g}" for v in vals)
        print(f"{sc.name}: grasped at lattice point {list(res.grasp)} (q = [{q}])")
    else:
        print(f"{sc.name}: cannot grasp: every target of B_T was proved forbidden or unreachable")
    print(
        f"  moves {c.moves}, path changes {c.path_changes}, sensor calls {c.sensor_calls}, "
        f"plans {c.plans}, Algorithm 1 calls {c.algorithm1_calls}, "
        f"known forbidden {res.known_forbidden}"
    )
    print(f"  proof trace: {trace} ({res.events} events)")


def do_run(sc: Scenario, out: Path, as_json: bool, observers: Sequence[Observer] = ()) -> int:
    """Run ``sc`` writing its trace to ``out``; returns the exit status (0, 3 or 130)."""
    progress = Progress(enabled=shown(as_json))
    try:
        with deferred_interrupts():  # Ctrl-C never lands inside a record being written
            res = run(sc, out, observers=observers, on_progress=progress)
    except KeyboardInterrupt:
        msg = f"interrupted; the trace so far (no end record) is in {out}"
        print(f"graspcert: {msg}", file=sys.stderr)
        if as_json:
            json_status("INTERRUPTED", 130, msg, scenario=sc.name, trace=str(out))
        return 130
    except UndecidedSign as e:  # the geometry's precision cap: the run cannot go on
        msg = f"{e}; the run stopped, and the trace so far (no end record) is in {out}"
        print(f"graspcert: error: {msg}", file=sys.stderr)
        if as_json:
            json_status("UNDECIDED", 3, msg, scenario=sc.name, trace=str(out))
        return 3
    except OSError as e:
        raise UsageError(f"{out}: cannot write the trace ({e.strerror or e})") from None
    if as_json:
        print(json.dumps(summary(sc, res, out)))
    else:
        print_human(sc, res, out)
    return 0
