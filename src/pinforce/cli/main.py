"""The command line: ``pinforce run``, ``types``, ``robots``, ``view``, ``compare``, ``sweep``.

Exit statuses are those of :mod:`pinforce.cli.exits`.
"""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from pinforce import signals
from pinforce.cli import clock
from pinforce.cli.arguments import (
    Parser,
    add_backend_argument,
    add_run_arguments,
    add_viewer_arguments,
    folder,
)
from pinforce.cli.exits import EXIT_OK, Exit, exit_status, guard
from pinforce.cli.shipped import add_shipped_commands
from pinforce.errors import PinforceError, SweepError
from pinforce.shipped import find


def overrides(args: argparse.Namespace) -> dict[str, Any]:
    """The ``--set KEY=VALUE`` flags as dotted keys and values (see :mod:`pinforce.scenario.toml`), and
    those of ``--robot HOST`` (plant.type, plant.host) and ``--dry-run`` (plant.shadow)."""
    from pinforce.scenario.toml import parse_override

    out: dict[str, Any] = dict(parse_override(text) for text in args.set)
    if getattr(args, "robot", None):
        out.update({"plant.type": "franka", "plant.host": args.robot})
    if getattr(args, "dry_run", False):
        out["plant.shadow"] = True
    return out


def interactive(args: argparse.Namespace) -> bool:
    """Whether the live viewer stays up for a user: stdin and stdout are a terminal, CI is not set,
    and neither --hold nor --no-hold was given."""
    at_terminal = sys.stdin.isatty() and sys.stdout.isatty()
    return at_terminal and not os.environ.get("CI") and not (args.hold or args.no_hold)


def run(args: argparse.Namespace) -> int:
    """``pinforce run``: load, build, simulate, write, view."""
    from pinforce.scenario.build import build
    from pinforce.scenario.figures import figure_worker_for
    from pinforce.scenario.folder import RunFolder
    from pinforce.scenario.load import load_scenario
    from pinforce.scenario.run import format_summary, progress_bar, run_simulation, write_outputs

    scenario = load_scenario(find(args.scenario), environment=args.env, overrides=overrides(args))
    with RunFolder(args.out, scenario.name, overwrite=args.overwrite) as folder:
        setup = build(scenario, allow_unstable=args.allow_unstable)
        signals.checkpoint()  # a signal that a library swallowed while the run was built
        with figure_worker_for(setup) as worker:  # matplotlib imported beside the simulation
            for condition in setup.preconditions:
                print(condition.describe())
            with progress_bar(setup) as progress:  # a signal stops the run, keeping what it has
                result = run_simulation(setup, args.reference, progress, args.backend)
            where = write_outputs(result, setup, folder, worker)  # all the files, or none; then signals
        print(format_summary(result, total_s=clock.elapsed()))  # since the command started
        kept = f" ({folder.path} keeps its previous run)" if where != folder.path else ""
        print(f"results in {where}{kept}")
        if not args.no_viewer and signals.received() is None:
            show_live(result, where, args)
    return exit_status(result, where)


def show_live(result: Any, folder: Path, args: argparse.Namespace, scene: Any = None) -> None:
    """The run in the live viewer, as the viewer's flags ask (:func:`pinforce.viewing.viewer.show`);
    ``scene``: the run's, if already built."""
    from pinforce.viewing.viewer import show

    flags = {"hold": args.hold, "speed": args.speed, "port": args.viewer_port, "scene": scene}
    show(result, folder, interactive=interactive(args), **flags)


def types(args: argparse.Namespace) -> int:
    """``pinforce types [KIND ...]``: the registered types and the keys of their tables."""
    from pinforce.scenario.listing import known_kinds, list_types

    unknown = [k for k in args.kinds if k not in known_kinds()]
    if unknown:
        raise PinforceError(f"unknown kind '{unknown[0]}'; the kinds are: {', '.join(known_kinds())}")
    print(list_types(args.kinds))
    return EXIT_OK


def inspect(args: argparse.Namespace) -> int:
    """``pinforce inspect URDF|NAME``: the arm's joints, bodies, frames and reach, or a starter scenario."""
    from pinforce.robot.inspect import inspect_arm

    found = inspect_arm(args.arm, args.end_effector)
    print(found.toml() if args.toml else found.text())
    return EXIT_OK


def robots(args: argparse.Namespace) -> int:
    """``pinforce robots``: the arms known by name, with their degrees of freedom and end-effector frame."""
    from pinforce.robot.catalog import describe_arms

    rows = describe_arms()
    print(f"{'name':<16} {'dof':>3}  {'end effector':<16} {'task axes':<9}  note")
    for r in rows:
        print(f"{r['name']:<16} {r['dof']:>3}  {r['end_effector']:<16} {r['task_axes']:<9}  {r['note']}")
    print("use one with [robot] name = ...; any other arm with [robot] urdf = PATH")
    return EXIT_OK


def view(args: argparse.Namespace) -> int:
    """``pinforce view RUN_DIR``: replay a finished run, live, or only write its animation.html."""
    from pinforce.viewing.compare import load_run
    from pinforce.viewing.recording import build_scene, write_recording

    run_dir: Path = args.run_dir
    result = load_run(run_dir)
    scene = build_scene(result)  # a folder whose run cannot be drawn: one line, exit 2
    if args.html:
        print(f"recording in {write_recording(result, run_dir, scene)}")
        return EXIT_OK
    show_live(result, run_dir, args, scene)
    if signals.received() is not None:  # --hold, or a user at a terminal, stopped by a signal
        print(f"pinforce: viewer stopped ({signals.name()})", file=sys.stderr)
        return signals.exit_status()
    return EXIT_OK


