"""The franky-sim fixture: an FR3 simulated by MuJoCo behind libfranka's protocol, on a free loopback
address, started in a subprocess (``franky_server.py`` beside this file) and stopped after the test.

Readiness is the server's own ``ready <address>`` line, read with a bounded wait (a hang guard, not a
synchronisation). Tests that need it are skipped where pylibfranka or franky-sim is not installed.
"""

from __future__ import annotations

import os
import selectors
import subprocess
import sys
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pytest

SERVER = Path(__file__).with_name("franky_server.py")
READY_WITHIN = 60.0  # [s] wall: the server imports MuJoCo and builds its scene first, on a loaded machine


@dataclass
class FrankySim:
    """A running server: its loopback ``host``, its process, and where it writes its contact log."""

    host: str
    process: subprocess.Popen[str]
    contact_log: Path | None = None

    def contacts(self) -> Any:
        """Stop the server; MuJoCo's record of the table's press, (N, 2): time [s], normal force [N]."""
        assert self.contact_log is not None, "start the server with a contact log"
        self.stop()
        return np.load(self.contact_log)

    def stop(self) -> int:
        """SIGTERM, then the exit status (SIGKILL after a bounded wait)."""
        if self.process.poll() is None:
            self.process.terminate()
            try:
                self.process.wait(timeout=10.0)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait()
        return self.process.returncode


def first_address() -> str:
    """Where this pytest worker's servers look for a free address first (127.0.N.2, N from the worker),
    so that parallel workers rarely try the same ones; the server counts up from it to a free one."""
    worker = os.environ.get("PYTEST_XDIST_WORKER", "gw0").removeprefix("gw")
    return f"127.0.{10 + int(worker or 0) % 200}.2"


def start_server(
    q0: list[float] | None = None, table_top: float | None = None, contact_log: Path | None = None
) -> FrankySim:
    """Start franky_server.py and wait for its ``ready`` line; pytest.fail with its output if none comes."""
    pytest.importorskip("pylibfranka")
    pytest.importorskip("franky_sim")
    command = [sys.executable, str(SERVER), "--first", first_address()]
    if q0 is not None:
        command.append("--q0=" + ",".join(map(repr, q0)))  # one word: argparse takes -1e-05 for a flag
    if table_top is not None:
        command += ["--table-top", repr(table_top)]
    if contact_log is not None:
        command += ["--contact-log", str(contact_log)]
    process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert process.stdout is not None
    with selectors.DefaultSelector() as selector:
        selector.register(process.stdout, selectors.EVENT_READ)
        if selector.select(timeout=READY_WITHIN):
            line = process.stdout.readline()
            if line.startswith("ready "):
                return FrankySim(line.split()[1], process, contact_log)
    process.kill()
    _, err = process.communicate()
    pytest.fail(f"franky-sim did not get ready within {READY_WITHIN:g} s: {err[-2000:]}")


@pytest.fixture
def franky_sim() -> Iterator[Callable[..., FrankySim]]:
    """``franky_sim(q0=None, table_top=None, contact_log=None)`` starts a server (q0: its FR3's start
    posture, (7,) [rad]; table_top [m]; contact_log: a .npy path); every server started is stopped after
    the test."""
    servers: list[FrankySim] = []

    def start(
        q0: list[float] | None = None, table_top: float | None = None, contact_log: Path | None = None
    ) -> FrankySim:
        servers.append(start_server(q0, table_top, contact_log))
        return servers[-1]

    yield start
    for server in servers:
        server.stop()
