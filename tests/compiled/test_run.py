"""The compiled run equals the Python path's: X(t) to 1e-9 m on every shipped scenario it supports,
and under each integrator, hold, law and environment it compiles; cut at the same sample on divergence."""

from __future__ import annotations

import numpy as np
import pytest
import tomllib

import pinforce
from helpers import PAPER, ROOT
from pinforce.compiled.run import CompiledRun, unsupported
from pinforce.scenario.run import explain_divergence

# pinforce's plant's (a MuJoCo variant's law compiled on its plant: tests/plants/test_compiled_law.py)
SHIPPED = [
    *sorted(
        p
        for p in (ROOT / "examples" / "scenarios").glob("*.toml")
        if tomllib.loads(p.read_text()).get("plant", {}).get("type", "pinforce") == "pinforce"
    ),
    ROOT / "examples" / "plugins" / "joint_pd_on_ball.toml",  # a plug-in law with a state, and a wall
]
VARIANTS = {
    "euler": {"simulation.integrator": "euler"},
    "held": {"simulation.control_period": 2e-3, "simulation.duration": 0.4},
    "paper-model-pd": {
        "environment.type": "paper-model",
        "controller.type": "pd",
        "simulation.duration": 0.5,
    },
    "sliding-mode": {"controller.type": "sliding-mode", "simulation.duration": 0.6},
    "sliding-mode-layer": {
        "controller.type": "sliding-mode",
        "controller.boundary_layer": 0.05,
        "simulation.integrator": "euler",
    },
    "saturated": {"uncertainty.torque_limit": 40.0, "simulation.duration": 0.4},
    "model-error": {"uncertainty.mass_scale": 1.2, "simulation.duration": 0.4},
    "delayed-saturated": {  # the delay line a state of the loop, across control periods
        "uncertainty.delay_steps": 1,
        "uncertainty.torque_limit": 40.0,
        "simulation.control_period": 1e-3,
        "simulation.duration": 0.6,
    },
    "impedance": {"controller.type": "impedance", "simulation.duration": 0.5},  # M⁻¹ Jᵀ, H, J̇q̇
    "force-position": {"controller.type": "force-position", "simulation.duration": 0.5},  # the wall's normal
    "noisy": {  # the draws the generator's own, computed ahead, one per control period
        "uncertainty.noise_q": 1e-4,
        "uncertainty.noise_v": 1e-3,
        "simulation.control_period": 1e-3,
        "simulation.duration": 0.6,
    },
    "noisy-delayed-model-error": {
        "uncertainty.noise_q": 1e-4,
        "uncertainty.delay_steps": 1,
        "uncertainty.mass_scale": 1.1,
        "simulation.control_period": 1e-3,
        "simulation.duration": 0.6,
    },
}


def _compare(setup: pinforce.Setup) -> float:
    run = CompiledRun.from_setup(setup)
    compiled = run.run(setup.controller, setup.environment, setup.q0, setup.lyapunov)
    explain_divergence(compiled, setup)  # as run_simulation, and a compiled sweep, say it
    python = pinforce.run_simulation(setup)
    assert (compiled.status, compiled.message) == (python.status, python.message)
    got, expected = compiled.arrays(), python.arrays()
    assert set(got) == set(expected)
    for name, array in expected.items():
        assert got[name].shape == array.shape, name
        scale = max(1.0, float(np.abs(array).max()))
        np.testing.assert_allclose(got[name], array, rtol=0.0, atol=1e-9 * scale, err_msg=name)
    return float(np.abs(compiled.X - python.X).max())


@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: p.stem)
def test_every_shipped_scenario_runs_compiled_as_in_python(path) -> None:
    setup = pinforce.build(pinforce.load_scenario(path))
    assert unsupported(setup.loop) == ""
    dx = _compare(setup)
    print(f"{path.stem}: max |dX| = {dx:.2e} m")
    assert dx <= 1e-9


@pytest.mark.parametrize(
    ("path", "reason"), [("monitor/monitor_step.toml", "(Observed) did not run on CasADi symbols")]
)
def test_the_other_shipped_scenarios_take_the_python_path(path: str, reason: str) -> None:
    """As docs/performance.md says: the monitor."""
    setup = pinforce.build(pinforce.load_scenario(ROOT / "examples" / path))
    assert reason in unsupported(setup.loop)


@pytest.mark.parametrize(
    ("overrides", "reason"),
    [
        (
            {"passivity.enabled": True, "simulation.control_period": 1e-3},
            "(Observed) did not run on CasADi symbols",
        )
    ],
)
def test_a_run_without_a_compiled_form_is_refused_naming_what(overrides, reason) -> None:
    setup = pinforce.build(pinforce.load_scenario(PAPER, overrides=overrides), allow_unstable=True)
    assert reason in unsupported(setup.loop)
    with pytest.raises(pinforce.PinforceError, match="cannot compile this run"):
        CompiledRun.from_setup(setup)


@pytest.mark.parametrize("name", list(VARIANTS))
def test_each_integrator_hold_law_and_environment_runs_as_in_python(name: str) -> None:
    setup = pinforce.build(pinforce.load_scenario(PAPER, overrides=VARIANTS[name]), allow_unstable=True)
    assert _compare(setup) <= 1e-9


def test_a_diverging_run_is_cut_where_python_cuts_it() -> None:
    overrides = {"environment.type": "paper-model", "controller.Kv": 2.0, "controller.Kp": 50.0}
    overrides.update({"controller.K": 0.0, "environment.delta_Ke": 3000.0, "simulation.duration": 1.0})
    overrides["simulation.max_joint_speed"] = 5.0
    setup = pinforce.build(pinforce.load_scenario(PAPER, overrides=overrides), allow_unstable=True)
    _compare(setup)
    result = CompiledRun.from_setup(setup).run(setup.controller, setup.environment, setup.q0)
    assert result.status == "diverged" and result.steps < 1999 and result.V is None


