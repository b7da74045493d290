"""The Meshcat viewer of a recorded run, live in the browser; :mod:`pinforce.viewing.recording`
writes the standalone page.

Simulation and display are separate: :func:`show` replays a :class:`Result`
(fresh, or read back with ``Result.load(run_dir)``). It writes ``animation.html``,
a Meshcat animation of the whole run as one static page that opens offline,
and, if asked, serves the scene live on loopback and plays the run in real time
(times a speed factor). A viewer that cannot start (meshcat missing, port taken)
costs one line on stderr, never the run. meshcat is imported only here, and only
when a viewer is asked for.
"""

from __future__ import annotations

import atexit
import os
import select
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from pinforce import signals
from pinforce.errors import ViewerError
from pinforce.simulation.result import Result
from pinforce.viewing.recording import build_scene, packed, require_meshcat, scene_path, write_recording

START_TIMEOUT_S = 15.0  # [s] for the server to report its URLs
REPLY_TIMEOUT_MS = 5000  # [ms] for the server to answer one command

# The server: meshcat's own bridge, in a child process bound to loopback. argv: web port or "",
# the parent's pid. On Linux the child dies with its parent, even if the parent is killed.
# meshcat's host argument binds only its ZMQ socket; the web server is bound here.
_SERVER = """
import ctypes, os, signal, sys
try:
    ctypes.CDLL(None).prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG
except Exception:
    pass
if os.getppid() != int(sys.argv[2]):
    sys.exit(0)
from meshcat.servers import zmqserver
from meshcat.servers.zmqserver import ZMQWebSocketBridge

_open = zmqserver.WebSocketHandler.open

def _announce(self, *args, **kwargs):
    _open(self, *args, **kwargs)
    print("browser=connected", flush=True)  # so that an interactive viewer plays for it

zmqserver.WebSocketHandler.open = _announce

class LoopbackBridge(ZMQWebSocketBridge):
    def make_app(self):
        app = super().make_app()
        listen = app.listen
        app.listen = lambda port, **kw: listen(port, address="127.0.0.1", **kw)
        return app

bridge = LoopbackBridge(host="127.0.0.1", port=int(sys.argv[1]) if sys.argv[1] else None)
print("zmq_url=" + bridge.zmq_url, flush=True)
print("web_url=" + bridge.web_url, flush=True)
try:
    bridge.run()
except KeyboardInterrupt:
    pass
"""


