"""Section 4 of the paper: a 3-DOF arm traces a 0.76 m half circle in 1 s under law (8).

Any other scenario with --scenario, e.g. examples/scenarios/ur5_table.toml (a UR5
drawing a circle on a table).

    python examples/circle_track.py [--scenario FILE] [--no-viewer] [--out DIR]
                                    [--env TYPE] [--hold] [--speed X]
                                    [--set KEY=VALUE ...]

Writes summary.json, trajectory.npz, the figures and animation.html into --out
(default: a fresh folder under runs/<scenario name>/, runs/paper/latest for the
paper), and plays the run in the Meshcat viewer, saying where. At a terminal the viewer
stays up until Ctrl-C; elsewhere (a pipe, CI) it plays the run once and closes, and says
so: --hold keeps it serving. Exit status: 0 done, 1 diverged, 2 bad input, 129 SIGHUP,
130 Ctrl-C, 143 SIGTERM.
"""

import argparse
import sys
from pathlib import Path

import pinforce

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--scenario", type=Path, default=Path(__file__).parent / "scenarios" / "paper.toml")
pinforce.cli.add_run_arguments(parser)
args = parser.parse_args()

with pinforce.guard():  # bad input: one line on stderr and exit status 2, no traceback
    # Scenario file -> robot (URDF in Pinocchio), trajectory, environment, the law (8 by default).
    scenario = pinforce.load_scenario(args.scenario, args.env, overrides=pinforce.cli.overrides(args))
    # The run folder, checked and locked before anything is built: one run's files, one writer.
    with pinforce.RunFolder(args.out, scenario.name, overwrite=args.overwrite) as folder:
        setup = pinforce.build(scenario, allow_unstable=args.allow_unstable)
        for condition in setup.preconditions:  # the law's own stability conditions, e.g. (10) for law (8)
            print(condition.describe())

        # The stepping loop, compiled where it can be; a divergence or Ctrl-C still returns what it recorded.
        result = pinforce.run_simulation(setup, reference=args.reference, backend=args.backend)
        # All the files or none, the folder's previous run kept until they are (Ctrl-C waits for them).
        where = pinforce.write_outputs(result, setup, folder)
        print(pinforce.format_summary(result))
        print(f"results in {where}")

        # The viewer replays the recorded run: animation.html, then live in the browser.
        if not args.no_viewer:
            pinforce.show(
                result,
                where,
                hold=args.hold,
                interactive=pinforce.cli.interactive(args),  # at a terminal: stay up, play for each browser
                speed=args.speed,
                port=args.viewer_port,
            )
    sys.exit(pinforce.exit_status(result, where))
