"""Screenshots from headless Chromium over the DevTools protocol on a pipe (no port, no extra package).

Chromium's own `--screenshot --virtual-time-budget` hangs now and then on a page that animates
while the machine is busy, so this drives the browser instead: open the page, then screenshot it
in real time until the picture is ready and has stopped changing.
"""

from __future__ import annotations

import base64
import fcntl
import json
import os
import select
import shutil
import signal
import subprocess
import tempfile
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Any

FLAGS = (
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
    "--remote-debugging-pipe",
)
SIZE = (800, 600)  # the page's viewport [px]
EVERY_S = 1.0  # between screenshots [s]


def find_chromium() -> str | None:
    """The first Chromium or Chrome on PATH, or None."""
    for name in ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable"):
        if found := shutil.which(name):
            return found
    return None


class _Pipe:
    """One DevTools session: JSON messages separated by NUL, written to the browser's fd 3, read from fd 4."""

    def __init__(self, browser: str, profile: str, deadline: float) -> None:
        to_browser, self._write = os.pipe()
        self._read, from_browser = os.pipe()
        low = [fcntl.fcntl(fd, fcntl.F_DUPFD_CLOEXEC, 10) for fd in (to_browser, from_browser)]
        for fd in (to_browser, from_browser):
            os.close(fd)

        def wire() -> None:  # runs in the child before exec; dup2 leaves fds 3 and 4 inheritable
            os.dup2(low[0], 3)
            os.dup2(low[1], 4)

        self.deadline = deadline
        self.proc = subprocess.Popen(
            [browser, *FLAGS, f"--user-data-dir={profile}", "about:blank"],
            stdin=subprocess.DEVNULL,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
            close_fds=False,
            preexec_fn=wire,
            start_new_session=True,
        )
        for fd in low:
            os.close(fd)
        self._buffer = b""
        self._next_id = 0

    def call(self, method: str, params: dict[str, Any] | None = None, session: str | None = None) -> Any:
        """Send one command and return its result, skipping the events that arrive meanwhile."""
        self._next_id += 1
        message: dict[str, Any] = {"id": self._next_id, "method": method, "params": params or {}}
        if session:
            message["sessionId"] = session
        os.write(self._write, json.dumps(message).encode() + b"\0")
        while True:
            reply = self._receive()
            if reply.get("id") == self._next_id:
                if "error" in reply:
                    raise RuntimeError(f"{method}: {reply['error']}")
                return reply["result"]

    def _receive(self) -> dict[str, Any]:
        while b"\0" not in self._buffer:
            left = self.deadline - time.monotonic()
            if left <= 0 or not select.select([self._read], [], [], left)[0]:
                raise TimeoutError("Chromium did not answer in time")
            chunk = os.read(self._read, 1 << 20)
            if not chunk:
                raise RuntimeError("Chromium closed the DevTools pipe")
            self._buffer += chunk
        message, self._buffer = self._buffer.split(b"\0", 1)
        return dict(json.loads(message))

    def close(self) -> None:
        try:
            self.call("Browser.close")
            self.proc.wait(timeout=10)
        except (OSError, RuntimeError, TimeoutError, subprocess.TimeoutExpired):
            pass
        finally:
            if self.proc.poll() is None:
                os.killpg(self.proc.pid, signal.SIGKILL)
                self.proc.wait()
            os.close(self._write)
            os.close(self._read)


@contextmanager
def _page(browser: str, url: str, timeout_s: float) -> Iterator[tuple[_Pipe, str]]:
    """A browser with one page open at `url`: the pipe and the page's session id."""
    with tempfile.TemporaryDirectory() as profile:
        pipe = _Pipe(browser, profile, time.monotonic() + timeout_s)
        try:
            target = pipe.call("Target.createTarget", {"url": "about:blank"})["targetId"]
            session = pipe.call("Target.attachToTarget", {"targetId": target, "flatten": True})["sessionId"]
            width, height = SIZE
            metrics = {"width": width, "height": height, "deviceScaleFactor": 1, "mobile": False}
            pipe.call("Emulation.setDeviceMetricsOverride", metrics, session)
            pipe.call("Page.navigate", {"url": url}, session)
            yield pipe, session
        finally:
            pipe.close()


def _shot(pipe: _Pipe, session: str, ready: Callable[[bytes], bool], settle: bool) -> bytes:
    """Screenshots every EVERY_S until one is ready (and equals the one before, with `settle`)."""
    last = b""
    try:
        while True:
            time.sleep(EVERY_S)
            shot = base64.b64decode(pipe.call("Page.captureScreenshot", {"format": "png"}, session)["data"])
            if (shot == last or not settle) and ready(shot):
                return shot
            last = shot
    except TimeoutError:
        if last:
            return last
        raise


def screenshot(
    browser: str,
    url: str,
    ready: Callable[[bytes], bool],
    timeout_s: float = 90.0,
    settle: bool = True,
) -> bytes:
    """A PNG of `url` once `ready(png)` holds, or the last one at timeout.

    With ``settle`` the picture must also equal the one before (an animation that has ended);
    without, the first ready one is taken (a page that keeps moving, such as the live viewer).
    """
    with _page(browser, url, timeout_s) as (pipe, session):
        return _shot(pipe, session, ready, settle)


def screenshots_around(
    browser: str,
    url: str,
    script: str,
    ready: Callable[[bytes], bool],
    timeout_s: float = 90.0,
) -> tuple[bytes, bytes]:
    """Settled PNGs of `url` before and after running the JavaScript `script` in the page."""
    with _page(browser, url, timeout_s) as (pipe, session):
        before = _shot(pipe, session, ready, settle=True)
        reply = pipe.call("Runtime.evaluate", {"expression": script}, session)
        if "exceptionDetails" in reply:
            raise RuntimeError(f"the page's script failed: {reply['exceptionDetails']}")
        return before, _shot(pipe, session, lambda _: True, settle=True)