class LiveViewer:
    """A Meshcat server on loopback in a child process, and a client that sends it commands.

    Use as a context manager: the server is killed on exit, and at interpreter exit
    if it was not closed. ``port`` is the web (HTTP) port; None takes the first free
    one from 7000 up.
    """

    def __init__(self, port: int | None = None) -> None:
        require_meshcat()
        import zmq

        self._stderr = tempfile.TemporaryFile()
        self.process = subprocess.Popen(
            [sys.executable, "-u", "-c", _SERVER, "" if port is None else str(port), str(os.getpid())],
            stdout=subprocess.PIPE,
            stderr=self._stderr,
            stdin=subprocess.DEVNULL,
            bufsize=0,  # unbuffered, so that select() sees every line not yet read
        )
        atexit.register(self.close)
        try:
            urls = self._read_urls()
        except ViewerError:
            self.close()
            raise
        self.url: str = urls["web_url"]
        self._context = zmq.Context()
        self._socket = self._context.socket(zmq.REQ)
        self._socket.setsockopt(zmq.LINGER, 0)
        self._socket.setsockopt(zmq.RCVTIMEO, REPLY_TIMEOUT_MS)
        self._socket.connect(urls["zmq_url"])

    def _read_urls(self) -> dict[str, str]:
        assert self.process.stdout is not None
        urls: dict[str, str] = {}
        deadline = time.monotonic() + START_TIMEOUT_S
        while len(urls) < 2:
            ready, _, _ = select.select([self.process.stdout], [], [], max(deadline - time.monotonic(), 0.0))
            line = self.process.stdout.readline().decode() if ready else ""
            if "=" in line:
                key, value = line.strip().split("=", 1)
                urls[key] = value
            elif not ready or self.process.poll() is not None:
                raise ViewerError(f"the Meshcat server did not start: {self._last_error()}")
        return urls

    def _last_error(self) -> str:
        if self.process.poll() is None:
            return f"no answer within {START_TIMEOUT_S:g} s"
        self._stderr.seek(0)
        lines = [ln for ln in self._stderr.read().decode(errors="replace").splitlines() if ln.strip()]
        return lines[-1].strip() if lines else f"it exited with status {self.process.returncode}"

    def wait_for_viewer(self) -> str:
        """Block until a browser connects (``"browser"``), a line is typed on stdin (``"enter"``)
        or stdin is closed (``"eof"``)."""
        assert self.process.stdout is not None
        while True:
            ready, _, _ = select.select([self.process.stdout, sys.stdin], [], [])
            if self.process.stdout in ready:
                line = self.process.stdout.readline().decode()
                if not line:
                    raise ViewerError("the Meshcat server stopped")
                if line.startswith("browser="):
                    return "browser"
            if sys.stdin in ready:
                return "enter" if sys.stdin.readline() else "eof"

    def send(self, command: Any) -> None:
        """Send one meshcat command and wait for the server's acknowledgement."""
        import zmq

        data = command.lower()
        try:
            self._socket.send_multipart([data["type"].encode(), data["path"].encode(), packed(command)])
            self._socket.recv()
        except zmq.Again:
            raise ViewerError("the Meshcat server stopped answering") from None

    def play(self, scene: Any, speed: float = 1.0) -> None:
        """Show the scene and play the run, frame k at wall time t_k / speed."""
        from meshcat.commands import SetProperty, SetTransform

        for command in scene.commands:
            self.send(command)
        start = time.perf_counter()
        for t, updates in zip(scene.times, scene.frames, strict=True):
            delay = t / speed - (time.perf_counter() - start)
            if delay > 0:
                time.sleep(delay)
            for u in updates:
                if u.matrix is not None:
                    self.send(SetTransform(u.matrix, scene_path(u.path)))
                if u.visible is not None:
                    self.send(SetProperty("visible", u.visible, scene_path(u.path)))

    def close(self) -> None:
        """Kill the server and wait for it; safe to call twice."""
        atexit.unregister(self.close)
        if self.process.poll() is None:
            self.process.kill()
        self.process.wait()
        if hasattr(self, "_context"):
            self._socket.close(linger=0)
            self._context.term()
        self._stderr.close()
        if self.process.stdout is not None:
            self.process.stdout.close()

    def __enter__(self) -> LiveViewer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def show(
    result: Result,
    out_dir: str | Path | None = None,
    *,
    live: bool = True,
    hold: bool = False,
    interactive: bool = False,
    speed: float = 1.0,
    port: int | None = None,
    scene: Any = None,
) -> Path | None:
    """Write the recording into out_dir (if given), then play the run live (if ``live``).

    With ``hold`` the live viewer replays the run until Ctrl-C. With ``interactive``
    (a user at a terminal) it keeps serving, plays the run whenever a browser connects
    and whenever Enter is pressed, until Ctrl-C or the end of stdin. Otherwise it plays
    the run once and closes, and says so: its URL is never printed as if it stayed.
    Never raises for a viewer that cannot start: it prints one line on stderr and returns.
    ``scene``: the run's, if already built (:func:`build_scene`).
    Returns the recording's path, or None if none was written.
    """
    if not speed > 0:
        raise ViewerError(f"the playback speed must be positive, got {speed}")
    recording = None
    try:
        scene = build_scene(result) if scene is None else scene
        if out_dir is not None:
            recording = write_recording(result, out_dir, scene)
            print(f"recording in {recording}")
        if live:
            with LiveViewer(port) as viewer, signals.handling():  # the server is killed on the way out
                if interactive:
                    _serve(viewer, scene, speed)
                    return recording
                if hold:
                    print(f"viewer at {viewer.url}  (Ctrl-C to stop)", flush=True)
                else:
                    print(_once(viewer.url, float(scene.times[-1]) / speed), flush=True)
                viewer.play(scene, speed)
                while hold:
                    time.sleep(1.0)
                    viewer.play(scene, speed)
            if not hold:
                kept = f"open {recording}, or " if recording is not None else ""
                print(f"viewer closed after one playback; to watch the run: {kept}rerun with --hold")
    except ViewerError as exc:
        print(f"pinforce: viewer unavailable: {exc}; the other outputs are written", file=sys.stderr)
    except KeyboardInterrupt:
        if not (hold or interactive):
            raise
    return recording


def _once(url: str, seconds: float) -> str:
    """What a viewer that plays once says: where, for how long, that it closes, and how to keep it."""
    return (
        f"playing the run once at {url} ({seconds:.1f} s), then the viewer closes "
        "(--hold keeps it serving until Ctrl-C)"
    )


def _serve(viewer: LiveViewer, scene: Any, speed: float) -> None:
    """Serve until Ctrl-C or the end of stdin, playing for every browser that connects and every Enter."""
    print(
        f"viewer at {viewer.url}\n  open it in a browser: the run plays when it connects; "
        "Enter replays it, Ctrl-C quits",
        flush=True,
    )
    while (event := viewer.wait_for_viewer()) != "eof":
        print("  playing" + (" for the browser that connected" if event == "browser" else ""), flush=True)
        time.sleep(0.5 if event == "browser" else 0.0)  # let the page load its scene first
        viewer.play(scene, speed)
