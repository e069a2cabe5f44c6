"""The B_T walk of an object target on a URDF arm, old code against new, both sides.

    python benchmarks/grasp_walk_bench.py --old 6abcb11 --write   # results file
    python benchmarks/grasp_walk_bench.py --old 6abcb11           # table on stdout

For every built-in whose robot is a URDF arm and whose target is an object, in ONE
process: the producer's walk (``reference/spatial_grasp.py``: ``grasp_targets``) and the
verifier's walk (``verifier/world/urdf_grasps.py``: ``grasp_walk``), each at revision
``--old`` (the two files read with ``git show`` and loaded as modules of their own,
on top of this checkout's other modules, which the walks only call) and as checked
out here, on the same worlds.  CPU seconds (``time.process_time``), the least of
``--repeat`` calls; and, from one more call of each with counting wrappers (not
timed), how many joint prefixes each walk measured against the object (the empty
prefix included; docs/spatial.md, "B_T without a full scan") and how many full
configurations it judged.  The old and new results must be equal (B_T on the
producer's side, the sure and possible codes on the verifier's); the script exits 1
if not.  Writes ``benchmarks/results/grasp-walk.md``.
"""

from __future__ import annotations

import argparse
import importlib.util
import subprocess
import sys
import tempfile
from pathlib import Path
from types import ModuleType
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import numpy as np  # noqa: E402

import graspcert  # noqa: E402
from benchmarks.cpu import best, known_revision, machine, publish  # noqa: E402
from graspcert import scenarios  # noqa: E402
from graspcert.reference import spatial_grasp  # noqa: E402
from graspcert.reference.algorithm import header_fields  # noqa: E402
from graspcert.reference.spatial import SpatialArmWorld  # noqa: E402
from graspcert.traces.io import header_record  # noqa: E402
from graspcert.verifier import world as vw  # noqa: E402
from graspcert.verifier.records import type_header  # noqa: E402
from graspcert.verifier.world import urdf_grasps  # noqa: E402
from graspcert.verifier.world.spec import type_world  # noqa: E402
from graspcert.verifier.world.urdf import SpatialWorld  # noqa: E402

OUT = ROOT / "benchmarks" / "results" / "grasp-walk.md"
PRODUCER = "reference/spatial_grasp.py"
VERIFIER = "verifier/world/urdf_grasps.py"


def old_module(rev: str, path: str, name: str, where: Path) -> ModuleType:
    """The file ``path`` at revision ``rev`` as a module named ``name``."""
    text = subprocess.run(["git", "-C", str(ROOT), "show", f"{rev}:{path}"], check=True,
                          capture_output=True, text=True).stdout
    file = where / f"{name}.py"
    file.write_text(text, "utf-8")
    spec = importlib.util.spec_from_file_location(name, file)
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    sys.modules[name] = mod
    spec.loader.exec_module(mod)
    return mod


