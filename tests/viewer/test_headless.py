"""The recording as a person sees it: rendered by a headless Rerun viewer, read from pixels.

Needs a software Vulkan driver when there is no GPU (Debian ``mesa-vulkan-drivers``,
installed by ``.ci/run``).  Skips when the renderer genuinely cannot start, except in
CI (the ``CI`` variable set), where that is a failure.
"""

from __future__ import annotations

import io
import os
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import numpy.typing as npt
import pytest
from PIL import Image

from graspcert.traces.io import read_all
from graspcert.viewer import style as S
from graspcert.viewer.record import EVENT, save_rrd
from graspcert.viewer.sinks import HeadlessUnavailable, HeadlessViewer
from tests.support import EXAMPLES, ROOT

DETOUR = EXAMPLES / "two-link-detour.jsonl"

# One xdist worker for the whole module (--dist loadgroup, pyproject.toml): each viewer
# here, the module's and scripts/screenshot.py's, takes port 9880 when it looks free, so
# two started at once from two workers could pick the same one.
pytestmark = pytest.mark.xdist_group("headless-viewer")


@pytest.fixture(scope="module")
def viewer() -> Iterator[HeadlessViewer]:
    hv = HeadlessViewer((1280, 800))
    try:
        hv.start()
    except HeadlessUnavailable as e:
        if os.environ.get("CI"):
            pytest.fail(f"CI: the headless Rerun viewer must start here, but: {e}")
        pytest.skip(f"no headless renderer here (install mesa-vulkan-drivers): {e}")
    try:
        yield hv
    finally:
        hv.stop()


def pixels(png: bytes) -> npt.NDArray[np.int16]:
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"), dtype=np.int16)


def near(img: npt.NDArray[np.int16], color: S.Rgba, tol: int = 40) -> int:
    """Pixels within ``tol`` (per channel) of a colour."""
    d = np.abs(img - np.array(color[:3], dtype=np.int16)).max(axis=2)
    return int((d <= tol).sum())


def box_part(img: npt.NDArray[np.int16]) -> npt.NDArray[np.int16]:
    """The left 70 % of a 2-D view: the lattice box, without the colour key at its right
    (which writes every colour it explains)."""
    return img[:, : int(0.7 * img.shape[1])]


def test_path_and_known_set_grow_on_screen(viewer: HeadlessViewer, tmp_path: Path) -> None:
    rrd = tmp_path / "detour.rrd"
    save_rrd(DETOUR, rrd)
    recs = read_all(DETOUR)
    first_moves = next(r["seq"] for r in recs if r.get("type") == "moves")
    end = recs[-1]["seq"]
    viewer.open(rrd)
    view = viewer.view_id("Configuration space")
    early = box_part(pixels(viewer.shot(EVENT, first_moves, view)))
    late = box_part(pixels(viewer.shot(EVENT, end, view)))
    assert early.shape == late.shape and early.shape[0] > 200
    known = (near(early, S.KNOWN), near(late, S.KNOWN))
    trajectory = (near(early, S.TRAJECTORY, 12), near(late, S.TRAJECTORY, 12))
    plans = (sum(near(early, c, 30) for c in S.PLAN_PALETTE),
             sum(near(late, c, 30) for c in S.PLAN_PALETTE))
    truth = (near(early, S.TRUTH, 12), near(late, S.TRUTH, 12))
    print(f"known {known} trajectory {trajectory} plans {plans} truth {truth}")
    # a few known points after the first sensor call, many more at the end
    assert known[0] > 20 and known[1] > 3 * known[0], known
    # the first moves, then all 51
    assert trajectory[1] > 3 * trajectory[0], trajectory
    # one planned path, then four (drawn, partly under the trajectory and the known set)
    assert plans[0] > 50 and plans[1] > 50, plans
    # the true obstacles are drawn, faint, under the known set (which covers part of them)
    assert truth[0] > 1000 and truth[1] < truth[0], truth
    Image.fromarray(late.astype(np.uint8)).save(tmp_path / "late.png")


