"""Robot model: Jacobians against finite differences, dynamics against a closed-form
Lagrangian derivation of a planar 3R arm, and clear errors for bad frames and task axes."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import pinforce
from helpers import PLANAR3, random_configurations, ulps

G0 = 9.81


def test_task_jacobian_matches_finite_differences(robot: pinforce.Robot) -> None:
    eps = 1e-7
    for q in random_configurations(20, robot.n):
        J = robot.jacobian(q)
        J_fd = np.zeros_like(J)
        for i in range(robot.n):
            dq = np.zeros(robot.n)
            dq[i] = eps
            q_plus = pin.integrate(robot.model, q, dq)
            q_minus = pin.integrate(robot.model, q, -dq)
            J_fd[:, i] = (robot.position(q_plus) - robot.position(q_minus)) / (2 * eps)
        np.testing.assert_allclose(J, J_fd, atol=1e-8)


def test_update_is_one_consistent_kinematics_pass(robot: pinforce.Robot) -> None:
    rng = np.random.default_rng(1)
    for q in random_configurations(5, robot.n, seed=2):
        v = rng.normal(size=robot.n)
        s = robot.update(q, v)
        np.testing.assert_allclose(s.X, robot.position(q), atol=ulps(s.X, n=64))
        np.testing.assert_allclose(s.J, robot.jacobian(q), atol=ulps(s.J, n=64))
        np.testing.assert_allclose(s.Xdot, robot.jacobian(q) @ v, atol=ulps(s.J, v, n=64))
        np.testing.assert_allclose(s.G, robot.gravity(q), atol=1e-12)


def _planar3_parameters(urdf: Path) -> dict[str, np.ndarray]:
    """Link lengths, masses, COM offsets and inertias about the joint axis, read from the URDF text."""
    root = ET.parse(urdf).getroot()
    joints = {j.get("name"): j for j in root.iter("joint")}
    links = {link.get("name"): link for link in root.iter("link")}
    lengths = [
        float(joints[name].find("origin").get("xyz").split()[0]) for name in ("elbow", "wrist", "tip_joint")
    ]
    masses, coms, inertias = [], [], []
    for name in ("link1", "link2", "link3"):
        inertial = links[name].find("inertial")
        masses.append(float(inertial.find("mass").get("value")))
        coms.append(float(inertial.find("origin").get("xyz").split()[0]))
        inertias.append(float(inertial.find("inertia").get("iyy")))  # joint axes are -y
    return {k: np.array(v) for k, v in dict(a=lengths, m=masses, r=coms, I=inertias).items()}


def _lagrangian_model(P: dict[str, np.ndarray], q: np.ndarray, v: np.ndarray):
    """M(q), Coriolis/centrifugal H(q, q̇) and G(q) of a planar 3R arm in a vertical plane.

    Absolute link angles φ_i = q_1 + ... + q_i; COM of link i at
    Σ_{j<i} a_j u(φ_j) + r_i u(φ_i), u(φ) = (cos φ, sin φ), height along the
    second coordinate. M from the kinetic energy, H from the Christoffel symbols
    of M (its derivatives written out by hand), G from the potential energy.
    """
    a1, a2 = P["a"][0], P["a"][1]
    m1, m2, m3 = P["m"]
    r1, r2, r3 = P["r"]
    I1, I2, I3 = P["I"]
    c2, c3, c23 = np.cos(q[1]), np.cos(q[2]), np.cos(q[1] + q[2])
    s2, s3, s23 = np.sin(q[1]), np.sin(q[2]), np.sin(q[1] + q[2])
    M = np.zeros((3, 3))
    M[0, 0] = (
        I1
        + I2
        + I3
        + m1 * r1**2
        + m2 * (a1**2 + r2**2 + 2 * a1 * r2 * c2)
        + m3 * (a1**2 + a2**2 + r3**2 + 2 * a1 * a2 * c2 + 2 * a1 * r3 * c23 + 2 * a2 * r3 * c3)
    )
    M[0, 1] = (
        I2
        + I3
        + m2 * (r2**2 + a1 * r2 * c2)
        + m3 * (a2**2 + r3**2 + a1 * a2 * c2 + a1 * r3 * c23 + 2 * a2 * r3 * c3)
    )
    M[0, 2] = I3 + m3 * (r3**2 + a1 * r3 * c23 + a2 * r3 * c3)
    M[1, 1] = I2 + I3 + m2 * r2**2 + m3 * (a2**2 + r3**2 + 2 * a2 * r3 * c3)
    M[1, 2] = I3 + m3 * (r3**2 + a2 * r3 * c3)
    M[2, 2] = I3 + m3 * r3**2
    M = np.triu(M) + np.triu(M, 1).T
    # dM[k] = ∂M/∂q_k; M does not depend on q_1.
    dM = np.zeros((3, 3, 3))
    d2 = np.zeros((3, 3))
    d2[0, 0] = -2 * m2 * a1 * r2 * s2 - m3 * (2 * a1 * a2 * s2 + 2 * a1 * r3 * s23)
    d2[0, 1] = -m2 * a1 * r2 * s2 - m3 * (a1 * a2 * s2 + a1 * r3 * s23)
    d2[0, 2] = -m3 * a1 * r3 * s23
    d3 = np.zeros((3, 3))
    d3[0, 0] = -m3 * (2 * a1 * r3 * s23 + 2 * a2 * r3 * s3)
    d3[0, 1] = -m3 * (a1 * r3 * s23 + 2 * a2 * r3 * s3)
    d3[0, 2] = -m3 * (a1 * r3 * s23 + a2 * r3 * s3)
    d3[1, 1] = -2 * m3 * a2 * r3 * s3
    d3[1, 2] = -m3 * a2 * r3 * s3
    dM[1] = np.triu(d2) + np.triu(d2, 1).T
    dM[2] = np.triu(d3) + np.triu(d3, 1).T
    H = np.zeros(3)
    for i in range(3):
        for j in range(3):
            for k in range(3):
                christoffel = 0.5 * (dM[k][i, j] + dM[j][i, k] - dM[i][j, k])
                H[i] += christoffel * v[j] * v[k]
    phi = np.cumsum(q)
    cos_phi = np.cos(phi)
    G = np.zeros(3)
    for k in range(3):
        # ∂(COM height of link i)/∂q_k = Σ_{k<=j<i} a_j cos φ_j + r_i cos φ_i for i >= k
        for i in range(k, 3):
            dz = sum(P["a"][j] * cos_phi[j] for j in range(k, i)) + P["r"][i] * cos_phi[i]
            G[k] += P["m"][i] * G0 * dz
    return M, H, G


def test_dynamics_match_closed_form_lagrangian(robot: pinforce.Robot) -> None:
    P = _planar3_parameters(PLANAR3)
    rng = np.random.default_rng(3)
    for q in random_configurations(20, 3, seed=4):
        v = rng.normal(scale=2.0, size=3)
        M_ref, H_ref, G_ref = _lagrangian_model(P, q, v)
        np.testing.assert_allclose(robot.mass_matrix(q), M_ref, rtol=1e-10, atol=1e-12)
        np.testing.assert_allclose(robot.gravity(q), G_ref, rtol=1e-10, atol=1e-12)
        np.testing.assert_allclose(
            robot.nonlinear_effects(q, v) - robot.gravity(q), H_ref, rtol=1e-9, atol=1e-11
        )
        # ABA solves model (1): M q̈ + H + G = tau.
        tau = rng.normal(scale=5.0, size=3)
        a = robot.forward_dynamics(q, v, tau)
        np.testing.assert_allclose(M_ref @ a + H_ref + G_ref, tau, rtol=1e-9, atol=1e-10)


def test_planar3_parameters_are_the_readme_ones() -> None:
    P = _planar3_parameters(PLANAR3)
    np.testing.assert_allclose(P["a"], [0.40, 0.35, 0.25])
    # Solid aluminium bars: m = ρ L w², I = m (L² + w²) / 12 about the joint axis through the COM.
    for L, w, m, I in zip(P["a"], [0.04, 0.035, 0.03], P["m"], P["I"], strict=True):
        assert m == pytest.approx(2700 * L * w * w, rel=1e-6)
        assert I == pytest.approx(m * (L * L + w * w) / 12, rel=1e-6)


def test_unknown_frame_lists_the_frames() -> None:
    with pytest.raises(pinforce.FrameNotFound) as info:
        pinforce.Robot.from_urdf(PLANAR3, "gripper", "xz")
    assert "gripper" in str(info.value) and "tip" in str(info.value) and "link3" in str(info.value)


@pytest.mark.parametrize("axes", ["", "xw", "xx"])
def test_bad_task_axes(axes: str) -> None:
    with pytest.raises(pinforce.PinforceError, match="task axes"):
        pinforce.Robot.from_urdf(PLANAR3, "tip", axes)


def test_task_axes_in_any_order_pick_the_same_rows(robot) -> None:
    """ "xz" takes a strided view of the Jacobian, "zx" an index copy: both give the same numbers."""
    swapped = pinforce.Robot(robot.model, "tip", "zx")
    q, v = np.array([0.4, -0.7, 0.9]), np.array([0.3, -0.2, 0.5])
    a, b = robot.update(q, v), swapped.update(q, v)
    np.testing.assert_array_equal(a.X[::-1], b.X)
    np.testing.assert_array_equal(a.J[::-1], b.J)
    np.testing.assert_array_equal(a.Xdot[::-1], b.Xdot)


def test_arrays_of_one_evaluation_survive_the_next(robot) -> None:
    """The loop keeps X, J, G and q̈ of earlier evaluations (RK4 stages): Pinocchio must not reuse them."""
    q, v, tau = np.array([0.4, -0.7, 0.9]), np.array([0.3, -0.2, 0.5]), np.array([1.0, -2.0, 0.5])
    first, a = robot.update(q, v), robot.forward_dynamics(q, v, tau)
    kept = [x.copy() for x in (first.X, first.Xdot, first.J, first.G, a)]
    robot.update(-q, 2 * v)
    robot.forward_dynamics(-q, 2 * v, -tau)
    for before, now in zip(kept, (first.X, first.Xdot, first.J, first.G, a), strict=True):
        np.testing.assert_array_equal(before, now)


def test_last_kinetic_energy_is_that_of_the_last_dynamics_call(robot) -> None:
    for q in random_configurations(5, robot.n, seed=4):
        v = np.linspace(-1.0, 1.5, robot.n)
        robot.forward_dynamics(q, v, np.zeros(robot.n))
        assert robot.last_kinetic_energy() == pytest.approx(robot.kinetic_energy(q, v), rel=1e-13)


def test_orientations_are_the_orientation_at_each_configuration_and_leave_the_data_alone() -> None:
    ur5 = pinforce.load_arm("ur5")
    qs = np.random.default_rng(4).uniform(-np.pi, np.pi, size=(5, 6))
    ur5.update(qs[0], np.zeros(6))
    before = ur5.data.oMf[ur5.frame_id].copy()
    R = ur5.orientations(qs)
    assert ur5.data.oMf[ur5.frame_id] == before  # its own data: the last evaluation's stay
    for q, Rk in zip(qs, R, strict=True):
        np.testing.assert_array_equal(Rk, ur5.orientation(q))


def test_pose_ik_solves_a_pose_tasks_rows_or_the_whole_pose() -> None:
    """The rows of the 6-D pose error [position; rotation] that pose IK drives to zero."""
    ur5 = pinforce.load_arm("ur5")
    np.testing.assert_array_equal(ur5.pose_rows, np.arange(6))
    np.testing.assert_array_equal(ur5.with_rotation("xyz").pose_rows, np.arange(6))
    np.testing.assert_array_equal(ur5.with_rotation("z").pose_rows, [0, 1, 2, 5])
