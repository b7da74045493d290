"""The command line's shared arguments (a run's, the viewer's, the backend's), and their types that
argparse checks before any work: what is refused is a usage error, one line and exit status 2."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import NoReturn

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


def add_run_arguments(parser: argparse.ArgumentParser) -> None:
    """The flags of the run contract: --no-viewer, --out, --overwrite, --env, --hold, and a few more."""
    parser.add_argument("--no-viewer", action="store_true", help="do not start the Meshcat viewer")
    parser.add_argument(
        "--out",
        type=folder,
        help="the run folder (default: a fresh one under runs/<scenario name>/; 'latest' points at it)",
    )
    parser.add_argument(
        "--overwrite", action="store_true", help="replace the run already in --out (its files only)"
    )
    parser.add_argument(
        "--env",
        metavar="TYPE",
        help="override the scenario's environment type (see `pinforce types environment`)",
    )
    parser.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override a scenario key, e.g. --set controller.type=impedance --set 'controller.Kp=[400, 600]'",
    )
    add_viewer_arguments(parser)
    parser.add_argument(
        "--allow-unstable",
        action="store_true",
        help="run even if the law's stability preconditions are broken",
    )
    parser.add_argument(
        "--reference",
        action="store_true",
        help="integrate with scipy's adaptive solve_ivp at tight tolerances (slow, for checks)",
    )
    add_backend_argument(parser)
    parser.add_argument(
        "--robot",
        metavar="HOST",
        help='drive a Franka at HOST over libfranka ([plant] type = "franka", host = HOST)',
    )
    parser.add_argument(
        "--dry-run",
        action="store_true",
        help="on a robot, compute and record the law's commands but send only a hold (plant.shadow)",
    )


def add_viewer_arguments(parser: argparse.ArgumentParser) -> None:
    """The live viewer's flags: --hold, --no-hold, --speed, --viewer-port."""
    parser.add_argument(
        "--hold", action="store_true", help="keep serving the viewer, replaying, until Ctrl-C"
    )
    parser.add_argument(
        "--no-hold",
        action="store_true",
        help="play once and exit, even at a terminal (where the viewer otherwise stays up, "
        "playing when a browser connects and on Enter)",
    )
    parser.add_argument("--speed", type=playback_speed, default=1.0, help=SPEED_HELP)
    parser.add_argument(
        "--viewer-port",
        type=port_number,
        default=None,
        help="HTTP port of the live viewer (default: the first free one from 7000)",
    )


class Parser(argparse.ArgumentParser):
    """argparse, with a usage error as one line (and exit status 2)."""

    def error(self, message: str) -> NoReturn:
        print(f"pinforce: error: {message} (see {self.prog} --help)", file=sys.stderr)
        sys.exit(2)


def folder(text: str) -> Path:
    """A folder argument: not empty (an empty one would mean the current folder)."""
    if not text.strip():
        raise argparse.ArgumentTypeError("the folder is empty; give a path")
    return Path(text)


def port_number(text: str) -> int:
    """A TCP port, 1 to 65535 (argparse refuses anything else with exit status 2)."""
    try:
        port = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"'{text}' is not a port number") from None
    if not 1 <= port <= 65535:
        raise argparse.ArgumentTypeError(f"port {port} is out of range; give 1 to 65535")
    return port
