"""The slice through the robot's configuration (viewer/slices.py, docs/viewer.md "The slice").

Each .rrd is read back and checked against its trace and against an oracle written
here: the four-joint maze's obstacles are boxes of lattice indices (joint value = index),
so a point is truly forbidden exactly when some box holds it, which numpy decides
without the verifier's world model that the viewer uses.
"""

from __future__ import annotations

import itertools
import types
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from graspcert.cli import main
from graspcert.traces.io import read_all
from graspcert.viewer import slices
from graspcert.viewer import style as S
from graspcert.viewer.record import TraceViewer, ViewError, app_id, new_recording, save_rrd
from graspcert.viewer.slices import Plane, parse_slice
from tests.support import EXAMPLES
from tests.viewer.test_recording import Rows, events, read_rrd

pytestmark = pytest.mark.usefixtures("no_display")

MAZE = EXAMPLES / "four-joint-maze.jsonl"
Maze = tuple[list[dict[str, Any]], Rows]


@pytest.fixture(scope="module")
def maze(tmp_path_factory: pytest.TempPathFactory) -> Maze:
    rrd = tmp_path_factory.mktemp("slice") / "maze.rrd"
    save_rrd(MAZE, rrd)
    return read_all(MAZE), read_rrd(rrd)


def box_oracle(header: dict[str, Any], pts: np.ndarray) -> np.ndarray:
    """Truly forbidden, for a cspace scene whose boxes are given in lattice indices."""
    sp = header["scenario"]["space"]
    assert sp["lower"] == [0.0] * 4 and sp["upper"] == [11.0] * 4 and sp["points"] == [12] * 4
    out = np.zeros(len(pts), dtype=bool)
    for ob in header["scenario"]["obstacles"]:
        lo, hi = np.array(ob["box"]["lower"]), np.array(ob["box"]["upper"])
        out |= np.all((pts >= lo) & (pts <= hi), axis=1)
    return out


def trajectory(recs: list[dict[str, Any]]) -> list[tuple[int, ...]]:
    out = [tuple(recs[0]["q0"])]
    for r in events(recs, "moves"):
        out += [tuple(p) for p in r["points"]]
    return out


def image(row: dict[str, Any]) -> np.ndarray:
    fmt = row["Image:format"][0]
    return np.array(row["Image:buffer"][0], dtype=np.uint8).reshape(fmt["height"], fmt["width"], 4)


def test_parse_slice() -> None:
    assert parse_slice("0,2", 4) == (0, 2)
    assert parse_slice("3,1", 4) == (3, 1)
    for bad, why in (("0", "two joints"), ("1,1", "twice"), ("0,4", "does not exist"),
                     ("a,b", "joint numbers"), ("0,1,2", "two joints")):
        with pytest.raises(ValueError, match=why):
            parse_slice(bad, 4)


def test_plane_rows_and_coordinates() -> None:
    p = Plane((3, 4, 5), (2, 0))
    assert p.others == (1,) and p.shape == (5, 3) and p.key((1, 2, 3)) == (2,)
    rows = p.rows((2,))
    assert rows.shape == (15, 3) and set(rows[:, 1].tolist()) == {2}
    assert sorted(map(tuple, rows[:, [2, 0]].tolist())) == [(a, b) for a in range(5)
                                                             for b in range(3)]
    # x = k[a] + 1/2, y = extent_b - 1 - k[b] + 1/2 (joint b upwards)
    assert p.xy([[0, 2, 4]]).tolist() == [[4.5, 2.5]]


def test_slice_truth_is_the_true_obstacles_of_each_plane(maze: Maze) -> None:
    recs, rows = maze
    plane = Plane((12,) * 4, (0, 1))
    # one truth image per plane the robot enters: at q0, then at each change of joints 2, 3
    keys = [plane.key(q) for q in trajectory(recs)]
    entered = [k for i, k in enumerate(keys) if i == 0 or k != keys[i - 1]]
    truth = rows["/slice/truth"]
    where = [r["Points2D:labels"][0] for r in rows["/slice/where"]]
    assert len(truth) == len(entered) == len(where) > 100
    for row, key, label in zip(truth, entered, where, strict=True):
        assert label.endswith(f"joints 2,3 = {key[0]},{key[1]}")
        img = image(row)
        forbidden = np.all(img == np.array(S.TRUTH, dtype=np.uint8), axis=2)
        free = np.all(img == np.array(S.FREE, dtype=np.uint8), axis=2)
        assert (forbidden | free).all()
        pts = plane.rows(key)  # joint 0 slowest; image row 0 is the top (joint 1 = 11)
        want = box_oracle(recs[0], pts).reshape(12, 12)
        assert (forbidden == want.T[::-1, :]).all(), key
    # the moves where the plane changes are on the move timeline
    assert truth[0]["move"] == 0
    assert all(a["move"] < b["move"] for a, b in itertools.pairwise(truth))


