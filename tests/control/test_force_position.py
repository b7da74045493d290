"""Parallel force/position control: the wall force settles at the setpoint, whatever ΔKe."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import pinforce
from helpers import ulps
from pinforce.schema import check_table
from pinforce.world.trajectories.base import Reference

SEED = np.array([0.5, -1.0, -0.5])


def _gains(Fd: float = 5.0) -> pinforce.ForcePositionGains:
    return pinforce.ForcePositionGains.from_values(2, [300, 500], [200, 350], Fd, 9.0, 100.0)


@pytest.mark.parametrize("delta_Ke", [0.0, 200.0])
def test_settles_at_its_force_setpoint_on_the_wall(robot, delta_Ke: float) -> None:
    wall = pinforce.CircularWall([0, 0], 0.76, [100, 100], delta_Ke, damping=5.0)
    target = np.array([0.76 * np.cos(1.2), 0.76 * np.sin(1.2)])  # on the surface
    ctrl = pinforce.ForcePositionController(_gains(), wall)
    loop = pinforce.ClosedLoop(robot, ctrl, wall, pinforce.FixedPoint(target))
    q0 = pinforce.solve_position_ik(robot, 0.98 * target, SEED)  # 1.5 cm off the wall
    res = pinforce.simulate(loop, q0, duration=1.5, dt=5e-4)
    force = np.linalg.norm(res.F[-1])
    n = res.X[-1] / np.linalg.norm(res.X[-1])
    tangential = abs(n[0] * target[1] - n[1] * target[0])
    print(
        f"dKe = {delta_Ke}: final |F| = {force:.4f} N (setpoint 5), "
        f"tangential error {1e3 * tangential:.3f} mm "
        "(the tangential PD settles slowly, Kp / Kv ≈ 1.5 1/s)"
    )
    assert res.status == "completed"
    assert force == pytest.approx(5.0, rel=2e-3)


@pytest.mark.parametrize("delta_Ke", [0.0, 400.0])
def test_settles_at_its_force_setpoint_on_a_plane_wall(robot, delta_Ke: float) -> None:
    table = pinforce.PlaneWall([0.0, 0.3], [0.0, 1.0], [100, 100], delta_Ke, damping=5.0)  # below z = 0.3
    target = np.array([0.6, 0.3])  # on the surface
    ctrl = pinforce.ForcePositionController(_gains(), table)  # pushes along -z
    loop = pinforce.ClosedLoop(robot, ctrl, table, pinforce.FixedPoint(target))
    q0 = pinforce.solve_position_ik(robot, target + np.array([0.0, 0.015]), SEED)  # 1.5 cm above it
    res = pinforce.simulate(loop, q0, duration=1.5, dt=5e-4)
    print(
        f"dKe = {delta_Ke}: final F = {res.F[-1].round(4).tolist()} N (setpoint 5 along -z), "
        f"x error {1e3 * abs(res.X[-1, 0] - target[0]):.3f} mm"
    )
    assert res.status == "completed"
    np.testing.assert_allclose(res.F[-1], [0.0, -5.0], atol=1e-2)


def _terms(ctrl: pinforce.Controller, out: pinforce.ControlOutput) -> dict:
    return dict(zip([t.name for t in ctrl.terms], out.terms, strict=True))


def test_without_contact_it_pushes_along_the_normal(robot) -> None:
    wall = pinforce.CircularWall([0, 0], 0.9, 100, 0, damping=5.0)
    ctrl = pinforce.ForcePositionController(_gains(), wall)
    s = robot.update(np.array([0.8, -1.1, -0.6]), np.zeros(3))
    out = ctrl.compute(s, Reference(s.X.copy(), np.zeros(2), np.zeros(2)))
    terms = _terms(ctrl, out)
    n = s.X / np.linalg.norm(s.X)
    np.testing.assert_allclose(ctrl.push_direction(s.X), n, atol=ulps(n))  # radially out, into the solid
    np.testing.assert_allclose(terms["U_force"], s.J.T @ (n * 5.0 * 10.0), atol=1e-12)  # Fd (1 + kf)
    assert not terms["U_motion"].any()
    assert terms["force_error"] == -5.0  # no contact: f = 0
    np.testing.assert_allclose(out.U, terms["U_motion"] + terms["U_force"] + s.G, atol=1e-12)
    assert ctrl.force_target() == 5.0


def test_a_plane_wall_is_pushed_along_minus_its_normal() -> None:
    table = pinforce.PlaneWall([0.0, 0.3], [0.0, 2.0], 100.0, 0.0)
    ctrl = pinforce.ForcePositionController(_gains(), table)
    for X in ([0.6, 0.3], [-0.2, 0.5], [0.1, 0.1]):
        np.testing.assert_array_equal(ctrl.push_direction(np.array(X)), [0.0, -1.0])


def _context(robot, environment: pinforce.Environment) -> pinforce.ControllerContext:
    trajectory = pinforce.FixedPoint([0.6, 0.3])
    return pinforce.ControllerContext(robot, Path("."), trajectory, environment, robot, np.zeros(3))


def test_gains_are_validated(robot) -> None:
    with pytest.raises(pinforce.InvalidGain, match="force_setpoint"):
        _gains(0.0)
    with pytest.raises(pinforce.InvalidGain, match="3-dimensional but the gains are for p = 2"):
        pinforce.ForcePositionController(_gains(), pinforce.FreeSpace(3))
    params = check_table(pinforce.ForcePositionController.KEYS, {"Kp": 300, "Kv": 200}, "controller")
    with pytest.raises(pinforce.PinforceError, match=r"needs a surface to press on.*'free space' has none"):
        pinforce.ForcePositionController.from_params(params, _context(robot, pinforce.FreeSpace(2)))
    table = pinforce.PlaneWall([0.0, 0.3], [0.0, 1.0], 100.0, 0.0)
    built = pinforce.ForcePositionController.from_params(params, _context(robot, table))
    assert built.environment is table and built.gains.force_setpoint == 5.0
