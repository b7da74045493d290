"""Shared fixtures: the planar3 arm, the paper's gains, and scenario files with changes."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

import pinforce
from helpers import PLANAR3, dump_toml, paper_table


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
