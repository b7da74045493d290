"""The orientation error on SO(3) and its rate, against finite differences on the manifold."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from helpers import ulps
from pinforce.robot.orientation import (
    angle,
    desired_frames,
    orientation_error,
    orientation_error_jacobian,
    orientation_error_rate,
    tool_down,
)


def _random_rotation(rng: np.random.Generator, scale: float = np.pi) -> np.ndarray:
    return np.asarray(pin.exp3(rng.uniform(-1.0, 1.0, 3) * scale / np.sqrt(3.0)))


def test_the_error_is_the_rotation_from_the_tool_to_the_target() -> None:
    rng = np.random.default_rng(0)
    for _ in range(20):
        R, R_d = _random_rotation(rng), _random_rotation(rng)
        e = orientation_error(R_d, R)
        np.testing.assert_allclose(pin.exp3(e) @ R, R_d, atol=1e-12)
        assert np.linalg.norm(e) == pytest.approx(angle(R_d, R), abs=1e-9)


def test_desired_frames_undo_the_error() -> None:
    """(Xd, R_d) back from e_R = log(R_d Rᵀ) and the tool's frames, sample by sample."""
    rng = np.random.default_rng(1)
    R_d = np.array([_random_rotation(rng) for _ in range(8)])
    tools = np.tile(np.eye(4), (8, 1, 1))
    tools[:, :3, :3] = [_random_rotation(rng) for _ in range(8)]
    tools[:, :3, 3] = rng.normal(size=(8, 3))
    Xd = rng.normal(size=(8, 3))
    errors = np.array([orientation_error(a, tool[:3, :3]) for a, tool in zip(R_d, tools, strict=True)])
    frames = desired_frames(errors, tools, Xd)
    assert frames.shape == (8, 4, 4)
    np.testing.assert_allclose(frames[:, :3, :3], R_d, atol=1e-12)
    np.testing.assert_array_equal(frames[:, :3, 3], Xd)
    np.testing.assert_array_equal(frames[:, 3], np.tile([0.0, 0.0, 0.0, 1.0], (8, 1)))


def test_the_rate_is_the_derivative_along_both_motions() -> None:
    """ė_R against a central difference of e_R as R and R_d turn at ω and ω_d (world frame)."""
    rng = np.random.default_rng(1)
    h = 1e-6
    for _ in range(20):
        R, R_d = _random_rotation(rng), _random_rotation(rng, 2.5)
        omega, omega_d = rng.normal(size=3), rng.normal(size=3)

        after = orientation_error(pin.exp3(h * omega_d) @ R_d, pin.exp3(h * omega) @ R)
        before = orientation_error(pin.exp3(-h * omega_d) @ R_d, pin.exp3(-h * omega) @ R)
        fd = (after - before) / (2 * h)
        np.testing.assert_allclose(orientation_error_rate(R_d, R, omega_d, omega), fd, atol=1e-7)


def test_at_a_small_error_the_rate_is_the_difference_of_angular_velocities() -> None:
    R = _random_rotation(np.random.default_rng(2))
    omega, omega_d = np.array([0.3, -0.2, 0.5]), np.array([-0.1, 0.4, 0.2])
    np.testing.assert_allclose(orientation_error_rate(R, R, omega_d, omega), omega_d - omega, atol=1e-12)


def test_tool_down_points_the_tool_z_axis_down_and_tilts_about_a_horizontal_axis() -> None:
    np.testing.assert_allclose(tool_down()[:, 2], [0.0, 0.0, -1.0], atol=ulps(1.0))
    tilted = tool_down(20.0, (0.0, 1.0, 0.0))
    assert angle(tilted, tool_down()) == pytest.approx(np.radians(20.0))
    assert np.degrees(np.arccos(-tilted[2, 2])) == pytest.approx(20.0)
    with pytest.raises(ValueError, match="horizontal"):
        tool_down(10.0, (0.0, 0.0, 1.0))


def _rotation(robot, q: np.ndarray) -> np.ndarray:
    pin.framesForwardKinematics(robot.model, robot.data, q)
    return robot.data.oMf[robot.frame_id].rotation.copy()


@pytest.mark.parametrize("name", ["ur5", "panda"])
def test_the_error_jacobian_is_its_derivative_on_the_manifold_at_random_configurations(name: str) -> None:
    """∂e_R/∂q against central differences q ⊕ ±h eᵢ (``pin.integrate``)."""
    from pinforce.robot.catalog import load_arm

    robot = load_arm(name, "", "xyz")
    model, rng, h = robot.model, np.random.default_rng(4), 1e-6
    pin.seed(4)  # pin.randomConfiguration's generator: the same configurations whatever ran before
    tested = 0
    while tested < 5:
        q, R_d = pin.randomConfiguration(model), _random_rotation(rng, 2.5)
        if np.linalg.norm(pin.log3(R_d @ _rotation(robot, q).T)) > np.pi - 0.1:
            continue  # log's branch cut at π: e_R jumps there, and differences across it mean nothing
        tested += 1
        J_omega = pin.computeFrameJacobian(model, robot.data, q, robot.frame_id, pin.LOCAL_WORLD_ALIGNED)[3:]
        J = orientation_error_jacobian(R_d, _rotation(robot, q), J_omega)
        fd = np.empty_like(J)
        for i in range(model.nv):
            step = np.zeros(model.nv)
            step[i] = h
            plus = orientation_error(R_d, _rotation(robot, pin.integrate(model, q, step)))
            minus = orientation_error(R_d, _rotation(robot, pin.integrate(model, q, -step)))
            fd[:, i] = (plus - minus) / (2 * h)
        np.testing.assert_allclose(J, fd, atol=1e-6)
