"""The commands on scenarios: ``run`` (a scenario to its proof trace), ``scenarios`` (the
built-ins), ``new`` (a template that runs) and ``check`` (what a run would use)."""

from __future__ import annotations

import argparse
import json
import math
import re
import sys
import time
import tomllib
from pathlib import Path

from graspcert import scenarios
from graspcert.api import load_scenario
from graspcert.authoring import check, start_meetings, template
from graspcert.cli import view
from graspcert.cli.policy import (
    UsageError,
    check_out,
    default_path,
    given,
    json_status,
    not_a_scenario,
    safe_name,
    scenario_file,
)
from graspcert.cli.progress import LoadProgress, shown
from graspcert.cli.running import do_run
from graspcert.reference.scenario import Scenario, StartForbidden


def output_path(arg: str | None, sc: Scenario, sc_file: Path | None = None,
                force: bool = False) -> Path:
    """The trace file of ``run``: ``-o`` or ``<name>.trace.jsonl`` here, writable."""
    path = given("-o", arg)
    if path is not None:
        out, where = path, f"-o {path}"
    else:
        out = Path(f"{safe_name(sc.name)}.trace.jsonl")
        where = default_path(out, "trace file", "give another with -o FILE")
    not_a_scenario(where, out, sc_file)
    check_out(out, where, force)
    return out


def cmd_run(a: argparse.Namespace) -> int:
    if a.dry_run:
        return cmd_check(argparse.Namespace(scenario=a.scenario, json=a.json))
    progress = shown(a.json)
    t0 = time.monotonic()
    with LoadProgress(enabled=progress) as stage:
        sc = load_scenario(a.scenario, stage)
    took = time.monotonic() - t0
    if took >= 1.0 and progress:  # a URDF arm, B_T found by a walk of the joint prefixes
        print(f"  loaded {sc.name} in {took:.1f}s: {sc.lattice.dim} joints, "
              f"{sc.lattice.size:,} lattice points, B_T {len(sc.targets)}", file=sys.stderr)
    sc_file = scenario_file(a.scenario)
    overrides = {k: v for k, v in (("memory", a.memory), ("target_order", a.order),
                                   ("planner", a.planner)) if v}
    if overrides:
        sc = sc.with_options(**overrides)
    out = output_path(a.output, sc, sc_file, a.force)
    mode = a.view if a.view is not None or a.rrd is None else "save"  # --rrd alone saves
    if a.joints and mode is None:
        raise UsageError("--joints: only with --view or --rrd (it picks the joints drawn)")
    if a.slice and mode is None:
        raise UsageError("--slice: only with --view or --rrd (it picks the slice drawn)")
    if mode is not None:
        return view.run_with_view(sc, out, mode, a, sc_file)
    return do_run(sc, out, a.json)


def cmd_scenarios(a: argparse.Namespace) -> int:
    """One line per built-in, from its file alone: loading a URDF arm and finding its B_T
    takes seconds, and the built-ins are checked by the tests.  ``--show NAME`` prints a
    built-in's file; ``--json`` one JSON object for scripts."""
    if a.show is not None:
        if a.show not in scenarios.names():
            raise UsageError(f"--show: no built-in scenario {a.show!r} (built-ins: "
                             f"{', '.join(scenarios.names())})")
        sys.stdout.write(scenarios.path(a.show).read_text(encoding="utf-8"))
        return 0
    rows = []
    for name in scenarios.names():
        data = tomllib.loads(scenarios.path(name).read_text(encoding="utf-8"))
        first = str(data.get("description", "")).strip().split("\n\n")[0].replace("\n", " ")
        points = data["space"]["points"]
        robot = data["robot"]["kind"]
        rows.append({"name": name, "robot": robot, "arm": data["robot"].get("urdf"),
                     "joints": len(points), "lattice_points": math.prod(points),
                     "description": first, "default": name == scenarios.DEFAULT})
    if a.json:
        print(json.dumps({"scenarios": rows}, separators=(",", ":")))
        return 0
    for r in rows:
        arm = f" ({r['arm']})" if r["arm"] else ""
        print(f"{r['name']:24s} {r['joints']} joints{arm}, {r['lattice_points']:>13,} "
              f"lattice points. {r['description']}")
    return 0


def cmd_new(a: argparse.Namespace) -> int:
    """``graspcert new FILE --robot KIND``: a commented scenario that runs as it is
    (``--robot urdf --urdf PATH``: for that arm, :mod:`graspcert.template_urdf`)."""
    out = Path(a.file)
    if out.suffix != ".toml":
        raise UsageError(f"{out}: a scenario file name ends in .toml")
    if out.exists() and not a.force:
        raise UsageError(f"{out}: exists; give --force to write over it")
    if out.exists() and not out.is_file():
        raise UsageError(f"{out}: exists and is not a regular file")
    name = re.sub(r"[^A-Za-z0-9._-]+", "-", out.stem).strip("-") or "my-scene"
    if a.urdf is not None and a.robot != "urdf":
        raise UsageError("--urdf: only with --robot urdf")
    if a.tip is not None and a.urdf is None:
        raise UsageError("--tip: only with --urdf (the built-in arm's tip is fixed)")
    if a.srdf is not None and a.urdf is None:
        raise UsageError("--srdf: only with --urdf")
    if a.urdf is not None:
        if not out.parent.is_dir():
            raise UsageError(f"{out}: folder {out.parent} does not exist")
        from graspcert.template_urdf import urdf_template
        given("--urdf", a.urdf, "path")  # not empty (a path or a package:// URI, kept as is)
        if a.srdf is not None:
            given("--srdf", a.srdf, "path")
        text = urdf_template(name, out, str(a.urdf), a.tip, a.srdf)
    else:
        text = template(a.robot, name, str(out))
    out.write_text(text, encoding="utf-8")
    print(f"wrote {out} (a {a.robot} scenario); run it with: graspcert run {out}")
    return 0


def cmd_check(a: argparse.Namespace) -> int:
    """``graspcert check FILE`` (``run --dry-run``): load and validate a scenario, print
    what a run would use and any warning; nothing is run or written.  A forbidden start
    of a urdf arm lists every pair that meets (stdout) before its one line (stderr)."""
    try:
        sc = load_scenario(a.scenario)
    except StartForbidden as e:
        if a.json:
            json_status("BAD-INPUT", 2, str(e), meetings=[
                {"phrase": m.phrase, "links": list(m.links) if m.links else None}
                for m in e.meetings], allowed_pairs=e.suggested_pairs())
            print(f"graspcert: error: {e}", file=sys.stderr)
            return 2
        print("\n".join(start_meetings(e)))
        raise
    rep = check(sc)
    if a.json:
        print(json.dumps({"status": "VALID", "exit": 0, "scenario": a.scenario,
                          **rep.as_dict()},
                         separators=(",", ":"), ensure_ascii=False))
        return 0
    width = max(len(k) for k, _ in rep.facts)
    print(f"{a.scenario}: a valid scenario")
    for k, v in rep.facts:
        print(f"  {k:<{width}}  {v}")
    for w in rep.warnings:
        print(f"  warning: {w}")
    return 0
