"""One symbolic step is one step of the Python loop: Euler and RK4, continuous and held (interpreted)."""

from __future__ import annotations

import numpy as np
import pytest

import pinforce
from helpers import PAPER, ulps
from pinforce.compiled.loop import Layout, SymbolicLoop
from pinforce.compiled.run import packings
from pinforce.simulation.integrators import STEPPERS

DT = 1e-3


@pytest.mark.parametrize("integrator", ["euler", "rk4"])
@pytest.mark.parametrize("hold", [False, True])
def test_a_step_is_the_python_loops(integrator: str, hold: bool) -> None:
    setup = pinforce.build(pinforce.load_scenario(PAPER))
    loop, robot = setup.loop, setup.robot
    law, env = packings(loop)
    n, p = robot.n, robot.p
    layout = Layout(n, p, (n, n, 1), law.size, env.size, integrator == "rk4")
    assert (layout.state, layout.sample) == (2 * n + n + 2 * n + 1, 3 * n + 3 * p + 2 * n + 1 + 1)
    step = SymbolicLoop(robot, setup.controller, setup.environment, (law, env), layout, DT, hold).step()
    t = 0.3
    q, v = setup.q0 + 0.05, np.array([0.2, -0.4, 0.3])
    refs = [loop.trajectory.sample(t + s) for s in ((0.0, 0.5 * DT, DT) if layout.rk4 else (0.0,))]
    r = np.concatenate([[1.0], *[np.concatenate(ref[:3]) for ref in refs]])
    P = np.concatenate(
        (
            law.pack(setup.controller.parameters(), "law"),
            env.pack(setup.environment.parameters(), "environment"),
        )
    )
    held = np.zeros(layout.held)
    x_next, sample = (np.array(x).ravel() for x in step(np.concatenate((q, v, held)), r, P))
    first = loop.evaluate(t, q, v)
    q_next, v_next = STEPPERS[integrator](loop, t, q, v, DT, first, first.control if hold else None)
    np.testing.assert_allclose(x_next[:n], q_next, rtol=0.0, atol=ulps(q_next, n=64))
    np.testing.assert_allclose(x_next[n : 2 * n], v_next, rtol=0.0, atol=1e-11)
    control = first.control
    recorded = np.concatenate(
        (q, v, first.state.X, first.state.Xdot, control.U, first.F, *control.terms[:2], [control.terms[2]])
    )
    np.testing.assert_allclose(sample[:-1], recorded, rtol=0.0, atol=1e-11)
    assert sample[-1] == pytest.approx(robot.kinetic_energy(q, v), rel=1e-13)
    if hold:  # the command sampled now is carried in the state, and used while the flag is 0
        np.testing.assert_allclose(
            x_next[2 * n :], np.concatenate((control.U, *control.terms[:2], [control.terms[2]])), atol=1e-11
        )
        r[0] = 0.0
        kept = np.array(step(np.concatenate((q, v, np.ones(layout.held))), r, P)[1]).ravel()
        np.testing.assert_array_equal(kept[2 * n + 2 * p : 3 * n + 2 * p], np.ones(n))  # U is the held one


@pytest.mark.parametrize("hold", [False, True])
def test_rk4_calls_one_evaluation_so_its_code_is_not_four(monkeypatch, tmp_path, hold: bool) -> None:
    """From CALL_FROM joints on, the step calls :meth:`SymbolicLoop.stage` instead of inlining four
    evaluations: the C of an RK4 step is about the size of an Euler step's, as the compile time of a
    big arm needs (issue 22); below, the four are inlined (faster to run on a small arm)."""
    from pinforce.compiled import loop as loop_module
    from pinforce.compiled.codegen import source

    setup = pinforce.build(pinforce.load_scenario(PAPER))
    law, env = packings(setup.loop)
    n, p = setup.robot.n, setup.robot.p
    assert n < loop_module.CALL_FROM

    def ratio() -> float:
        sizes = []
        for rk4 in (False, True):
            layout = Layout(n, p, (n, n, 1), law.size, env.size, rk4)
            symbolic = SymbolicLoop(
                setup.robot, setup.controller, setup.environment, (law, env), layout, DT, hold
            )
            sizes.append(len(source(symbolic.step(), tmp_path)))
        return sizes[1] / sizes[0]

    assert ratio() > 1.8  # planar3: four evaluations inlined
    monkeypatch.setattr(loop_module, "CALL_FROM", n)
    assert ratio() < 1.3  # one evaluation, called
