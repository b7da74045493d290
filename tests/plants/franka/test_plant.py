"""The Franka plant against franky-sim: a short hold run, the start check, and every limit tripped on the
robot with an orderly stop that leaves it idle. Assertions are on the robot's (tick-based) clock and
states, never on wall time."""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

import numpy as np
import pytest

from pinforce.errors import PinforceError, SupervisorStop
from pinforce.plants.franka.connection import RobotError, mode_name
from pinforce.plants.franka.plant import FrankaPlant
from pinforce.robot.model import Robot
from pinforce.schema import check_table

Q0 = [0.0, -0.3, 0.0, -2.0, 0.0, 1.7, 0.785]  # [rad], a posture well inside the FR3's limits
Law = Callable[[int, np.ndarray, np.ndarray], np.ndarray]


@pytest.fixture(scope="module")
def fr3() -> Robot:
    franky_sim = pytest.importorskip("franky_sim")
    from franky_sim.urdf import URDF_PATH

    assert franky_sim is not None
    return Robot.from_urdf(str(URDF_PATH), "link8", "xyz")


def plant(robot: Robot, host: str, **keys: Any) -> FrankaPlant:
    """The plant at ``host``; its deadline 4 ms unless given, since a loaded machine may stall these
    tests' process for more than the default 0.5 ms three cycles in a row (the 5 ms law still trips it)."""
    table = {"host": host, "realtime": False, "deadline": 4e-3, **keys}
    return FrankaPlant(check_table(FrankaPlant.KEYS, table, "plant"), robot)


def pd(robot: Robot, q0: np.ndarray) -> Law:
    """U = G(q) + K (q0 − q) − D q̇, with the hold's gains: a law that holds the arm at q0."""
    K = np.array([600.0, 600.0, 600.0, 600.0, 250.0, 150.0, 50.0])
    D = np.array([50.0, 50.0, 50.0, 50.0, 30.0, 25.0, 15.0])
    return lambda k, q, v: robot.gravity(q) + K * (q0 - q) - D * v


def drive(p: FrankaPlant, law: Law, q0: np.ndarray, cycles: int) -> list[Any]:
    """Start, then ``cycles`` steps of ``law(k, q, q̇)``; the measurements. The plant is closed after."""
    try:
        m = p.start(q0, np.zeros(7))
        out = [m]
        for k in range(cycles):
            m = p.step(law(k, m.q, m.v), 1e-3)
            out.append(m)
        return out
    finally:
        p.close()


def mode_of(host: str) -> str:
    import pylibfranka

    return mode_name(pylibfranka.Robot(host, pylibfranka.RealtimeConfig.kIgnore).read_once())


def test_a_short_run_holds_the_arm_and_ends_idle(franky_sim: Any, fr3: Robot) -> None:
    sim = franky_sim(q0=Q0)
    q0 = np.array(Q0)
    p = plant(fr3, sim.host)
    out = drive(p, pd(fr3, q0), q0, 200)
    t = np.array([m.t for m in out])
    assert t[0] == 0.0 and np.all(np.diff(t) > 0.0)  # the robot's own clock
    assert max(np.abs(m.q - q0).max() for m in out) < 0.01  # held within 10 mrad
    assert p.trip is None and p.stopped is not None and p.stopped.still
    assert p.mode_after == "Idle" and mode_of(sim.host) == "Idle"
    timing = p.describe()["timing"]
    assert timing["cycles"] == 200 and timing["command_success_rate"]["min"] > 0.9
    assert timing["robot_time_step_s"]["p50"] == pytest.approx(1e-3)


def test_an_arm_elsewhere_is_refused_before_any_torque_without_the_approach(
    franky_sim: Any, fr3: Robot
) -> None:
    sim = franky_sim(q0=Q0)
    off = np.array(Q0)
    off[0] += 0.2
    p = plant(fr3, sim.host, approach=False)
    with pytest.raises(RobotError, match=r"0\.2 rad from the scenario's start at joint 1"):
        p.start(off, np.zeros(7))
    p.close()
    assert p.stopped is None  # no torque control was started
    assert mode_of(sim.host) == "Idle"


def test_a_start_posture_outside_the_limits_is_refused_before_connecting(fr3: Robot) -> None:
    beyond = np.array(Q0)
    beyond[3] = -0.05  # joint 4's upper limit is -0.1169 rad
    p = plant(fr3, "127.0.0.254")  # nothing listens there: the posture is refused first
    with pytest.raises(PinforceError, match=r"start posture's joint 4 is -0\.0500 rad"):
        p.start(beyond, np.zeros(7))


def test_a_start_posture_outside_the_workspace_is_refused_before_connecting(fr3: Robot) -> None:
    p = plant(fr3, "127.0.0.254", workspace_min=[-0.9, -0.9, 0.6])  # the flange is at z = 0.585 m at Q0
    with pytest.raises(PinforceError, match=r"start posture q0 puts the tool at \[0\.465, 0\.0, 0\.585\] m"):
        p.start(np.array(Q0), np.zeros(7))


