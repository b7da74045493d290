"""The fixed tables' declarations: every default passes its own check, and the checks bite."""

from __future__ import annotations

import pytest

import pinforce
from pinforce.control import nullspace, uncertainty
from pinforce.errors import ScenarioError
from pinforce.scenario import sections
from pinforce.schema import check_table

TABLES = {
    "robot": sections.ROBOT,
    "simulation": sections.SIMULATION,
    "uncertainty": uncertainty.KEYS,
    "controller.nullspace": nullspace.KEYS,
}


@pytest.mark.parametrize("where", list(TABLES))
def test_every_default_of_a_fixed_table_passes_its_own_check(where: str) -> None:
    params = check_table(TABLES[where], {}, where)
    for key in TABLES[where]:
        assert key.check(params[key.name], f"{where}.{key.name}") == params[key.name]


def test_every_default_of_every_registered_type_passes_its_own_check() -> None:
    for registry in (pinforce.CONTROLLERS, pinforce.ENVIRONMENTS, pinforce.TRAJECTORIES):
        for name, cls in registry:
            for key in cls.KEYS:
                if not key.required and key.default is not None:
                    key.check(key.default, f"{name}.{key.name}")


@pytest.mark.parametrize(
    ("values", "fragment"),
    [
        ({"dt": 1e-300}, "simulation.dt must be >= 1e-07 s"),
        ({"duration": 1e9}, "simulation.duration must be <= 100000 s"),
        ({"integrator": "leapfrog"}, "simulation.integrator must be one of rk4, euler"),
        ({"max_joint_speed": 0.0}, "simulation.max_joint_speed must be > 0"),
        ({"memory_budget_gib": -1.0}, "simulation.memory_budget_gib must be > 0"),
    ],
)
def test_the_simulation_table_refuses_what_no_run_can_be(values: dict, fragment: str) -> None:
    with pytest.raises(ScenarioError, match=fragment.replace("(", r"\(")):
        check_table(sections.SIMULATION, values, "simulation")