def test_slice_on_screen(viewer: HeadlessViewer, tmp_path: Path) -> None:
    """four-joint-maze: the slice through the robot shows the true walls of its plane from
    the start, the known points of the plane grow, and the plane follows the robot."""
    maze = EXAMPLES / "four-joint-maze.jsonl"
    rrd = tmp_path / "maze.rrd"
    save_rrd(maze, rrd)
    recs = read_all(maze)
    first_moves = next(r["seq"] for r in recs if r.get("type") == "moves")
    viewer.open(rrd)
    view = viewer.view_id("Slice through the robot")
    early = box_part(pixels(viewer.shot(EVENT, first_moves, view)))
    late = box_part(pixels(viewer.shot(EVENT, recs[-1]["seq"], view)))
    truth = (near(early, S.TRUTH, 12), near(late, S.TRUTH, 12))
    known = (near(early, S.KNOWN, 30), near(late, S.KNOWN, 30))
    robot = (near(early, S.ROBOT, 8), near(late, S.ROBOT, 8))
    print(f"truth {truth} known {known} robot {robot}")
    # three walls of the plane, faint purple, at the first moves; the known points of the
    # last plane cover much of them at the end
    assert truth[0] > 5000 and truth[1] < truth[0], truth
    assert known[1] > 5000 and known[1] > 10 * max(known[0], 1), known
    assert min(robot) > 60, robot  # a shaded disc: its brightest pixels


def test_screenshot_script(tmp_path: Path) -> None:
    """scripts/screenshot.py regenerates docs/images/detour.png (here into tmp)."""
    out = tmp_path / "detour.png"
    r = subprocess.run([sys.executable, str(ROOT / "scripts" / "screenshot.py"), "--out",
                        str(out)], capture_output=True, text=True, timeout=120,
                       env={**os.environ, "CI": os.environ.get("CI", "1")})
    if r.returncode == 1 and "cannot start" in r.stderr and not os.environ.get("CI"):
        pytest.skip(r.stderr.strip())
    assert r.returncode == 0, r.stderr
    size = out.stat().st_size
    assert 10_000 < size < 300_000
    img = Image.open(out)
    assert img.width == 1600 and img.height > 800
    committed = ROOT / "docs" / "images" / "detour.png"
    assert committed.exists() and committed.stat().st_size < 300_000


def test_spatial_arm_on_screen(viewer: HeadlessViewer, tmp_path: Path) -> None:
    """A hand-written Panda trace: the 3-D workspace shows the obstacles, and a ghost of
    the arm appears at the first path-changing point."""
    from tests.viewer.spatial_traces import panda_records, write

    recs = panda_records()
    trace = write(recs, tmp_path / "panda.jsonl")
    rrd = tmp_path / "panda.rrd"
    save_rrd(trace, rrd)
    first_block = next(r["seq"] for r in recs if r.get("type") == "blocked")
    viewer.open(rrd)
    view = viewer.view_id("Workspace")
    before = pixels(viewer.shot(EVENT, first_block - 1, view))
    after = pixels(viewer.shot(EVENT, recs[-1]["seq"], view))
    ghost = (near(before, S.GHOST_3D, 25), near(after, S.GHOST_3D, 25))
    edges = (near(before, S.OBSTACLE_3D, 30), near(after, S.OBSTACLE_3D, 30))
    arm = (near(before, S.ARM_3D, 30), near(after, S.ARM_3D, 30))
    print(f"ghost {ghost} obstacle edges {edges} arm {arm}")
    assert ghost[1] > 200 and ghost[1] > 5 * max(ghost[0], 1), ghost
    assert min(edges) > 40, edges  # thin see-through edges in a half-width view
    assert min(arm) > 500, arm


def test_screenshot_script_draws_a_trace(tmp_path: Path) -> None:
    """scripts/screenshot.py --trace renders a given trace (the path for panda-shelf)."""
    from tests.viewer.spatial_traces import panda_records, write

    trace = write(panda_records(), tmp_path / "panda.jsonl")
    out = tmp_path / "panda.png"
    r = subprocess.run([sys.executable, str(ROOT / "scripts" / "screenshot.py"), "--trace",
                        str(trace), "--out", str(out), "--joints", "0,1,3"],
                       capture_output=True, text=True, timeout=120,
                       env={**os.environ, "CI": os.environ.get("CI", "1")})
    if r.returncode == 1 and "cannot start" in r.stderr and not os.environ.get("CI"):
        pytest.skip(r.stderr.strip())
    assert r.returncode == 0, r.stderr
    assert 10_000 < out.stat().st_size < 300_000
    bad = subprocess.run([sys.executable, str(ROOT / "scripts" / "screenshot.py"), "--trace",
                          str(trace), "--out", str(out), "--joints", "0,9"],
                         capture_output=True, text=True, timeout=120)
    assert bad.returncode == 2 and len(bad.stderr.strip().splitlines()) == 1, bad.stderr
