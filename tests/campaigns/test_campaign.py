"""Campaigns end to end (campaigns/driver.py, worker.py, ``graspcert campaign``).

Small campaigns of built-in scenarios: every row against the run's own trace, the
traces verified, the outcome of every way a run can fail (a faulty external producer),
``--resume`` after a kill giving the rows of an uninterrupted campaign, the same
campaign on a Dask LocalCluster, and the command line's bad input.
"""

from __future__ import annotations

import csv
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import pytest

from graspcert import verifier
from graspcert.campaigns import driver
from graspcert.campaigns.spec import parse
from tests.support import subprocess_env

HERE = Path(__file__).resolve().parent
FAULTY = HERE / "data" / "faulty_producer.py"
GATED = HERE / "data" / "gated_producer.py"
TIMING = ("cpu_s", "verify_cpu_s")  # measured, so not equal between two campaigns


def _spec(tmp: Path, text: str) -> Path:
    p = tmp / "spec.toml"
    p.write_text(text, encoding="utf-8")
    return p


def _rows(out: Path) -> list[dict[str, str]]:
    with open(out / "results.csv", encoding="utf-8", newline="") as f:
        return list(csv.DictReader(f))


def _untimed(rows: list[dict[str, str]]) -> list[dict[str, str]]:
    return [{k: v for k, v in r.items() if k not in TIMING} for r in rows]


def _cli(*args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "graspcert", *args], cwd=cwd,
                          env=subprocess_env(), capture_output=True, text=True, timeout=600)


def _wait_for_rows(journal: Path, n: int, proc: subprocess.Popen[Any]) -> None:
    """Until a running campaign's journal has ``n`` rows (or it ended, or 300 s)."""
    deadline = time.monotonic() + 300
    while time.monotonic() < deadline and proc.poll() is None:
        if journal.is_file() and journal.read_text().count("\n") >= n:
            return
        time.sleep(0.05)


SMALL = """name = "small"
scenarios = ["two-link-reach", "two-link-detour", "walled-target"]
[grid]
"sensor.radius" = [0.25, 0.4]
[compare]
omniscient = true
breadth_first = true
"""


def test_a_small_campaign_counts_what_its_traces_say(tmp_path: Path) -> None:
    out = tmp_path / "out"
    summary = driver.run(parse(SMALL, tmp_path), out, jobs=2,
                         progress=driver.Progress(6, stream=open(os.devnull, "w")))  # noqa: SIM115
    assert summary.status == 0 and summary.outcomes == {"ok": 6}
    rows = _rows(out)
    assert [r["run"] for r in rows] == [f"{i:05d}" for i in range(6)]
    assert [r["sensor.radius"] for r in rows] == ["0.25", "0.4"] * 3
    assert [r["claim"] for r in rows[::2]] == ["grasped", "grasped", "cannot-grasp"]
    for r in rows:
        assert r["outcome"] == "ok" and r["verdict"] == "ACCEPTED" and not r["error"]
        trace = out / r["trace"]
        assert verifier.check(trace).accepted
        assert int(r["trace_bytes"]) == trace.stat().st_size
        end = _records(trace)[-1]
        assert end["type"] == "end" and end["claim"] == r["claim"]
        for k in ("moves", "path_changes", "sensor_calls", "plans", "known_forbidden"):
            assert int(r[k]) == end["totals"][k], k
        assert int(r["targets"]) == len(_records(trace)[0]["targets"])
        assert int(r["path_changes"]) <= int(r["known_forbidden"])  # the theorem's bound
        if r["claim"] == "grasped":
            assert int(r["omniscient"]) <= int(r["moves"]) <= int(r["breadth_first"])
    jsonl = [json.loads(line) for line in (out / "results.jsonl").read_text().splitlines()]
    assert [j["run"] for j in jsonl] == [r["run"] for r in rows]
    assert jsonl[0]["sensor.radius"] == 0.25 and isinstance(jsonl[0]["moves"], int)
    assert (out / "summary.md").is_file() and (out / "spec.toml").read_text() == SMALL


def _records(path: Path) -> list[dict[str, Any]]:
    import gzip

    with gzip.open(path, "rt", encoding="utf-8") as f:
        return [json.loads(line) for line in f]


