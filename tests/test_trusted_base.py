"""docs/trusted-base.md tells the truth: every verifier file listed once with its line
count and ring, the rings' totals, the kernel's closure (and that it stays small), and
the libraries the verifier imports."""

from __future__ import annotations

import ast
import re
import sys

from tests.support import ROOT
from tests.support.trusted import closure, lines

PAGE = ROOT / "docs" / "trusted-base.md"
KERNEL_LIMIT = 1650  # lines: the kernel's closure stays about this small (1445 before the
# batch checks of issue 21: the closed certificate, the ball by outward neighbours, marks;
# 1599 before long point lists were packed into rows while typed, fields.Points; 1639
# before the ball's edge masks were kept and header numbers read as integer ratios)
RINGS = {"kernel": "The kernel", "driver": "The driver and the header checks",
         "ground truth": "Ground truth"}


def _rows() -> dict[str, tuple[int, str]]:
    out: dict[str, tuple[int, str]] = {}
    for m in re.finditer(r"^\| `(verifier/[^`]+\.py)` \| (\d+) \| ([a-z ]+) \|", PAGE.read_text(),
                         re.M):
        assert m.group(1) not in out, f"{m.group(1)} is listed twice"
        out[m.group(1)] = (int(m.group(2)), m.group(3))
    return out


def _stated_total(ring: str) -> tuple[int, int]:
    text = " ".join(PAGE.read_text().split())
    m = re.search(re.escape(f"**{RINGS[ring]}**") + r".*?\*\*(\d+) lines in (\d+) files\*\*",
                  text)
    assert m, f"no total for the ring {ring!r}"
    return int(m.group(1)), int(m.group(2))


def test_every_verifier_file_is_listed_with_its_line_count() -> None:
    rows = _rows()
    files = {f.relative_to(ROOT).as_posix() for f in (ROOT / "verifier").rglob("*.py")}
    assert set(rows) == files, (sorted(files - set(rows)), sorted(set(rows) - files))
    wrong = {f: (n, lines(f)) for f, (n, _) in rows.items() if n != lines(f)}
    assert not wrong, f"stale counts (page, file): {wrong}"
    assert {ring for _, ring in rows.values()} == set(RINGS)


def test_the_rings_totals_are_their_files() -> None:
    rows = _rows()
    for ring in RINGS:
        mine = [n for n, r in rows.values() if r == ring]
        assert _stated_total(ring) == (sum(mine), len(mine)), ring


def test_the_kernel_ring_is_the_kernels_import_closure_and_small() -> None:
    kernel = {f for f, (_, ring) in _rows().items() if ring == "kernel"}
    assert closure("graspcert.verifier.kernel") == kernel
    assert sum(lines(f) for f in kernel) <= KERNEL_LIMIT
    for f in kernel:  # and no file of the kernel ring reaches a world or ground truth
        assert not (closure(f[:-3].replace("/", ".").replace("verifier", "graspcert.verifier",
                                                              1)) - kernel), f


def test_the_driver_ring_with_the_kernel_needs_no_ground_truth() -> None:
    """What a --no-world verdict rests on: the driver's ring and the kernel's, plus the
    world's spec, which only adds format violations (the page says so)."""
    rows = _rows()
    ring = {f for f, (_, r) in rows.items() if r in ("kernel", "driver")}
    truth = {f for f, (_, r) in rows.items() if r == "ground truth"}
    for f in ring - {"verifier/checker.py", "verifier/__init__.py", "verifier/cli.py",
                     "verifier/__main__.py"}:
        name = "graspcert." + f[:-3].replace("/", ".")
        assert not (closure(name) & truth), f


def test_the_libraries_are_the_ones_listed() -> None:
    used: set[str] = set()
    for f in (ROOT / "verifier").rglob("*.py"):
        for node in ast.walk(ast.parse(f.read_text("utf-8"))):
            if isinstance(node, ast.Import):
                used.update(a.name for a in node.names)
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                used.add(node.module)
    used = {m for m in used if not m.startswith("graspcert") and m != "__future__"}
    table = PAGE.read_text().split("## Libraries", 1)[1].split("\n## ", 1)[0]
    listed = set(re.findall(r"`([A-Za-z0-9_.]+)`", table))
    top = {m.split(".")[0] for m in used}
    assert {m for m in used if m.split(".")[0] in ("mpmath", "xml")} <= listed, used
    assert top - {"mpmath", "xml"} <= listed, sorted(top - listed)
    assert all(m.split(".")[0] in sys.stdlib_module_names or m.split(".")[0] in
               ("numpy", "mpmath") for m in used)
