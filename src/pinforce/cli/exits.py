"""Exit statuses, and the guard that turns errors into one line each.

Exit status: 0 success; 1 the simulation diverged (partial results written);
2 bad input (one line on stderr), an unusable disk or folder included; 3 an internal
error, and nothing else; 4 a run on a robot stopped by the safety supervisor (results so far written,
the arm left holding); 129 SIGHUP, 130 Ctrl-C and 143 SIGTERM, with a message that
says truly whether results were written (:mod:`pinforce.signals`).
"""

from __future__ import annotations

import errno
import os
import sys
import threading
import traceback
import warnings
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING, NoReturn, TextIO

from pinforce import signals
from pinforce.cli import clock
from pinforce.errors import PinforceError
from pinforce.files import DISK_ERRORS
from pinforce.registry import plugin_failure

if TYPE_CHECKING:
    from pinforce.simulation.result import Result

EXIT_OK, EXIT_DIVERGED, EXIT_BAD_INPUT, EXIT_INTERNAL, EXIT_INTERRUPTED = 0, 1, 2, 3, 130
EXIT_STOPPED = 4  # a robot's run stopped by its safety supervisor (pinforce.errors.SupervisorStop)
EXIT_HANGUP, EXIT_TERMINATED = 129, 143  # SIGHUP, SIGTERM: 128 + the signal's number


class Exit(SystemExit):
    """Raised inside :func:`guard` to stop with a status and a one-line message."""


def fail(message: str, status: int) -> None:
    """Print ``pinforce: <message>`` as one line on stderr and exit with ``status``."""
    print("pinforce: " + " ".join(message.split()), file=sys.stderr)
    raise Exit(status)


@contextmanager
def guard() -> Iterator[None]:
    """Turn pinforce errors and signals into one-line messages and exit codes, never tracebacks.

    SIGINT, SIGTERM and SIGHUP are handled meanwhile (:mod:`pinforce.signals`); the message of
    one says whether anything was written (:func:`pinforce.signals.outcome`). An error raised in a
    plug-in's code (any BaseException but a signal's, ``SystemExit(0)`` too) is bad input, status 2,
    naming the plug-in (:func:`~pinforce.registry.plugin_failure`). A full disk, a quota or a read-only
    folder met on the way is bad input too, naming the file. Any other error is a bug, status 3.
    Warnings (a plug-in that does not load, say) are printed as one line each. Set PINFORCE_DEBUG=1
    to see the traceback of an internal error.
    """
    if threading.current_thread() is threading.main_thread():
        signals.install()
    clock.command_start()  # the command's wall time counts from here, or from its process's start
    previous, stdout = warnings.showwarning, sys.stdout
    warnings.showwarning = _one_line_warning
    for stream in (stdout, sys.stderr):
        _any_encoding(stream)
    sys.stdout = ClosedPipeTolerant(stdout)
    try:
        yield
    except PinforceError as exc:
        fail(f"error: {exc}", getattr(exc, "exit_status", EXIT_BAD_INPUT))
    except KeyboardInterrupt:
        fail(signals.outcome(), signals.exit_status())
    except BaseException as exc:  # a plug-in's error, even its SystemExit, is bad input (status 2)
        culprit = plugin_failure(exc)
        if culprit is not None:
            if os.environ.get("PINFORCE_DEBUG"):
                traceback.print_exc()
            fail(f"error: {culprit}; fix the plug-in or choose another type", EXIT_BAD_INPUT)
        if not isinstance(exc, Exception):
            raise
        if isinstance(exc, OSError) and exc.errno in DISK_ERRORS and not os.environ.get("PINFORCE_DEBUG"):
            where = f"{exc.filename}: " if exc.filename else ""
            fix = "free some space" if exc.errno in (errno.ENOSPC, errno.EDQUOT) else "check its permissions"
            fail(f"error: {where}{exc.strerror} ({fix}, or choose another folder)", EXIT_BAD_INPUT)
        _internal(exc)
    finally:
        warnings.showwarning, sys.stdout = previous, stdout


def _internal(exc: Exception) -> NoReturn:
    """A bug of pinforce: one line and status 3, or the traceback with PINFORCE_DEBUG set."""
    if os.environ.get("PINFORCE_DEBUG"):
        raise exc
    fail(
        f"internal error: {type(exc).__name__}: {exc} (set PINFORCE_DEBUG=1 for the traceback)",
        EXIT_INTERNAL,
    )
    raise AssertionError("fail() returned")  # pragma: no cover


def _any_encoding(stream: TextIO) -> None:
    """Let ``stream`` write what its encoding lacks as escapes (N\\xb7m for N·m under
    PYTHONIOENCODING=ascii, or LC_ALL=C), as Python's stderr does, rather than fail on it."""
    reconfigure = getattr(stream, "reconfigure", None)
    if reconfigure is not None and getattr(stream, "errors", "strict") in ("strict", "surrogateescape"):
        try:
            reconfigure(errors="backslashreplace")
        except (ValueError, OSError):  # a stream that cannot be reconfigured once written to
            pass


class ClosedPipeTolerant:
    """Standard output that drops what it is given once its reader has gone (``pinforce run ... | head``):
    the run goes on, writes its folder and exits with its own status."""

    def __init__(self, stream: TextIO) -> None:
        self.stream = stream
        self.closed_pipe = False

    def write(self, text: str) -> int:
        if not self.closed_pipe:
            try:
                self.stream.write(text)
                self.stream.flush()
            except BrokenPipeError:
                self._drop()
        return len(text)

    def flush(self) -> None:
        if not self.closed_pipe:
            try:
                self.stream.flush()
            except BrokenPipeError:
                self._drop()

    def _drop(self) -> None:
        self.closed_pipe = True
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, self.stream.fileno())  # the interpreter's own flush at exit must not fail either
        os.close(devnull)

    def __getattr__(self, name: str) -> object:
        return getattr(self.stream, name)


def _one_line_warning(
    message: Warning | str, category: type[Warning], *args: object, **kwargs: object
) -> None:
    text = " ".join(str(message).removeprefix("pinforce: ").split())
    print(f"pinforce: warning: {text}", file=sys.stderr)


def exit_status(result: Result, where: str | Path | None = None) -> int:
    """The exit status a finished run earns; prints why on stderr if it is not 0. ``where``: the folder
    its results were written into, named in the message.

    A run that completed and was then stopped by a signal (in the viewer, say) earns the signal's
    status, like a run that it interrupted.
    """
    from pinforce.simulation.result import COMPLETED, DIVERGED, INTERRUPTED, STOPPED

    written = f"results up to then were written in {where}" if where else "results up to then were written"
    if result.status == DIVERGED:
        print(f"pinforce: {result.message}; {written}", file=sys.stderr)
        return EXIT_DIVERGED
    if result.status == STOPPED:
        print(f"pinforce: {result.message}; the arm is holding; {written}", file=sys.stderr)
        return EXIT_STOPPED
    if result.status == INTERRUPTED:
        how = signals.name()
        print(f"pinforce: {result.message} ({how}); {written}", file=sys.stderr)
        return signals.exit_status()
    if result.status != COMPLETED:
        raise ValueError(f"unknown run status {result.status!r}")
    if signals.received() is not None:
        done = f"; its results are in {where}" if where else ""
        print(f"pinforce: stopped ({signals.name()}) after the run completed{done}", file=sys.stderr)
        return signals.exit_status()
    return EXIT_OK
