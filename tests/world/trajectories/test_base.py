"""What the trajectories share: the paper's time law, the samples the loop reads, and the answers of a
trajectory that lies on nothing."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import pinforce
from helpers import PAPER, ulps
from pinforce.world.trajectories.base import Reference, Samples, check_circle, check_dimension, paper_time_law


def test_time_law_is_the_papers_and_rest_to_rest() -> None:
    for t in np.linspace(0.0, 1.0, 11):
        s, _, _ = paper_time_law(t, 1.0, math.pi)
        assert s == pytest.approx(3 * math.pi * t**2 - 2 * math.pi * t**3, abs=ulps(3 * math.pi))
    assert paper_time_law(0.0, 1.0, math.pi)[:2] == (0.0, 0.0)
    assert paper_time_law(1.0, 1.0, math.pi)[:2] == (math.pi, 0.0)
    assert paper_time_law(1.7, 1.0, math.pi) == (math.pi, 0.0, 0.0)
    assert paper_time_law(-0.5, 1.0, math.pi) == (0.0, 0.0, 0.0)


def test_time_law_derivatives_match_finite_differences() -> None:
    h = 1e-6
    for t in np.linspace(0.01, 1.99, 21):
        _, s_dot, s_ddot = paper_time_law(t, 2.0, 3.0)
        plus, minus = paper_time_law(t + h, 2.0, 3.0), paper_time_law(t - h, 2.0, 3.0)
        assert s_dot == pytest.approx((plus[0] - minus[0]) / (2 * h), abs=1e-8)
        assert s_ddot == pytest.approx((plus[1] - minus[1]) / (2 * h), abs=1e-8)


def test_a_trajectory_lies_on_no_circle_and_in_no_plane_unless_it_says_so() -> None:
    point = pinforce.FixedPoint([0.5, 0.2, 0.1])
    assert point.circle() is None and point.plane() is None


def test_checks_name_the_problem(robot) -> None:
    with pytest.raises(pinforce.PinforceError, match="circle radius must be positive, got 0"):
        check_circle(0.0, 1.0)
    with pytest.raises(pinforce.PinforceError, match="duration must be positive, got -1"):
        check_circle(0.5, -1.0)
    with pytest.raises(
        pinforce.PinforceError, match=r"a disc trajectory needs a 3-axis task space.*'xz'; hint"
    ):
        check_dimension("disc", 3, pinforce.TrajectoryContext(robot, Path(".")), "; hint")
    check_dimension("disc", 2, pinforce.TrajectoryContext(robot, Path(".")))  # no error


def test_the_quintic_time_law_is_minimum_jerk_rest_to_rest() -> None:
    from pinforce.world.trajectories.base import quintic_time_law

    T, sweep, h = 2.0, 3.0, 1e-5
    assert quintic_time_law(0.0, T, sweep) == (0.0, 0.0, 0.0) and quintic_time_law(T, T, sweep) == (
        sweep,
        0.0,
        0.0,
    )
    for t in np.linspace(0.05, 1.95, 11):
        _, s_dot, s_ddot = quintic_time_law(t, T, sweep)
        ahead, behind = quintic_time_law(t + h, T, sweep), quintic_time_law(t - h, T, sweep)
        assert s_dot == pytest.approx((ahead[0] - behind[0]) / (2 * h), rel=1e-6, abs=1e-8)
        assert s_ddot == pytest.approx((ahead[1] - behind[1]) / (2 * h), rel=1e-6, abs=1e-6)
    small = 1e-4  # the acceleration vanishes at both ends, unlike the paper's cubic
    assert abs(quintic_time_law(small, T, sweep)[2]) < 1e-3 * abs(paper_time_law(small, T, sweep)[2])
    assert abs(quintic_time_law(T - small, T, sweep)[2]) < 1e-3 * abs(paper_time_law(T - small, T, sweep)[2])


def test_a_quintic_reference_starts_and_ends_the_torques_without_a_kink() -> None:
    """The cubic's acceleration jumps at t = 0 and t = T, and Fig. 2's torques kink there; the
    quintic's does not. The kink: the largest change of the step's torque increment, U's second
    difference, at the start and at the end of the motion (in free space, so the wall does not add one)."""
    kinks = {}
    for law in ("cubic", "quintic"):
        overrides = {"trajectory.time_law": law, "simulation.duration": 1.05, "environment.type": "none"}
        result = pinforce.run_simulation(pinforce.build(pinforce.load_scenario(PAPER, overrides=overrides)))
        step = np.diff(result.U, axis=0)
        end = round(1.0 / result.dt)
        kinks[law] = (float(np.abs(step[1] - step[0]).max()), float(np.abs(step[end] - step[end - 1]).max()))
    assert kinks["quintic"][0] < 0.05 * kinks["cubic"][0] and kinks["quintic"][1] < 0.05 * kinks["cubic"][1]


def test_an_unknown_time_law_is_refused_at_load() -> None:
    with pytest.raises(pinforce.ScenarioError, match=r"trajectory\.time_law must be one of cubic, quintic"):
        pinforce.load_scenario(PAPER, overrides={"trajectory.time_law": "linear"})


def _every_trajectory() -> list[pinforce.Trajectory]:
    circle = pinforce.CircleArc([0.1, 0.0], 0.5, 0.3, math.pi, 1.0)
    return [
        circle,
        pinforce.CircleArc(time_law="quintic"),
        pinforce.Circle3D([0.4, 0.0, 0.3], [0.0, 1.0, 1.0], 0.2),
        pinforce.Segment([0.1, 0.2], [0.5, -0.1], 0.8),
        pinforce.FixedPoint([0.3, 0.1, 0.2]),
        pinforce.Shifted(circle, np.array([0.0, -0.02])),
        pinforce.RadialOffset(circle, np.array([0.1, 0.0]), 0.05),
    ]


@pytest.mark.parametrize("trajectory", _every_trajectory(), ids=lambda t: t.title)
def test_sample_many_gives_the_samples_of_sample_one_by_one(trajectory) -> None:
    """Inside the motion, at its ends and beyond (held), the arrays are the scalar samples."""
    times = np.array([-0.1, 0.0, 0.013, 0.37, 0.5, 0.81, 1.0, 1.4])
    many = trajectory.sample_many(times)
    for name, array in zip(("Xd", "Xd_dot", "Xd_ddot"), many[:3], strict=True):
        assert array.shape == (len(times), trajectory.p) and not array.flags.writeable, name
    for k, t in enumerate(times):
        one = trajectory.sample(float(t))
        for name, got, expected in zip(("Xd", "Xd_dot", "Xd_ddot"), many.at(k)[:3], one[:3], strict=True):
            np.testing.assert_allclose(
                got, expected, rtol=0.0, atol=ulps(expected, n=64), err_msg=f"{name} at {t}"
            )


def test_the_default_sample_many_asks_sample_at_each_time() -> None:
    class Ramp(pinforce.Trajectory):
        p = 1  # type: ignore[assignment]

        def sample(self, t: float) -> pinforce.Reference:
            return pinforce.Reference(np.array([2.0 * t]), np.array([2.0]), np.array([0.0]))

    many = Ramp().sample_many(np.array([0.0, 0.5, 1.0]))
    np.testing.assert_array_equal(many.Xd[:, 0], [0.0, 1.0, 2.0])
    np.testing.assert_array_equal(many.Xd_dot[:, 0], [2.0, 2.0, 2.0])


def test_references_are_the_samples_in_order() -> None:
    """Samples.references() gives what at(k) gives, for position and pose samples."""
    circle = pinforce.CircleArc()
    t = np.linspace(0.0, 1.2, 9)
    samples = circle.sample_many(t)
    pose = Samples(*samples[:3], np.tile(np.eye(3), (9, 1, 1)), np.ones((9, 3)), np.zeros((9, 3)))
    for grid in (samples, pose):
        references = list(grid.references())
        assert len(references) == 9
        for k, ref in enumerate(references):
            assert type(ref) is Reference
            for got, want in zip(ref, grid.at(k), strict=True):
                assert (got is None and want is None) or np.array_equal(got, want)