def test_slice_known_points_are_the_known_points_in_the_plane(maze: Maze) -> None:
    recs, rows = maze
    plane = Plane((12,) * 4, (0, 1))
    known: set[tuple[int, ...]] = set()
    at = tuple(recs[0]["q0"])
    want: dict[int, list[list[float]]] = {0: []}  # event -> the known points of its plane
    for r in recs[1:]:
        if r["type"] == "sense":
            known |= {tuple(p) for p in r["forbidden"]}
        elif r["type"] == "moves":
            at = tuple(r["points"][-1])
        key = plane.key(at)
        inside = np.array(sorted(p for p in known if plane.key(p) == key), dtype=np.int64)
        want[r["seq"]] = sorted(plane.xy(inside.reshape(-1, 4)).tolist())
    shown: dict[int, list[list[float]]] = {}  # the last slice/known row of each event
    for row in rows["/slice/known"]:
        shown[row["event"]] = sorted(row["Points2D:positions"])
    # redrawn at every sensor call (and whenever the robot enters another plane)
    assert {r["seq"] for r in events(recs, "sense")} <= set(shown)
    for seq, pts in shown.items():
        assert np.allclose(np.array(pts).reshape(-1, 2), np.array(want[seq]).reshape(-1, 2)), seq
    assert len(shown[recs[-1]["seq"] - 1]) > 20  # the walls of the last plane are known


def test_slice_robot_projected_markers_and_grasp(maze: Maze) -> None:
    recs, rows = maze
    plane = Plane((12,) * 4, (0, 1))
    traj = trajectory(recs)
    robot = rows["/slice/robot"]
    assert [r["move"] for r in robot] == list(range(len(traj)))
    assert np.allclose([r["Points2D:positions"][0] for r in robot], plane.xy(traj))
    plans = [p for p in events(recs, "plan") if p["result"] == "path"]
    assert len(rows["/slice/plan"]) == len(plans)
    assert np.allclose(rows["/slice/plan"][-1]["LineStrips2D:strips"][0],
                       plane.xy(plans[-1]["path"]))
    start = rows["/slice/start"][0]
    assert np.allclose(start["Boxes2D:centers"], plane.xy([recs[0]["q0"]]))
    assert start["Boxes2D:labels"] == ["start q0"]
    grasp = rows["/slice/grasp"][0]
    assert np.allclose(grasp["Ellipses2D:centers"], plane.xy([recs[-1]["grasp"]]))
    assert grasp["Ellipses2D:labels"] == ["grasped"]
    # at the grasp the q^T ring gives way to the grasp ring
    assert rows["/slice/target"][-1].get("Clear:is_recursive") is not None


def test_axis_labels_name_the_joints_and_their_range(maze: Maze) -> None:
    _, rows = maze
    labels = rows["/slice/axes/names"][0]["Points2D:labels"]
    assert labels == ["joint 0: 0 \u2026 11 \u2192", "\u2191 joint 1: 0 \u2026 11"]
    assert len(rows["/cspace/axes"][0]["Arrows3D:labels"]) == 3
    legend = rows["/slice/legend"][0]["Points2D:labels"]
    assert "true obstacle" in legend and "known forbidden" in legend


def test_a_two_joint_space_has_no_slice(tmp_path: Path) -> None:
    rrd = tmp_path / "detour.rrd"
    save_rrd(EXAMPLES / "two-link-detour.jsonl", rrd)
    rows = read_rrd(rrd)
    assert not any(e.startswith("/slice") for e in rows)
    labels = rows["/cspace/axes/names"][0]["Points2D:labels"]
    assert labels[0].startswith("joint 0: ") and labels[0].endswith(" rad \u2192")


