"""The move to the start: ruckig's profile within every bound, sampled; at the target at its end; inside
the joint limits; the settle phase at rest; and the start postures refused in one line."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from pinforce.errors import PinforceError
from pinforce.plants.franka.approach import KEYS, Approach
from pinforce.robot.model import Robot
from pinforce.schema import Params

PERIOD = 1e-3  # [s]


def params(**overrides: object) -> Params:
    """The approach's defaults (gains of the FR3's 7 joints) with ``overrides``."""
    return Params({**{key.name: key.default for key in KEYS}, **overrides})


ONE_JOINT = {"Kp": [100.0], "Kd": [10.0]}


@pytest.fixture(scope="module")
def fr3() -> Robot:
    franky_sim = pytest.importorskip("franky_sim")
    return Robot.from_urdf(Path(franky_sim.__file__).parent / "assets" / "fr3_clean.urdf", "link8")


def random_postures(approach: Approach, count: int, seed: int) -> np.ndarray:
    """Postures drawn uniformly in the limits' box shrunk by 0.1 rad."""
    rng = np.random.default_rng(seed)
    return rng.uniform(approach.lower + 0.1, approach.upper - 0.1, size=(count, len(approach.lower)))


@pytest.mark.parametrize("seed", range(4))
def test_the_profile_respects_every_bound_and_ends_at_rest_at_the_target(fr3: Robot, seed: int) -> None:
    """Sampled every period: |q̇| ≤ v̄ (capped by the URDF), |q̈| ≤ ā, |q⃛| (finite differences of q̈)
    ≤ j̄, every joint inside its limits; the last move row is the target at rest, and the settle rows
    hold it for settle_time. ruckig's bounds hold to its own tolerance, a few ulps of each bound."""
    p = params(max_speed=0.8, max_acceleration=2.0, max_jerk=10.0, settle_time=0.25)
    approach = Approach.for_robot(p, fr3)
    q_now, q_target = random_postures(approach, 2, seed)
    ref = approach.plan(q_now, q_target, PERIOD)
    v_bar = np.minimum(0.8, np.array(fr3.model.velocityLimit))
    slack = 1e-9  # ruckig's own tolerance on its bounds, relative
    assert np.all(np.abs(ref.v) <= v_bar * (1 + slack))
    assert np.all(np.abs(ref.a) <= 2.0 * (1 + slack))
    jerk = np.diff(ref.a[: ref.move_steps], axis=0) / PERIOD  # the mean jerk over each period
    assert np.all(np.abs(jerk) <= 10.0 * (1 + slack))
    assert np.all(ref.q >= approach.lower) and np.all(ref.q <= approach.upper)
    assert np.array_equal(ref.q[ref.move_steps - 1], q_target)
    assert np.all(ref.v[ref.move_steps - 1 :] == 0.0) and np.all(ref.a[ref.move_steps - 1 :] == 0.0)
    assert np.all(ref.q[ref.move_steps :] == q_target)
    assert ref.move_steps == int(np.ceil(ref.move_duration / PERIOD - 1e-9)) + 1
    assert len(ref.t) - ref.move_steps == 250
    # the rows before the end come from the profile: q̇ integrates to q (trapezoid, O(h²) of q⃛)
    dq = np.diff(ref.q[: ref.move_steps - 1], axis=0)
    trapezoid = 0.5 * PERIOD * (ref.v[1 : ref.move_steps - 1] + ref.v[: ref.move_steps - 2])
    assert np.max(np.abs(dq - trapezoid)) <= PERIOD**3 * 10.0


def test_one_joint_takes_the_time_of_its_trapezoid_with_jerk_ramps() -> None:
    """A single joint from rest over D that reaches v̄ and ā: T = D/v̄ + v̄/ā + ā/j̄ (the doc's formula),
    the time-optimal duration; the sampled profile reaches v̄ and ā (time-optimal: it uses them)."""
    v, a, j, D = 0.5, 1.0, 5.0, 1.2
    p = params(max_speed=v, max_acceleration=a, max_jerk=j, settle_time=0.0, limit_margin=0.0, **ONE_JOINT)
    approach = Approach(p, np.array([-3.0]), np.array([3.0]), np.array([2.0]))
    ref = approach.plan(np.array([0.0]), np.array([D]), PERIOD)
    assert ref.move_duration == pytest.approx(D / v + v / a + a / j, rel=1e-9)
    assert np.max(np.abs(ref.v)) == pytest.approx(v, rel=1e-9)
    assert np.max(np.abs(ref.a)) == pytest.approx(a, rel=1e-6)


def test_every_joint_arrives_together(fr3: Robot) -> None:
    """Time-synchronised: no joint is at its target (and at rest) before the last row of the move."""
    approach = Approach.for_robot(params(settle_time=0.0), fr3)
    q_now, q_target = random_postures(approach, 2, seed=7)
    ref = approach.plan(q_now, q_target, PERIOD)
    before = ref.move_steps - 3
    assert np.all(np.abs(ref.q[before] - q_target) > 0.0)
    assert np.all(ref.v[before] != 0.0)


