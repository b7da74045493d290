"""Exit statuses, and the guard that turns errors into one line each.

Exit status: 0 success; 1 the simulation diverged (partial results written);
2 bad input (one line on stderr); 3 an internal error; 130 interrupted by
Ctrl-C and 143 by SIGTERM (results so far written; :mod:`pinforce.signals`).
"""

from __future__ import annotations

import os
import sys
import threading
import traceback
import warnings
from collections.abc import Iterator
from contextlib import contextmanager
from typing import TYPE_CHECKING, TextIO

from pinforce import signals
from pinforce.errors import PinforceError
from pinforce.registry import plugin_failure

if TYPE_CHECKING:
    from pinforce.simulation.result import Result

EXIT_OK, EXIT_DIVERGED, EXIT_BAD_INPUT, EXIT_INTERNAL, EXIT_INTERRUPTED = 0, 1, 2, 3, 130


class Exit(SystemExit):
    """Raised inside :func:`guard` to stop with a status and a one-line message."""


def fail(message: str, status: int) -> None:
    """Print ``pinforce: <message>`` as one line on stderr and exit with ``status``."""
    print("pinforce: " + " ".join(message.split()), file=sys.stderr)
    raise Exit(status)


@contextmanager
def guard() -> Iterator[None]:
    """Turn pinforce errors and Ctrl-C into one-line messages and exit codes, never tracebacks.

    An error raised in a plug-in's code (any BaseException but Ctrl-C's, ``SystemExit(0)``
    too) is bad input, status 2, naming the plug-in (:func:`~pinforce.registry.plugin_failure`);
    any other error is a bug, status 3.

    SIGINT and SIGTERM are handled meanwhile (:mod:`pinforce.signals`). Warnings (a
    plug-in that does not load, say) are printed as one line each. Set PINFORCE_DEBUG=1
    to see the traceback of an internal error.
    """
    if threading.current_thread() is threading.main_thread():
        signals.install()
    previous, stdout = warnings.showwarning, sys.stdout
    warnings.showwarning = _one_line_warning
    for stream in (stdout, sys.stderr):
        _any_encoding(stream)
    sys.stdout = ClosedPipeTolerant(stdout)
    try:
        yield
    except PinforceError as exc:
        fail(f"error: {exc}", EXIT_BAD_INPUT)
    except KeyboardInterrupt:
        fail(f"interrupted ({signals.name()}); results computed so far were written", signals.exit_status())
    except BaseException as exc:  # a plug-in's error, even its SystemExit, is bad input (status 2)
        culprit = plugin_failure(exc)
        if culprit is not None:
            if os.environ.get("PINFORCE_DEBUG"):
                traceback.print_exc()
            fail(f"error: {culprit}; fix the plug-in or choose another type", EXIT_BAD_INPUT)
        if not isinstance(exc, Exception) or os.environ.get("PINFORCE_DEBUG"):
            raise
        fail(
            f"internal error: {type(exc).__name__}: {exc} (set PINFORCE_DEBUG=1 for the traceback)",
            EXIT_INTERNAL,
        )
    finally:
        warnings.showwarning, sys.stdout = previous, stdout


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


def exit_status(result: Result) -> int:
    """The exit status a finished run earns; prints why on stderr if it is not 0."""
    from pinforce.simulation.result import COMPLETED, DIVERGED, INTERRUPTED

    if result.status == DIVERGED:
        print(f"pinforce: {result.message}; results up to then were written", file=sys.stderr)
        return EXIT_DIVERGED
    if result.status == INTERRUPTED:
        how = signals.name()
        print(f"pinforce: {result.message} ({how}); results up to then were written", file=sys.stderr)
        return signals.exit_status()
    if result.status != COMPLETED:
        raise ValueError(f"unknown run status {result.status!r}")
    return EXIT_OK
