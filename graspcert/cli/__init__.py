"""The ``graspcert`` command line (the console script ``graspcert = graspcert.cli:main``).

Exit status: 0 done, 2 bad input (one line on stderr naming the problem), 3 a sign the
exact planar-arm geometry left undecided at its precision cap (never seen; one line, and
a run keeps the trace written so far, without its ``end`` record), 130 interrupted by
Ctrl-C or SIGTERM (the trace written so far is kept, without its ``end`` record; a gzip
trace is still a complete gzip file).  ``graspcert verify`` exits as
``graspcert-verify`` does.

One module per idea:

* :mod:`.parser`: the commands and their options (``build_parser``);
* :mod:`.policy`: the output policy: one-line errors and exit statuses, the ``--json``
  objects of a command that stops short, which files may be written over, plain file
  names for the default outputs;
* :mod:`.progress`: the progress lines of a long load or run, when stderr is a terminal;
* :mod:`.running`: one run as the commands make it (interrupts, its summary);
* one module per command group: :mod:`.runs` (``run``, ``new``, ``check``,
  ``scenarios``), :mod:`.placing` (``fk``), :mod:`.view` (``view``, ``demo``,
  ``run --view``), :mod:`.verify` (``verify``), :mod:`.campaign` (``campaign``).

Start-up stays light (``graspcert --version`` and a small run): Rerun and the viewer,
the verifier, and the campaign machinery (multiprocessing, Dask, matplotlib) are
imported inside the commands that use them, and only there.
"""

from __future__ import annotations

import argparse
import sys

from graspcert.cli import policy, verify
from graspcert.cli.parser import build_parser

__all__ = ["build_parser", "main"]


def main(argv: list[str] | None = None) -> int:
    args = sys.argv[1:] if argv is None else argv
    if args[:1] == ["verify"]:  # every option goes to the verifier's own parser
        return verify.cmd_verify(argparse.Namespace(args=args[1:]))
    parser = build_parser()

    def command() -> int:
        a = parser.parse_args(argv)
        if not getattr(a, "func", None):
            parser.print_help()
            return 2
        code: int = a.func(a)
        return code

    return policy.exit_status(command, policy.wants_json(args))
