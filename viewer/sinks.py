"""Where a recording goes: an .rrd file, the native viewer, a web viewer, a headless viewer.

A recording stream is made by :func:`new_recording` under the application id of its
trace (:func:`app_id`); :func:`save_to` and :class:`Session` send it to an .rrd file
(:func:`check_rrd_path` refuses a folder or a missing folder first), the viewers, or
both.

Every server this module starts binds 127.0.0.1 only: the viewer processes are the
``rerun`` binary shipped in the ``rerun_cli`` package, started with ``--bind 127.0.0.1``
(the SDK's own ``serve_web_viewer`` listens on every interface, so it is not used).
Child processes run in their own session and are stopped by their own process group,
never by name.
"""

from __future__ import annotations

import contextlib
import importlib.util
import os
import re
import shutil
import signal
import socket
import subprocess
import tempfile
import time
from collections.abc import Sequence
from pathlib import Path
from types import TracebackType
from typing import IO, Any
from urllib.parse import quote

import rerun as rr

APP_ID = "graspcert"
HOST = "127.0.0.1"
GRPC_PORT = 9876  # the Rerun viewer's usual port
WEB_PORT = 9090
SERVE_GRPC_PORT = 9877


class SinkError(RuntimeError):
    """A viewer or server that could not be started; the message is one line."""


class RecordingError(OSError):
    """An .rrd file that cannot be written; the message is one line naming it."""


def app_id(scenario: Any, joints: Sequence[int] | None = None,
           slice_joints: Sequence[int] | None = None) -> str:
    """The Rerun application id of a trace: ``graspcert <scenario name>`` (+ the joints).

    The viewer keeps one blueprint per application id, so traces that need different
    layouts (2-D or 3-D, with or without a workspace) must not share one.  Only ASCII
    letters, digits, ``-`` and ``_`` are kept, anything else becomes ``-`` (Rerun 0.41
    renames, with a warning, an id holding anything else, even ``.``).
    """
    name = scenario.get("name") if isinstance(scenario, dict) else None
    out = APP_ID
    if isinstance(name, str) and name:
        out += "-" + re.sub(r"[^A-Za-z0-9_-]", "-", name)[:60]
    if joints is not None:
        out += "-joints-" + "-".join(str(j) for j in joints)
    if slice_joints is not None:
        out += "-slice-" + "-".join(str(j) for j in slice_joints)
    return out


def new_recording(app: str = APP_ID, recording_id: str | None = None) -> rr.RecordingStream:
    """A recording stream for one trace; no wall-clock timeline (only event and move)."""
    rec = rr.RecordingStream(app, recording_id=recording_id)
    rec.set_log_time_enabled(False)
    return rec


def check_rrd_path(path: Path) -> None:
    """:class:`RecordingError` if ``path`` cannot be an .rrd file (a folder, no folder)."""
    if path.is_dir():
        raise RecordingError(f"{path}: is a directory")
    if not path.parent.is_dir():
        raise RecordingError(f"{path}: folder {path.parent} does not exist")


def _cannot_write(path: Path, e: Exception) -> str:
    """Rerun's failure to create a file (RuntimeError("Failed to create file: ...")), as
    one line naming it."""
    return f"{path}: cannot write the recording ({' '.join(str(e).split())[:120]})"


def save_to(rec: rr.RecordingStream, path: Path) -> None:
    """``rec.save(path)``, with a failure as :class:`RecordingError` rather than Rerun's own."""
    check_rrd_path(path)
    try:
        rec.save(path)
    except Exception as e:
        raise RecordingError(_cannot_write(path, e)) from None


def rerun_binary() -> str:
    """The ``rerun`` executable inside the installed ``rerun_cli`` package."""
    spec = importlib.util.find_spec("rerun_cli")
    if spec is not None and spec.origin:
        exe = Path(spec.origin).parent / "rerun"
        if exe.is_file():
            return str(exe)
    found = shutil.which("rerun")
    if found is None:
        raise SinkError("the rerun viewer binary is not installed (pip install rerun-sdk)")
    return found


def has_display() -> bool:
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def port_in_use(port: int) -> bool:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.settimeout(0.2)
        return s.connect_ex((HOST, port)) == 0


def free_port(preferred: int) -> int:
    """``preferred`` if nothing listens there and it can be bound, else a free port."""
    for port in (preferred, 0):
        with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
            try:
                s.bind((HOST, port))
            except OSError:
                continue
            got: int = s.getsockname()[1]
            return got
    raise SinkError("no free TCP port on 127.0.0.1")


def grpc_url(port: int) -> str:
    return f"rerun+http://{HOST}:{port}/proxy"


def web_url(web_port: int, grpc_port: int) -> str:
    return f"http://{HOST}:{web_port}/?url={quote(grpc_url(grpc_port), safe='')}"


