"""Section 4 end to end: the paper's scenario under both environments.

Measured with dt = 5e-4 s (RK4), printed by each test; the bounds are a little looser.
"""

from __future__ import annotations

import numpy as np
import pytest

import pinforce
from helpers import PAPER

# environment: (rms, max, final error [m], max |U| [N·m]) bounds; measured 18.5/34.6/22.9 mm, 62.1 N·m
# against the wall and 19.3/34.4/28.3 mm, 67.4 N·m under model (7).
BOUNDS = {"wall": (0.021, 0.038, 0.026, 70.0), "paper-model": (0.022, 0.038, 0.032, 75.0)}


@pytest.fixture(scope="module")
def runs() -> dict[str, tuple[pinforce.Setup, pinforce.Result]]:
    out = {}
    for environment in BOUNDS:
        setup = pinforce.build(pinforce.load_scenario(PAPER, environment=environment))
        out[environment] = (setup, pinforce.run_simulation(setup))
    return out


@pytest.fixture(params=sorted(BOUNDS))
def run(request, runs) -> tuple[pinforce.Setup, pinforce.Result]:
    return runs[request.param]


def test_path_follows_the_half_circle(run) -> None:
    _setup, res = run
    s = res.summary()
    print(
        f"{s['environment']}: error rms {s['rms_error_m'] * 1e3:.2f} mm, "
        f"max {s['max_error_m'] * 1e3:.2f} mm, "
        f"final {s['final_error_m'] * 1e3:.2f} mm; max |U| {s['max_abs_torque_nm']:.2f} N·m; "
        f"max |F| {s['max_force_n']:.2f} N, rms {s['rms_force_n']:.2f} N"
    )
    rms, worst, final, torque = BOUNDS[s["environment"]]
    assert res.status == "completed" and len(res.t) == 3001
    assert s["rms_error_m"] < rms and s["max_error_m"] < worst and s["final_error_m"] < final
    assert s["max_abs_torque_nm"] < torque
    # Rest to rest over the half circle: from angle 0 to angle π, over the top.
    angle = np.unwrap(np.arctan2(res.X[:, 1], res.X[:, 0]))
    assert angle[0] == pytest.approx(0.0, abs=0.02) and angle[-1] == pytest.approx(np.pi, abs=0.05)
    assert res.X[:, 1].max() > 0.74


def test_torques_are_smooth(run) -> None:
    """A continuous law changes by |dU/dt|·dt per step: the jumps halve when dt halves.

    The steepest slope measured is about 7,200 N·m/s (at t = 0 against the wall, when
    the wall first pushes, and at t = 1 s when Ẍd of the time law jumps), so at
    dt = 5e-4 s no step may change U by more than 4 N·m (6 % of the torque range).
    A switching law, sign(σ) alone, would jump by the same amount whatever dt.
    """
    setup, res = run
    jump = np.abs(np.diff(res.U, axis=0)).max()
    assert setup.scenario.simulation.dt == 5e-4
    environment = setup.scenario.environment.name
    finer = pinforce.run_simulation(
        pinforce.build(
            pinforce.load_scenario(PAPER, environment=environment, overrides={"simulation.dt": 2.5e-4})
        )
    )
    assert finer.dt == 2.5e-4 and finer.status == "completed"
    jump_fine = np.abs(np.diff(finer.U, axis=0)).max()
    print(
        f"largest step-to-step torque change: {jump:.3f} N·m at dt = 5e-4 s, {jump_fine:.3f} N·m at 2.5e-4 s"
    )
    assert jump < 4.0
    assert jump / jump_fine > 1.6


def test_wall_force_is_zero_without_penetration_and_spring_like_in_contact(runs) -> None:
    setup, res = runs["wall"]
    wall = setup.environment
    assert isinstance(wall, pinforce.CircularWall)
    depth = wall.penetration(res.X)
    np.testing.assert_array_equal(depth, [wall.penetration(x)[0] for x in res.X])
    force = res.force_magnitude
    assert np.all(force[depth <= 0.0] == 0.0)
    print(f"penetration {depth.min() * 1e3:.1f} to {depth.max() * 1e3:.1f} mm; final force {force[-1]:.2f} N")
    assert depth.min() > 0.01  # the 5 cm depth keeps contact over the whole run
    k_n = np.array([wall.normal_stiffness(x) for x in res.X])
    # Once the motion is over (t > 1.2 s) the force is the spring's, kₙ δ, up to the small damping term.
    settled = res.t > 1.2
    np.testing.assert_allclose(force[settled], (k_n * depth)[settled], rtol=0.1)
