"""Regenerate traces/examples/: the proof traces of the small built-in scenarios.

Run ``python scripts/regen_examples.py`` after a change that alters traces on purpose;
``tests/reference/test_scenarios.py`` checks that the stored files equal a fresh run byte for byte.
"""

from __future__ import annotations

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import graspcert  # noqa: E402
from graspcert import scenarios  # noqa: E402

# the 6-joint scene is a benchmark (benchmarks/run_bench.py), not an example; the panda
# shelf takes seconds to load; the vendors' arms' traces would carry the vendors' meshes
# (tests/reference/test_scenarios.py, NO_EXAMPLE)
EXAMPLES = [n for n in scenarios.names()
            if n not in ("six-joint-giga", "panda-shelf", "panda-vendor-shelf", "ur5-vendor-wall")]


def main() -> int:
    out = ROOT / "traces" / "examples"
    out.mkdir(exist_ok=True)
    for name in EXAMPLES:
        res = graspcert.run(graspcert.load_scenario(name), out / f"{name}.jsonl")
        print(f"{name}: {res.claim}, {res.events} events")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
