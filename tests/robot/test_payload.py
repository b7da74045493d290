"""[robot.payload]: a rigid body fixed to a frame, added to the joint that carries it. Checked against an
independent derivation: the payload's own gravity torque −J_cᵀ m g and mass matrix m J_cᵀJ_c + J_ωᵀ Ī J_ω,
from the Jacobians of its centre of mass and of its frame."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from helpers import PLANAR3, dump_toml, paper_table, random_configurations, ulps
from pinforce.errors import FrameNotFound, InvalidGain, ScenarioError
from pinforce.robot.model import Robot
from pinforce.robot.payload import KEYS, inertia_matrix, with_payload
from pinforce.scenario.load import load_scenario
from pinforce.schema import Params

PAYLOAD = {"frame": "", "mass": 0.7, "com": [0.02, -0.01, 0.05]}
I_C = [[2e-3, 1e-4, -2e-4], [1e-4, 3e-3, 5e-5], [-2e-4, 5e-5, 1.5e-3]]  # [kg·m²], symmetric positive definite


def params(**overrides: object) -> Params:
    return Params({**{key.name: key.default for key in KEYS}, **PAYLOAD, "inertia": I_C, **overrides})


@pytest.fixture(scope="module")
def ur5() -> Robot:
    import pinforce

    return pinforce.load_arm("ur5")


def test_the_payloads_gravity_and_mass_matrix_are_added(ur5: Robot) -> None:
    """G' − G = −J_cᵀ m g and M' − M = m J_cᵀ J_c + J_ωᵀ (R I_c Rᵀ) J_ω, J_c the world Jacobian of the
    payload's centre of mass (frame f at c), J_ω the frame's angular rows, R its orientation."""
    loaded = with_payload(ur5, params())
    model, data = ur5.model, ur5.model.createData()
    frame = model.getFrameId(ur5.end_effector)
    c = np.array(PAYLOAD["com"])
    for q in random_configurations(3, model.nq, seed=3):
        pin.framesForwardKinematics(model, data, q)
        oMf = data.oMf[frame]
        J_f = pin.computeFrameJacobian(model, data, q, frame, pin.LOCAL_WORLD_ALIGNED)
        r = oMf.rotation @ c  # from the frame's origin to c, world axes
        J_c = J_f[:3] - pin.skew(r) @ J_f[3:]
        J_w = J_f[3:]
        g = model.gravity.linear
        dG = -0.7 * J_c.T @ g
        dM = 0.7 * J_c.T @ J_c + J_w.T @ (oMf.rotation @ np.array(I_C) @ oMf.rotation.T) @ J_w
        G0 = pin.computeGeneralizedGravity(model, data, q)
        G1 = pin.computeGeneralizedGravity(loaded.model, loaded.model.createData(), q)
        M0 = pin.crba(model, data, q)
        M1 = pin.crba(loaded.model, loaded.model.createData(), q)
        M0, M1 = np.triu(M0) + np.triu(M0, 1).T, np.triu(M1) + np.triu(M1, 1).T
        assert np.abs(G1 - G0 - dG).max() <= ulps(G0, G1, n=64)
        assert np.abs(M1 - M0 - dM).max() <= ulps(M0, M1, n=64)


def test_the_robots_own_model_is_not_changed_and_no_mass_is_no_payload(ur5: Robot) -> None:
    before = [np.array(Y.toDynamicParameters()) for Y in ur5.model.inertias]
    loaded = with_payload(ur5, params())
    assert all(
        np.array_equal(a, np.array(Y.toDynamicParameters()))
        for a, Y in zip(before, ur5.model.inertias, strict=True)
    )
    assert loaded is not ur5 and loaded.end_effector == ur5.end_effector
    assert with_payload(ur5, params(mass=0.0)) is ur5


def test_an_unknown_frame_lists_the_frames(ur5: Robot) -> None:
    with pytest.raises(FrameNotFound, match="frame 'hand' not found; the model's frames are: universe"):
        with_payload(ur5, params(frame="hand"))


def test_inertia_is_a_number_three_moments_or_a_symmetric_semidefinite_matrix() -> None:
    assert np.array_equal(inertia_matrix(0.5), 0.5 * np.eye(3))
    assert np.array_equal(inertia_matrix([1.0, 2.0, 3.0]), np.diag([1.0, 2.0, 3.0]))
    assert np.array_equal(inertia_matrix(I_C), np.array(I_C))
    with pytest.raises(InvalidGain, match=r"robot\.payload\.inertia must be symmetric"):
        inertia_matrix([[1.0, 0.1, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])
    with pytest.raises(InvalidGain, match=r"robot\.payload\.inertia.* positive semidefinite"):
        inertia_matrix([[1.0, 2.0, 0.0], [2.0, 1.0, 0.0], [0.0, 0.0, 1.0]])  # an eigenvalue −1


def test_a_scenarios_payload_is_checked_at_load(tmp_path: Path) -> None:
    table = paper_table()
    table["robot"] = {"urdf": str(PLANAR3), "end_effector": "tip", "task_axes": "xz"}
    table["robot"]["payload"] = {"mass": 0.5, "inertia": [[1.0, 0.5], [0.5, 1.0]]}
    path = tmp_path / "s.toml"
    path.write_text(dump_toml(table))
    with pytest.raises(ScenarioError, match=r"robot\.payload\.inertia") as info:
        load_scenario(path)
    assert "\n" not in str(info.value)