def test_the_approach_brings_the_arm_to_the_start_then_the_scenario_begins(
    franky_sim: Any, fr3: Robot
) -> None:
    sim = franky_sim(q0=Q0)
    q0 = np.array(Q0)
    q0[0] += 0.3
    q0[3] += 0.2  # joint 1 0.3 rad away: at 0.5 rad/s, 1 rad/s², 5 rad/s³, 0.3/0.5 + 0.5/1 + 1/5 = 1.3 s
    p = plant(fr3, sim.host)
    out = drive(p, pd(fr3, q0), q0, 100)
    approached = p.describe()["approach"]
    assert approached is not None and p.trip is None
    move = approached["move_duration_s"]
    assert move == pytest.approx(1.3, rel=0.05)  # ruckig's time-optimal move under the default bounds
    # then 0.5 s of settling, on the robot's clock (a cycle the server misses takes it a tick more)
    assert approached["duration_s"] == pytest.approx(move + 0.5, abs=5e-3)
    assert approached["max_tracking_error_rad"] < 0.02  # the joint PD follows ruckig's move
    assert out[0].t == 0.0 and np.abs(out[0].q - q0).max() < p.params["start_tolerance"]
    assert p.mode_after == "Idle"


Maker = Callable[[Robot, np.ndarray], Law]


def holding(robot: Robot, q0: np.ndarray) -> Law:
    return pd(robot, q0)


def nan_at(k0: int) -> Maker:
    """The holding PD, its command NaN from cycle ``k0`` on (a plug-in law gone wrong)."""
    return lambda robot, q0: lambda k, q, v: pd(robot, q0)(k, q, v) * (np.nan if k >= k0 else 1.0)


def jump_at(k0: int) -> Maker:
    """The holding PD plus 5 N·m on joint 3 from cycle ``k0`` on: 5000 N·m/s in one cycle."""
    step = np.array([0.0, 0.0, 5.0, 0.0, 0.0, 0.0, 0.0])
    return lambda robot, q0: lambda k, q, v: pd(robot, q0)(k, q, v) + (step if k >= k0 else 0.0)


def slow(robot: Robot, q0: np.ndarray) -> Law:
    """The holding PD that "computes" for 5 ms a cycle (the watchdog's case, not a synchronisation)."""
    law = pd(robot, q0)

    def late(k: int, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        time.sleep(5e-3)
        return law(k, q, v)

    return late


def spin(joint: int, speed: float) -> Maker:
    """The holding PD whose target for ``joint`` (0-based) turns at ``speed`` [rad/s]: the joint follows
    at about that speed, lagging by D·speed/K, its torque growing by K·speed·h per cycle."""
    turn = np.zeros(7)
    turn[joint] = speed
    return lambda robot, q0: lambda k, q, v: pd(robot, q0 + 1e-3 * k * turn)(k, q, v)


TRIPS: dict[str, tuple[dict[str, Any], Maker, list[float]]] = {  # limit: (keys, law, start posture)
    "torque_limit": (dict(torque_limit=[87.0, 87.0, 87.0, 10.0, 12.0, 12.0, 12.0]), holding, Q0),  # G4 19.5
    "torque_rate_limit": ({}, jump_at(20), Q0),
    "non_finite": ({}, nan_at(20), Q0),
    "deadline": (dict(deadline_misses=3), slow, Q0),
    "joint_speed_limit": (dict(joint_speed_limit=0.5), spin(6, 1.0), Q0),
    # joint 1's limit is 2.9007 rad: the margin leaves 2.7007, reached after about 0.4 s at 0.5 rad/s
    "joint_limit_margin": (dict(joint_limit_margin=0.2), spin(0, 0.5), [2.5, *Q0[1:]]),
    # the flange, 0.465 m out along x, turns towards +y with joint 1: y = 0.05 m after 0.11 rad
    "workspace": (dict(workspace_max=[0.9, 0.05, 1.3]), spin(0, 0.5), Q0),
}


@pytest.mark.parametrize("limit", TRIPS)
def test_each_limit_trips_into_an_orderly_stop_that_leaves_the_robot_idle(
    franky_sim: Any, fr3: Robot, limit: str
) -> None:
    keys, wrap, start = TRIPS[limit]
    sim = franky_sim(q0=start)
    q0 = np.array(start)
    p = plant(fr3, sim.host, **keys)
    law = wrap(fr3, q0)
    with pytest.raises(SupervisorStop, match=rf"stopped by the safety supervisor \({limit}\)"):
        drive(p, law, q0, 1000)
    assert p.trip is not None and p.trip.limit == limit
    assert p.stopped is not None and p.stopped.cycles >= 1
    assert p.mode_after == "Idle" and mode_of(sim.host) == "Idle"


def test_the_franky_sim_force_source_takes_the_simulator_s_drive_losses_unless_given(fr3: Robot) -> None:
    from pinforce.plants.franka.model import drive_losses, simulator_model

    mjcf = drive_losses(fr3.model, simulator_model())
    observer = plant(fr3, "127.0.0.254", force_source="franky_sim").observer
    assert observer is not None
    np.testing.assert_array_equal(observer.armature, mjcf["armature"])
    np.testing.assert_array_equal(observer.coulomb, mjcf["coulomb"])
    given = plant(fr3, "127.0.0.254", force_source="franky_sim", force_damping=[0.5] * 7).observer
    assert given is not None and np.all(given.damping == 0.5)
    assert plant(fr3, "127.0.0.254").observer is None  # the robot's own estimate
