"""The installed layout as a folder, for the tools that read files rather than import.

The repository keeps its top-level folders (``reference/``, ``verifier/``, ...) and
installs them as ``graspcert.reference``, ``graspcert.verifier``, ... through
``[tool.setuptools.package-dir]`` in pyproject.toml; Python imports them that way once
the project is installed (``pip install -e .``), on any system, with no link in the
checkout.  The type checker and import-linter find packages by walking folders, so they
are given this tree: ``graspcert/`` holding the package root's own files and, beside
them, each mapped folder, as symbolic links where the system allows them and as copies
where it does not (Windows without the privilege).  The tree is rebuilt on every call,
so a copy is never stale::

    python scripts/tree.py mypy            # mypy, strict, on the whole product
    python scripts/tree.py lint-imports    # the import contracts of pyproject.toml
    python scripts/tree.py                 # only build it: build/tree/

The tests build their own tree (``tests/test_architecture.py`` runs import-linter on it).
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
PACKAGE = "graspcert"


def mapped_folders(root: Path = ROOT) -> dict[str, Path]:
    """Each top-level import name under the package and the folder it is, from
    pyproject.toml (``graspcert.reference`` -> ``reference/``, ...)."""
    cfg = tomllib.loads((root / "pyproject.toml").read_text("utf-8"))
    dirs: dict[str, str] = cfg["tool"]["setuptools"]["package-dir"]
    return {name.split(".", 1)[1]: root / path for name, path in dirs.items()
            if name.count(".") == 1 and name.startswith(PACKAGE + ".")}


def _place(src: Path, dst: Path) -> None:
    try:
        os.symlink(src, dst, target_is_directory=src.is_dir())
    except (OSError, NotImplementedError):
        if src.is_dir():
            shutil.copytree(src, dst, ignore=shutil.ignore_patterns("__pycache__"))
        else:
            shutil.copy2(src, dst)


def build(dest: Path, root: Path = ROOT) -> Path:
    """Make ``dest/graspcert`` the installed layout of the checkout at ``root``; gives
    ``dest``, the folder to run a tool in."""
    if dest.exists():
        shutil.rmtree(dest)
    pkg = dest / PACKAGE
    pkg.mkdir(parents=True)
    folders = mapped_folders(root)
    for entry in sorted((root / PACKAGE).iterdir()):
        if entry.name in folders or entry.name == "__pycache__":
            continue  # a link or stand-in file of an older checkout: the mapping decides
        _place(entry, pkg / entry.name)
    for name, folder in sorted(folders.items()):
        _place(folder, pkg / name)
    return dest


def main(argv: list[str]) -> int:
    dest = build(ROOT / "build" / "tree")
    if not argv:
        print(dest)
        return 0
    tools = {"mypy": [sys.executable, "-m", "mypy", "--config-file", str(ROOT / "pyproject.toml"),
                      "--cache-dir", str(ROOT / ".mypy_cache" / "tree")],
             "lint-imports": [sys.executable, "-c", "import sys; from importlinter.cli import "
                              "lint_imports_command as c; sys.exit(c())", "--config",
                              str(ROOT / "pyproject.toml")]}
    if argv[0] not in tools:
        print(f"tree.py: unknown tool {argv[0]!r} (mypy or lint-imports)", file=sys.stderr)
        return 2
    env = dict(os.environ, PYTHONPATH=str(dest))
    return subprocess.run([*tools[argv[0]], *argv[1:]], cwd=dest, env=env).returncode


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
