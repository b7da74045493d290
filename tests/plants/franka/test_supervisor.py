"""The supervisor against synthetic states: every limit trips just past its bound and not just inside it."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from pinforce.errors import ScenarioError
from pinforce.plants.franka.supervisor import KEYS, Limits, Supervisor
from pinforce.schema import check_table

LOWER = np.array([-2.7, -1.8, -2.9, -3.0, -2.8, 0.5, -3.0])  # [rad], the FR3's limits, rounded
UPPER = np.array([2.7, 1.8, 2.9, -0.1, 2.8, 4.5, 3.0])
Q = np.array([0.0, -0.3, 0.0, -2.0, 0.0, 1.7, 0.8])  # well inside
H = 1e-3  # [s]


def limits(**changes: Any) -> Limits:
    return Limits.from_params(check_table(KEYS, changes, "plant"), LOWER, UPPER)


def cycle(supervisor: Supervisor, **changes: Any) -> Any:
    """A quiet cycle at Q with the given entries changed; the supervisor's verdict."""
    values: dict[str, Any] = dict(
        q=Q, v=np.zeros(7), tool=np.array([0.5, 0.0, 0.4]), force=np.zeros(3), U=np.zeros(7),
        sent=np.zeros(7), period=H, compute=1e-5,
    )  # fmt: skip
    values.update(changes)
    return supervisor.check(**values)


def test_a_quiet_cycle_passes_with_the_defaults() -> None:
    assert cycle(Supervisor(limits())) is None


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_a_non_finite_command_trips(bad: float) -> None:
    U = np.zeros(7)
    U[3] = bad
    trip = cycle(Supervisor(limits()), U=U)
    assert trip is not None and trip.limit == "non_finite" and "command" in trip.message


def test_a_non_finite_state_trips() -> None:
    assert cycle(Supervisor(limits()), v=np.full(7, np.nan)).limit == "non_finite"


def test_the_torque_limit_trips_per_joint() -> None:
    sup = Supervisor(limits())
    inside, beyond = np.zeros(7), np.zeros(7)
    inside[4], beyond[4] = 12.0, 12.0 + 1e-9  # joint 5: 12 N·m
    assert cycle(sup, U=inside) is None
    trip = cycle(sup, U=beyond)
    assert trip.limit == "torque_limit" and "joint 5" in trip.message
    assert cycle(Supervisor(limits()), U=-beyond).limit == "torque_limit"
    big = np.zeros(7)
    big[0] = 80.0  # within 87 N·m
    assert cycle(Supervisor(limits()), U=big) is None
    assert cycle(Supervisor(limits(torque_limit=[50.0] * 7)), U=big).limit == "torque_limit"


def test_the_torque_rate_is_the_change_of_the_torque_sent_per_period() -> None:
    sup = Supervisor(limits())  # 1000 N·m/s: 1 N·m per 1 ms cycle
    step = np.zeros(7)
    step[2] = 0.999
    assert cycle(sup, sent=step) is None  # from τ_-1 = 0
    assert cycle(sup, sent=2 * step) is None  # +0.999 again
    trip = cycle(sup, sent=2 * step + 0.002)  # +0.002 on every joint: still fine
    assert trip is None
    trip = cycle(sup, sent=2 * step + 1.1)
    assert trip.limit == "torque_rate_limit" and "joint 1" in trip.message


def test_a_tripped_cycle_is_not_the_reference_of_the_next() -> None:
    sup = Supervisor(limits())
    assert cycle(sup, sent=np.full(7, 5.0)).limit == "torque_rate_limit"
    assert sup.last_sent.tolist() == [0.0] * 7


@pytest.mark.parametrize(("joint", "side"), [(0, -1), (3, 1), (5, -1)])
def test_the_joint_limits_trip_within_the_margin(joint: int, side: int) -> None:
    sup = Supervisor(limits(joint_limit_margin=0.1))
    bound = UPPER if side > 0 else LOWER
    q = Q.copy()
    q[joint] = bound[joint] - side * 0.1001
    assert cycle(sup, q=q) is None
    q[joint] = bound[joint] - side * 0.0999
    trip = cycle(sup, q=q)
    assert trip.limit == "joint_limit_margin" and f"joint {joint + 1}" in trip.message


def test_the_joint_speed_trips() -> None:
    v = np.zeros(7)
    v[6] = -1.0
    assert cycle(Supervisor(limits()), v=v) is None
    v[6] = -1.0001
    trip = cycle(Supervisor(limits()), v=v)
    assert trip.limit == "joint_speed_limit" and "joint 7" in trip.message


