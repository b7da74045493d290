"""Shared fixtures: the planar3 arm, the paper scenario, and scenario files with changes."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import pinforce

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

ROOT = Path(__file__).resolve().parents[1]
PLANAR3 = ROOT / "robots" / "planar3" / "planar3.urdf"
PAPER = ROOT / "examples" / "scenarios" / "paper.toml"

# A sweep of six short runs: a 2 x 2 grid and two Monte-Carlo samples.
TINY_SWEEP = f"""
name = "tiny"
scenario = "{PAPER.as_posix()}"
seed = 11
[base]
"simulation.duration" = 0.1
"simulation.control_period" = 1e-3
[[part]]
name = "grid"
[part.grid]
"controller.type" = ["robust", "pd"]
"environment.delta_Ke" = [0.0, 200.0]
[[part]]
name = "noise"
samples = 2
[part.base]
"uncertainty.noise_q" = 1e-4
[part.random]
"uncertainty.mass_scale" = {{uniform = [0.8, 1.2]}}
"""


@pytest.fixture
def robot() -> pinforce.Robot:
    return pinforce.Robot.from_urdf(PLANAR3, "tip", "xz")


@pytest.fixture
def paper_gains() -> pinforce.RobustGains:
    return pinforce.RobustGains.from_values(2, [300, 500], [200, 350], [10, 10], 30, [1, 1])


def random_configurations(count: int, n: int, seed: int = 0) -> np.ndarray:
    return np.random.default_rng(seed).uniform(-np.pi, np.pi, size=(count, n))


def _toml_value(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    return repr(value)


def dump_toml(table: dict[str, Any], prefix: str = "") -> str:
    """A small TOML writer for scenario tables (scalars, lists, nested tables)."""
    lines = [f"{k} = {_toml_value(v)}" for k, v in table.items() if not isinstance(v, dict)]
    for k, v in table.items():
        if isinstance(v, dict):
            lines += ["", f"[{prefix}{k}]", dump_toml(v, f"{prefix}{k}.")]
    return "\n".join(lines)


def paper_table() -> dict[str, Any]:
    table = tomllib.loads(PAPER.read_text())
    table["robot"]["urdf"] = str(PLANAR3)
    return table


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


def assert_one_line_error(proc: subprocess.CompletedProcess[str], *fragments: str) -> None:
    """Exit status 2, one line on stderr holding every fragment, no traceback."""
    assert proc.returncode == 2, (proc.stdout, proc.stderr)
    lines = proc.stderr.strip().splitlines()
    print(lines)
    assert len(lines) == 1 and "Traceback" not in proc.stderr
    for fragment in fragments:
        assert fragment in lines[0]
