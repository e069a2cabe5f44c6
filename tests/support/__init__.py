"""What the tests share: the repository's paths, the omniscient oracle (``oracle``),
hypothesis strategies over the one scene generator, ``graspcert.campaigns.scenes``
(``strategies``), and helpers that produce, edit and check traces (``traces``).

The support modules may use the producer (the tests check the verifier against it);
the verifier itself may not (tests/test_architecture.py).
"""

from __future__ import annotations

import copy
import os
import re
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[2]  # the repository
EXAMPLES = ROOT / "traces" / "examples"  # the stored example traces


def subprocess_env() -> dict[str, str]:
    """The environment for a command the tests run: this one, with the repository
    first on PYTHONPATH (so ``python -m graspcert`` runs this checkout)."""
    return {**os.environ, "PYTHONPATH": str(ROOT)}


# ``graspcert run``'s progress lines on stderr (graspcert/cli.py): "  … 1.5s  loading: …"
# and "  … 2.5s  moves …" once loading or running has taken 1.5 s, "  loaded NAME in 1.2s:
# …" after a load of a second or more
_PROGRESS = re.compile(r"  … +[0-9.]+s  |  loaded .* in [0-9.]+s: ")


def message_lines(stderr: str) -> list[str]:
    """The lines of a command's stderr (stripped, as ``stderr.strip().splitlines()``)
    without ``graspcert run``'s progress lines, which come with an error or not by how
    long the load took: a URDF scene's load imports yourdfpy and trimesh, about a second
    on an idle machine and more on a busy one."""
    kept = [ln for ln in stderr.splitlines() if not _PROGRESS.match(ln)]
    return "\n".join(kept).strip().splitlines()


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
