"""Declared TOML keys: each kind checked and normalised, ranges and choices, whole tables, Params."""

from __future__ import annotations

import math
import re
from collections.abc import Mapping

import pytest

from pinforce.errors import ScenarioError
from pinforce.schema import KINDS, REQUIRED, Key, Params, check_table

WHERE = "section.key"


def _refused(key: Key, value: object, pattern: str) -> None:
    with pytest.raises(ScenarioError, match=pattern) as info:
        key.check(value, WHERE)
    message = str(info.value)
    assert message.startswith(WHERE) and "\n" not in message, message


@pytest.mark.parametrize(
    ("kind", "value", "normalised"),
    [
        ("number", 3, 3.0),
        ("number", -2.5, -2.5),
        ("integer", 4, 4),
        ("integer", -1, -1),
        ("bool", True, True),
        ("bool", False, False),
        ("string", "rk4", "rk4"),
        ("string", "", ""),
        ("vector", [1, 2.5, -3], [1.0, 2.5, -3.0]),
        ("vector", [], []),
        ("strings", ["a", "b"], ["a", "b"]),
        ("strings", [], []),
        ("gain", 3, 3.0),
        ("gain", [1, 2], [1.0, 2.0]),
        ("gain", [[2, 1], [1, 3]], [[2.0, 1.0], [1.0, 3.0]]),
    ],
)
def test_accepted_values_are_normalised(kind: str, value: object, normalised: object) -> None:
    checked = Key("key", kind).check(value, WHERE)
    assert checked == normalised
    assert type(checked) is type(normalised)
    if isinstance(normalised, list) and normalised:
        flat = normalised[0] if isinstance(normalised[0], list) else normalised
        checked_flat = checked[0] if isinstance(checked[0], list) else checked
        assert all(type(a) is type(b) for a, b in zip(checked_flat, flat, strict=True))


def test_a_checked_list_is_a_copy() -> None:
    given = ["a", "b"]
    checked = Key("key", "strings").check(given, WHERE)
    given.append("c")
    assert checked == ["a", "b"]


@pytest.mark.parametrize(
    ("kind", "value", "text"),
    [
        ("number", True, "a number, got True"),
        ("number", "3", "a number, got '3'"),
        ("number", math.nan, "a number, got nan"),
        ("number", math.inf, "a number, got inf"),
        ("number", [1.0], "a number"),
        ("integer", 3.0, "a whole number, got 3.0"),
        ("integer", True, "a whole number, got True"),
        ("integer", "3", "a whole number"),
        ("bool", 1, "true or false, got 1"),
        ("bool", "true", "true or false"),
        ("string", 3, "a string, got 3"),
        ("string", ["a"], "a string"),
        ("vector", 1.0, "a list of numbers, got 1.0"),
        ("vector", (1.0, 2.0), "a list of numbers"),
        ("vector", [1.0, "a"], "a list of numbers"),
        ("vector", [True, 1.0], "a list of numbers"),
        ("vector", [1.0, math.nan], "a list of numbers"),
        ("strings", "a", "a list of strings, got 'a'"),
        ("strings", ["a", 1], "a list of strings"),
        ("gain", "a", "a number, a list of numbers or a matrix, got 'a'"),
        ("gain", True, "a number, a list of numbers or a matrix"),
        ("gain", [1.0, math.nan], "a number, a list of numbers or a matrix"),
        ("gain", [[[1.0]]], "a number, a list of numbers or a matrix"),
        ("gain", [[1.0, 2.0]], "is a 1x2 matrix; a gain matrix is square"),
        ("gain", [[1.0, 2.0], [0.0, 1.0]], "must be a symmetric matrix"),
    ],
)
def test_wrong_kinds_are_refused_naming_the_dotted_key(kind: str, value: object, text: str) -> None:
    _refused(Key("key", kind), value, pattern=re.escape(f"{WHERE} ") + ".*" + re.escape(text))


def test_minimum_inclusive_and_exclusive() -> None:
    friction = Key("friction", "number", 0.0, minimum=0.0)
    assert friction.check(0, WHERE) == 0.0
    _refused(friction, -0.2, r"^section\.key must be >= 0, got -0\.2$")
    dt = Key("dt", "number", 1e-3, "s", minimum=0.0, exclusive=True)
    assert dt.check(1e-9, WHERE) == 1e-9
    _refused(dt, 0, r"^section\.key must be > 0 s, got 0$")
    _refused(dt, -1.0, r"must be > 0 s, got -1$")
    steps = Key("steps", "integer", 0, minimum=1)
    assert steps.check(1, WHERE) == 1
    _refused(steps, 0, r"must be >= 1, got 0$")


def test_minimum_of_a_vector_is_its_smallest_entry_and_of_a_gain_its_smallest_eigenvalue() -> None:
    vector = Key("v", "vector", minimum=0.0)
    assert vector.check([0.0, 2.0], WHERE) == [0.0, 2.0]
    assert vector.check([], WHERE) == []
    _refused(vector, [1.0, -1.0, 2.0], r"must be >= 0, its smallest entry is -1$")
    gain = Key("Kv", "gain", unit="N·s/m", minimum=0.0, exclusive=True)
    assert gain.check([[2.0, 1.0], [1.0, 2.0]], WHERE) == [[2.0, 1.0], [1.0, 2.0]]  # eigenvalues 1, 3
    _refused(gain, [[1.0, 2.0], [2.0, 1.0]], r"must be > 0 N·s/m, its smallest eigenvalue is -1$")  # -1, 3
    _refused(gain, [0.0, 5.0], r"must be > 0 N·s/m, its smallest eigenvalue is 0$")
    _refused(gain, 0.0, r"must be > 0 N·s/m, its smallest eigenvalue is 0$")