def test_the_slice_joints_are_chosen(tmp_path: Path) -> None:
    rrd = tmp_path / "maze.rrd"
    assert main(["view", str(MAZE), "--slice", "3,1", "--save", str(rrd)]) == 0
    rows = read_rrd(rrd)
    assert rows["/slice/where"][0]["Points2D:labels"][0].endswith("joints 0,2 = 0,5")
    assert rows["/slice/axes/names"][0]["Points2D:labels"][0].startswith("joint 3")
    assert app_id({"name": "m"}, None, (3, 1)) == "graspcert-m-slice-3-1"


@pytest.mark.parametrize("args, words", [
    (["view", str(MAZE), "--slice", "0,0"], "--slice 0,0: a joint is named twice"),
    (["view", str(MAZE), "--slice", "0,7"], "--slice 0,7: joint 7 does not exist"),
    (["view", str(EXAMPLES / "two-link-detour.jsonl"), "--slice", "0,1"], "has 2 joints"),
    (["run", "four-joint-maze", "--slice", "0,1"], "--slice: only with --view or --rrd"),
])
def test_bad_slice_is_one_line_and_exit_2(args: list[str], words: str, tmp_path: Path,
                                          capsys: pytest.CaptureFixture[str]) -> None:
    assert main([*args, "--save" if args[0] == "view" else "-o",
                 str(tmp_path / ("x.rrd" if args[0] == "view" else "x.jsonl"))]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and words in err[0], err
    assert not (tmp_path / "x.rrd").exists() and not (tmp_path / "x.jsonl").exists()


def test_the_slice_truth_stops_at_its_budget(tmp_path: Path, monkeypatch: pytest.MonkeyPatch
                                             ) -> None:
    """Past the budget of classified points a new plane's truth is cleared, not left stale,
    and the event log says so once; planes already classified are still drawn."""
    monkeypatch.setattr(slices, "MAX_SLICE_TRUTH", 3 * 144)
    rrd = tmp_path / "maze.rrd"
    save_rrd(MAZE, rrd)
    rows = read_rrd(rrd)
    truth = rows["/slice/truth"]
    where = [r["Points2D:labels"][0] for r in rows["/slice/where"]]
    assert len(truth) == len(where)
    drawn = {w for r, w in zip(truth, where, strict=True) if r.get("Image:buffer") is not None}
    cleared = {w for r, w in zip(truth, where, strict=True)
               if r.get("Clear:is_recursive") is not None}
    # three planes are classified (and drawn again when the robot comes back to them)
    assert len(drawn) == 3 and cleared and not drawn & cleared
    assert truth[3].get("Clear:is_recursive") is not None
    warn = [b for r in rows["/events"] for b in r["TextLog:text"]
            if "slice: the true obstacles are drawn for at most 432" in b]
    assert len(warn) == 1


def test_a_bad_slice_for_the_viewer_object_raises() -> None:
    header = read_all(MAZE)[0]
    with pytest.raises(ViewError, match="slice joints"):
        TraceViewer(new_recording(), slice_joints=(0, 9), blueprint=False).observe(header)


def test_violations_are_marked_on_the_slice(tmp_path: Path) -> None:
    """A verifier report's violation points appear in the slice too (projected)."""

    class V:
        invariant, check, message, context = "plan", None, "forged", None

        def __init__(self, seq: int, point: list[int]) -> None:
            self.seq, self.point = seq, point

    report = types.SimpleNamespace(accepted=False,
                                   violations=[V(5, [3, 5, 5, 5]), V(9, [6, 2, 0, 1])])
    rrd = tmp_path / "maze.rrd"
    save_rrd(MAZE, rrd, report=report)
    rows = read_rrd(rrd)
    marks = rows["/slice/violations"]
    plane = Plane((12,) * 4, (0, 1))
    assert [r["event"] for r in marks] == [5, 9]
    assert np.allclose(marks[-1]["Points2D:positions"], plane.xy([[3, 5, 5, 5], [6, 2, 0, 1]]))
    assert marks[-1]["Points2D:labels"] == ["plan", "plan"]