def serve_command(exe: str, grpc_port: int, web_port: int) -> list[str]:
    """The web viewer and its gRPC proxy, both on 127.0.0.1."""
    return [exe, "--serve-web", "--bind", HOST, "--port", str(grpc_port),
            "--web-viewer-port", str(web_port)]


def spawn_command(exe: str, port: int) -> list[str]:
    """The native viewer, its gRPC server on 127.0.0.1."""
    return [exe, "--bind", HOST, "--port", str(port), "--expect-data-soon"]


def headless_command(exe: str, port: int, size: tuple[int, int]) -> list[str]:
    return [exe, "--headless", "--bind", HOST, "--port", str(port),
            "--window-size", f"{size[0]}x{size[1]}", "--hide-welcome-screen"]


class Child:
    """A rerun process in its own session (so it can be stopped with its children)."""

    def __init__(self, args: Sequence[str], *, env: dict[str, str] | None = None,
                 log: IO[bytes] | None = None) -> None:
        self.args = list(args)
        self.log = log
        self.proc = subprocess.Popen(
            self.args, stdin=subprocess.DEVNULL,
            stdout=log if log is not None else subprocess.DEVNULL,
            stderr=log if log is not None else subprocess.DEVNULL,
            env={**os.environ, **(env or {})}, start_new_session=True,
        )

    def wait_for_port(self, port: int, timeout: float, what: str) -> None:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if self.proc.poll() is not None:
                raise SinkError(f"{what} exited at once (status {self.proc.returncode})")
            if port_in_use(port):
                return
            time.sleep(0.05)
        self.stop()
        raise SinkError(f"{what} did not listen on {HOST}:{port} within {timeout:.0f} s")

    def stop(self) -> None:
        if self.proc.poll() is None:
            with contextlib.suppress(ProcessLookupError, PermissionError):
                os.killpg(self.proc.pid, signal.SIGTERM)
            try:
                self.proc.wait(timeout=5)
            except subprocess.TimeoutExpired:
                with contextlib.suppress(ProcessLookupError, PermissionError):
                    os.killpg(self.proc.pid, signal.SIGKILL)
                self.proc.wait(timeout=5)


class Session:
    """A recording stream with its sinks: any of an .rrd file, the native viewer, a web viewer.

    ``spawn`` connects to a viewer already listening on 127.0.0.1:9876, or starts one
    (detached: it outlives this process, as a viewer window should).  ``serve`` starts
    the web viewer and its gRPC proxy on 127.0.0.1 and keeps them until :meth:`close`.
    """

    def __init__(self, *, save: Path | None = None, spawn: bool = False,
                 serve: bool = False, app: str = APP_ID) -> None:
        self.save_path = save
        self.server: Child | None = None
        self.url: str | None = None
        self._old_handlers: list[tuple[int, Any]] = []
        self.rec = new_recording(app)
        sinks: list[Any] = []
        exe = rerun_binary() if (spawn or serve) else ""
        try:
            if save is not None:
                try:
                    check_rrd_path(save)
                    sinks.append(rr.FileSink(str(save)))
                except RecordingError as e:
                    raise SinkError(str(e)) from None
                except Exception as e:
                    raise SinkError(_cannot_write(save, e)) from None
            if spawn:
                if not port_in_use(GRPC_PORT):
                    viewer = Child(spawn_command(exe, GRPC_PORT))
                    viewer.wait_for_port(GRPC_PORT, 15,
                                         "the native Rerun viewer (is there a display?)")
                sinks.append(rr.GrpcSink(grpc_url(GRPC_PORT)))
            if serve:
                gport = free_port(SERVE_GRPC_PORT)
                wport = free_port(WEB_PORT)
                self.server = Child(serve_command(exe, gport, wport))
                self.server.wait_for_port(gport, 15, "the Rerun web viewer server")
                self.server.wait_for_port(wport, 15, "the Rerun web viewer server")
                self.url = web_url(wport, gport)
                sinks.append(rr.GrpcSink(grpc_url(gport)))
                self._trap_signals()
        except BaseException:
            self.stop_server()
            raise
        self.rec.set_sinks(*sinks)

    def close(self) -> None:
        """Flush everything and close the file (the web server, if any, keeps running)."""
        self.rec.flush()
        self.rec.disconnect()

    def serve_until_interrupted(self) -> None:
        """Block while the web viewer is served; Ctrl-C stops it."""
        if self.server is None:
            return
        try:
            while self.server.proc.poll() is None:
                time.sleep(0.5)
        except KeyboardInterrupt:
            pass
        finally:
            self.stop_server()

    def stop_server(self) -> None:
        if self.server is not None:
            self.server.stop()
            self.server = None
        for sig, old in self._old_handlers:
            with contextlib.suppress(ValueError):
                signal.signal(sig, old)
        self._old_handlers = []

    def _trap_signals(self) -> None:
        """While the server runs, SIGTERM and SIGHUP end it as Ctrl-C does (no orphan)."""

        def interrupt(signum: int, frame: object) -> None:
            raise KeyboardInterrupt

        for sig in (signal.SIGTERM, signal.SIGHUP):
            with contextlib.suppress(ValueError):  # not the main thread: leave them
                self._old_handlers.append((sig, signal.signal(sig, interrupt)))


