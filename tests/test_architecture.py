"""The floors point one way: enforced by import-linter and by a grep.

Everything installs under the one name ``graspcert``; the folders at the top of the
repository are its subpackages (reference/ is graspcert.reference, and so on).  The
contracts live in pyproject.toml ([tool.importlinter]), one per rule:

* verifier imports nothing of reference, traces, viewer, scenarios or the command
  line and API (graspcert.cli, graspcert.api);
* traces (the contract) imports none of reference, verifier, viewer, scenarios, cli or
  api, and nothing outside the standard library;
* viewer does not import reference, scenarios, cli or api (it reads traces and may use
  the verifier as a library);
* reference does not import verifier, viewer, cli or api (it writes traces);
* campaigns do not import cli, api or authoring (they make runs with the floors below).

graspcert.cli, graspcert.api and graspcert.authoring, on top, may import everything.
"""

from __future__ import annotations

import ast
import importlib.util
import os
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path
from typing import Any

import pytest

import graspcert
from tests.support import ROOT

FOLDERS = ("reference", "traces", "verifier", "viewer", "scenarios", "campaigns")
# above the floors: graspcert/cli/, graspcert/api.py, graspcert/authoring.py, campaigns/
TOP = ("cli", "api", "authoring", "campaigns")

# package -> the project packages it may not import (what pyproject.toml's contracts say)
RULES: dict[str, tuple[str, ...]] = {
    "verifier": ("reference", "traces", "viewer", "scenarios", *TOP),
    "traces": ("reference", "verifier", "viewer", "scenarios", *TOP),
    "viewer": ("reference", "scenarios", *TOP),
    "reference": ("verifier", "viewer", *TOP),
    "campaigns": ("cli", "api", "authoring"),
}

# the package root's names, served lazily by graspcert.api and reference (graspcert/__init__.py)
ROOT_API = tuple(graspcert.__all__)


def _full(name: str) -> str:
    return f"graspcert.{name}"


def _contracts() -> list[dict[str, object]]:
    cfg = tomllib.loads((ROOT / "pyproject.toml").read_text("utf-8"))
    contracts: list[dict[str, object]] = cfg["tool"]["importlinter"]["contracts"]
    return contracts


# inside the verifier (docs/trusted-base.md): container -> its layers, top first
LAYERS: dict[str, list[str]] = {
    "graspcert.verifier": ["__main__", "cli", "checker", "truth", "header", "world", "kernel",
                           "records", "fields | report | text", "lattice"],
    "graspcert.verifier.world": ["urdf_grasps", "urdf | planar | cspace", "urdf_poses",
                                 "urdf_mesh", "urdf_mesh_exact | urdf_mesh_float | urdf_mesh_local",
                                 "urdf_bound | urdf_pairs | spec | search | planar_exact",
                                 "urdf_reader | urdf_cylinder", "urdf_numbers | urdf_mesh_read",
                                 "urdf_trig | urdf_mesh_hull",
                                 "common"],
}


def test_the_verifier_layers_are_the_contracts() -> None:
    """One layers contract per container, exhaustive (every module of it is placed)."""
    got = {c["containers"][0]: c["layers"] for c in _contracts()  # type: ignore[index]
           if c["type"] == "layers"}
    assert got == LAYERS
    assert all(c["exhaustive"] for c in _contracts() if c["type"] == "layers")


def test_one_contract_per_rule() -> None:
    cfg = tomllib.loads((ROOT / "pyproject.toml").read_text("utf-8"))
    assert cfg["tool"]["importlinter"]["root_packages"] == ["graspcert"]
    got: dict[str, tuple[str, ...]] = {}
    for c in _contracts():
        if c["type"] == "layers":
            continue
        assert c["type"] == "forbidden", c["name"]
        sources = c["source_modules"]
        assert isinstance(sources, list) and len(sources) == 1, c["name"]
        assert sources[0] not in got, f"two contracts for {sources[0]}"
        forbidden = c["forbidden_modules"]
        assert isinstance(forbidden, list)
        got[sources[0]] = tuple(sorted(forbidden))
    assert got == {_full(k): tuple(sorted(map(_full, v))) for k, v in RULES.items()}


