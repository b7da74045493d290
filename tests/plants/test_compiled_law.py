"""The law's compiled form on the MuJoCo plant: its Python form's U and terms, to 1e-9."""

from __future__ import annotations

import numpy as np
import pytest

from helpers import PAPER, ROOT
from pinforce.errors import PinforceError
from pinforce.plants.compiled_law import CompiledLaw
from pinforce.plants.drive import drive
from pinforce.scenario.build import build
from pinforce.scenario.load import load_scenario
from pinforce.scenario.run import run_simulation
from pinforce.simulation.result import COMPLETED

UR5_MUJOCO = ROOT / "examples" / "scenarios" / "ur5_table_mujoco.toml"


@pytest.mark.parametrize(
    "path, duration",
    [(PAPER, 0.3), (UR5_MUJOCO, 0.3)],  # law (8); law (8) with the null-space posture term
)
def test_the_compiled_law_on_the_mujoco_plant_is_its_python_form(path, duration) -> None:  # type: ignore[no-untyped-def]
    overrides = {"plant.type": "mujoco", "simulation.duration": duration}
    python = build(load_scenario(path, overrides=overrides))
    sim = python.scenario.simulation
    law = CompiledLaw(python.loop.controller, python.loop.robot, python.loop.trajectory.sample(0.0))
    assert python.plant is not None
    ours = drive(python.loop, python.plant, python.q0, duration=sim.duration, period=sim.dt)
    for k in range(0, len(ours.t), 37):  # the compiled law at the Python run's own states
        state = python.loop.robot.update(ours.q[k], ours.v[k])
        out = law(state, python.loop.trajectory.sample(float(ours.t[k])))
        scale = float(np.abs(ours.U[k]).max())
        np.testing.assert_allclose(out.U, ours.U[k], rtol=0, atol=1e-9 * scale)
        for term, name in zip(out.terms, ours.terms, strict=True):
            recorded = ours.terms[name][k]
            np.testing.assert_allclose(
                term, recorded, rtol=0, atol=1e-9 * max(float(np.abs(recorded).max()), 1.0)
            )
    compiled = build(load_scenario(path, overrides={**overrides, "plant.law": "compiled"}))
    theirs = run_simulation(compiled)  # [plant] law = "compiled", through the run
    assert theirs.status == COMPLETED
    np.testing.assert_allclose(theirs.U, ours.U, rtol=0, atol=1e-9 * float(np.abs(ours.U).max()))
    np.testing.assert_allclose(theirs.q, ours.q, rtol=0, atol=1e-9)


def test_a_law_without_a_compiled_form_is_refused_in_one_line() -> None:
    """The monitor's law does not run on symbols (yet): one line naming it."""
    setup = build(load_scenario(ROOT / "examples" / "monitor" / "monitor_step.toml"))
    with pytest.raises(PinforceError, match=r"\(Observed\) did not run on CasADi symbols"):
        CompiledLaw(setup.loop.controller, setup.loop.robot, setup.loop.trajectory.sample(0.0))