def test_a_faulty_external_producer_is_caught(tmp_path: Path) -> None:
    """Every way another implementation can go wrong is a row; the campaign goes on
    and exits 1.

    The timeout is generous: the honest runs (a Python start and a ``graspcert run``
    each, about a second) must finish within it however busy the machine is, and the
    sleeper sleeps far past it."""
    text = (f'name = "conformance"\nscenarios = ["two-link-detour"]\ntimeout = 20\n'
            f'[grid]\n"sensor.radius" = [0.25, 0.3, 0.35, 0.45, 0.55]\n'
            f'[producer]\ncommand = "{sys.executable} {FAULTY} {{scenario}} {{trace}}"\n')
    out = tmp_path / "out"
    res = _cli("campaign", str(_spec(tmp_path, text)), "-o", str(out), "--jobs", "2",
               cwd=tmp_path)
    assert res.returncode == 1, res.stderr
    rows = _rows(out)
    got = [(r["sensor.radius"], r["outcome"], r["verdict"]) for r in rows]
    assert got == [("0.25", "ok", "ACCEPTED"), ("0.3", "rejected", "REJECTED"),
                   ("0.35", "rejected", "REJECTED"), ("0.45", "crashed", ""),
                   ("0.55", "timeout", "")]
    assert rows[1]["invariant"] and rows[1]["error"].startswith(rows[1]["invariant"])
    assert rows[2]["invariant"] and rows[2]["trace"]  # a rejected trace is kept
    assert rows[3]["error"] == "exit status 3: faulty producer: out of cheese"
    assert rows[4]["error"] == "over 20 s" and not rows[4]["trace"]
    assert "5 runs: 1 crashed, 1 ok, 2 rejected, 1 timeout" in res.stdout


