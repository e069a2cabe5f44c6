"""What the tests share: the repository's paths, the omniscient oracle (``oracle``),
hypothesis strategies over the one scene generator, ``graspcert.campaigns.scenes``
(``strategies``), and helpers that produce, edit and check traces (``traces``).

The support modules may use the producer (the tests check the verifier against it);
the verifier itself may not (tests/test_architecture.py).
"""

from __future__ import annotations

import copy
import os
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[2]  # the repository
EXAMPLES = ROOT / "traces" / "examples"  # the stored example traces


def subprocess_env() -> dict[str, str]:
    """The environment for a command the tests run: this one, with the repository
    first on PYTHONPATH (so ``python -m graspcert`` runs this checkout)."""
    return {**os.environ, "PYTHONPATH": str(ROOT)}


def edited(base: dict[str, Any], *changes: tuple[str, Any]) -> dict[str, Any]:
    """A copy of a scenario mapping with dotted keys set ("obstacles.0.box.lower.1");
    the value None deletes the key."""
    d = copy.deepcopy(base)
    for key, value in changes:
        *path, last = [int(k) if k.isdigit() else k for k in key.split(".")]
        t: Any = d
        for k in path:
            t = t[k]
        if value is None:
            del t[last]
        else:
            t[last] = value
    return d
