"""Start postures of pose tasks: pinforce's damped least squares against pink's differential IK.

For each arm, ``--targets`` poses are drawn as forward kinematics of random configurations within
the joint limits (so each is reachable), the tool's z axis then pointing within 30° of world −z
(the table scenarios' kind of pose). Both solvers start from the arm's table-scenario start
posture and must reach the pose to 1e-6 (m and rad) within the joint limits:

- ``dls``: :func:`pinforce.robot.pose_ik.solve_pose_ik` (tolerance 1e-6);
- ``dls_then_pink``: pink only where the damped least squares fail (what pinforce does);
- ``pink``: :func:`pinforce.robot.pink_ik.solve_pose_ik_pink`, pink's ``FrameTask``
  (position and orientation cost 1) with a ``PostureTask``
  toward the seed as a regulariser (cost 1e-6: heavier costs leave a residual above the
  tolerance), the URDF's position and velocity limits as constraints, QP solver proxqp
  (daqp, if proxsuite is not installed: it reports the Panda's QPs infeasible), the
  velocity integrated over 10 ms steps until the residual is below 1e-6 or 500 steps ran
  (steps of 0.1 s and 1 s solved fewer poses or took longer in a trial).

Prints and writes JSON (success count, median and 90th-percentile time per solve, the CPU and
the load average, and how many warnings pink logged).

pink logs a warning through the root logger each time a step leaves the joint limits;
pinforce takes them onto its own logger at DEBUG (``pinforce.robot.pink_ik``), where this
script counts them, and shows them only with ``--verbose``.

    python benchmarks/bench_pose_ik.py [--targets 40] [--json out.json] [--verbose]
"""

from __future__ import annotations

import argparse
import json
import logging
import os
import platform
import statistics
import time
from pathlib import Path

import numpy as np

import pinforce
from pinforce.errors import IKNotConverged, UnreachableTarget
from pinforce.robot.pink_ik import LOG, solve_pose_ik_pink
from pinforce.robot.pose_ik import solve_pose_ik

ARMS = {  # the start posture of examples/scenarios/<arm>_table.toml
    "ur5": [0.0, -1.2, 1.8, -2.17, -1.57, 0.0],
    "panda": [0.0, -0.3, 0.0, -2.2, 0.0, 1.9, 0.785],
}
TOLERANCE = 1e-6


def targets(
    robot: pinforce.Robot, count: int, rng: np.random.Generator
) -> list[tuple[np.ndarray, np.ndarray]]:
    """``count`` reachable poses with the tool pointing within 30° of straight down."""
    lower, upper = robot.position_limits
    lower, upper = np.maximum(lower, -np.pi), np.minimum(upper, np.pi)
    out: list[tuple[np.ndarray, np.ndarray]] = []
    while len(out) < count:
        q = rng.uniform(lower, upper)
        R = robot.orientation(q)
        X = robot.position(q)
        if -R[2, 2] > np.cos(np.radians(30.0)) and X[2] > 0.05:
            out.append((X, R))
    return out


def dls(
    robot: pinforce.Robot, seed: np.ndarray, X: np.ndarray, R: np.ndarray, fallback: bool = False
) -> bool:
    try:
        solve_pose_ik(robot, X, R, seed, tolerance=TOLERANCE, fallback=fallback)
    except (UnreachableTarget, IKNotConverged):
        return False
    return True


def pink(robot: pinforce.Robot, seed: np.ndarray, X: np.ndarray, R: np.ndarray) -> bool:
    return solve_pose_ik_pink(robot, X, R, seed, tolerance=TOLERANCE) is not None


def measure(count: int) -> dict[str, object]:
    rng = np.random.default_rng(2026)
    out: dict[str, object] = {
        "cpu": _cpu(),
        "load_average": os.getloadavg()[0],
        "targets": count,
        "tolerance": TOLERANCE,
    }
    for arm, start in ARMS.items():
        robot = pinforce.load_arm(arm)
        seed = np.array(start)
        poses = targets(robot, count, rng)
        solvers = {
            "dls": lambda s, X, R, r=robot: dls(r, s, X, R),
            "pink": lambda s, X, R, r=robot: pink(r, s, X, R),
            "dls_then_pink": lambda s, X, R, r=robot: dls(r, s, X, R, fallback=True),
        }
        times: dict[str, list[float]] = {name: [] for name in solvers}
        solved = dict.fromkeys(solvers, 0)
        for X, R in poses:
            for name, solve in solvers.items():  # interleaved, so load changes hit both alike
                begin = time.perf_counter()
                solved[name] += solve(seed, X, R)
                times[name].append(time.perf_counter() - begin)
        for name in solvers:
            ms = sorted(1e3 * t for t in times[name])
            out[f"{arm}_{name}"] = {
                "solved": solved[name],
                "median_ms": statistics.median(ms),
                "p90_ms": ms[int(0.9 * (len(ms) - 1))],
            }
    return out


def _cpu() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor()


class Counted(logging.Handler):
    """Counts the warnings pink logged (its out-of-limits steps), whether or not they are shown."""

    def __init__(self) -> None:
        super().__init__(logging.DEBUG)
        self.count = 0

    def emit(self, record: logging.LogRecord) -> None:
        self.count += 1


FORMAT = "%(levelname)s:%(name)s: %(message)s"


def route_logging(verbose: bool) -> Counted:
    """Count the records of pinforce's pink logger (:data:`pinforce.robot.pink_ik.LOG`, at DEBUG), and
    print them as ``FORMAT`` only if ``verbose``."""
    counted = Counted()
    LOG.addHandler(counted)
    if verbose:
        shown = logging.StreamHandler()
        shown.setFormatter(logging.Formatter(FORMAT))
        LOG.addHandler(shown)
    LOG.setLevel(logging.DEBUG)
    return counted


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--targets", type=int, default=40, help="poses per arm (default 40)")
    parser.add_argument("--json", type=Path, help="also write the figures here")
    parser.add_argument("--verbose", action="store_true", help="show the warnings pink logs")
    args = parser.parse_args(argv)
    counted = route_logging(args.verbose)
    figures = measure(args.targets)
    figures["logged_warnings"] = counted.count
    for key, value in figures.items():
        print(f"{key}: {value}")
    if args.json:
        args.json.write_text(json.dumps(figures, indent=2) + "\n")


if __name__ == "__main__":
    main()