def test_a_move_that_starts_moving_within_the_limits_stays_there() -> None:
    """From a speed towards the limit, the profile overshoots; it is refused when it would leave them,
    planned when the limit leaves room."""
    p = params(max_speed=1.0, max_acceleration=1.0, max_jerk=10.0, limit_margin=0.0, **ONE_JOINT)
    tight = Approach(p, np.array([-1.0]), np.array([0.6]), np.array([2.0]))
    with pytest.raises(PinforceError, match="would leave the joint limits; start the arm at rest"):
        tight.plan(np.array([0.4]), np.array([0.5]), PERIOD, v_now=np.array([1.0]))
    roomy = Approach(p, np.array([-1.0]), np.array([2.0]), np.array([2.0]))
    ref = roomy.plan(np.array([0.4]), np.array([0.5]), PERIOD, v_now=np.array([1.0]))
    assert ref.q.max() > 0.5 + 0.3  # it overshoots (v²/2ā = 0.5 rad of braking) and comes back
    assert ref.q[-1, 0] == 0.5


def test_targets_and_arms_outside_the_limits_are_refused_in_one_line(fr3: Robot) -> None:
    approach = Approach.for_robot(params(limit_margin=0.05), fr3)
    lower, upper = approach.lower, approach.upper
    mid = 0.5 * (lower + upper)
    near = mid.copy()
    near[3] = upper[3] - 0.01
    with pytest.raises(PinforceError, match=r"start posture's joint 4 .* not 0\.05 rad inside") as info:
        approach.plan(mid, near, PERIOD)
    assert "\n" not in str(info.value) and "robot.start_posture" in str(info.value)
    out = mid.copy()
    out[0] = lower[0] - 0.1
    with pytest.raises(PinforceError, match=r"arm's joint 1 is at .* outside its limits"):
        approach.plan(out, mid, PERIOD)


def test_the_law_is_gravity_plus_joint_pd_and_settled_reads_both_tolerances() -> None:
    p = params(Kp=[100.0, 200.0], Kd=[10.0, 20.0], limit_margin=0.0)
    approach = Approach(p, np.array([-1.0, -1.0]), np.array([1.0, 1.0]), np.array([1.0, 1.0]))
    G, q, v = np.array([1.0, -2.0]), np.array([0.1, 0.2]), np.array([0.5, -0.5])
    q_ref, v_ref = np.array([0.0, 0.3]), np.array([0.0, 0.0])
    tau = approach.torque(G, q, v, q_ref, v_ref)
    assert tau == pytest.approx([1.0 + 100 * -0.1 + 10 * -0.5, -2.0 + 200 * 0.1 + 20 * 0.5], rel=1e-12)
    assert approach.settled(q, np.zeros(2), q_ref + np.array([0.1, -0.1]), position=0.1, speed=0.0)
    assert not approach.settled(q, np.zeros(2), q_ref, position=0.05, speed=1.0)
    assert not approach.settled(q, v, q + 0.0, position=0.0, speed=0.4)


def test_gains_that_are_not_positive_definite_are_refused() -> None:
    from pinforce.errors import InvalidGain

    with pytest.raises(InvalidGain, match=r"approach\.Kd"):
        Approach(params(Kp=[1.0], Kd=[[-1.0]]), np.array([-1.0]), np.array([1.0]), np.array([1.0]))


def test_the_approach_runs_on_an_arm_with_rotors_and_is_logged(fr3: Robot, tmp_path: Path) -> None:
    """On pinforce's own FR3 with the simulator's rotor inertia (its MJCF armature in Pinocchio's
    model, which ABA adds to M), τ held over each 1 ms and integrated by RK4: the joint PD with the
    model's gravity follows ruckig's profile and holds q₀ (measured: 4.7 mrad behind the reference
    at most, 0.12 mrad from q₀ after 0.5 s of settling). The log is the run as sent, written whole."""
    import pinocchio as pin

    from pinforce.plants.franka.approach import APPROACH_FILE, ApproachLog
    from pinforce.plants.franka.model import drive_losses, simulator_model

    model = pin.Model(fr3.model)
    model.armature[:] = drive_losses(fr3.model, simulator_model())["armature"]
    data = model.createData()
    approach = Approach.for_robot(params(), fr3)
    q_start = np.array([0.3, -0.4, 0.2, -1.9, -0.3, 1.5, 0.2])
    q0 = np.array([0.0, 0.2, 0.0, -2.2, 0.0, 2.4, 0.785])
    plan = approach.plan(q_start, q0, PERIOD)
    log = ApproachLog(plan)
    q, v, h = q_start.copy(), np.zeros(7), PERIOD / 4
    for k in range(len(plan.t)):
        tau = approach.torque(pin.computeGeneralizedGravity(model, data, q), q, v, *plan.row(k))
        log.add(plan.t[k], q, v, k, tau)
        for _ in range(4):
            k1 = (v, pin.aba(model, data, q, v, tau))
            k2 = (v + h / 2 * k1[1], pin.aba(model, data, q + h / 2 * k1[0], v + h / 2 * k1[1], tau))
            k3 = (v + h / 2 * k2[1], pin.aba(model, data, q + h / 2 * k2[0], v + h / 2 * k2[1], tau))
            k4 = (v + h * k3[1], pin.aba(model, data, q + h * k3[0], v + h * k3[1], tau))
            q = q + h / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
            v = v + h / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
    summary = log.summary()
    assert summary["cycles"] == len(plan.t) and summary["move_duration_s"] == plan.move_duration
    assert summary["max_tracking_error_rad"] < 0.01
    assert summary["final_error_rad"] < 5e-4
    arrays = log.arrays()
    assert np.all(arrays["q"] >= approach.lower) and np.all(arrays["q"] <= approach.upper)
    saved = np.load(log.save(tmp_path))
    assert sorted(saved.files) == sorted(arrays) and (tmp_path / APPROACH_FILE).is_file()
    assert all(np.array_equal(saved[name], arrays[name]) for name in arrays)
    assert [p.name for p in tmp_path.iterdir()] == [APPROACH_FILE]  # no temporary file left
