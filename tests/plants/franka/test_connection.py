"""Reaching a Franka: an unreachable host, and a host whose port 1337 accepts but does not speak
libfranka's protocol, are each one line within the 5 s bound; nothing here listens but the test's own
silent port on loopback."""

from __future__ import annotations

import re
import socket
import time

import pytest

from pinforce.plants.franka.connection import CONNECT_TIMEOUT, RobotError, connect


def test_an_unreachable_host_is_one_line() -> None:
    pytest.importorskip("pylibfranka")
    with pytest.raises(RobotError, match=re.escape("cannot reach a Franka at 127.0.0.254:1337")):
        connect("127.0.0.254", realtime=False)


def test_a_host_that_is_not_a_franka_is_one_line_within_the_timeout() -> None:
    """A loopback port 1337 that accepts and says nothing: libfranka would wait for ever."""
    pytest.importorskip("pylibfranka")
    with socket.socket() as server:
        server.bind(("127.0.0.253", 1337))
        server.listen()
        start = time.monotonic()
        with pytest.raises(RobotError, match="does not answer as a Franka within 5 s"):
            connect("127.0.0.253", realtime=False)
        assert time.monotonic() - start < 3 * CONNECT_TIMEOUT  # a hang guard, not a measurement
