"""The listing of `pinforce types`: every registered type with its keys, from the declarations themselves."""

from __future__ import annotations

import pytest

import pinforce
from pinforce.control import nullspace, uncertainty
from pinforce.monitoring.keys import TABLES
from pinforce.plants.base import PLANTS
from pinforce.scenario import sections
from pinforce.scenario.listing import known_kinds, list_types

KINDS = {
    "trajectory": (pinforce.TRAJECTORIES, "circle"),
    "controller": (pinforce.CONTROLLERS, "robust"),
    "environment": (pinforce.ENVIRONMENTS, "wall"),
    "plant": (PLANTS, "pinforce"),
}
FIXED = {
    "robot": sections.ROBOT,
    "simulation": sections.SIMULATION,
    "uncertainty": uncertainty.KEYS,
    "controller.nullspace": nullspace.KEYS,
    **TABLES,
}


def test_the_kinds() -> None:
    assert known_kinds() == [*KINDS, *FIXED]


@pytest.mark.parametrize("kind", sorted(KINDS))
def test_every_registered_type_is_listed_with_its_keys(kind: str) -> None:
    registry, default = KINDS[kind]
    text = list_types([kind])
    lines = text.splitlines()
    assert lines[0] == f'[{kind}] type = ...   (default "{default}"; or "module:Class")'
    names = registry.names()
    assert names and [line for line in lines if line.startswith('  "')] == [
        f'  "{name}": {cls.title}  ({cls.__module__}:{cls.__qualname__})' for name, cls in registry
    ]
    for _, cls in registry:
        for key in cls.KEYS:
            assert "      " + key.describe() in lines, (cls.__name__, key.name)
    assert not any(
        line.startswith(f"[{other}]") for other in known_kinds() if other != kind for line in lines
    )


def test_a_type_without_keys_says_so() -> None:
    lines = list_types(["environment"]).splitlines()
    free = lines.index('  "none": free space  (pinforce.world.environments.free_space:FreeSpace)')
    assert lines[free + 1] == "      (no keys)"


@pytest.mark.parametrize("kind", sorted(FIXED))
def test_the_fixed_tables_are_listed(kind: str) -> None:
    lines = list_types([kind]).splitlines()
    assert lines[0] == f"[{kind}]"
    keys = len(FIXED[kind])
    assert lines[1 : 1 + keys] == ["  " + key.describe() for key in FIXED[kind]]
    # [monitor]'s estimators, [robot]'s table of locked joints
    assert all(line.startswith(("  estimator ", "  [robot.locked_joints]")) for line in lines[1 + keys :])


def test_everything_by_default() -> None:
    text = list_types()
    assert text == "\n\n".join(list_types([kind]) for kind in known_kinds())
    for line in (
        "      Kp [N/m]: gain, required",
        '  "impedance": impedance control',
        "[controller.nullspace]",
    ):
        assert line in text


def test_the_robots_locked_joints_are_listed() -> None:
    assert "  [robot.locked_joints] {joint name = value} [rad or m]" in list_types(["robot"])
