"""The command line's output policy: what a command prints when it cannot go on, and
which files it may write.

* **One line, an exit status.**  Bad input is one line ``graspcert: error: …`` on
  stderr and exit status 2 (:class:`UsageError`, a scenario's own
  :class:`~graspcert.reference.scenario.ScenarioError`, a file that cannot be read); a
  sign the exact geometry left undecided is 3; Ctrl-C or SIGTERM is 130
  (:func:`exit_status`).
* **``--json``: one object, whatever happens.**  ``run``, ``check``, ``scenarios`` and ``fk``
  with ``--json`` print exactly one JSON object on stdout, errors too
  (:func:`json_status`: the status, the exit status and the message of stderr).
* **Writing over files.**  An output must be a regular file (not a folder, a named pipe
  or a device, ``/dev/null`` included) in a folder that exists, and an existing one is
  written over only when it is empty, a graspcert trace or a Rerun recording, unless
  ``--force`` (:func:`check_out`); never the scenario being run or a built-in's file
  (:func:`not_a_scenario`).
* **Default names.**  A scenario's name made a plain file name (:func:`safe_name`); a
  message names a default output as such (:func:`default_path`).
"""

from __future__ import annotations

import json
import os
import re
import sys
from collections.abc import Callable, Sequence
from pathlib import Path

from graspcert import scenarios
from graspcert.reference.scenario_fields import ScenarioError
from graspcert.traces.files import not_regular
from graspcert.traces.io import starts_as_trace

JSON_COMMANDS = ("run", "check", "scenarios", "fk")  # the commands whose --json is one object


class UsageError(Exception):
    """Bad input from the command line: print one line, exit 2."""


def plural(k: int, noun: str) -> str:
    return f"{k} {noun}{'' if k == 1 else 's'}"


def fail(msg: str, as_json: bool = False) -> int:
    """Bad input: one line on stderr (and with ``--json`` the object); exit status 2."""
    print(f"graspcert: error: {msg}", file=sys.stderr)
    if as_json:
        json_status("BAD-INPUT", 2, msg)
    return 2


def json_status(status: str, code: int, error: str, **fields: object) -> None:
    """``--json`` when a command stops short: still one object on stdout, with the status
    (BAD-INPUT, UNDECIDED, INTERRUPTED), the exit status and the message of stderr."""
    print(json.dumps({"status": status, "exit": code, "error": error, **fields}))


def wants_json(args: Sequence[str]) -> bool:
    """Whether the command line asks for one JSON object, known before it is parsed (so
    that a command line that does not parse gets its object too)."""
    return bool(args) and args[0] in JSON_COMMANDS and "--json" in args


def exit_status(command: Callable[[], int], as_json: bool) -> int:
    """Run a command; what stops it becomes one line on stderr (and with ``as_json`` the
    object on stdout) and its exit status, never a traceback."""
    try:
        return command()
    except (UsageError, ScenarioError) as e:
        return fail(str(e), as_json)
    except ArithmeticError as e:
        if not _undecided(e):
            raise
        # while loading (q0, an object's grasps): not bad input
        print(f"graspcert: error: {e}", file=sys.stderr)
        if as_json:
            json_status("UNDECIDED", 3, str(e))
        return 3
    except OSError as e:
        name = getattr(e, "filename", None)
        return fail(f"{name}: {e.strerror or e}" if name else str(e.strerror or e), as_json)
    except KeyboardInterrupt:
        print("graspcert: interrupted", file=sys.stderr)
        if as_json:
            json_status("INTERRUPTED", 130, "interrupted")
        return 130


def _undecided(e: BaseException) -> bool:
    """``e`` is the exact path's UndecidedSign; its module (and the arbitrary-precision
    library under it) is looked up, not imported: if it is not loaded, nothing raised it."""
    trig = sys.modules.get("graspcert.reference.exact_trig")
    return trig is not None and isinstance(e, trig.UndecidedSign)


# ---------------------------------------------------------------- file names


_UNSAFE = re.compile(r"[^A-Za-z0-9._-]")


def safe_name(name: str, fallback: str = "scenario") -> str:
    """A scenario name made into a plain file name for the current folder.

    Letters, digits, ``.``, ``_`` and ``-`` are kept, anything else becomes ``-``; no
    leading ``.`` or ``-`` (no hidden file, no option look-alike), at most 100
    characters, and ``fallback`` when nothing is left.  So ``../x/y`` gives ``x-y``.
    """
    return _UNSAFE.sub("-", name).lstrip(".-")[:100] or fallback


def given(opt: str, arg: str | None, what: str = "file name") -> Path | None:
    """The path of an option, or None when absent; an empty name is an error."""
    if arg is None:
        return None
    if not arg.strip():
        raise UsageError(f"{opt}: the {what} is empty")
    return Path(arg)


def default_path(path: Path, what: str, hint: str) -> str:
    """How a message names a default output path (no option was given for it)."""
    return f"{path} (the default {what}; {hint})"


# ---------------------------------------------------------------- writing over files


_RRD_MAGIC = b"RRF"  # a Rerun recording begins RRF0, RRF2, ... (the version after it)


def ours(path: Path) -> bool:
    """Whether an existing file is one graspcert may write over: empty, a trace (its
    first line a graspcert-trace header), or a Rerun recording."""
    try:
        with path.open("rb") as f:
            head = f.read(len(_RRD_MAGIC))
    except OSError:
        return False
    return not head or head == _RRD_MAGIC or starts_as_trace(path)


def check_out(path: Path, where: str, force: bool = False) -> Path:
    """A file to be written: not a folder, a named pipe or a device, in a folder that
    exists; an existing file only if :func:`ours` (or with ``force``).

    ``where`` names it in the message: the option and the path (``-o x.jsonl``), or
    :func:`default_path` for a name the command chose.
    """
    why = not_regular(path)
    if why is not None:
        raise UsageError(f"{where}: {why}")
    if not path.parent.is_dir():
        raise UsageError(f"{where}: folder {path.parent} does not exist")
    if path.exists() and not force and not ours(path):
        raise UsageError(f"{where}: the file exists and is not a graspcert trace or Rerun "
                         "recording; add --force to write over it")
    return path


def same_file(a: Path, b: Path) -> bool:
    try:
        return a.resolve() == b.resolve() or (a.exists() and b.exists() and os.path.samefile(a, b))
    except OSError:
        return False


def scenario_file(arg: str) -> Path | None:
    """The file a scenario argument names (as :func:`graspcert.load_scenario` finds it)."""
    p = Path(arg)
    if p.exists():
        return p
    return scenarios.path(arg) if arg in scenarios.names() else None


def not_a_scenario(label: str, path: Path, sc_file: Path | None) -> None:
    """Refuse to write over the scenario being run or any built-in scenario file."""
    if sc_file is not None and same_file(path, sc_file):
        raise UsageError(f"{label}: is the scenario file itself")
    for name in scenarios.names():
        if same_file(path, scenarios.path(name)):
            raise UsageError(f"{label}: is the file of the built-in scenario {name!r}")
