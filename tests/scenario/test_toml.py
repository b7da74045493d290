"""Dotted-key overrides: values read as TOML, tables created, values never turned into tables."""

from __future__ import annotations

import pytest

import pinforce
from pinforce.overrides import parse_override, set_dotted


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
