"""The ``graspcert`` commands and their options: :func:`build_parser`.

A command line that does not parse raises :class:`~graspcert.cli.policy.UsageError`
(one line, exit status 2) instead of argparse's own exit.
"""

from __future__ import annotations

import argparse
import importlib
from collections.abc import Callable
from typing import NoReturn

from graspcert.cli.policy import UsageError
from graspcert.reference import __version__
from graspcert.reference.options import MEMORY_MODES, PLANNERS, TARGET_ORDERS


def _lazy(module: str, name: str) -> Callable[[argparse.Namespace], int]:
    """A command's handler, ``graspcert.cli.<module>.<name>``, imported when it runs:
    the parser itself (and ``--version``, ``--help``) loads no command's machinery."""
    def handler(a: argparse.Namespace) -> int:
        mod = importlib.import_module(f"graspcert.cli.{module}")
        code: int = getattr(mod, name)(a)
        return code

    handler.__name__ = name
    return handler

DESCRIPTION = ("The graspcert command: run scenarios, list, write, check and place them, run the "
               "demo, import a MoveIt scene, view a trace in Rerun, run campaigns of verified "
               "runs, and (graspcert verify) hand a trace to graspcert-verify.")

_FORCE_HELP = "write over an existing file that is not a graspcert trace or Rerun recording"


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:
        raise UsageError(message)


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="graspcert", description=DESCRIPTION)
    p.add_argument("--version", action="version", version=f"graspcert {__version__}")
    sub = p.add_subparsers(dest="command", parser_class=_Parser)
    r = sub.add_parser("run", help="run the Algorithm on a scenario and write its proof trace")
    r.add_argument("scenario", help="a scenario file, or a built-in name (graspcert scenarios)")
    r.add_argument("-o", "--output", help="trace file (.jsonl, or .jsonl.gz for gzip); "
                   "default <name>.trace.jsonl here, the scenario name made a plain file name")
    r.add_argument("--json", action="store_true", help="print one JSON object with the result")
    r.add_argument("--memory", choices=MEMORY_MODES, help="override options.memory")
    r.add_argument("--order", choices=TARGET_ORDERS, help="override options.target_order")
    r.add_argument("--planner", choices=PLANNERS, help="override options.planner (PI's search)")
    r.add_argument("--view", nargs="?", const="auto", choices=("auto", "spawn", "serve", "save"),
                   help="stream the run to Rerun while it happens: spawn the native viewer, "
                   "serve the web viewer on 127.0.0.1, or save an .rrd (default: spawn when "
                   "there is a display, else save)")
    r.add_argument("--rrd", metavar="FILE.rrd", help="also write the recording here (alone, "
                   "it means --view save; the default for save: next to the trace)")
    r.add_argument("--joints", metavar="I,J[,K]", help="with --view: the joints to draw, as "
                   "for graspcert view --joints")
    r.add_argument("--slice", metavar="I,J", help="with --view: the two joints of the slice "
                   "through the robot, as for graspcert view --slice")
    r.add_argument("--dry-run", action="store_true",
                   help="only check the scenario and print what the run would use "
                   "(as graspcert check)")
    r.add_argument("--force", action="store_true", help=_FORCE_HELP)
    r.set_defaults(func=_lazy("runs", "cmd_run"))
    s = sub.add_parser("scenarios", help="list the built-in scenarios")
    s.add_argument("--show", metavar="NAME", help="print a built-in's scenario file")
    s.add_argument("--json", action="store_true", help="print one JSON object for scripts")
    s.set_defaults(func=_lazy("runs", "cmd_scenarios"))
    n = sub.add_parser("new", help="write a commented scenario template that runs as it is")
    n.add_argument("file", help="the scenario file to write (NAME.toml)")
    n.add_argument("--robot", choices=("cspace", "planar-arm", "urdf"), default="planar-arm",
                   help="the robot kind (default planar-arm)")
    n.add_argument("--urdf", metavar="PATH", help="with --robot urdf: your arm's URDF file; "
                   "the template names its joints, limits and tip, the object at the "
                   "start's tool point")
    n.add_argument("--tip", metavar="LINK", help="with --urdf: the tip link (default: the "
                   "last link of the longest chain from the root)")
    n.add_argument("--srdf", metavar="PATH", help="with --urdf: the arm's SRDF, whose "
                   "disabled pairs become allowed pairs")
    n.add_argument("--force", action="store_true", help="write over an existing file")
    n.set_defaults(func=_lazy("runs", "cmd_new"))
    ck = sub.add_parser("check", help="validate a scenario and print what a run would use")
    ck.add_argument("scenario", help="a scenario file, or a built-in name")
    ck.add_argument("--json", action="store_true", help="print one JSON object")
    ck.set_defaults(func=_lazy("runs", "cmd_check"))
    fk = sub.add_parser("fk", help="where the tool point and the links are, at the start or "
                        "at given joint values (to place a scene)")
    fk.add_argument("scenario", help="a scenario file, or a built-in name")
    fk.add_argument("--q", metavar="V1,V2,...", help="the joint values, one per joint, "
                    "inside X (default: the scenario's start.q)")
    fk.add_argument("--json", action="store_true", help="print one JSON object")
    fk.set_defaults(func=_lazy("placing", "cmd_fk"))
    im = sub.add_parser("import-scene", help="a MoveIt scene's boxes and spheres as "
                        "a scenario's obstacles (docs/scenes.md)")
    im.add_argument("scene", help="the scene file: SCENE.scene (MoveIt's text format) or "
                    "SCENE.yaml (a moveit_msgs/PlanningScene)")
    im.add_argument("--robot", required=True, metavar="SCENARIO",
                    help="a urdf scenario (a built-in name or a file) whose robot, lattice, "
                    "sensor, start and targets the new scenario keeps")
    im.add_argument("-o", "--output", required=True, metavar="OUT.toml",
                    help="the scenario file to write")
    im.add_argument("--force", action="store_true", help="write over an existing file")
    im.set_defaults(func=_lazy("scenes", "cmd_import_scene"))
    ip = sub.add_parser("import-problems", help="a problem set (sceneNNNN.yaml and "
                        "requestNNNN.yaml files) as scenarios and a campaign (docs/scenes.md)")
    ip.add_argument("folder", help="the problem set's folder")
    ip.add_argument("--robot", required=True, metavar="SCENARIO",
                    help="a urdf scenario (a built-in name or a file) whose robot, lattice "
                    "and sensor every problem's scenario keeps")
    ip.add_argument("-o", "--output", required=True, metavar="DIR",
                    help="the folder to write: problems/*.toml and campaign.toml")
    ip.add_argument("--force", action="store_true", help="write into a folder that is "
                    "not empty")
    ip.set_defaults(func=_lazy("scenes", "cmd_import_problems"))
    d = sub.add_parser("demo", help="run the default built-in scenario")
    d.add_argument("--dir", default="graspcert-demo", help="output folder (default graspcert-demo)")
    d.add_argument("--force", action="store_true", help=_FORCE_HELP)
    d.set_defaults(func=_lazy("view", "cmd_demo"))
    v = sub.add_parser("view", help="show a proof trace in Rerun (docs/viewer.md)")
    v.add_argument("trace", help="a proof trace (.jsonl or .jsonl.gz) from any producer")
    v.add_argument("--save", metavar="FILE.rrd", help="write a Rerun recording (the default, "
                   "as <trace name>.rrd, when there is no display)")
    v.add_argument("--spawn", action="store_true", help="open the native Rerun viewer")
    v.add_argument("--serve", action="store_true",
                   help="serve the web viewer on 127.0.0.1 until Ctrl-C")
    v.add_argument("--verify", action="store_true",
                   help="run the verifier and mark every violation on the timeline")
    v.add_argument("--joints", metavar="I,J[,K]",
                   help="joints to draw for a space of more than 3 (default 0,1,2; for a "
                   "urdf arm the three along which q0 and B_T differ most)")
    v.add_argument("--slice", metavar="I,J",
                   help="for 3 joints or more: the two joints of the slice through the robot's "
                   "configuration, every other joint held at its value (default: the first "
                   "two drawn joints)")
    v.add_argument("--force", action="store_true", help=_FORCE_HELP)
    v.set_defaults(func=_lazy("view", "cmd_view"))
    c = sub.add_parser("campaign", help="many verified runs from a spec, summarised and "
                       "plotted (docs/campaigns.md)")
    c.add_argument("spec", help="a campaign spec (TOML; docs/campaigns.md)")
    c.add_argument("-o", "--output", required=True, metavar="DIR",
                   help="the campaign's folder (new, or with --resume the one to continue)")
    c.add_argument("--jobs", type=int, metavar="N",
                   help="worker processes (default: the number of cores)")
    c.add_argument("--dask", metavar="ADDRESS", help="run on a Dask cluster: the scheduler's "
                   "address, or 'local' for a LocalCluster here (pip install 'graspcert[dask]')")
    c.add_argument("--resume", action="store_true", help="continue the campaign in DIR: "
                   "runs whose trace and row are there and verify are not made again")
    c.set_defaults(func=_lazy("campaign", "cmd_campaign"))
    vf = sub.add_parser("verify", add_help=False,
                        help="check proof traces with the independent verifier "
                        "(graspcert-verify; docs/verifier.md)")
    vf.add_argument("args", nargs=argparse.REMAINDER,
                    help="TRACE... [--json] [--no-world], passed to graspcert-verify")
    vf.set_defaults(func=_lazy("verify", "cmd_verify"))
    return p
