"""The command line: ``pinforce run SCENARIO.toml``, ``pinforce sweep SPEC.toml``, ``pinforce robots``,
and exit statuses.

Exit status: 0 success; 1 the simulation diverged (partial results written);
2 bad input (one line on stderr); 3 an internal error; 130 interrupted by
Ctrl-C (results so far written).
"""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from pinforce.errors import PinforceError
from pinforce.result import COMPLETED, DIVERGED, INTERRUPTED, Result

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

    Set PINFORCE_DEBUG=1 to see the traceback of an internal error.
    """
    try:
        yield
    except PinforceError as exc:
        fail(f"error: {exc}", EXIT_BAD_INPUT)
    except KeyboardInterrupt:
        fail("interrupted (Ctrl-C); results computed so far were written", EXIT_INTERRUPTED)
    except Exception as exc:
        if os.environ.get("PINFORCE_DEBUG"):
            raise
        fail(
            f"internal error: {type(exc).__name__}: {exc} (set PINFORCE_DEBUG=1 for the traceback)",
            EXIT_INTERNAL,
        )


def exit_status(result: Result) -> int:
    """The exit status a finished run earns; prints why on stderr if it is not 0."""
    if result.status == DIVERGED:
        print(f"pinforce: {result.message}; results up to then were written", file=sys.stderr)
        return EXIT_DIVERGED
    if result.status == INTERRUPTED:
        print(f"pinforce: {result.message} (Ctrl-C); results up to then were written", file=sys.stderr)
        return EXIT_INTERRUPTED
    assert result.status == COMPLETED
    return EXIT_OK


def add_run_arguments(parser: argparse.ArgumentParser, default_out: str | None) -> None:
    """The flags of the run contract: --no-viewer, --out, --env, --hold, and a few more."""
    from pinforce.scenario import ENVIRONMENTS

    parser.add_argument("--no-viewer", action="store_true", help="do not start the Meshcat viewer")
    parser.add_argument(
        "--out",
        type=Path,
        default=default_out,
        help="output folder (default: %(default)s)"
        if default_out
        else "output folder (default: runs/<scenario name>)",
    )
    parser.add_argument("--env", choices=ENVIRONMENTS, help="override the scenario's environment")
    parser.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override a scenario key, e.g. --set controller.type=impedance --set 'controller.Kp=[400, 600]'",
    )
    add_viewer_arguments(parser)
    parser.add_argument(
        "--allow-unstable", action="store_true", help="run even if the gains break condition (10)"
    )
    parser.add_argument(
        "--reference",
        action="store_true",
        help="integrate with scipy's adaptive solve_ivp at tight tolerances (slow, for checks)",
    )


def overrides(args: argparse.Namespace) -> dict[str, Any]:
    """The ``--set KEY=VALUE`` flags as dotted keys and values (:func:`pinforce.overrides.parse_override`)."""
    from pinforce.overrides import parse_override

    return dict(parse_override(text) for text in args.set)


def add_viewer_arguments(parser: argparse.ArgumentParser) -> None:
    """The live viewer's flags: --hold, --speed, --viewer-port."""
    parser.add_argument("--hold", action="store_true", help="keep serving the viewer until Ctrl-C")
    parser.add_argument(
        "--speed", type=float, default=1.0, help="live playback speed, 1 for real time (default: %(default)s)"
    )
    parser.add_argument(
        "--viewer-port",
        type=int,
        default=None,
        help="HTTP port of the live viewer (default: the first free one from 7000)",
    )


def run(args: argparse.Namespace) -> int:
    """``pinforce run``: load, build, simulate, write, view."""
    from pinforce.assembly import build
    from pinforce.runner import format_summary, run_simulation, write_outputs
    from pinforce.scenario import load_scenario

    scenario = load_scenario(args.scenario, environment=args.env, overrides=overrides(args))
    setup = build(scenario, allow_unstable=args.allow_unstable)
    print(setup.condition.describe())
    result = run_simulation(setup, reference=args.reference)
    out = write_outputs(result, setup, args.out or Path("runs") / scenario.name)
    print(format_summary(result))
    print(f"results in {out}")
    if not args.no_viewer:
        from pinforce.viewer import show

        show(result, out, hold=args.hold, speed=args.speed, port=args.viewer_port)
    return exit_status(result)


