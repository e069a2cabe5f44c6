"""The ``graspcert-verify`` command (also ``python -m graspcert.verifier``, ``graspcert verify``).

    graspcert-verify [--json] [--no-world] TRACE...

For each trace: the status line (ACCEPTED / REJECTED) on stdout, the violations and
notes on stderr; with ``--json`` one JSON object per trace on stdout instead.
Exit status: 0 every trace accepted; 1 some trace rejected; 2 some input unusable
(unreadable, not a trace, unknown version) or bad command line - 2 wins over 1;
3 an internal error of the verifier.  Unusable input prints one line
``graspcert-verify: error: <message>`` on stderr, never a traceback.
"""

from __future__ import annotations

import argparse
import json
import sys
from typing import NoReturn

from graspcert.verifier import check
from graspcert.verifier.records import UnusableTrace

PROG = "graspcert-verify"


class _UsageError(Exception):
    pass


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:
        raise _UsageError(message)


def build_parser(prog: str = PROG) -> argparse.ArgumentParser:
    p = _Parser(prog=prog, description="Check graspcert proof traces against the theorem: "
                "is each a correct run of the paper's Algorithm, with its claim proved?")
    p.add_argument("traces", nargs="+", metavar="TRACE", help="a trace file (.jsonl or gzip)")
    p.add_argument("--json", action="store_true",
                   help="print one JSON object per trace on stdout (see docs/verifier.md)")
    p.add_argument("--no-world", action="store_true",
                   help="skip ground truth (for traces recorded from a real robot)")
    return p


def _error(prog: str, message: str) -> None:
    print(f"{prog}: error: {' '.join(message.split())}", file=sys.stderr)


def main(argv: list[str] | None = None, prog: str = PROG) -> int:
    """Run the command; returns the exit status.  ``prog`` names it in messages."""
    try:
        a = build_parser(prog).parse_args(argv)
    except _UsageError as e:
        _error(prog, str(e))
        if "--json" in (sys.argv[1:] if argv is None else argv):  # still one object
            print(json.dumps({"trace": None, "status": "USAGE-ERROR", "accepted": False,
                              "error": " ".join(str(e).split())}, separators=(",", ":")))
        return 2
    worst = 0
    for path in a.traces:
        try:
            report = check(path, world=not a.no_world)
        except UnusableTrace as e:
            msg = str(e)
            if not msg.startswith(path):
                msg = f"{path}: {msg}"
            _error(prog, msg)
            if a.json:
                print(json.dumps({"trace": path, "status": "UNUSABLE", "accepted": False,
                                  "error": msg}, separators=(",", ":")))
            worst = max(worst, 2)
            continue
        except Exception as e:  # a bug in the verifier: one line, exit 3
            msg = f"{e.__class__.__name__}: {' '.join(str(e).split())[:200]}"
            print(f"{prog}: internal error on {path}: {msg}", file=sys.stderr)
            if a.json:
                print(json.dumps({"trace": path, "status": "INTERNAL-ERROR", "accepted": False,
                                  "error": msg}, separators=(",", ":")))
            return 3
        if a.json:
            print(json.dumps(report.as_dict(path), separators=(",", ":")))
        else:
            head, diag = report.lines(path)
            print(head)
            for line in diag:
                print(line, file=sys.stderr)
        if not report.accepted:
            worst = max(worst, 1)
    sys.stdout.flush()
    return worst
