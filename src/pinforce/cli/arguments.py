"""Types of the command line's arguments that argparse checks before any work: what is refused
is a usage error, one line and exit status 2."""

from __future__ import annotations

import argparse

SPEEDS = (0.01, 100.0)  # the playback speeds --speed accepts: a 1 s run shown in 100 s to 10 ms
SPEED_HELP = f"live playback speed, {SPEEDS[0]:g} to {SPEEDS[1]:g}; 1 for real time (default: %(default)s)"


def playback_speed(text: str) -> float:
    """A playback speed within :data:`SPEEDS` (argparse refuses anything else with exit status 2)."""
    accepted = f"give {SPEEDS[0]:g} to {SPEEDS[1]:g} (1 is real time)"
    try:
        speed = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"speed '{text}' is not a number; {accepted}") from None
    if not SPEEDS[0] <= speed <= SPEEDS[1]:  # nan, inf, 0 and negatives fail too
        raise argparse.ArgumentTypeError(f"speed '{text}' is out of range; {accepted}")
    return speed


def add_backend_argument(parser: argparse.ArgumentParser) -> None:
    """``--backend`` of ``pinforce run`` and ``pinforce sweep`` (:mod:`pinforce.compiled.choose`)."""
    parser.add_argument(
        "--backend",
        choices=("compiled", "python"),  # compiled.choose.BACKENDS, without importing CasADi here
        help="python: the reference path; compiled: the closed loop as native code (default: compiled "
        "wherever a run, or a sweep's group of runs, has a compiled form and a C compiler exists, else "
        "python; a run asked to compile without one is refused)",
    )
