"""The sampled driver: the law on a plant's measurements, recorded as simulate records."""

from __future__ import annotations

import re

import numpy as np
import pytest

from helpers import PAPER
from pinforce.plants.base import Measurement, Plant, PlantDiverged
from pinforce.plants.drive import drive
from pinforce.scenario.build import Setup, build
from pinforce.scenario.load import load_scenario
from pinforce.simulation.result import COMPLETED, DIVERGED, INTERRUPTED
from pinforce.simulation.simulate import simulate

PERIOD = 0.001
SHORT = {"simulation.duration": 0.1, "simulation.control_period": PERIOD}


@pytest.fixture(scope="module")
def setup() -> Setup:
    return build(load_scenario(PAPER, overrides=SHORT))


class Scripted(Plant):
    """pinforce's plant, measuring a force of its own and breaking as told at step ``at``."""

    title = "scripted"
    type_name = "scripted"

    def __init__(self, inner: Plant, at: int = -1, breaks: BaseException | None = None, v: float = 0.0):
        self.inner, self.at, self.breaks, self.v = inner, at, breaks, v
        self.steps, self.closed = 0, False

    @classmethod
    def from_params(cls, params, context):  # type: ignore[no-untyped-def]
        raise NotImplementedError

    def start(self, q0: np.ndarray, v0: np.ndarray) -> Measurement:
        return self.inner.start(q0, v0)._replace(F=np.array([1.0, 2.0]))

    def step(self, U: np.ndarray, period: float) -> Measurement:
        self.steps += 1
        if self.steps == self.at and self.breaks is not None:
            raise self.breaks
        measured = self.inner.step(U, period)._replace(F=np.array([1.0, 2.0]) * self.steps)
        if self.steps == self.at:
            return measured._replace(v=measured.v + self.v)
        return measured

    def close(self) -> None:
        self.closed = True


def _drive(setup: Setup, plant: Plant):  # type: ignore[no-untyped-def]
    return drive(setup.loop, plant, setup.q0, duration=0.1, period=PERIOD, lyapunov=setup.lyapunov)


def test_the_driver_on_pinforce_s_plant_is_simulate_s_sampled_run_bit_for_bit(setup: Setup) -> None:
    sim = setup.scenario.simulation
    reference = simulate(
        setup.loop, setup.q0, duration=0.1, dt=sim.dt, control_period=PERIOD, lyapunov=setup.lyapunov
    )
    assert setup.plant is not None
    driven = _drive(setup, setup.plant)
    every = round(PERIOD / sim.dt)
    assert driven.status == COMPLETED and len(driven.t) == 101
    for name in ("t", "q", "v", "X", "Xdot", "Xd", "U", "F", "V"):  # simulate's samples at the periods
        np.testing.assert_array_equal(getattr(driven, name), getattr(reference, name)[::every], err_msg=name)
    np.testing.assert_array_equal(driven.terms["sigma"], reference.terms["sigma"][::every])


def test_a_plant_s_measured_force_is_the_recorded_one(setup: Setup) -> None:
    assert setup.plant is not None
    plant = Scripted(setup.plant)
    result = _drive(setup, plant)
    np.testing.assert_array_equal(result.F, np.outer(np.maximum(np.arange(101), 1), [1.0, 2.0]))
    assert plant.closed and result.integrator == "scripted"


@pytest.mark.parametrize(
    "breaks, v, status, message",
    [
        (None, 1e3, DIVERGED, r"diverged at t = 0\.0030 s, in the step from 0\.0020 s .*joint speed"),
        (PlantDiverged("its accelerations are non-finite"), 0.0, DIVERGED, r"from 0\.0020 s .*non-finite$"),
        (KeyboardInterrupt(), 0.0, INTERRUPTED, r"^interrupted at t = 0\.0020 s$"),
    ],
)
def test_a_run_that_breaks_keeps_its_samples_and_says_why(
    setup: Setup, breaks: BaseException | None, v: float, status: str, message: str
) -> None:
    assert setup.plant is not None
    plant = Scripted(setup.plant, at=3, breaks=breaks, v=v)
    result = _drive(setup, plant)
    assert (result.status, len(result.t)) == (status, 3)
    assert plant.closed
    assert re.search(message, result.message), result.message


def test_a_command_that_is_no_command_drops_its_sample(setup: Setup, monkeypatch) -> None:
    assert setup.plant is not None
    law = setup.loop.controller
    calls = []

    def broken(state, ref):  # type: ignore[no-untyped-def]
        calls.append(1)
        out = type(law).compute(law, state, ref)
        return out._replace(U=out.U * np.nan) if len(calls) == 4 else out

    monkeypatch.setattr(law, "compute", broken)
    result = _drive(setup, Scripted(setup.plant))
    assert (result.status, len(result.t)) == (DIVERGED, 3)
    assert "simulation diverged at t = 0.0030 s: the law's command is not finite, U = [nan" in result.message
