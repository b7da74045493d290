"""Reaching a Franka: an unreachable host, and a host whose port 1337 accepts but does not speak
libfranka's protocol, are each one line within the 5 s bound; nothing here listens but the test's own
silent port on loopback."""

from __future__ import annotations

import re
import socket
import time
from collections.abc import Iterator
from contextlib import contextmanager

import pytest

from pinforce.plants.franka.connection import CONNECT_TIMEOUT, RobotError, connect


@contextmanager
def silent_port() -> Iterator[str]:
    """A loopback address whose port 1337 accepts connections and never answers (the first free one
    of 127.0.200.N, so that tests run side by side do not collide)."""
    for n in range(2, 255):
        server = socket.socket()
        try:
            server.bind((f"127.0.200.{n}", 1337))
        except OSError:
            server.close()
            continue
        with server:
            server.listen()
            yield f"127.0.200.{n}"
        return
    raise AssertionError("no free loopback address for a silent port")


def test_an_unreachable_host_is_one_line() -> None:
    pytest.importorskip("pylibfranka")
    with pytest.raises(RobotError, match=re.escape("cannot reach a Franka at 127.0.0.254:1337")):
        connect("127.0.0.254", realtime=False)


def test_a_host_that_is_not_a_franka_is_one_line_within_the_timeout() -> None:
    """A loopback port 1337 that accepts and says nothing: libfranka would wait for ever."""
    pytest.importorskip("pylibfranka")
    with silent_port() as host:
        start = time.monotonic()
        with pytest.raises(RobotError, match="does not answer as a Franka within 5 s"):
            connect(host, realtime=False)
        assert time.monotonic() - start < 3 * CONNECT_TIMEOUT  # a hang guard, not a measurement
