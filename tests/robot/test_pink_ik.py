"""pink's QP as the fallback of pose IK: where the damped least squares stall at a joint limit, it
reaches the pose within the limits; where nothing can, the damped least squares' error stands."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

import pinforce
from pinforce.robot.pink_ik import solve_pose_ik_pink
from pinforce.robot.pose_ik import solve_pose_ik

READY = np.array([0.0, -0.3, 0.0, -2.2, 0.0, 1.9, 0.785])  # panda_table.toml's start posture
# A reachable pose (forward kinematics of q) behind the Panda, hand 20-odd degrees off vertical.
# A pose above the Panda's base (benchmarks/bench_pose_ik.py's, seed 2026) where pink's steps leave a limit.
OVERHEAD = (
    [-0.046774291115197764, 0.01813673901399504, 0.8667928421204804],
    [
        [-0.6137858643756835, -0.7542670667913404, 0.23312679950315235],
        [-0.6833325329743599, 0.6554619213352406, 0.3215996254014608],
        [-0.39537774604982534, 0.03809017765123676, -0.9177284872417641],
    ],
)
BEHIND = np.array([-2.566, -0.74, -0.668, -2.761, -0.407, 2.503, -0.499])


@pytest.fixture(scope="module")
def panda() -> pinforce.Robot:
    return pinforce.load_arm("panda")


def test_pink_reaches_a_pose_where_damped_least_squares_stall_at_a_limit(panda) -> None:
    X, R = panda.position(BEHIND), panda.orientation(BEHIND)
    with pytest.raises(pinforce.UnreachableTarget, match="panda_joint2' is held at its lower limit"):
        solve_pose_ik(panda, X, R, READY, fallback=False)
    q = solve_pose_ik_pink(panda, X, R, READY)
    assert q is not None
    lower, upper = panda.position_limits
    assert np.all(lower - 1e-9 <= q) and np.all(q <= upper + 1e-9)
    assert np.linalg.norm(panda.pose_error(q, X, R)) < 1e-10
    by_default = solve_pose_ik(panda, X, R, READY)  # the fallback is on by default
    assert np.linalg.norm(panda.pose_error(by_default, X, R)) < 1e-10


def test_an_unreachable_pose_keeps_the_damped_least_squares_error(panda) -> None:
    far = np.array([1.5, 0.0, 0.3])
    assert solve_pose_ik_pink(panda, far, panda.orientation(READY), READY, max_iterations=100) is None
    with pytest.raises(pinforce.UnreachableTarget, match="out of reach of 'panda'"):
        solve_pose_ik(panda, far, panda.orientation(READY), READY)


def test_pinks_limit_warnings_go_to_debug_not_to_stderr() -> None:
    """pink warns through the root logger at each step that leaves a limit by a hair: in a fresh process
    (no logging set up) nothing reaches stderr and the root logger is left as it was; the warnings are
    still there, at DEBUG on pinforce's logger."""
    script = f"""
import logging, sys
import numpy as np, pinforce
from pinforce.robot.pink_ik import LOG, solve_pose_ik_pink
seen = []
LOG.addHandler(type("H", (logging.Handler,), {{"emit": lambda self, r: seen.append(r)}})())
LOG.setLevel(logging.DEBUG)
panda = pinforce.load_arm("panda")
X, R = np.array({OVERHEAD[0]}), np.array({OVERHEAD[1]})
solve_pose_ik_pink(panda, X, R, np.array({READY.tolist()}), tolerance=1e-6)
print(len(seen), len(logging.getLogger().handlers))
"""
    proc = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0 and proc.stderr == "", proc.stderr[-2000:]
    warnings, root_handlers = proc.stdout.split()
    assert int(warnings) > 0 and root_handlers == "0"
