"""Each compiled form gives what its Python type computes, at random states (no compiler needed)."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

import pinforce
from pinforce.compiled.forms import controller_form, environment_form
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


@pytest.mark.parametrize(
    "law", _laws(), ids=lambda c: f"{c.title} {getattr(getattr(c, 'gains', None), 'boundary_layer', '')}"
)
def test_a_laws_form_is_its_compute(law: pinforce.Controller) -> None:
    form = controller_form(law)
    assert form is not None
    values = form.pack(law)
    rng = np.random.default_rng(1)
    for _ in range(5):
        state, ref = _state(rng)
        expected = law.compute(state, ref)
        symbols = KinematicState(
            *(
                ca.SX.sym(name, *np.shape(x) or (1,))
                for name, x in zip(state._fields[:6], state[:6], strict=True)
            )
        )
        Xd, Xd_dot = ca.SX.sym("Xd", P), ca.SX.sym("Xd_dot", P)
        Ps = ca.SX.sym("P", len(values))
        got = form.build(Ps, symbols, Reference(Xd, Xd_dot, None), P, None)
        f = ca.Function("law", [*symbols[:6], Xd, Xd_dot, Ps], [got.U, *got.terms])
        out = f(*state[:6], ref.Xd, ref.Xd_dot, values)
        for value, want in zip(out, (expected.U, *expected.terms), strict=True):
            np.testing.assert_allclose(np.array(value).ravel(), np.ravel(want), rtol=1e-13, atol=1e-12)


@pytest.mark.parametrize("environment", _environments(), ids=lambda e: e.title)
def test_an_environments_form_is_its_force(environment: pinforce.Environment) -> None:
    form = environment_form(environment)
    assert form is not None
    values = form.pack(environment)
    X, Xdot, Xd, Ps = ca.SX.sym("X", P), ca.SX.sym("Xdot", P), ca.SX.sym("Xd", P), ca.SX.sym("P", len(values))
    f = ca.Function("force", [X, Xdot, Xd, Ps], [form.build(Ps, X, Xdot, Reference(Xd, None, None), P)])
    rng = np.random.default_rng(2)
    inside = 0
    for _ in range(40):
        state, ref = _state(rng)
        expected = environment.compute_force(state.X, state.Xdot, ref)
        inside += bool(np.any(expected))
        got = np.array(f(state.X, state.Xdot, ref.Xd, values)).ravel()
        np.testing.assert_allclose(got, expected, rtol=1e-13, atol=1e-12)
    assert inside > 0 or isinstance(environment, pinforce.FreeSpace)  # the contact branch was tried


def test_a_plug_in_opts_in_by_saying_its_compute_works_on_symbols() -> None:
    class Damped(pinforce.Controller):
        symbolic = True

        def compute(self, state, ref):
            return pinforce.ControlOutput(
                state.J.T @ (np.diag([5.0, 7.0]) @ (ref.Xd_dot - state.Xdot)) + state.G
            )

    class Opaque(Damped):
        symbolic = False

    assert controller_form(Opaque()) is None
    form = controller_form(Damped())
    assert form is not None and form.pack(Damped()).size == 0


def test_a_matrix_is_packed_row_by_row() -> None:
    from pinforce.compiled.forms import _mat

    A = np.array([[1.0, 2.0], [3.0, 4.0]])
    np.testing.assert_array_equal(
        np.array(ca.evalf(_mat(ca.SX(np.concatenate(([9.0], A.ravel()))), 1, 2))), A
    )
