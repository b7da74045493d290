"""Uncertainty decorators: model error, noise, delay, saturation; and their scenario keys."""

from __future__ import annotations

import numpy as np
import pytest

import pinforce
from helpers import ulps
from pinforce.control.uncertainty import (
    Delayed,
    ModelGravity,
    NoisyMeasurement,
    Saturated,
    saturated_fraction,
    scaled_model,
)

Q0 = np.array([0.8284, -1.1076, -0.6312])


def _law(paper_gains):
    return pinforce.RobustTrackingController(paper_gains)


def _ref(state):
    return pinforce.Reference(state.X + 0.01, np.zeros(2), np.zeros(2))


def test_scaled_model_scales_M_H_G_and_keeps_the_kinematics(robot) -> None:
    model = scaled_model(robot, 1.3)
    q, v = np.array([0.3, -0.7, 1.1]), np.array([0.5, -0.2, 0.9])
    np.testing.assert_allclose(model.mass_matrix(q), 1.3 * robot.mass_matrix(q), rtol=1e-12)
    np.testing.assert_allclose(model.nonlinear_effects(q, v), 1.3 * robot.nonlinear_effects(q, v), rtol=1e-12)
    np.testing.assert_allclose(model.position(q), robot.position(q), atol=ulps(robot.position(q)))
    assert robot.model.inertias[1].mass == pytest.approx(1.728)  # the plant is untouched


def test_model_gravity_swaps_the_plants_g_for_the_models(robot, paper_gains) -> None:
    s = robot.update(Q0, np.zeros(3))
    model = scaled_model(robot, 0.8)
    plain, wrapped = (
        _law(paper_gains).compute(s, _ref(s)),
        ModelGravity(_law(paper_gains), model).compute(s, _ref(s)),
    )
    np.testing.assert_allclose(wrapped.U - plain.U, -0.2 * robot.gravity(Q0), atol=1e-12)


def test_model_gravity_acts_before_every_law_that_takes_g_from_the_state(robot, paper_gains) -> None:
    s = robot.update(Q0, np.array([0.1, -0.2, 0.3]))
    model = scaled_model(robot, 0.8)
    laws = [
        pinforce.PDController([300, 500], [200, 350], 2),
        pinforce.SlidingModeController(
            pinforce.SlidingModeGains.from_values(2, [300, 500], [200, 350], 10, 10.0, 0.05)
        ),
        pinforce.ForcePositionController(
            pinforce.ForcePositionGains.from_values(2, 300, 200, 5.0, 9.0, 100.0),
            pinforce.CircularWall([0, 0], 0.76, 100, 0),
        ),
    ]
    for law in laws:
        plain, wrapped = law.compute(s, _ref(s)), ModelGravity(law, model).compute(s, _ref(s))
        np.testing.assert_allclose(wrapped.U - plain.U, -0.2 * robot.gravity(Q0), atol=1e-12)
    # The impedance law computes G (and M, H) from its own model: the state's G does not matter to it.
    gains = pinforce.ImpedanceGains.from_values(2, [300, 500], [40, 60], 1.0)
    impedance = pinforce.ImpedanceController(gains, model)
    np.testing.assert_array_equal(
        ModelGravity(impedance, model).compute(s, _ref(s)).U, impedance.compute(s, _ref(s)).U
    )


def test_saturation_clips_and_its_time_is_measured(robot, paper_gains) -> None:
    s = robot.update(Q0, np.zeros(3))
    limits = np.array([5.0, 5.0, 0.5])
    out = Saturated(_law(paper_gains), limits).compute(s, _ref(s))
    assert np.all(np.abs(out.U) <= limits)
    U = np.array([[1.0, 0.0, 0.0], [5.0, 0.0, 0.0], [0.0, -0.5, -0.5], [0.0, 0.0, 0.1]])
    assert saturated_fraction(U, limits) == 0.5
    assert saturated_fraction(U, None) == 0.0
    np.testing.assert_array_equal(Saturated(_law(paper_gains), limits).torque_limits(), limits)
    assert _law(paper_gains).torque_limits() is None


def test_noise_is_reproducible_and_changes_the_command(robot, paper_gains) -> None:
    s = robot.update(Q0, np.zeros(3))
    outs = [
        NoisyMeasurement(_law(paper_gains), scaled_model(robot, 1.0), 1e-3, 1e-2, seed).compute(s, _ref(s)).U
        for seed in (7, 7, 8)
    ]
    np.testing.assert_array_equal(outs[0], outs[1])
    assert np.abs(outs[0] - outs[2]).max() > 1e-3


def test_delay_uses_the_measurement_of_steps_calls_ago(robot, paper_gains) -> None:
    delayed, law = Delayed(_law(paper_gains), 2, scaled_model(robot, 1.0), Q0), _law(paper_gains)
    states = [robot.update(Q0 + 0.01 * k, np.zeros(3)) for k in range(4)]
    ref = _ref(states[0])
    got = [delayed.compute(s, ref).U for s in states]
    np.testing.assert_array_equal(got[0], law.compute(states[0], ref).U)
    np.testing.assert_array_equal(got[2], law.compute(states[0], ref).U)
    np.testing.assert_array_equal(got[3], law.compute(states[1], ref).U)


def test_scenario_builds_the_stack_innermost_first(scenario_file) -> None:
    path = scenario_file(
        {
            "simulation": {"control_period": 5e-4},  # 1 kHz with the delay diverges: refused
            "uncertainty": {"mass_scale": 1.2, "torque_limit": 30.0, "noise_q": 1e-4, "delay_steps": 1},
        }
    )
    ctrl = pinforce.build(pinforce.load_scenario(path)).loop.controller
    chain = [type(ctrl)]
    while hasattr(ctrl, "inner"):
        ctrl = ctrl.inner
        chain.append(type(ctrl))
    assert chain == [Saturated, Delayed, NoisyMeasurement, ModelGravity, pinforce.RobustTrackingController]
    setup = pinforce.build(pinforce.load_scenario(path))
    top = setup.loop.controller
    np.testing.assert_array_equal(top.torque_limits(), [30.0, 30.0, 30.0])  # asked through every layer
    # The decorators answer for the law inside: its terms, preconditions, Lyapunov function.
    assert top.terms == pinforce.RobustTrackingController.TERMS
    assert [c.key for c in top.preconditions(setup.environment)] == ["condition_10"]
    assert top.lyapunov(setup.environment) is not None and setup.lyapunov is not None
    assert top.label == "law (8), saturated"


def test_noise_without_a_control_period_is_refused(scenario_file) -> None:
    path = scenario_file({"uncertainty": {"noise_v": 1e-3}})
    with pytest.raises(pinforce.ScenarioError, match="control_period"):
        pinforce.build(pinforce.load_scenario(path))


def test_saturation_degrades_tracking_and_is_recorded(scenario_file) -> None:
    path = scenario_file({"simulation": {"duration": 1.0}, "uncertainty": {"torque_limit": 30.0}})
    setup = pinforce.build(pinforce.load_scenario(path))
    res = pinforce.run_simulation(setup)
    free = pinforce.run_simulation(
        pinforce.build(pinforce.load_scenario(scenario_file({"simulation": {"duration": 1.0}})))
    )
    share = saturated_fraction(res.U, setup.loop.controller.torque_limits())
    print(
        f"limit 30 N·m: saturated {100 * share:.1f} % of the time, "
        f"max error {res.summary()['max_error_m']:.4f} m"
    )
    assert np.abs(res.U).max() <= 30.0 + 1e-12 and share > 0.05
    assert res.summary()["max_error_m"] > free.summary()["max_error_m"]
