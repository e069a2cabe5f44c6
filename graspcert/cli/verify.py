"""``graspcert verify``: the independent verifier's own command line (``graspcert-verify``,
:mod:`graspcert.verifier.cli`) under the name ``graspcert verify``; it exits as that
command does.  The verifier is imported when the command runs, not at start-up."""

from __future__ import annotations

import argparse


def cmd_verify(a: argparse.Namespace) -> int:
    """``graspcert verify ARGS``: the verifier's own command line, named ``graspcert verify``."""
    from graspcert.verifier.cli import main as verify_main

    code: int = verify_main(list(a.args), prog="graspcert verify")
    return code