class HeadlessUnavailable(RuntimeError):
    """The headless renderer cannot start here (no Vulkan/GL adapter, no binary)."""


class HeadlessViewer:
    """A headless Rerun viewer on 127.0.0.1 for screenshots (tests, docs/images).

    Needs a software renderer when there is no GPU: Debian's ``mesa-vulkan-drivers``
    (lavapipe).  The viewer keeps no analytics (``CI=1``) and no persisted state.
    """

    def __init__(self, size: tuple[int, int] = (1600, 900), port: int | None = None) -> None:
        self.size = size
        self.port = port
        self.child: Child | None = None
        self.client: Any = None
        self._tmp: tempfile.TemporaryDirectory[str] | None = None

    def __enter__(self) -> HeadlessViewer:
        self.start()
        return self

    def __exit__(self, t: type[BaseException] | None, e: BaseException | None,
                 tb: TracebackType | None) -> None:
        self.stop()

    def start(self) -> None:
        from rerun.experimental import ViewerClient

        try:
            exe = rerun_binary()
        except SinkError as e:
            raise HeadlessUnavailable(str(e)) from None
        port = self.port or free_port(9880)
        self._tmp = tempfile.TemporaryDirectory(prefix="graspcert-rerun-")
        runtime = Path(self._tmp.name)
        runtime.chmod(0o700)
        log = open(runtime / "viewer.log", "wb")  # noqa: SIM115 - closed in stop()
        env = {"CI": "1", "RERUN_APP_ONLY": "true", "XDG_RUNTIME_DIR": str(runtime),
               "HOME": str(runtime)}
        self.child = Child(headless_command(exe, port, self.size), env=env, log=log)
        try:
            self.child.wait_for_port(port, 20, "the headless Rerun viewer")
            self.client = ViewerClient.connect(grpc_url(port))
            deadline = time.monotonic() + 20
            while True:
                try:
                    self.client.get_state()
                    break
                except Exception:
                    if time.monotonic() > deadline or self.child.proc.poll() is not None:
                        raise
                    time.sleep(0.1)
            # the renderer starts lazily: one small shot proves it works here
            self.client.take_screenshot(max_size=64)
        except Exception as e:
            reason = self._log_tail() or str(e)
            self.stop()
            raise HeadlessUnavailable(reason) from None

    def _log_tail(self) -> str:
        if self._tmp is None:
            return ""
        try:
            text = (Path(self._tmp.name) / "viewer.log").read_text("utf-8", "replace")
        except OSError:
            return ""
        text = re.sub(r"\x1b\[[0-9;]*m", "", text)
        lines = [ln.strip() for ln in text.splitlines()
                 if "panicked" in ln or "ERROR" in ln or "No graphics adapter" in ln]
        return (lines or [ln for ln in text.splitlines() if ln.strip()] or [""])[0][-300:]

    def open(self, rrd: Path) -> Any:
        """Open an .rrd and wait until it has loaded; returns the viewer state."""
        self.client.open(str(rrd))
        deadline = time.monotonic() + 20
        while True:
            state = self.client.get_state()
            if not state.loading and state.recordings and state.recordings[0].timelines:
                return state
            if time.monotonic() > deadline:
                raise TimeoutError(f"{rrd} did not load in the headless viewer")
            time.sleep(0.1)

    def view_id(self, name_prefix: str) -> str:
        for v in self.client.get_state().views:
            if v.name.startswith(name_prefix):
                return str(v.view_id)
        raise KeyError(name_prefix)

    def shot(self, timeline: str, seq: int, view_id: str | None = None,
             settle: float = 20.0) -> bytes:
        """A PNG of the whole viewer (or one view) with the time cursor at ``seq``.

        Chunks arrive and notifications fade after ``open`` returns, so shots are taken
        until two in a row are identical (or ``settle`` seconds have passed).
        """
        self.client.set_time(timeline, sequence=seq, play_state="paused")
        deadline = time.monotonic() + settle
        prev = b""
        while True:
            png: bytes = self.client.take_screenshot(view_id)
            if png == prev or time.monotonic() > deadline:
                return png
            prev = png
            time.sleep(0.25)

    def stop(self) -> None:
        if self.child is not None:
            self.child.stop()
            if self.child.log is not None:
                self.child.log.close()
            self.child = None
        if self._tmp is not None:
            self._tmp.cleanup()
            self._tmp = None
