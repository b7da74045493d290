"""Each built-in law and environment, on symbols through its own code, gives what it computes on numbers."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

import pinforce
from helpers import PAPER
from pinforce.compiled.run import unsupported
from pinforce.compiled.traced import Packing, Traced
from pinforce.control.sliding_mode import SlidingModeGains
from pinforce.robot.model import KinematicState
from pinforce.world.trajectories.base import Reference

N, P = 3, 2


def _laws() -> list[pinforce.Controller]:
    gains = pinforce.RobustGains.from_values(P, [[300, 20], [20, 500]], [200, 350], [10, 12], 30, [1, 0.5])
    sliding = [
        pinforce.SlidingModeController(
            SlidingModeGains.from_values(P, [300, 500], [200, 350], [10, 12], [[8, 1], [1, 6]], phi)
        )
        for phi in (0.0, 0.05)
    ]
    return [
        pinforce.RobustTrackingController(gains),
        pinforce.PDController([300, 500], [200, 350], P),
        *sliding,
    ]


def _environments() -> list[pinforce.Environment]:
    return [
        pinforce.PaperForceModel([[100, 10], [10, 100]], [20, 50], P),
        pinforce.CircularWall([0.0, 0.0], 0.5, [100, 150], [20, 50], damping=5.0, friction=0.3),
        pinforce.PlaneWall([0.0, 0.1], [0.2, 1.0], [1e3, 2e3], [0, 100], damping=8.0, friction=0.2),
        pinforce.FreeSpace(P),
    ]


def _state(rng: np.random.Generator) -> tuple[KinematicState, Reference]:
    X = rng.uniform(-0.7, 0.7, P)
    state = KinematicState(
        rng.normal(size=N),
        rng.normal(size=N),
        X,
        rng.normal(size=P),
        rng.normal(size=(P, N)),
        rng.normal(size=N),
    )
    return state, Reference(X + rng.normal(0, 0.05, P), rng.normal(size=P), np.zeros(P))


def _symbols(state: KinematicState) -> KinematicState:
    return KinematicState(
        *(ca.SX.sym(name, *np.shape(x)) for name, x in zip(state._fields[:6], state[:6], strict=True))
    )


@pytest.mark.parametrize(
    "law", _laws(), ids=lambda c: f"{c.title} {getattr(getattr(c, 'gains', None), 'boundary_layer', '')}"
)
def test_a_law_on_symbols_is_its_compute(law: pinforce.Controller) -> None:
    values = law.parameters()
    packing = Packing.of(values)
    assert {"gains.Kp", "Kp"} & set(packing.names)  # its gains are parameters, not constants of the code
    Ps = ca.SX.sym("P", packing.size)
    rng = np.random.default_rng(1)
    state, ref = _state(rng)
    symbols = _symbols(state)
    Xd, Xd_dot = ca.SX.sym("Xd", P), ca.SX.sym("Xd_dot", P)
    got = Traced().on(law, packing, Ps).compute(symbols, Reference(Xd, Xd_dot, None))
    f = ca.Function("law", [*symbols[:6], Xd, Xd_dot, Ps], [got.U, *got.terms])
    for _ in range(5):
        state, ref = _state(rng)
        expected = law.compute(state, ref)
        out = f(*state[:6], ref.Xd, ref.Xd_dot, packing.pack(values, "law"))
        for value, want in zip(out, (expected.U, *expected.terms), strict=True):
            np.testing.assert_allclose(np.array(value).ravel(), np.ravel(want), rtol=1e-13, atol=1e-12)


@pytest.mark.parametrize("environment", _environments(), ids=lambda e: e.title)
def test_an_environment_on_symbols_is_its_force(environment: pinforce.Environment) -> None:
    values = environment.parameters()
    packing = Packing.of(values)
    X, Xdot, Xd, Ps = (
        ca.SX.sym("X", P),
        ca.SX.sym("Xdot", P),
        ca.SX.sym("Xd", P),
        ca.SX.sym("P", packing.size),
    )
    traced = Traced().on(environment, packing, Ps)
    f = ca.Function("force", [X, Xdot, Xd, Ps], [traced.compute_force(X, Xdot, Reference(Xd, None, None))])
    rng = np.random.default_rng(2)
    inside = 0
    for _ in range(40):
        state, ref = _state(rng)
        expected = environment.compute_force(state.X, state.Xdot, ref)
        inside += bool(np.any(expected))
        got = np.array(f(state.X, state.Xdot, ref.Xd, packing.pack(values, "environment"))).ravel()
        np.testing.assert_allclose(got, expected, rtol=1e-13, atol=1e-12)
    assert inside > 0 or isinstance(environment, pinforce.FreeSpace)  # the contact branch was tried


def test_a_matrix_is_packed_column_by_column_as_casadi_reads_it() -> None:
    A = np.array([[1.0, 2.0], [3.0, 4.0]])
    packing = Packing.of({"k": np.asarray(9.0), "A": A, "c": np.array([5.0, 6.0])})
    P = packing.pack({"k": np.asarray(9.0), "A": A, "c": np.array([5.0, 6.0])}, "law")
    symbols = packing.symbols(ca.DM(P))
    np.testing.assert_array_equal(np.array(symbols["A"]), A)
    np.testing.assert_array_equal(np.array(symbols["c"]).ravel(), [5.0, 6.0])
    assert float(symbols["k"]) == 9.0
    with pytest.raises(pinforce.PinforceError, match="differ from those it was compiled for"):
        packing.pack({"k": np.asarray(9.0), "A": A, "c": np.zeros(3)}, "law")


def test_a_law_that_branches_on_a_value_is_named_and_not_compiled() -> None:
    class Branchy(pinforce.Controller):
        def __init__(self) -> None:
            self.gain = 3.0

        def compute(self, state, ref):
            e = ref.Xd - state.X
            U = state.J.T @ (self.gain * e) if e[0] > 0 else state.J.T @ e  # `if` on a symbol
            return pinforce.ControlOutput(U + state.G)

    setup = pinforce.build(pinforce.load_scenario(PAPER))
    loop = pinforce.ClosedLoop(setup.robot, Branchy(), setup.environment, setup.loop.trajectory)
    assert "did not run on CasADi symbols" in unsupported(loop)
    assert unsupported(setup.loop) == ""