def compare_runs(args: argparse.Namespace) -> int:
    """``pinforce compare RUN_DIR RUN_DIR ...``: overlay finished runs, tabulate their figures."""
    from pinforce.viewing.compare import compare_with_gaps, format_table
    from pinforce.viewing.gap import format_gaps

    rows, gaps = compare_with_gaps(args.run_dirs, args.out)
    print(format_table(rows))
    print(f"\nthe gap to {rows[0]['run']}, on its time base:")
    print(format_gaps(gaps))
    print(f"compare.png, compare.csv, compare_gap.csv, compare_path.png, compare_torques.png in {args.out}")
    return EXIT_OK


def sweep(args: argparse.Namespace) -> int:
    """``pinforce sweep``: expand, run, write the table and the report."""
    from pinforce.study.spec import load_spec
    from pinforce.study.sweep import run_sweep
    from pinforce.study.table import CSV_NAME

    if args.workers is not None and args.workers < 1:
        raise SweepError(f"--workers must be >= 1, got {args.workers}")
    spec = load_spec(find(args.spec, "sweep"))
    out = args.out or Path("runs") / "sweeps" / spec.name
    outcome = run_sweep(
        spec,
        out,
        workers=args.workers,
        scheduler=args.scheduler,
        serial=args.serial,
        resume=args.resume,
        progress=not args.no_progress,
        backend=args.backend,
        worker_timeout=args.worker_timeout,
    )
    diverged = sum(1 for r in outcome.rows if r.get("diverged") is True)
    print(
        f"{spec.name}: {len(outcome.rows)} runs ({diverged} diverged) in {outcome.wall_time_s:.1f} s "
        f"on {outcome.executor}" + (f" x{outcome.workers}" if outcome.executor == "processes" else "")
    )
    print(f"table in {out / CSV_NAME}, report in {out / 'report.html'}")
    return EXIT_OK


def parser() -> argparse.ArgumentParser:
    """The ``pinforce`` command's parser, each subcommand with its handler as ``handler``."""
    from importlib.metadata import version

    top = Parser(prog="pinforce", description="Robust position/force tracking on URDF arms.")
    top.add_argument("--version", action="version", version=f"pinforce {version('pinforce')}")
    commands = top.add_subparsers(dest="command", required=True, metavar="COMMAND")

    def command(name: str, handler: Any, description: str) -> argparse.ArgumentParser:
        sub = commands.add_parser(name, help=description, description=description)
        sub.set_defaults(handler=handler)
        return sub

    run_parser = command("run", run, "run a scenario file: simulate, write the run folder, show it")
    run_parser.add_argument("scenario", help="scenario TOML file, or a shipped one by name (e.g. paper)")
    add_run_arguments(run_parser)
    types_parser = command(
        "types", types, "list the controller, environment and trajectory types and their keys"
    )
    types_parser.add_argument(
        "kinds", nargs="*", help="controller, environment, trajectory, robot, ... (default: all)"
    )
    command("robots", robots, "list the arms known by name (pinforce's and example-robot-data's)")
    inspect_parser = command(
        "inspect", inspect, "describe an arm (a URDF file or a catalogue name) and its reach"
    )
    inspect_parser.add_argument("arm", help="a URDF file, or a name of `pinforce robots`")
    inspect_parser.add_argument("--end-effector", default="", help="the frame to use (default: suggested)")
    inspect_parser.add_argument(
        "--toml", action="store_true", help="print a starter scenario that runs as is"
    )
    view_parser = command("view", view, "replay a finished run in the viewer")
    view_parser.add_argument("run_dir", type=Path, help="a run's output folder")
    view_parser.add_argument("--html", action="store_true", help="only write animation.html, no live viewer")
    add_viewer_arguments(view_parser)
    compare_parser = command("compare", compare_runs, "overlay finished runs and tabulate their figures")
    compare_parser.add_argument("run_dirs", type=Path, nargs="+", help="run output folders")
    compare_parser.add_argument(
        "--out", type=Path, default=Path("runs/compare"), help="output folder (default: %(default)s)"
    )
    sweep_parser = command("sweep", sweep, "run a sweep spec: a grid or Monte Carlo of scenarios")
    sweep_parser.add_argument("spec", help="sweep spec TOML file, or a shipped one by name (e.g. tiny)")
    sweep_parser.add_argument("--out", type=folder, help="output folder (default: runs/sweeps/<spec name>)")
    sweep_parser.add_argument(
        "--workers", type=int, help="local worker processes (default: the number of CPUs)"
    )
    sweep_parser.add_argument("--scheduler", help="address of a Dask scheduler, e.g. tcp://10.0.0.5:8786")
    sweep_parser.add_argument("--worker-timeout", type=float, help="seconds with no Dask worker (default 60)")
    sweep_parser.add_argument(
        "--serial", action="store_true", help="run in this process, one run after another"
    )
    sweep_parser.add_argument(
        "--resume", action="store_true", help="skip the runs already in the folder's table (same parameters)"
    )
    sweep_parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    add_backend_argument(sweep_parser)
    add_shipped_commands(commands, command)  # pinforce examples, pinforce demo
    return top


def main(argv: Sequence[str] | None = None) -> int:
    try:
        with guard():  # installs the signal handlers before anything else runs
            args = parser().parse_args(argv)
            return int(args.handler(args))
    except Exit as exc:
        return int(exc.code or 0)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
