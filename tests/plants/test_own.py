"""pinforce's own plant behind the seam: the same steps as simulate's sampled loop."""

from __future__ import annotations

import numpy as np
import pytest

from helpers import PAPER
from pinforce.errors import PinforceError
from pinforce.plants.own import HeldCommand, PinforcePlant
from pinforce.scenario.build import build
from pinforce.scenario.load import load_scenario
from pinforce.simulation.simulate import simulate

SHORT = {"simulation.duration": 0.05, "simulation.control_period": 0.001}


def test_a_held_command_steps_as_simulate_holds_it_bit_for_bit() -> None:
    setup = build(load_scenario(PAPER, overrides=SHORT))
    sim = setup.scenario.simulation
    reference = simulate(
        setup.loop, setup.q0, duration=sim.duration, dt=sim.dt, control_period=sim.control_period
    )
    plant = setup.plant
    assert isinstance(plant, PinforcePlant)
    plant.start(setup.q0, np.zeros(3))
    every = round(sim.control_period / sim.dt)
    for k in range(0, len(reference.t) - 1, every):  # the recorded command, held by the plant
        measured = plant.step(reference.U[k], sim.control_period)
        np.testing.assert_array_equal(measured.q, reference.q[k + every])
        np.testing.assert_array_equal(measured.v, reference.v[k + every])
        assert measured.t == reference.t[k + every]
        assert measured.F is None  # no measurement: the driver records the environment's model


def test_the_plant_computes_no_command_and_refuses_an_unknown_integrator() -> None:
    setup = build(load_scenario(PAPER, overrides=SHORT))
    with pytest.raises(PinforceError, match="computes none"):
        HeldCommand().compute(setup.loop.robot.update(setup.q0, np.zeros(3)), setup.loop.trajectory.sample(0))
    with pytest.raises(PinforceError, match="unknown integrator 'rk45'; choose one of rk4, euler"):
        PinforcePlant(setup.robot, setup.environment, setup.loop.trajectory, 1e-3, "rk45")