class _CountingLinalg:
    """``numpy.linalg`` whose ``norm`` counts the vectors it is given along an axis."""

    def __init__(self) -> None:
        self.vectors = {1: 0, 2: 0}

    def __getattr__(self, name: str) -> Any:
        return getattr(np.linalg, name)

    def norm(self, x: Any, *args: Any, **kw: Any) -> Any:
        axis = kw.get("axis")
        if axis in self.vectors:
            self.vectors[axis] += int(np.asarray(x).size // 3)
        elif axis is None and np.asarray(x).shape == (3,):
            self.vectors[2] += 1  # the empty prefix (and the tool vector's length)
        return np.linalg.norm(x, *args, **kw)


class _CountingNumpy:
    """``numpy`` with :class:`_CountingLinalg` for ``linalg`` (the old verifier's walk
    measures prefixes with ``np.linalg.norm(..., axis=2)`` and full configurations
    with ``axis=1``)."""

    def __init__(self) -> None:
        self.linalg = _CountingLinalg()

    def __getattr__(self, name: str) -> Any:
        return getattr(np, name)


def object_builtins() -> list[str]:
    """The built-ins with a URDF arm and an object target."""
    out = []
    for name in scenarios.names():
        text = scenarios.path(name).read_text(encoding="utf-8")
        if 'kind = "urdf"' in text and "object" in text.split("[targets]", 1)[-1]:
            out.append(name)
    return out


def measure(name: str, old_p: ModuleType, old_v: ModuleType, counting_p: ModuleType,
            counting_v: ModuleType, repeat: int) -> dict[str, Any]:
    """Every figure for one scenario."""
    sc = graspcert.load_scenario(name)
    w = sc.world
    assert isinstance(w, SpatialArmWorld)
    tg = sc.spec["targets"]
    obj = (float(tg["object"][0]), float(tg["object"][1]), float(tg["object"][2]))
    tol = float(tg["tolerance"])
    hdr, problems = type_header(header_record(header_fields(sc)))
    assert hdr is not None and type_world(hdr) is not None, problems
    ver = vw.build(type_world(hdr), hdr.lattice)
    assert isinstance(ver, SpatialWorld)
    lat = hdr.lattice
    out: dict[str, Any] = {"scenario": name, "joints": sc.lattice.dim,
                           "lattice": sc.lattice.size}
    # the results, old and new, must agree
    got = {"old": old_p.grasp_targets(w, obj, tol), "new": spatial_grasp.grasp_targets(w, obj, tol)}
    vgot = {"old": old_v.grasp_walk(ver, lat, obj, tol),
            "new": urdf_grasps.grasp_walk(ver, lat, obj, tol)}
    out["grasps"] = len(got["new"])
    out["equal"] = (got["old"] == got["new"]
                    and all((a == b).all() for a, b in zip(vgot["old"], vgot["new"],
                                                           strict=True))
                    and len(vgot["new"][0]) == len(got["new"]))
    out["p_old"] = best(lambda: old_p.grasp_targets(w, obj, tol), repeat)
    out["p_new"] = best(lambda: spatial_grasp.grasp_targets(w, obj, tol), repeat)
    out["v_old"] = best(lambda: old_v.grasp_walk(ver, lat, obj, tol), repeat)
    out["v_new"] = best(lambda: urdf_grasps.grasp_walk(ver, lat, obj, tol), repeat)
    # counts, from one untimed call each
    prefixes = [0]
    inner = getattr(counting_p, "_walk")  # noqa: B009 (a module loaded from a file)
    n = sc.lattice.dim

    def counted(k: int, pre: Any, *args: Any) -> Any:
        if k < n:
            prefixes[0] += len(pre)
        return inner(k, pre, *args)

    setattr(counting_p, "_walk", counted)  # noqa: B010
    near = counting_p.Nearest()
    counting_p.grasp_targets(w, obj, tol, near)
    setattr(counting_p, "_walk", inner)  # noqa: B010
    out["p_old_prefixes"], out["p_old_full"] = prefixes[0], near.examined
    near = spatial_grasp.Nearest()
    spatial_grasp.grasp_targets(w, obj, tol, near)
    out["p_new_prefixes"], out["p_new_full"] = near.tested + 1, near.examined
    proxy = _CountingNumpy()
    setattr(counting_v, "np", proxy)  # noqa: B010
    counting_v.grasp_walk(ver, lat, obj, tol)
    out["v_old_prefixes"] = proxy.linalg.vectors[2] - 1  # less the tool vector's length
    out["v_old_full"] = proxy.linalg.vectors[1]
    tally: dict[str, int] = {}
    urdf_grasps.grasp_walk(ver, lat, obj, tol, tally)
    out["v_new_prefixes"] = tally.get("candidates", 0) + 1
    out["v_new_full"] = tally.get("full", 0)
    return out


def rows(m: dict[str, Any]) -> list[str]:
    """Two table rows (producer, verifier) for one scenario."""
    out = []
    for side, key in (("producer", "p"), ("verifier", "v")):
        old, new = m[f"{key}_old"], m[f"{key}_new"]
        out.append(f"| {m['scenario']} | {side} | {m['grasps']:,} | {old:.3f} | {new:.3f} | "
                   f"{old / max(new, 1e-9):.1f} | {m[f'{key}_old_prefixes']:,} | "
                   f"{m[f'{key}_new_prefixes']:,} | {m[f'{key}_old_full']:,} | "
                   f"{m[f'{key}_new_full']:,} | {'yes' if m['equal'] else 'NO'} |")
    return out


HEAD = ("| scenario | side | B_T | old s | new s | old / new | old prefixes | new prefixes | "
        "old full | new full | same result |\n" + "|---" * 11 + "|")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("names", nargs="*", help="scenarios (default: every URDF built-in with "
                    "an object target)")
    ap.add_argument("--old", default="6abcb11", help="the revision to compare with")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--write", action="store_true", help=f"write {OUT.relative_to(ROOT)}")
    a = ap.parse_args(argv)
    known_revision(ROOT, a.old)
    names = a.names or object_builtins()
    with tempfile.TemporaryDirectory() as tmp:
        where = Path(tmp)
        old_p = old_module(a.old, PRODUCER, "old_spatial_grasp", where)
        old_v = old_module(a.old, VERIFIER, "old_urdf_grasps", where)
        counting_p = old_module(a.old, PRODUCER, "old_spatial_grasp_counted", where)
        counting_v = old_module(a.old, VERIFIER, "old_urdf_grasps_counted", where)
        results = [measure(n, old_p, old_v, counting_p, counting_v, a.repeat) for n in names]
    command = "python benchmarks/grasp_walk_bench.py --old " + a.old
    if a.repeat != 3:
        command += f" --repeat {a.repeat}"
    if a.names:
        command += " " + " ".join(a.names)
    lines = ["# The B_T walk of an object target, old and new", "",
             f"`{command} --write`", "",
             f"{machine()} CPU seconds (`time.process_time`), the least of {a.repeat} calls, "
             f"in one process: the walks of {a.old} (`{PRODUCER}` and `{VERIFIER}` as they were "
             "there) and of this checkout, on the same worlds.  B_T: the object's grasps; "
             "prefixes: joint prefixes measured against the object (the empty one "
             "included); full: full configurations judged.  The producer's times include "
             "its exact grasp test of the configurations its float test leaves unsure.",
             "", HEAD]
    for m in results:
        lines += rows(m)
    publish(lines, OUT, a.write)
    return 0 if all(m["equal"] for m in results) else 1


if __name__ == "__main__":
    raise SystemExit(main())
