"""The connection to a Franka arm (or a server of its protocol): reach it, check it, leave it idle.

libfranka's client speaks TCP to the robot's command port (1337) and receives the robot's state over
UDP, once per 1 ms cycle. Before libfranka is asked to connect here, the host is tried within
:data:`CONNECT_TIMEOUT` in all: its command port with a bounded TCP connect, then libfranka's own
handshake in a child process (:func:`handshake`), which is killed when time is up, since a host that
accepts the port but does not speak the protocol keeps libfranka waiting, holding the interpreter, for
ever. So an unreachable host or one that is not a Franka is one line within 5 s. Nothing here listens:
the only address dialled is the one the user named (libfranka's state socket is its client's).
"""

from __future__ import annotations

import socket
import subprocess
import sys
import time
from typing import Any

from pinforce.errors import PinforceError

COMMAND_PORT = 1337  # libfranka's TCP port on the robot
CONNECT_TIMEOUT = 5.0  # [s]
READY_MODES = ("Idle",)  # the modes a torque control may start from


class RobotError(PinforceError):
    """The robot cannot be reached, is not a Franka, or is not ready (bad input, exit status 2)."""


def pylibfranka() -> Any:
    """The pylibfranka module, or a :class:`RobotError` saying how to install it."""
    try:
        import pylibfranka
    except ImportError:
        raise RobotError(
            "a Franka plant needs pylibfranka (pip install 'pinforce[franka]', CPython 3.11)"
        ) from None
    return pylibfranka


def probe(host: str, timeout: float = CONNECT_TIMEOUT) -> None:
    """A :class:`RobotError` unless ``host`` accepts a TCP connection on :data:`COMMAND_PORT` within
    ``timeout`` [s]; the connection is closed again at once."""
    try:
        with socket.create_connection((host, COMMAND_PORT), timeout=timeout):
            pass
    except OSError as exc:
        reason = "no answer" if isinstance(exc, TimeoutError) else exc.strerror or str(exc)
        raise RobotError(
            f"cannot reach a Franka at {host}:{COMMAND_PORT} ({reason} within {timeout:g} s); check "
            "plant.host (or --robot), the network and that the robot's FCI is enabled"
        ) from None


HANDSHAKE = """
import sys
import pylibfranka as franka
robot = franka.Robot(sys.argv[1], franka.RealtimeConfig.kIgnore)
print(robot.read_once().robot_mode.name)
"""


def handshake(host: str, timeout: float) -> str:
    """The robot mode at ``host`` after libfranka's handshake, run in a child process given ``timeout``
    [s]; a :class:`RobotError` if it does not complete in time or fails."""
    try:
        done = subprocess.run(
            [sys.executable, "-c", HANDSHAKE, host], capture_output=True, text=True, timeout=timeout
        )
    except subprocess.TimeoutExpired:
        raise RobotError(
            f"{host}:{COMMAND_PORT} accepts connections but does not answer as a Franka within "
            f"{CONNECT_TIMEOUT:g} s; check plant.host (or --robot)"
        ) from None
    if done.returncode != 0:
        lines = done.stderr.strip().splitlines() or ["no reason given"]
        raise RobotError(f"{host} does not answer as a Franka: {lines[-1]}")
    return done.stdout.strip()


def connect(host: str, realtime: bool) -> Any:
    """A ``pylibfranka.Robot`` at ``host``, its mode checked to be idle (:data:`READY_MODES`);
    ``realtime``: libfranka enforces a real-time kernel (a real robot's setting) or ignores it."""
    franka = pylibfranka()
    start = time.monotonic()
    probe(host)
    handshake(host, max(CONNECT_TIMEOUT - (time.monotonic() - start), 0.5))
    config = franka.RealtimeConfig.kEnforce if realtime else franka.RealtimeConfig.kIgnore
    try:
        robot = franka.Robot(host, config)
        state = robot.read_once()
    except franka.RealtimeException as exc:
        raise RobotError(
            f"libfranka needs a real-time kernel here ({_line(exc)}); set plant.realtime = false only "
            "for a simulator"
        ) from None
    except (franka.NetworkException, franka.FrankaException, RuntimeError) as exc:
        raise RobotError(f"{host} does not answer as a Franka: {_line(exc)}") from None
    mode = mode_name(state)
    if mode not in READY_MODES:
        raise RobotError(
            f"the robot at {host} is in mode {mode}, not idle; release its stop or clear its errors "
            "(Desk), then run again"
        )
    return robot


def mode_name(state: Any) -> str:
    """The robot mode of a ``RobotState``: Idle, Move, Reflex, UserStopped, ..."""
    return str(state.robot_mode.name)


def recover(robot: Any) -> str:
    """Clear a reflex with libfranka's automatic error recovery if the robot is in one; its mode after."""
    mode = mode_name(robot.read_once())
    if mode == "Reflex":
        robot.automatic_error_recovery()
        mode = mode_name(robot.read_once())
    return mode


def _line(exc: BaseException) -> str:
    return " ".join(str(exc).split()) or type(exc).__name__