def test_resume_after_a_kill_gives_the_uninterrupted_rows(tmp_path: Path) -> None:
    """A campaign killed after its third row and resumed gives the rows of one never
    killed.  The runs come from an external producer that holds every run after the
    third behind a gate (tests/campaigns/data/gated_producer.py), so the kill lands at
    the same place on any machine."""
    gate, counter = tmp_path / "gate", tmp_path / "calls"
    text = ('name = "resume"\nscenarios = ["two-link-detour", "walled-target", '
            '"sealed-start"]\n[grid]\n"sensor.radius" = [0.25, 0.3, 0.35, 0.4]\n'
            f'[producer]\ncommand = "{sys.executable} {GATED} {gate} {counter} '
            '{scenario} {trace}"\n')
    spec = _spec(tmp_path, text)
    whole = tmp_path / "whole"
    gate.touch()
    assert _cli("campaign", str(spec), "-o", str(whole), "--jobs", "2",
                cwd=tmp_path).returncode == 0
    gate.unlink()
    counter.unlink()
    cut = tmp_path / "cut"
    proc = subprocess.Popen([sys.executable, "-m", "graspcert", "campaign", str(spec), "-o",
                             str(cut), "--jobs", "1"], cwd=tmp_path, env=subprocess_env(),
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)
    journal = cut / "journal.jsonl"
    _wait_for_rows(journal, 3, proc)
    os.killpg(proc.pid, signal.SIGKILL)  # the fourth run waits at the gate
    proc.wait()
    done = journal.read_text().count("\n")
    assert done == 3
    with open(journal, "a", encoding="utf-8") as f:
        f.write('{"run":"00011","outc')  # a row cut short by the kill
    gate.touch()
    res = _cli("campaign", str(spec), "-o", str(cut), "--resume", cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    assert "3 kept from before" in res.stdout
    assert _untimed(_rows(cut)) == _untimed(_rows(whole))
    assert _cli("campaign", str(spec), "-o", str(cut), cwd=tmp_path).returncode == 2


def test_resume_runs_again_what_no_longer_verifies(tmp_path: Path) -> None:
    text = 'name = "r"\nscenarios = ["two-link-reach", "two-link-detour"]\n'
    out = tmp_path / "out"
    quiet = driver.Progress(2, stream=open(os.devnull, "w"))  # noqa: SIM115
    driver.run(parse(text, tmp_path), out, jobs=1, progress=quiet)
    before = _rows(out)
    (out / before[1]["trace"]).write_bytes(b"not a trace")
    again = driver.run(parse(text, tmp_path), out, jobs=1, resume=True, progress=quiet)
    assert again.skipped == 1 and again.status == 0
    assert _untimed(_rows(out)) == _untimed(before)


def test_the_same_campaign_on_a_dask_local_cluster(tmp_path: Path) -> None:
    pytest.importorskip("distributed")
    text = 'name = "d"\nscenarios = ["two-link-detour", "walled-target", "sealed-start"]\n' \
           '[grid]\n"options.planner" = ["astar", "adaptive"]\n'
    quiet = driver.Progress(6, stream=open(os.devnull, "w"))  # noqa: SIM115
    local = driver.run(parse(text, tmp_path), tmp_path / "local", jobs=2, progress=quiet)
    # one worker: 2 runs in flight, so most runs are submitted as others come back
    dask = driver.run(parse(text, tmp_path), tmp_path / "dask", jobs=1, dask="local",
                      progress=quiet)
    assert dask.outcomes == {"ok": 6}
    assert local.status == dask.status == 0
    assert _untimed(_rows(tmp_path / "dask")) == _untimed(_rows(tmp_path / "local"))


@pytest.mark.parametrize(("args", "message"), [
    (["missing.toml", "-o", "out"], "missing.toml: no such file"),
    (["spec.toml"], "the following arguments are required: -o"),
    (["spec.toml", "-o", "spec.toml"], "exists and is not a folder"),
    (["spec.toml", "-o", "out", "--jobs", "0"], "--jobs: expected at least 1"),
])
def test_bad_command_lines_get_one_line(tmp_path: Path, args: list[str], message: str) -> None:
    _spec(tmp_path, 'name = "x"\nscenarios = ["two-link-reach"]\n')
    res = _cli("campaign", *args, cwd=tmp_path)
    assert res.returncode == 2
    assert res.stderr.count("\n") == 1 and message in res.stderr, res.stderr


def test_a_grid_key_typo_is_refused_before_any_run(tmp_path: Path) -> None:
    text = 'name = "x"\nscenarios = ["two-link-reach"]\n[grid]\n"sensor.raduis" = [0.2, 0.3]\n'
    out = tmp_path / "out"
    res = _cli("campaign", str(_spec(tmp_path, text)), "-o", str(out), cwd=tmp_path)
    assert res.returncode == 2
    assert res.stderr.count("\n") == 1, res.stderr
    assert "grid.sensor.raduis: not a scenario key" in res.stderr and "radius" in res.stderr
    assert not out.exists()  # nothing ran, nothing was written


def test_a_producer_beside_the_spec_runs_from_anywhere(tmp_path: Path) -> None:
    """docs/campaigns.md's own example, ``command = "./my-planner ..."``: a program
    beside the spec, the campaign started from another folder."""
    here = tmp_path / "spec"
    here.mkdir()
    planner = here / "my-planner"
    planner.write_text(f"#!{sys.executable}\nimport subprocess, sys\n"
                       "subprocess.run([sys.executable, '-m', 'graspcert', 'run', sys.argv[2], "
                       "'-o', sys.argv[4]], check=True, stdout=subprocess.DEVNULL)\n",
                       encoding="utf-8")
    planner.chmod(0o755)
    text = ('name = "mine"\nscenarios = ["two-link-reach"]\n[producer]\n'
            'command = "./my-planner --scenario {scenario} --trace {trace}"\n')
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    res = _cli("campaign", str(_spec(here, text)), "-o", str(tmp_path / "out"), cwd=elsewhere)
    assert res.returncode == 0, res.stdout + res.stderr
    assert [r["outcome"] for r in _rows(tmp_path / "out")] == ["ok"]


def test_an_invalid_grid_value_is_a_row_not_a_stop(tmp_path: Path) -> None:
    text = 'name = "x"\nscenarios = ["two-link-reach"]\n[grid]\n"sensor.radius" = [0.25, -1]\n'
    out = tmp_path / "out"
    res = _cli("campaign", str(_spec(tmp_path, text)), "-o", str(out), cwd=tmp_path)
    assert res.returncode == 1
    rows = _rows(out)
    assert [r["outcome"] for r in rows] == ["ok", "invalid"]
    assert "sensor.radius" in rows[1]["error"]
    assert "2/2" in res.stderr  # the progress line


def test_without_matplotlib_the_summary_is_written_without_plots(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    import importlib.util

    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec",
                        lambda name, *a: None if name == "matplotlib" else real(name, *a))
    quiet = driver.Progress(1, stream=open(os.devnull, "w"))  # noqa: SIM115
    out = tmp_path / "out"
    summary = driver.run(parse('name = "x"\nscenarios = ["two-link-reach"]\n', tmp_path), out,
                         jobs=1, progress=quiet)
    assert summary.status == 0 and not summary.plots
    assert (out / "summary.md").is_file() and not (out / "plots").exists()


def test_ctrl_c_keeps_the_rows_so_far_and_exits_130(tmp_path: Path) -> None:
    """72 runs, interrupted after the first 3 rows: the runs not yet done when the
    interrupt lands are far more than a busy machine could finish meanwhile (they are
    never run, so they cost nothing)."""
    text = ('name = "int"\nscenarios = ["two-link-detour", "walled-target", "sealed-start"]\n'
            '[grid]\n"sensor.radius" = [0.25, 0.3, 0.35, 0.4, 0.45, 0.5]\n'
            '"options.memory" = ["persistent", "per-call"]\n'
            '"options.target_order" = ["first", "nearest"]\n')
    spec = _spec(tmp_path, text)
    proc = subprocess.Popen([sys.executable, "-m", "graspcert", "campaign", str(spec), "-o",
                             str(tmp_path / "out"), "--jobs", "1"], cwd=tmp_path,
                            env=subprocess_env(), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, start_new_session=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    journal = tmp_path / "out" / "journal.jsonl"
    _wait_for_rows(journal, 3, proc)
    os.killpg(proc.pid, signal.SIGINT)
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    assert "interrupted; continue with --resume" in err
    done = journal.read_text().count("\n")
    assert 3 <= done < 72
    assert len(_rows(tmp_path / "out")) == done and f"{72 - done} not run" in out


def _running(marker: str) -> list[int]:
    """The processes whose command line holds ``marker`` (Linux's /proc)."""
    found = []
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                if marker.encode() in (d / "cmdline").read_bytes():
                    found.append(int(d.name))
            except OSError:
                pass
    return found


@pytest.mark.skipif(not Path("/proc/self/cmdline").exists(), reason="needs Linux's /proc")
def test_an_interrupt_stops_the_runs_in_flight_at_once(tmp_path: Path) -> None:
    """SIGINT to the driver alone (not the terminal's whole group): the run in flight
    waits at a shut gate for up to ten minutes, yet the campaign says it is stopping,
    ends its worker and that worker's producer, keeps the three finished rows and writes
    a summary that says it is partial, well within the bound (issue 22: it took 17-23 s,
    silently)."""
    gate, counter = tmp_path / "gate", tmp_path / "calls"
    text = ('name = "stop"\nscenarios = ["two-link-detour", "walled-target", '
            '"sealed-start"]\n[grid]\n"sensor.radius" = [0.25, 0.3, 0.35, 0.4]\n'
            f'[producer]\ncommand = "{sys.executable} {GATED} {gate} {counter} '
            '{scenario} {trace}"\n')
    out = tmp_path / "out"
    proc = subprocess.Popen([sys.executable, "-m", "graspcert", "campaign",
                             str(_spec(tmp_path, text)), "-o", str(out), "--jobs", "1"],
                            cwd=tmp_path, env=subprocess_env(), stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, start_new_session=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    journal = out / "journal.jsonl"
    _wait_for_rows(journal, 3, proc)
    deadline = time.monotonic() + 60
    while not _running(str(gate)) and time.monotonic() < deadline:
        time.sleep(0.05)  # the fourth run's producer is at the gate
    assert _running(str(gate))
    start = time.monotonic()
    os.kill(proc.pid, signal.SIGINT)
    stdout, stderr = proc.communicate(timeout=120)
    took = time.monotonic() - start
    assert proc.returncode == 130, stderr
    assert took < 30, took  # generous: the gate would hold the run for ten minutes
    assert "stopping (interrupted): the 3 runs finished are kept" in stderr
    assert "Traceback" not in stderr
    assert journal.read_text().count("\n") == 3 and len(_rows(out)) == 3
    summary = (out / "summary.md").read_text()
    assert "**Partial: the campaign was interrupted.** 3 of 12 runs were made, 9 not" in summary
    assert "partial: no plots until --resume" in stdout and not (out / "plots").exists()
    deadline = time.monotonic() + 10
    while _running(str(gate)) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not _running(str(gate))  # the producer at the gate died with its worker


def test_a_campaign_on_a_separate_dask_scheduler_and_worker(tmp_path: Path) -> None:
    """``--dask ADDRESS``: a scheduler and a worker of their own, the worker in a folder
    of its own; rows and traces come back to the client, which alone writes DIR."""
    pytest.importorskip("distributed")
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    address = f"tcp://127.0.0.1:{port}"
    exe = Path(sys.executable).parent / "dask"
    if not exe.exists():
        pytest.skip("the dask command is not installed beside this Python")
    elsewhere = tmp_path / "worker"
    elsewhere.mkdir()
    procs = [subprocess.Popen([str(exe), "scheduler", "--host", "127.0.0.1", "--port",
                               str(port), "--no-dashboard"], cwd=tmp_path,
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
    try:
        procs.append(subprocess.Popen([str(exe), "worker", address, "--nworkers", "1",
                                       "--nthreads", "1", "--no-dashboard",
                                       "--local-directory", str(elsewhere)], cwd=elsewhere,
                                      stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        text = ('name = "remote"\nscenarios = ["two-link-detour", "walled-target"]\n'
                '[grid]\n"sensor.radius" = [0.25, 0.3, 0.4]\n')
        quiet = driver.Progress(6, stream=open(os.devnull, "w"))  # noqa: SIM115
        local = driver.run(parse(text, tmp_path), tmp_path / "local", jobs=1, progress=quiet)
        remote = driver.run(parse(text, tmp_path), tmp_path / "remote", jobs=1, dask=address,
                            progress=quiet)
        assert local.status == remote.status == 0
        assert _untimed(_rows(tmp_path / "remote")) == _untimed(_rows(tmp_path / "local"))
        assert not list(elsewhere.rglob("*.jsonl.gz"))  # no trace left on the worker's side
    finally:
        for p in reversed(procs):
            p.terminate()
            p.wait(timeout=30)