def test_other_gains_and_stiffness_reuse_the_compiled_code(compile_cache) -> None:
    setup = pinforce.build(pinforce.load_scenario(PAPER, overrides={"simulation.duration": 0.3}))
    run = CompiledRun.from_setup(setup)
    libraries = set(compile_cache.glob("*.so"))
    other = pinforce.build(
        pinforce.load_scenario(
            PAPER,
            overrides={
                "simulation.duration": 0.3,
                "controller.Kp": [400.0, 600.0],
                "environment.delta_Ke": 80.0,
            },
        )
    )
    CompiledRun.from_setup(other)
    assert set(compile_cache.glob("*.so")) == libraries  # the same code: nothing compiled
    result = run.run(other.controller, other.environment, other.q0, other.lyapunov)
    np.testing.assert_allclose(result.X, pinforce.run_simulation(other).X, rtol=0.0, atol=1e-9)


class TaskDamping(pinforce.Controller):
    """A plug-in written with operations that work on numpy arrays and CasADi symbols alike."""

    TERMS = (pinforce.Term("U_task", "N·m", "Jᵀ[Kp e + Kv ė]"),)

    def __init__(self, Kp: np.ndarray, Kv: np.ndarray) -> None:
        self.Kp, self.Kv = Kp, Kv

    def compute(self, state, ref):
        U = state.J.T @ (self.Kp @ (ref.Xd - state.X) + self.Kv @ (ref.Xd_dot - state.Xdot))
        return pinforce.ControlOutput(U + state.G, (U,))


def test_a_plug_in_runs_compiled_as_in_python_with_its_gains_as_parameters(compile_cache) -> None:
    setup = pinforce.build(pinforce.load_scenario(PAPER, overrides={"simulation.duration": 0.3}))
    law = TaskDamping(np.diag([300.0, 500.0]), np.diag([200.0, 350.0]))
    loop = pinforce.ClosedLoop(setup.robot, law, setup.environment, setup.loop.trajectory)
    compiled = CompiledRun(loop, duration=0.3, dt=5e-4).run(law, setup.environment, setup.q0)
    python = pinforce.simulate(loop, setup.q0, duration=0.3, dt=5e-4)
    np.testing.assert_allclose(compiled.X, python.X, rtol=0.0, atol=1e-9)
    np.testing.assert_allclose(compiled.terms["U_task"], python.terms["U_task"], rtol=0.0, atol=1e-8)
    libraries = set(compile_cache.glob("*.so"))
    stiffer = TaskDamping(np.diag([900.0, 700.0]), np.diag([250.0, 300.0]))
    loop = pinforce.ClosedLoop(setup.robot, stiffer, setup.environment, setup.loop.trajectory)
    again = CompiledRun(loop, duration=0.3, dt=5e-4)
    assert set(compile_cache.glob("*.so")) == libraries  # its gains are inputs: nothing compiled
    python = pinforce.simulate(loop, setup.q0, duration=0.3, dt=5e-4)
    np.testing.assert_allclose(again.run(stiffer, setup.environment, setup.q0).X, python.X, atol=1e-9)


def test_a_plug_in_that_reads_a_float_off_a_value_is_refused_with_its_reason() -> None:
    class Floats(TaskDamping):
        def compute(self, state, ref):
            return pinforce.ControlOutput(state.G * float(ref.Xd[0]))

    setup = pinforce.build(pinforce.load_scenario(PAPER, overrides={"simulation.duration": 0.1}))
    law = Floats(np.eye(2), np.eye(2))
    loop = pinforce.ClosedLoop(setup.robot, law, setup.environment, setup.loop.trajectory)
    with pytest.raises(pinforce.PinforceError, match="on CasADi symbols"):
        CompiledRun(loop, duration=0.1, dt=5e-4)


def test_without_a_compiler_the_run_is_the_same_in_the_interpreter(monkeypatch, tmp_path, capsys) -> None:
    from pinforce.compiled import cache, codegen

    monkeypatch.setenv("PINFORCE_CACHE_DIR", str(tmp_path))
    monkeypatch.setattr(codegen, "compiler", lambda: None)
    monkeypatch.setattr(cache, "_notified", set())
    setup = pinforce.build(pinforce.load_scenario(PAPER, overrides={"simulation.duration": 0.2}))
    result = CompiledRun.from_setup(setup).run(setup.controller, setup.environment, setup.q0, setup.lyapunov)
    assert "no C compiler found" in capsys.readouterr().err and not list(tmp_path.iterdir())
    np.testing.assert_allclose(result.X, pinforce.run_simulation(setup).X, rtol=0.0, atol=1e-9)


def test_a_plug_in_environment_written_with_ops_compiles_with_its_numbers_as_parameters() -> None:
    """examples/plugins/ball.py under PD: no opting in, the same run as on the Python path."""
    overrides = {"controller.type": "pd", "controller.Kp": [300.0, 300.0], "controller.Kv": [30.0, 30.0]}
    overrides["simulation.duration"] = 0.5
    path = ROOT / "examples" / "plugins" / "joint_pd_on_ball.toml"
    setup = pinforce.build(pinforce.load_scenario(path, overrides=overrides), allow_unstable=True)
    assert unsupported(setup.loop) == ""
    assert {"Ke", "delta_Ke", "damping"} <= set(setup.environment.parameters())
    assert _compare(setup) <= 1e-9