@pytest.mark.parametrize("axis", range(3))
def test_the_workspace_box_trips_on_each_axis(axis: int) -> None:
    box = dict(workspace_min=[0.3, -0.2, 0.1], workspace_max=[0.7, 0.2, 0.5])
    tool = np.array([0.5, 0.0, 0.3])
    tool[axis] = box["workspace_max"][axis] - 1e-6
    assert cycle(Supervisor(limits(**box)), tool=tool) is None
    tool[axis] = box["workspace_max"][axis] + 1e-6
    trip = cycle(Supervisor(limits(**box)), tool=tool)
    assert trip.limit == "workspace" and f"along {'xyz'[axis]}" in trip.message
    tool[axis] = box["workspace_min"][axis] - 1e-6
    assert cycle(Supervisor(limits(**box)), tool=tool).limit == "workspace"


def test_the_contact_force_trips_on_its_magnitude() -> None:
    sup = Supervisor(limits(contact_force_limit=10.0))
    assert cycle(sup, force=np.array([6.0, 0.0, 7.9])) is None  # 9.99 N
    assert cycle(sup, force=np.array([6.0, 0.0, 8.1])).limit == "contact_force_limit"  # 10.06 N
    assert cycle(sup, force=None) is None  # no force known: nothing to check


def test_the_deadline_trips_after_misses_in_a_row() -> None:
    sup = Supervisor(limits(deadline=5e-4, deadline_misses=3))
    late = 6e-4
    assert cycle(sup, compute=late) is None
    assert cycle(sup, compute=late) is None
    assert cycle(sup, compute=1e-4) is None  # on time: the count starts again
    assert cycle(sup, compute=late) is None
    assert cycle(sup, compute=late) is None
    trip = cycle(sup, compute=late)
    assert trip.limit == "deadline" and "3 cycles in a row" in trip.message
    assert sup.misses == 5


def test_a_limit_that_closes_the_range_is_bad_input() -> None:
    with pytest.raises(ScenarioError, match="joint_limit_margin"):
        limits(joint_limit_margin=1.5)  # joint 4's range is 2.9 rad
    with pytest.raises(ScenarioError, match="workspace_min"):
        limits(workspace_min=[0.0, 0.0, 0.5], workspace_max=[1.0, 1.0, 0.5])
    with pytest.raises(ScenarioError, match="7 numbers"):
        limits(torque_limit=[87.0] * 6)


def test_the_one_pass_and_the_limit_by_limit_checks_agree_on_every_cycle() -> None:
    """2000 seeded cycles near every bound (some entries NaN): check's one pass and its limit by limit
    path give the same verdict, the same limit and the same message."""
    rng = np.random.default_rng(24)
    lim = limits(workspace_min=[0.3, -0.3, 0.1], workspace_max=[0.7, 0.3, 0.6], contact_force_limit=10.0)
    tripped = set()
    for _ in range(2000):
        near = rng.uniform(0.9, 1.1, size=7)
        values: dict[str, Any] = dict(
            q=rng.uniform(lim.joint_low - 0.05, lim.joint_high + 0.05),
            v=rng.uniform(-1.1, 1.1, 7) * lim.joint_speed * (rng.random() < 0.2),
            tool=rng.uniform(lim.workspace_min - 0.02, lim.workspace_max + 0.02),
            force=rng.uniform(-7.0, 7.0, 3),
            U=lim.torque * near * rng.choice([-1.0, 1.0], 7) * (rng.random() < 0.2),
            sent=rng.uniform(-1.1, 1.1, 7) * lim.torque_rate * H * (rng.random() < 0.2),
            period=H,
            compute=float(rng.uniform(0.0, 2.0 * lim.deadline)),
        )
        if rng.random() < 0.05:
            values["U"] = np.where(rng.random(7) < 0.3, np.nan, values["U"])
        fast, slow = Supervisor(lim), Supervisor(lim)
        fast.in_a_row = slow.in_a_row = lim.deadline_misses - 1  # one miss more trips the watchdog
        verdict = fast.check(**values)
        assert verdict == slow._first_broken(**values)
        assert (fast.in_a_row, fast.misses) == (slow.in_a_row, slow.misses)
        tripped.add(verdict.limit if verdict is not None else None)
    limits_named = {k.name for k in KEYS if k.name.endswith("_limit")} | {"joint_limit_margin"}
    assert tripped == {None, "non_finite", "deadline", "workspace", *limits_named}  # every one, and none
