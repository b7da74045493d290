"""The wall time of a command, from its start: the process's start for the first command of a process
(what ``time pinforce run ...`` measures: the interpreter, the imports, the run and its files), and the
command's own start for any later one in the same process (tests calling :func:`pinforce.cli.main`).

The process's age comes from Linux's /proc (its start in clock ticks since boot, against the time since
boot; 10 ms resolution); elsewhere the clock starts when the command line is imported.
"""

from __future__ import annotations

import os
import time

IMPORTED = time.perf_counter()  # [s] when the command line was imported (perf_counter's clock)
_first = True
_started = IMPORTED  # [s] the current command's start, perf_counter's clock


def process_age() -> float | None:
    """Seconds since this process started, from /proc; None where it cannot say."""
    try:
        with open("/proc/self/stat", encoding="utf-8", errors="replace") as f:
            fields = f.read().rsplit(")", 1)[1].split()  # after the command's name, which may hold spaces
        with open("/proc/uptime", encoding="ascii") as f:
            uptime = float(f.read().split()[0])
        start = int(fields[19]) / os.sysconf("SC_CLK_TCK")  # field 22 of proc(5): starttime
    except (OSError, ValueError, IndexError):
        return None
    return max(uptime - start, 0.0)


def command_start() -> float:
    """Note that a command starts (:func:`pinforce.cli.exits.guard` does); its start on perf_counter's
    clock [s]: the process's start for the first command of a process, else now."""
    global _first, _started
    now = time.perf_counter()
    if _first:
        _first = False
        age = process_age()
        now = now - age if age is not None else IMPORTED
    _started = now
    return now


def elapsed() -> float:
    """The wall time [s] since the current command started (:func:`command_start`)."""
    return time.perf_counter() - _started
