"""Shared fixtures: the planar3 arm, the paper's gains, scenario files with changes, and a compile cache."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin
import pytest

import pinforce
from helpers import PLANAR3, dump_toml, paper_table


@pytest.fixture(scope="session", autouse=True)
def compile_cache(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Path]:
    """The compiled backend's libraries go to a folder of the session (each loop compiles once),
    never to the user's cache; subprocesses inherit it."""
    with pytest.MonkeyPatch.context() as patch:
        folder = tmp_path_factory.mktemp("pinforce-cache")
        patch.setenv("PINFORCE_CACHE_DIR", str(folder))
        yield folder


@pytest.fixture(autouse=True)
def seeded_generators() -> None:
    """The global generators seeded before every test, so that a draw a test forgot to seed (numpy's
    legacy ``np.random.*``, Pinocchio's ``randomConfiguration``) is still the same in any order, on any
    worker of pytest-xdist. Tests seed their own draws as well; this only closes the gap."""
    np.random.seed(0)
    pin.seed(0)


@pytest.fixture
def robot() -> pinforce.Robot:
    return pinforce.Robot.from_urdf(PLANAR3, "tip", "xz")


@pytest.fixture
def paper_gains() -> pinforce.RobustGains:
    return pinforce.RobustGains.from_values(2, [300, 500], [200, 350], [10, 10], 30, [1, 1])


@pytest.fixture
def scenario_file(tmp_path: Path):
    """Write the paper scenario with changes: ``scenario_file({"controller": {"Kp": [1, 2]}})``."""

    def write(changes: dict[str, Any] | None = None, name: str = "scenario.toml") -> Path:
        table = paper_table()
        for section, values in (changes or {}).items():
            if isinstance(values, dict):
                target = table.setdefault(section, {})
                for key, value in values.items():
                    if isinstance(value, dict):
                        target.setdefault(key, {}).update(value)
                    else:
                        target[key] = value
            else:
                table[section] = values
        path = tmp_path / name
        path.write_text(dump_toml(table) + "\n")
        return path

    return write