def robots(args: argparse.Namespace) -> int:
    """``pinforce robots``: the arms known by name, with their degrees of freedom and end-effector frame."""
    from pinforce.catalog import describe_arms

    rows = describe_arms()
    print(f"{'name':<16} {'dof':>3}  {'end effector':<16} {'task axes':<9}  note")
    for r in rows:
        print(f"{r['name']:<16} {r['dof']:>3}  {r['end_effector']:<16} {r['task_axes']:<9}  {r['note']}")
    print("use one with [robot] name = ...; any other arm with [robot] urdf = PATH")
    return EXIT_OK


def view(args: argparse.Namespace) -> int:
    """``pinforce view RUN_DIR``: replay a finished run, live, or only write its animation.html."""
    from pinforce.compare import load_run
    from pinforce.viewer import build_scene, show, write_recording

    run_dir: Path = args.run_dir
    result = load_run(run_dir)
    if args.html:
        print(f"recording in {write_recording(result, run_dir, build_scene(result))}")
    else:
        show(result, run_dir, hold=args.hold, speed=args.speed, port=args.viewer_port)
    return EXIT_OK


def compare_runs(args: argparse.Namespace) -> int:
    """``pinforce compare RUN_DIR RUN_DIR ...``: overlay finished runs, tabulate their figures."""
    from pinforce.compare import compare, format_table

    rows = compare(args.run_dirs, args.out)
    print(format_table(rows))
    print(f"compare.png and compare.csv in {args.out}")
    return EXIT_OK


def bench(args: argparse.Namespace) -> int:
    """``pinforce bench``: the stepping-loop benchmark of :mod:`pinforce.bench`."""
    from pinforce.bench import run_from_arguments

    run_from_arguments(args)
    return EXIT_OK


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="pinforce", description="Robust position/force tracking on URDF arms."
    )
    commands = parser.add_subparsers(dest="command", required=True)
    run_parser = commands.add_parser("run", help="run a scenario file")
    run_parser.add_argument("scenario", type=Path, help="scenario TOML file")
    add_run_arguments(run_parser, default_out=None)
    commands.add_parser("robots", help="list the arms known by name (example-robot-data)")
    view_parser = commands.add_parser("view", help="replay a finished run in the viewer")
    view_parser.add_argument("run_dir", type=Path, help="a run's output folder")
    view_parser.add_argument("--html", action="store_true", help="only write animation.html, no live viewer")
    add_viewer_arguments(view_parser)
    compare_parser = commands.add_parser("compare", help="overlay finished runs and tabulate their figures")
    compare_parser.add_argument("run_dirs", type=Path, nargs="+", help="run output folders")
    compare_parser.add_argument(
        "--out", type=Path, default=Path("runs/compare"), help="output folder (default: %(default)s)"
    )
    from pinforce.sweep import add_sweep_arguments, sweep_command

    sweep_parser = commands.add_parser("sweep", help="run a sweep spec: a grid or Monte Carlo of scenarios")
    add_sweep_arguments(sweep_parser)
    from pinforce.bench import add_arguments as add_bench_arguments

    add_bench_arguments(commands.add_parser("bench", help="benchmark the stepping loop against one ABA call"))
    args = parser.parse_args(argv)
    handlers = {
        "run": run,
        "view": view,
        "compare": compare_runs,
        "sweep": sweep_command,
        "bench": bench,
        "robots": robots,
    }
    try:
        with guard():
            return handlers[args.command](args)
    except Exit as exc:
        return int(exc.code or 0)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
