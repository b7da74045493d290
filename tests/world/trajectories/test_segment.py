"""The straight segment: the paper's time law from start to end, derivatives, its table."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import pinforce
from pinforce.schema import check_table
from pinforce.world.trajectories import Segment


@pytest.mark.parametrize(
    "trajectory", [Segment([0.1, 0.2, 0.3], [0.4, -0.1, 0.2], 1.5), Segment([0.0, 0.2], [0.3, 0.2], 1.5)]
)
def test_derivatives_match_finite_differences(trajectory: pinforce.Trajectory) -> None:
    h = 1e-6
    for t in np.linspace(0.05, 1.45, 15):
        ref = trajectory.sample(t)
        plus, minus = trajectory.sample(t + h), trajectory.sample(t - h)
        np.testing.assert_allclose(ref.Xd_dot, (plus.Xd - minus.Xd) / (2 * h), atol=1e-7)
        np.testing.assert_allclose(ref.Xd_ddot, (plus.Xd_dot - minus.Xd_dot) / (2 * h), atol=1e-6)


def test_segment_goes_from_start_to_end_with_the_paper_time_law() -> None:
    seg = Segment([0.0, 0.0, 0.0], [0.3, 0.0, 0.0], 2.0)
    np.testing.assert_allclose(seg.sample(0.0).Xd, [0, 0, 0])
    np.testing.assert_allclose(seg.sample(1.0).Xd, [0.15, 0, 0])  # s(½) = ½
    np.testing.assert_allclose(seg.sample(5.0).Xd, [0.3, 0, 0])
    # Peak speed of 3τ² − 2τ³ is 1.5 / T times the length, at mid-time.
    assert seg.sample(1.0).Xd_dot[0] == pytest.approx(0.3 * 1.5 / 2.0)
    assert not seg.sample(0.0).Xd_dot.any() and not seg.sample(2.0).Xd_dot.any()  # rest to rest


def test_it_lies_on_no_circle_and_in_no_plane() -> None:
    seg = Segment([0.0, 0.0, 0.0], [0.3, 0.0, 0.0], 2.0)
    assert seg.circle() is None and seg.plane() is None


def test_from_params_checks_the_points_against_the_task_space(robot) -> None:
    context = pinforce.TrajectoryContext(robot, Path("."))
    params = check_table(
        Segment.KEYS, {"start": [0.5, 0.2], "end": [0.6, 0.0], "duration": 2.0}, "trajectory"
    )
    seg = Segment.from_params(params, context)
    np.testing.assert_array_equal(seg.sample(2.0).Xd, [0.6, 0.0])
    assert seg.duration == 2.0
    params = check_table(Segment.KEYS, {"start": [0.5, 0.0, 0.2], "end": [0.6, 0.0]}, "trajectory")
    with pytest.raises(pinforce.ScenarioError, match=r"trajectory.start has 3 coordinates.*'xz' has p = 2"):
        Segment.from_params(params, context)


@pytest.mark.parametrize(
    "make, pattern",
    [
        (lambda: Segment([0, 0, 0], [1, 1], 1.0), "same dimension"),
        (lambda: Segment([0, 0], [1, 1], 0.0), "duration must be positive"),
        (lambda: Segment([], [], 1.0), "same dimension"),
    ],
)
def test_bad_segments_are_refused(make, pattern: str) -> None:
    with pytest.raises(pinforce.PinforceError, match=pattern):
        make()
