"""The controller interface: a law's defaults, decorators that answer for the law inside, preconditions."""

from __future__ import annotations

import numpy as np

import pinforce
from pinforce.control.base import ControllerDecorator, Precondition
from pinforce.world.trajectories.base import Reference


def _force_position() -> pinforce.ForcePositionController:
    gains = pinforce.ForcePositionGains.from_values(2, 300, 200, 5.0, 9.0, 100.0)
    return pinforce.ForcePositionController(gains, pinforce.CircularWall([0, 0], 0.76, 100, 0))


def test_a_law_declares_nothing_it_does_not_have() -> None:
    law = pinforce.SlidingModeController(
        pinforce.SlidingModeGains.from_values(2, [300, 500], [200, 350], 10, 10.0, 0.0)
    )
    env = pinforce.PaperForceModel(100, 20, 2)
    assert law.preconditions(env) == [] and law.lyapunov(env) is None
    assert law.force_target() is None and law.torque_limits() is None
    assert law.label == law.title == "sliding-mode control"
    assert law.terms is pinforce.SlidingModeController.TERMS


def test_a_decorator_answers_every_question_by_asking_the_law_inside(robot) -> None:
    law = _force_position()
    wrapped = ControllerDecorator(law)
    env = pinforce.PaperForceModel(100, 20, 2)
    assert wrapped.terms == law.terms and wrapped.label == law.label
    assert wrapped.force_target() == law.force_target() == 5.0
    assert wrapped.preconditions(env) == law.preconditions(env) == []
    assert wrapped.lyapunov(env) is None and wrapped.torque_limits() is None
    s = robot.update(np.array([0.8, -1.1, -0.6]), np.array([0.1, 0.2, -0.3]))
    ref = Reference(s.X + 0.01, np.zeros(2), np.zeros(2))
    a, b = wrapped.compute(s, ref), law.compute(s, ref)
    np.testing.assert_array_equal(a.U, b.U)
    for x, y in zip(a.terms, b.terms, strict=True):
        np.testing.assert_array_equal(x, y)
    robust = pinforce.RobustTrackingController(
        pinforce.RobustGains.from_values(2, [300, 500], [200, 350], 10, 30, 1)
    )
    np.testing.assert_array_equal(ControllerDecorator(robust).lyapunov(env).K1, robust.lyapunov(env).K1)
    assert (
        ControllerDecorator(robust).preconditions(env)[0].summary() == robust.preconditions(env)[0].summary()
    )


def test_a_precondition_describes_itself_in_one_line() -> None:
    eig = np.array([-3.0, 4.0])
    broken = Precondition("k", "condition (x)", False, -3.0, eig, "eigenvalues of A = [-3, 4]", "raise A")
    assert broken.describe() == "condition (x) is broken: eigenvalues of A = [-3, 4]"
    assert broken._replace(holds=True).describe() == "condition (x) holds: eigenvalues of A = [-3, 4]"
    assert broken.summary() == {"holds": False, "margin": -3.0, "eigenvalues": [-3.0, 4.0]}
