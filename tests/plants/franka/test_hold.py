"""The hold's torque: the joint impedance, clipped to the torque bound, its change per cycle bounded by
the torque rate; and when it counts as settled. Values from its formula, by hand."""

from __future__ import annotations

import numpy as np

from pinforce.plants.franka.hold import HOLD_DAMPING, HOLD_STIFFNESS, Hold

LIMIT = np.array([87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0])  # [N·m]
STEP = 1.0  # [N·m] per cycle: 1000 N·m/s at 1 ms


def hold() -> Hold:
    return Hold(np.array(HOLD_STIFFNESS), np.array(HOLD_DAMPING), LIMIT, STEP)


def test_near_its_posture_the_hold_is_the_joint_impedance() -> None:
    h, q_h = hold(), np.linspace(-0.5, 0.5, 7)
    dq = 1e-4 * np.arange(1, 8)  # [rad]: K dq at most 0.42 N·m, within one cycle's step
    v = -2e-4 * np.ones(7)
    tau = h.torque(q_h - dq, v, q_h, np.zeros(7))
    np.testing.assert_allclose(tau, np.array(HOLD_STIFFNESS) * dq - np.array(HOLD_DAMPING) * v, rtol=1e-12)


def test_its_change_per_cycle_and_its_size_are_bounded() -> None:
    h, q_h = hold(), np.zeros(7)
    far = q_h - 0.5  # [rad]: K · 0.5 is 300 N·m on joints 1-4, beyond the bound
    tau = np.zeros(7)
    steps = []
    for _ in range(200):
        new = h.torque(far, np.zeros(7), q_h, tau)
        steps.append(np.abs(new - tau).max())
        tau = new
    assert max(steps) <= STEP * (1 + 1e-12)
    np.testing.assert_allclose(tau, np.minimum(np.array(HOLD_STIFFNESS) * 0.5, LIMIT), rtol=1e-12)


def test_it_is_settled_when_still_and_no_longer_rate_bound() -> None:
    h, q_h = hold(), np.zeros(7)
    target = h.torque(q_h, np.zeros(7), q_h, np.zeros(7))
    assert h.settled(np.zeros(7), q_h, q_h, target, still=0.02)
    assert not h.settled(np.full(7, 0.05), q_h, q_h, target, still=0.02)  # moving
    assert not h.settled(np.zeros(7), q_h - 0.1, q_h, np.zeros(7), still=0.02)  # 60 N·m to go: rate-bound
