"""``graspcert fk``: where the robot's tool point and links are, to place a scene
(:mod:`graspcert.placing`)."""

from __future__ import annotations

import argparse
import json

from graspcert import placing


def cmd_fk(a: argparse.Namespace) -> int:
    """``graspcert fk SCENE [--q v1,v2,…] [--json]``: the tool point and every link's
    origin (a urdf arm), or every joint and the tip (a planar arm), at the scenario's
    start or at ``--q``; nothing is run or written."""
    sc = placing.scene(a.scenario)
    q, source = placing.joint_values(sc, a.q)
    fk = placing.forward(sc, q)
    if a.json:
        print(json.dumps({"status": "DONE", "exit": 0, "scenario": a.scenario,
                          "source": source, **fk}, separators=(",", ":")))
        return 0
    print("\n".join(placing.lines(sc, fk, source)))
    return 0
