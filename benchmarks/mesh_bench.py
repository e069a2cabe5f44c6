"""Benchmark reading vendors' collision meshes exactly: triangles per arm, CPU seconds.

    python benchmarks/mesh_bench.py                 # example-robot-data's Panda and UR5
    python benchmarks/mesh_bench.py --repeat 3 --no-write

For each arm of example-robot-data (the ``robots`` extra) its URDF is found by its
``package://`` URI (``graspcert.reference.uris``), then every ``<collision>`` mesh is
found the same way and read to exact rationals (``graspcert.reference.meshes``); the
closedness test runs on each.  CPU seconds (``time.process_time``), the least of
``--repeat`` runs, per arm: finding the files, reading them, the closedness test.
Results go to ``benchmarks/results/meshes.md`` with the command that produced them.
"""

from __future__ import annotations

import argparse
import sys
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from benchmarks.cpu import best, machine, publish  # noqa: E402
from graspcert.reference.meshes import Mesh, open_edges, parse_scale, read_mesh  # noqa: E402
from graspcert.reference.uris import resolve, this_process  # noqa: E402

ARMS = {
    "panda": "package://example-robot-data/robots/panda_description/urdf/panda.urdf",
    "ur5": "package://example-robot-data/robots/ur_description/urdf/ur5_robot.urdf",
}


def bench(name: str, repeat: int) -> dict[str, Any]:
    places = this_process()

    def find() -> list[tuple[str, Path, str | None]]:
        urdf = resolve(ARMS[name], Path.cwd(), places)
        return [(m.get("filename", ""), resolve(m.get("filename", ""), urdf.parent, places),
                 m.get("scale"))
                for c in ET.parse(urdf).getroot().iter("collision") for m in c.iter("mesh")]

    files = find()

    def read() -> list[Mesh]:
        return [read_mesh(p.read_bytes(), uri, parse_scale(s)) for uri, p, s in files]

    meshes = read()
    return {
        "arm": name, "meshes": len(meshes),
        "triangles": sum(len(m.triangles) for m in meshes),
        "vertices": sum(len(m.vertices) for m in meshes),
        "bytes": sum(p.stat().st_size for _, p, _ in files),
        "open": sum(len(open_edges(m)) for m in meshes),
        "find": best(find, repeat), "read": best(read, repeat),
        "closed": best(lambda: [open_edges(m) for m in meshes], repeat),
    }


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5, help="least of N timings (default 5)")
    ap.add_argument("--no-write", action="store_true", help="print only")
    a = ap.parse_args()
    rows = [bench(name, a.repeat) for name in ARMS]
    command = "python benchmarks/mesh_bench.py" + "".join(f" {x}" for x in sys.argv[1:])
    lines = [
        "# Vendors' collision meshes, read exactly",
        "",
        f"Command: `{command}`",
        "",
        machine(),
        "",
        "example-robot-data's arms as installed (the `robots` extra): every collision mesh "
        "found by its `package://` URI and read to exact rationals; CPU seconds, the least "
        f"of {a.repeat} runs.",
        "",
        "| arm | meshes | triangles | vertices | bytes | open edges | find (s) | read (s) "
        "| closedness (s) |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for r in rows:
        lines.append(f"| {r['arm']} | {r['meshes']} | {r['triangles']:,} | {r['vertices']:,} "
                     f"| {r['bytes']:,} | {r['open']} | {r['find']:.4f} | {r['read']:.4f} "
                     f"| {r['closed']:.4f} |")
    publish(lines, ROOT / "benchmarks" / "results" / "meshes.md", not a.no_write)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
