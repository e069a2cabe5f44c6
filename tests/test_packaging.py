"""The source distribution is the whole project: an unpacked sdist has the tests and
their data, the docs and the example traces (MANIFEST.in), not only what installs."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tarfile
from pathlib import Path

import pytest

from tests.support import ROOT

LEFT_OUT = {".gitignore"}  # the checkout's, not the project's


def _project_files() -> set[str]:
    """The files of this checkout (git's list), or of this unpacked sdist."""
    if (ROOT / ".git").exists() and shutil.which("git"):
        res = subprocess.run(["git", "ls-files", "-z"], cwd=ROOT, capture_output=True,
                             check=True, timeout=60)
        return {f for f in res.stdout.decode("utf-8").split("\0") if f} - LEFT_OUT
    return {p.relative_to(ROOT).as_posix() for p in ROOT.rglob("*") if p.is_file()
            and "__pycache__" not in p.parts and not p.name.endswith(".pyc")
            and p.parts[len(ROOT.parts)] not in (".venv", ".venv-ci", "build")
            and not p.parts[len(ROOT.parts)].endswith(".egg-info")}


@pytest.mark.xdist_group("sdist")
def test_the_sdist_holds_every_file_of_the_project(tmp_path: Path) -> None:
    code = ("import sys; from setuptools import build_meta as b; "
            "print(b.build_sdist(sys.argv[1]))")
    res = subprocess.run([sys.executable, "-c", code, str(tmp_path)], cwd=ROOT,
                         capture_output=True, text=True, timeout=300,
                         env={**os.environ, "PYTHONWARNINGS": "ignore"})
    assert res.returncode == 0, res.stderr[-2000:]
    name = res.stdout.split()[-1]
    with tarfile.open(tmp_path / name) as tar:
        members = {m.name.split("/", 1)[1] for m in tar.getmembers()
                   if m.isfile() and "/" in m.name}
        assert not [m.name for m in tar.getmembers() if m.issym() or m.islnk()]
    missing = sorted(_project_files() - members)
    assert not missing, f"not in the sdist: {missing[:20]}"
    assert {"tests/support/__init__.py", "docs/trusted-base.md",
            "traces/trace.schema.json", "scripts/tree.py"} <= members
    assert not [m for m in members if "__pycache__" in m or m.endswith(".pyc")]
