"""TOML tables: files read with one-line errors, and dotted-key overrides (values read as TOML, tables
created, values never turned into tables)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

import pinforce
from helpers import PAPER
from pinforce.errors import SweepError
from pinforce.scenario.toml import parse_override, read_toml, set_dotted


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("controller.type=impedance", ("controller.type", "impedance")),
        ("simulation.dt = 1e-3", ("simulation.dt", 1e-3)),
        ("controller.Kp=[400, 600]", ("controller.Kp", [400, 600])),
        ("simulation.allow_unstable=true", ("simulation.allow_unstable", True)),
        ('name="a b"', ("name", "a b")),
    ],
)
def test_overrides_are_read_as_toml_values(text: str, expected: tuple) -> None:
    assert parse_override(text) == expected


def test_set_dotted_refuses_unknown_paths() -> None:
    table = {"simulation": {"dt": 5e-4}}
    set_dotted(table, "simulation.dt", 1e-3)
    assert table["simulation"]["dt"] == 1e-3
    set_dotted(table, "controller.nullspace.Kp", 20.0)  # missing tables are created
    assert table["controller"] == {"nullspace": {"Kp": 20.0}}
    with pytest.raises(pinforce.ScenarioError, match="'simulation' is a value, not a table"):
        set_dotted({"simulation": 3}, "simulation.dt", 1e-3)


def test_a_malformed_override_is_named() -> None:
    with pytest.raises(pinforce.ScenarioError, match="'Kp' is not KEY=VALUE"):
        parse_override("Kp")


def test_the_readme_overrides() -> None:
    """--set controller.type=impedance --set 'environment.delta_Ke=[200, 400]' on the flat tables."""
    table = {"controller": {"type": "robust"}, "environment": {"type": "wall", "delta_Ke": [20, 50]}}
    for text in ("controller.type=impedance", "environment.delta_Ke=[200, 400]", "environment.friction=0.3"):
        set_dotted(table, *parse_override(text))
    assert table == {
        "controller": {"type": "impedance"},
        "environment": {"type": "wall", "delta_Ke": [200, 400], "friction": 0.3},
    }


def test_read_toml_names_what_and_the_file(tmp_path: Path) -> None:
    good = tmp_path / "good.toml"
    good.write_text('name = "x"\n[simulation]\ndt = 1e-3\n')
    assert read_toml(good, "scenario file", pinforce.ScenarioError) == {
        "name": "x",
        "simulation": {"dt": 1e-3},
    }
    with pytest.raises(SweepError, match=r"^sweep spec not found: .*missing\.toml$"):
        read_toml(tmp_path / "missing.toml", "sweep spec", SweepError)
    bad = tmp_path / "bad.toml"
    bad.write_text("[robot\n")
    with pytest.raises(pinforce.ScenarioError, match=r"^scenario file .*bad\.toml is not valid TOML: "):
        read_toml(bad, "scenario file", pinforce.ScenarioError)
    binary = tmp_path / "binary.toml"
    binary.write_bytes(b"\xff\xfe\x00name")
    with pytest.raises(pinforce.ScenarioError, match="is not valid TOML"):
        read_toml(binary, "scenario file", pinforce.ScenarioError)


def test_a_scenario_is_read_as_utf8_whatever_the_locale(tmp_path: Path) -> None:
    """Under LC_ALL=C without Python's UTF-8 mode the locale's encoding is ASCII: paper.toml (its θ, π
    and ·) was refused, and the run's N·m on stdout failed too."""
    out = tmp_path / "out"
    env = {**os.environ, "LC_ALL": "C", "PYTHONUTF8": "0", "MPLBACKEND": "Agg"}
    env.pop("PYTHONIOENCODING", None)
    argv = ["run", str(PAPER), "--no-viewer", "--out", str(out), "--set", "simulation.duration=0.05"]
    proc = subprocess.run(
        [sys.executable, "-m", "pinforce", *argv], capture_output=True, env=env, timeout=300, check=False
    )
    assert proc.returncode == 0, proc.stderr.decode("ascii", "replace")
    assert (out / "summary.json").is_file() and b"N\\xb7m" in proc.stdout  # escaped, not an error
    assert read_toml(PAPER, "scenario file", pinforce.ScenarioError)["controller"]["type"] == "robust"