def _tree_script() -> Any:
    spec = importlib.util.spec_from_file_location("graspcert_tree", ROOT / "scripts" / "tree.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_import_linter_contracts_hold(tmp_path: Path) -> None:
    """On the installed layout as scripts/tree.py builds it (import-linter walks folders)."""
    exe = shutil.which("lint-imports", path=str(Path(sys.executable).parent)) or shutil.which(
        "lint-imports")
    assert exe is not None, "import-linter is not installed (pip install -e '.[test]')"
    tree = _tree_script().build(tmp_path / "tree")
    res = subprocess.run([exe, "--config", str(ROOT / "pyproject.toml")], cwd=tree,
                         env={**os.environ, "PYTHONPATH": str(tree)},
                         capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stdout + res.stderr
    out = " ".join(res.stdout.split())
    names = [str(c["name"]) for c in _contracts()]
    assert len(names) == len(RULES) + len(LAYERS)
    for name in names:
        assert f"{name} KEPT" in out, (name, res.stdout)
    assert f"{len(names)} kept, 0 broken" in out


def _imports(f: Path) -> list[str]:
    """The absolute modules a file imports, ``from a import b`` counted as ``a.b``
    (relative imports stay inside the package)."""
    names: list[str] = []
    for node in ast.walk(ast.parse(f.read_text("utf-8"), filename=str(f))):
        if isinstance(node, ast.Import):
            names += [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names += [f"{node.module}.{a.name}" for a in node.names]
    return names


@pytest.mark.parametrize("package", sorted(RULES))
def test_no_module_imports_a_floor_it_may_not(package: str) -> None:
    """A grep beside import-linter: also catches ``importlib.import_module("…")``, and
    ``from graspcert import run`` (the package root's lazy API is graspcert.api)."""
    files = sorted((ROOT / package).rglob("*.py"))
    assert files
    forbidden = [_full(w) for w in RULES[package]]
    for f in files:
        for name in _imports(f):
            for word in forbidden:
                assert name != word and not name.startswith(word + "."), \
                    f"{package}/{f.name} imports {name}"
            assert name not in map(_full, ROOT_API), f"{package}/{f.name} imports {name}"
        text = f.read_text("utf-8")
        for word in forbidden:
            assert f"import_module(\"{word}" not in text, (f.name, word)
            assert f"import_module('{word}" not in text, (f.name, word)


def test_installed_under_the_project_name_only() -> None:
    """No top-level ``reference``, ``verifier``, … in site-packages: one name, graspcert."""
    cfg = tomllib.loads((ROOT / "pyproject.toml").read_text("utf-8"))
    packages = cfg["tool"]["setuptools"]["packages"]
    # every package directory of the tree is listed, so that a wheel holds all of them:
    # the mapped folders' and graspcert/'s own (graspcert/cli/)
    def packages_in(top: Path, base: Path) -> list[str]:
        return [".".join(d.relative_to(base).parts) for d in [top, *top.rglob("*")]
                if d.is_dir() and (d / "__init__.py").is_file()]

    own = [d for d in (ROOT / "graspcert").iterdir() if d.is_dir() and d.name != "__pycache__"]
    found = sorted([*(_full(p) for k in FOLDERS for p in packages_in(ROOT / k, ROOT)),
                    *(p for d in own for p in packages_in(d, ROOT))])
    assert packages[0] == "graspcert" and sorted(packages[1:]) == found
    assert {_full("verifier.world"), _full("campaigns.report"), _full("cli")} <= set(found)
    assert cfg["tool"]["setuptools"]["package-dir"] == {
        "graspcert": "graspcert", **{_full(k): k for k in FOLDERS}}
    for k in FOLDERS:  # the mapping is the layout: no link (a checkout without symlinks,
        # such as Git for Windows makes, is the same checkout); scripts/tree.py gives tools one
        assert not os.path.lexists(ROOT / "graspcert" / k), f"graspcert/{k} in the checkout"


def test_importing_the_verifier_loads_no_producer_code() -> None:
    """The package's API is lazy: ``import graspcert.verifier`` runs no producer module."""
    code = ("import sys, graspcert.verifier; "
            "print(' '.join(m for m in sys.modules if m.startswith('graspcert.')))")
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         cwd=ROOT, timeout=120)
    assert res.returncode == 0, res.stderr
    loaded = res.stdout.split()
    assert "graspcert.verifier.checker" in loaded
    assert not [m for m in loaded if m.split(".")[1] in ("reference", "traces", "viewer",
                                                          "scenarios", "api", "cli")], loaded


def test_verifier_dependencies_are_stdlib_numpy_and_mpmath() -> None:
    """And mpmath, for exact planar-arm signs; never python-flint (the producer's)."""
    allowed = set(sys.stdlib_module_names) | {"numpy", "mpmath"}
    for f in sorted((ROOT / "verifier").rglob("*.py")):
        for m in _imports(f):
            if m.startswith("graspcert."):
                assert m.startswith("graspcert.verifier"), f"{f.name} imports {m}"
            else:
                assert m.split(".")[0] in allowed, f"{f.name} imports {m}"


def test_trace_contract_depends_on_the_standard_library_only() -> None:
    files = sorted((ROOT / "traces").glob("*.py"))
    assert files
    for f in files:
        for m in _imports(f):
            assert (m.split(".")[0] in sys.stdlib_module_names
                    or m.startswith("graspcert.traces")), f"traces/{f.name} imports {m}"


def test_viewer_lives_in_its_own_package() -> None:
    assert not list((ROOT / "traces").glob("view*.py")), "the viewer belongs in viewer/"
    assert {f.name for f in (ROOT / "viewer").glob("*.py")} >= {
        "__init__.py", "record.py", "sinks.py", "style.py", "truth.py"}


def _private_uses(f: Path, project: str) -> list[str]:
    """Names starting with one underscore that ``f`` takes from another module of the
    project: ``from x import _y``, or ``m._y`` where ``m`` names an imported module."""
    tree = ast.parse(f.read_text("utf-8"), filename=str(f))
    modules: set[str] = set()
    out: list[str] = []
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith(project):
            for a in node.names:
                if a.name.startswith("_") and not a.name.startswith("__"):
                    out.append(f"from {node.module} import {a.name}")
                modules.add(a.asname or a.name)
        elif isinstance(node, ast.Import):
            modules.update(a.asname or a.name for a in node.names if a.name.startswith(project))
    for node in ast.walk(tree):
        if (isinstance(node, ast.Attribute) and node.attr.startswith("_")
                and not node.attr.startswith("__") and isinstance(node.value, ast.Name)
                and node.value.id in modules):
            out.append(f"{node.value.id}.{node.attr}")
    return out


def test_no_private_names_across_verifier_files() -> None:
    """Inside the verifier a file uses only the public names of another (the trusted
    base's rule, docs/trusted-base.md: what a file offers is what it names without
    ``_``)."""
    for f in sorted((ROOT / "verifier").rglob("*.py")):
        assert _private_uses(f, "graspcert.verifier") == [], f.relative_to(ROOT)


def test_the_tree_for_tools_is_the_installed_layout_with_links_or_copies(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """scripts/tree.py: each folder of pyproject's package-dir under graspcert/, as a link
    where the system allows one and as a copy where it does not (Windows, by default)."""
    tree_py = _tree_script()
    assert set(tree_py.mapped_folders()) == set(FOLDERS)
    linked = tree_py.build(tmp_path / "links") / "graspcert"
    assert (linked / "verifier").is_symlink()

    def refuse(*args: object, **kwargs: object) -> None:
        raise OSError("symbolic links are not allowed here")

    monkeypatch.setattr(os, "symlink", refuse)
    copied = tree_py.build(tmp_path / "copies") / "graspcert"
    for k in FOLDERS:
        assert (copied / k).is_dir() and not (copied / k).is_symlink(), k
    for f in (ROOT / "verifier").rglob("*.py"):
        twin = copied / "verifier" / f.relative_to(ROOT / "verifier")
        assert twin.read_bytes() == f.read_bytes(), twin
    assert (copied / "cli").is_dir() and not (copied / "cli.py").exists()
    assert not list(copied.rglob("__pycache__"))


@pytest.mark.parametrize("folder", ["campaigns", "graspcert/cli", "reference", "traces",
                                    "viewer"])
def test_no_private_names_across_the_other_packages_files(folder: str) -> None:
    """The same rule for the rest of the project's code: a split package (campaigns/report/,
    graspcert/cli/, reference's split modules) shares only the names without ``_``."""
    files = sorted((ROOT / folder).rglob("*.py"))
    assert files
    for f in files:
        assert _private_uses(f, "graspcert") == [], f.relative_to(ROOT)


PRODUCT = ("reference", "traces", "verifier", "viewer", "scenarios", "campaigns", "graspcert")
MAX_LINES = 600


def test_no_product_file_is_over_600_lines_without_a_reason_at_its_top() -> None:
    """One idea per file: a module past about 600 lines says why in its docstring."""
    long = {}
    for folder in PRODUCT:
        for f in sorted((ROOT / folder).rglob("*.py")):
            n = len(f.read_text("utf-8").splitlines())
            doc = ast.get_docstring(ast.parse(f.read_text("utf-8"))) or ""
            if n > MAX_LINES and "over 600 lines" not in " ".join(doc.split()):
                long[f.relative_to(ROOT).as_posix()] = n
    assert long == {}
