"""Joint drift: the self-motion figures of a run, against a direct computation from the null space of J."""

from __future__ import annotations

import numpy as np
import pytest

import pinforce
from helpers import PAPER


def _result(t: np.ndarray, q: np.ndarray, v: np.ndarray) -> pinforce.Result:
    N = len(t)
    two = np.zeros((N, 2))
    return pinforce.Result(t, q, v, two, two, two, two, np.zeros_like(v), two, float(t[1] - t[0]), "rk4")


def _null_basis(J: np.ndarray) -> np.ndarray:
    """An orthonormal basis of the null space of J (n, n − rank) from its SVD."""
    _, s, Vt = np.linalg.svd(J)
    rank = int(np.sum(s > 1e-10 * s[0]))
    return Vt[rank:].T


def test_figures_against_a_direct_computation(robot) -> None:
    rng = np.random.default_rng(4)
    t = np.linspace(0.0, 0.5, 51)
    v = rng.normal(size=(51, 3))
    q = np.array([0.5, -1.0, -0.5]) + np.cumsum(v, axis=0) * 0.01
    figures = pinforce.joint_drift(robot, _result(t, q, v))
    speeds = np.array(
        [np.linalg.norm(_null_basis(robot.jacobian(x)).T @ w) for x, w in zip(q, v, strict=True)]
    )
    self_motion = float(np.sum(np.diff(t) * (speeds[1:] + speeds[:-1]) / 2))  # trapezoid rule
    excursion = q - q[0]  # revolute joints: the joint-space difference is q − q0
    assert figures == pytest.approx(
        {
            "max_joint_speed_rad_s": np.abs(v).max(),
            "joint_excursion_rad": np.abs(excursion).max(),
            "final_posture_change_rad": np.linalg.norm(excursion[-1]),
            "self_motion_rad": self_motion,
            "max_self_motion_speed_rad_s": speeds.max(),
        },
        rel=1e-10,
    )


def test_only_the_motion_in_the_null_space_of_j_counts(robot) -> None:
    t = np.linspace(0.0, 1.0, 11)
    q = np.tile([0.5, -1.0, -0.5], (11, 1))  # a posture held while the velocity is probed
    null = _null_basis(robot.jacobian(q[0]))[:, 0]  # n − p = 1: a line of self-motion
    in_null = pinforce.joint_drift(robot, _result(t, q, np.tile(2.0 * null, (11, 1))))
    assert in_null["self_motion_rad"] == pytest.approx(2.0, rel=1e-10)  # |q̇_N| = 2 rad/s for 1 s
    assert in_null["max_self_motion_speed_rad_s"] == pytest.approx(2.0, rel=1e-10)
    task = np.linalg.pinv(robot.jacobian(q[0])) @ np.array([0.3, -0.1])  # in the row space of J
    moving = pinforce.joint_drift(robot, _result(t, q, np.tile(task, (11, 1))))
    assert moving["max_self_motion_speed_rad_s"] == pytest.approx(0.0, abs=1e-12)
    assert moving["max_joint_speed_rad_s"] == pytest.approx(np.abs(task).max())


def test_a_run_shorter_than_two_samples_has_no_figures(robot) -> None:
    q = np.array([[0.5, -1.0, -0.5]])
    one = pinforce.Result(np.zeros(1), q, q, *(np.zeros((1, 2)),) * 4, q, np.zeros((1, 2)), 1e-3, "rk4")
    assert pinforce.joint_drift(robot, one) == {}


def test_every_run_summary_has_the_drift_figures() -> None:
    setup = pinforce.build(pinforce.load_scenario(PAPER, overrides={"simulation.duration": 0.2}))
    result = pinforce.run_simulation(setup)
    figures = pinforce.joint_drift(setup.robot, result)
    assert set(figures) == {
        "max_joint_speed_rad_s",
        "joint_excursion_rad",
        "final_posture_change_rad",
        "self_motion_rad",
        "max_self_motion_speed_rad_s",
    }
    assert {k: result.summary()[k] for k in figures} == figures
    assert figures["self_motion_rad"] > 0.0  # planar3 is redundant: law (8) leaves its self-motion free


def test_the_tool_rotation_is_the_angle_the_last_joint_turns_it_by() -> None:
    """The UR5's last joint turns the tool about its own axis: the tool's rotation is that angle."""
    robot = pinforce.load_arm("ur5", "tool0", "xyz")
    t = np.linspace(0.0, 1.0, 11)
    q = np.tile([0.0, -1.2, 1.8, -2.17, -1.57, 0.0], (11, 1))
    q[:, 5] = 0.6 * np.sin(np.pi * t)  # out and back to 0.6 rad
    figures = pinforce.tool_rotation(robot, _result(t, q, np.zeros_like(q)))
    assert figures["tool_rotation_max_rad"] == pytest.approx(0.6, rel=1e-9)
    assert figures["tool_rotation_final_rad"] == pytest.approx(0.0, abs=1e-9)
