"""The verifier's files as a sceptic counts them (docs/trusted-base.md): line counts and
static import closures inside ``graspcert.verifier``.

A module's closure is the module and, recursively, every module of the verifier it
imports by name: ``from graspcert.verifier.x import y`` depends on ``x`` (and on ``x.y``
when that is a module), ``from graspcert.verifier import x`` on ``x`` only.  A package's
``__init__`` counts where it is imported by name, not for being the parent of a module
imported (its code is not what the importer calls)."""

from __future__ import annotations

import ast
import re
from pathlib import Path

from tests.support import ROOT

PREFIX = "graspcert.verifier"


def module_file(name: str) -> str | None:
    """The repository path of a verifier module, or None."""
    parts = name.split(".")[2:]
    base = ROOT / "verifier" / Path(*parts) if parts else ROOT / "verifier"
    if base.is_dir() and (base / "__init__.py").is_file():
        return (base / "__init__.py").relative_to(ROOT).as_posix()
    if base.with_suffix(".py").is_file():
        return base.with_suffix(".py").relative_to(ROOT).as_posix()
    return None


def imported(path: str) -> set[str]:
    """The verifier modules a file imports by name."""
    out: set[str] = set()
    tree = ast.parse((ROOT / path).read_text("utf-8"), filename=path)
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith(PREFIX):
            subs = [f"{node.module}.{a.name}" for a in node.names]
            mods = [m for m in subs if module_file(m) is not None]
            out.update(mods)
            if len(mods) < len(subs):  # some names are the module's own
                out.add(node.module)
        elif isinstance(node, ast.Import):
            out.update(a.name for a in node.names if a.name.startswith(PREFIX))
    return out


def closure(name: str) -> set[str]:
    """The files of a module's static import closure inside the verifier."""
    seen: set[str] = set()
    todo = [name]
    while todo:
        path = module_file(todo.pop())
        if path is None or path in seen:
            continue
        seen.add(path)
        todo.extend(imported(path))
    return seen


def lines(path: str) -> int:
    return len((ROOT / path).read_text("utf-8").splitlines())


PAGE = ROOT / "docs" / "trusted-base.md"
RINGS = {"kernel": "The kernel", "driver": "The driver and the header checks",
         "ground truth": "Ground truth"}
_ROW = re.compile(r"^(\| `(verifier/[^`]+\.py)` \| )(\d+)( \| ([a-z ]+) \|)", re.M)


def refresh(text: str) -> str:
    """The page with every listed file's count and each ring's total recounted (the
    rows, rings and words stay as written: a new file is still added by hand)."""
    text = _ROW.sub(lambda m: f"{m.group(1)}{lines(m.group(2))}{m.group(4)}", text)
    for ring, title in RINGS.items():
        mine = [lines(m.group(2)) for m in _ROW.finditer(text) if m.group(5) == ring]
        total = re.compile(re.escape(f"**{title}**") +
                           r"(.*?\*\*)\d+(\s+lines\s+in\s+)\d+(\s+files\*\*)", re.S)
        m = total.search(text)
        if m is not None:
            text = (text[:m.start()] + f"**{title}**{m.group(1)}{sum(mine)}{m.group(2)}"
                    f"{len(mine)}{m.group(3)}" + text[m.end():])
    return text


if __name__ == "__main__":  # python -m tests.support.trusted: recount docs/trusted-base.md
    PAGE.write_text(refresh(PAGE.read_text("utf-8")), "utf-8")