def test_choices_of_a_string() -> None:
    key = Key("integrator", "string", "rk4", choices=("rk4", "euler"))
    assert key.check("euler", WHERE) == "euler"
    _refused(key, "RK4", r"^section\.key must be one of rk4, euler, got 'RK4'$")


def test_length_of_a_vector() -> None:
    key = Key("center", "vector", length=2)
    assert key.check([1, 2], WHERE) == [1.0, 2.0]
    _refused(key, [1.0, 2.0, 3.0], r"^section\.key needs 2 numbers, got 3$")
    _refused(key, [], r"needs 2 numbers, got 0$")


def test_a_key_of_an_unknown_kind_is_a_programming_error() -> None:
    with pytest.raises(ValueError, match="kind 'float' is not one of " + ", ".join(KINDS)):
        Key("x", "float")


KEYS = (
    Key("Kp", "gain", unit="N/m", doc="task-space stiffness", minimum=0.0),
    Key("damping", "number", 5.0, "N·s/m", "normal damping", minimum=0.0),
    Key("name", "string", "wall"),
)


def test_check_table_fills_defaults_and_checks_every_value() -> None:
    params = check_table(KEYS, {"Kp": [300, 500]}, "environment")
    assert dict(params) == {"Kp": [300.0, 500.0], "damping": 5.0, "name": "wall"}
    params = check_table(KEYS, {"Kp": 1, "damping": 2}, "environment")
    assert params["damping"] == 2.0 and isinstance(params["damping"], float)
    with pytest.raises(ScenarioError, match=r"^environment\.damping must be >= 0 N·s/m, got -1$"):
        check_table(KEYS, {"Kp": 1, "damping": -1}, "environment")


def test_unknown_key_is_refused_listing_the_allowed_keys() -> None:
    with pytest.raises(ScenarioError) as info:
        check_table(KEYS, {"Kp": 1, "stiffness": 3}, "environment", subtables=("nullspace",))
    assert str(info.value) == (
        "unknown key 'environment.stiffness'; "
        "the keys allowed in [environment] are: Kp, damping, name, nullspace"
    )
    with pytest.raises(ScenarioError, match=r"the keys allowed in \[robot\] are: none$"):
        check_table((), {"x": 1}, "robot")


def test_tolerated_keys_and_subtables_are_accepted_and_ignored() -> None:
    table = {"Kp": 1, "inertia": "anything", "nullspace": {"enabled": True}}
    params = check_table(
        KEYS, table, "controller", tolerated=frozenset({"inertia"}), subtables=("nullspace",)
    )
    assert set(params) == {"Kp", "damping", "name"}
    assert "inertia" not in params and "nullspace" not in params


def test_missing_required_key_is_refused_with_its_doc() -> None:
    with pytest.raises(ScenarioError, match=r"^missing key 'controller\.Kp' \(task-space stiffness\)$"):
        check_table(KEYS, {"damping": 1.0}, "controller")
    with pytest.raises(ScenarioError, match=r"^missing key 'controller\.x' \(vector\)$"):
        check_table((Key("x", "vector"),), {}, "controller")
    assert Key("x", "vector").required and Key("x", "vector").default is REQUIRED
    assert not Key("x", "vector", None).required  # None is a default like any other


def test_params_by_attribute_and_as_a_mapping() -> None:
    params = Params({"Kp": [1.0, 2.0], "dt": 1e-3})
    assert params.Kp == params["Kp"] == [1.0, 2.0]
    assert params.dt == 1e-3 and len(params) == 2 and list(params) == ["Kp", "dt"]
    assert isinstance(params, Mapping) and dict(params) == {"Kp": [1.0, 2.0], "dt": 1e-3}
    assert params.get("missing", 7) == 7 and "dt" in params
    with pytest.raises(AttributeError, match="missing"):
        _ = params.missing
    with pytest.raises(KeyError):
        params["missing"]
    assert "Kp" in repr(params)


def test_params_do_not_change_after_the_table_they_came_from() -> None:
    table = {"dt": 1e-3}
    params = Params(table)
    table["dt"] = 5.0
    assert params.dt == 1e-3


def test_params_are_read_only() -> None:
    """Changes go through overrides, which are checked; a Params is a read-only mapping."""
    params = Params({"duration": 1.0})
    with pytest.raises(TypeError):
        params["duration"] = 0.5  # type: ignore[index]
    try:
        params.duration = 0.5  # the old API's way to change a value
    except (AttributeError, TypeError):
        pass
    assert params.duration == params["duration"] == 1.0, (
        "attribute assignment on a Params is accepted and shadows the checked value: "
        f"params.duration = {params.duration} but params['duration'] = {params['duration']}"
    )


def test_describe_mentions_unit_default_range_and_doc() -> None:
    dt = Key("dt", "number", 1e-3, "s", "integration step", minimum=0.0, exclusive=True)
    assert dt.describe() == "dt [s]: number, default 0.001; > 0. integration step"
    friction = Key("friction", "number", 0.0, doc="Coulomb coefficient", minimum=0.0)
    assert friction.describe() == "friction: number, default 0.0; >= 0. Coulomb coefficient"
    integrator = Key("integrator", "string", "rk4", choices=("rk4", "euler"))
    assert integrator.describe() == 'integrator: string, default "rk4"; one of rk4, euler.'
    assert Key("allow", "bool", False).describe() == "allow: bool, default false."
    assert Key("Kp", "gain", unit="N/m", doc="stiffness").describe() == "Kp [N/m]: gain, required. stiffness"
