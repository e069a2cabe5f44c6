"""The verifier is independent of the producer: enforced by import-linter and by a grep.

The contract "The verifier is independent of the producer and the viewer" lives in
pyproject.toml ([tool.importlinter]): verifier may not import reference, traces,
graspcert or scenarios.
"""

from __future__ import annotations

import ast
import os
import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
FORBIDDEN = ("reference", "traces", "graspcert", "scenarios")


def test_import_linter_contract_holds() -> None:
    exe = shutil.which("lint-imports", path=str(Path(sys.executable).parent)) or shutil.which(
        "lint-imports")
    assert exe is not None, "import-linter is not installed (pip install -e '.[test]')"
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    res = subprocess.run([exe, "--config", str(ROOT / "pyproject.toml")], cwd=ROOT, env=env,
                         capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stdout + res.stderr
    assert "independent of the producer" in res.stdout and "KEPT" in res.stdout


def test_no_verifier_module_imports_the_producer() -> None:
    files = sorted((ROOT / "verifier").glob("*.py"))
    assert files
    for f in files:
        tree = ast.parse(f.read_text("utf-8"), filename=str(f))
        for node in ast.walk(tree):
            names: list[str] = []
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                names = [node.module]
            for name in names:
                assert name.split(".")[0] not in FORBIDDEN, f"{f.name} imports {name}"
        text = f.read_text("utf-8")
        for word in FORBIDDEN:
            assert f"import {word}" not in text and f"from {word}" not in text, (f.name, word)
            assert f"importlib.import_module(\"{word}" not in text


def test_verifier_dependencies_are_stdlib_and_numpy() -> None:
    """And mpmath, for exact planar-arm signs; never python-flint (the producer's)."""
    allowed = set(sys.stdlib_module_names) | {"numpy", "mpmath", "verifier"}
    for f in sorted((ROOT / "verifier").glob("*.py")):
        tree = ast.parse(f.read_text("utf-8"))
        for node in ast.walk(tree):
            if isinstance(node, ast.Import):
                mods = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                mods = [node.module]
            else:
                continue
            for m in mods:
                assert m.split(".")[0] in allowed, f"{f.name} imports {m}"
