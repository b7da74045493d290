"""Registries of types by name: registered names, "module:Class" from a folder, installed plug-ins.

Every test uses a fresh Registry of its own kind, so the global registries stay as they are.
"""

from __future__ import annotations

import importlib.metadata
import sys
import textwrap
import warnings
from pathlib import Path

import numpy as np
import pytest

import pinforce
from pinforce.errors import PinforceError, ScenarioError
from pinforce.registry import PluginWarning, Registry
from pinforce.world.trajectories.base import Reference, Trajectory

GROUP = "pinforce.test-widgets"  # no installed package announces types under it


class Gear(Trajectory):
    """A type of the test kind: pinforce's Trajectory, as a plug-in would subclass it."""

    title = "gear"

    @classmethod
    def from_params(cls, params, context):
        return cls()

    @property
    def p(self) -> int:
        return 1

    def sample(self, t: float) -> Reference:
        return Reference(np.array([t]), np.ones(1), np.zeros(1))


class Wheel(Gear):
    title = "wheel"

    @classmethod
    def from_params(cls, params, context):
        return cls()


class Untitled(Trajectory):
    """Inherits title and from_params from the base class only."""

    @property
    def p(self) -> int:
        return 1

    def sample(self, t: float) -> Reference:
        return Reference(np.zeros(1), np.zeros(1), np.zeros(1))


class Abstract(Trajectory):
    title = "abstract"

    @classmethod
    def from_params(cls, params, context):
        return cls()


def _registry() -> Registry[Trajectory]:
    registry: Registry[Trajectory] = Registry("widget", Trajectory, GROUP)
    registry.add("gear", Gear)
    registry.add("wheel", Wheel)
    return registry


def _one_line(info: pytest.ExceptionInfo[BaseException]) -> str:
    message = str(info.value)
    assert "\n" not in message, message
    return message


def test_registered_names_are_listed_and_iterated() -> None:
    registry = _registry()
    assert registry.names() == ["gear", "wheel"]
    assert list(registry) == [("gear", Gear), ("wheel", Wheel)]
    assert registry.get("gear") is Gear and Gear.type_name == "gear"


def test_the_decorator_registers_the_class_as_is() -> None:
    registry: Registry[Trajectory] = Registry("widget", Trajectory, GROUP)

    @registry.register("cog")
    class Cog(Gear):
        title = "cog"

    assert registry.get("cog") is Cog and Cog.type_name == "cog"


def test_a_name_is_taken_once() -> None:
    registry = _registry()
    registry.add("gear", Gear)  # the same class again: nothing changes
    with pytest.raises(PinforceError, match="widget type 'gear' is already registered"):
        registry.add("gear", Wheel)
    assert registry.get("gear") is Gear


def test_unknown_name_lists_the_registered_ones() -> None:
    with pytest.raises(ScenarioError) as info:
        _registry().get("sprocket")
    message = _one_line(info)
    assert message.startswith("unknown widget type 'sprocket'; the registered ones are: gear, wheel")
    assert "module:Class" in message


def test_the_global_registries_hold_the_shipped_types() -> None:
    assert {"robust", "pd", "impedance", "sliding-mode", "force-position"} <= set(
        pinforce.CONTROLLERS.names()
    )
    assert {"wall", "plane", "paper-model", "none"} <= set(pinforce.ENVIRONMENTS.names())
    assert {"circle", "circle3d", "segment", "point"} <= set(pinforce.TRAJECTORIES.names())
    with pytest.raises(
        ScenarioError, match=r"unknown controller type 'x'; the registered ones are: .*robust"
    ):
        pinforce.CONTROLLERS.get("x")


def _plugin(folder: Path, module: str, source: str) -> str:
    """Write ``module`` into ``folder``; the test's own module name, so no other test imports it."""
    (folder / f"{module}.py").write_text(textwrap.dedent(source))
    return module


@pytest.fixture
def plugins(tmp_path: Path, monkeypatch: pytest.MonkeyPatch):
    """A folder for plug-in modules; modules imported from it are forgotten afterwards."""
    before = set(sys.modules)
    yield tmp_path
    for name in set(sys.modules) - before:
        if name.startswith("pf_plugin_"):
            monkeypatch.delitem(sys.modules, name, raising=False)


GOOD = """
import numpy as np

from pinforce import FixedPoint, Trajectory

class Sprocket(Trajectory):
    title = "sprocket"

    @classmethod
    def from_params(cls, params, context):
        return cls()

    @property
    def p(self):
        return 1

    def sample(self, t):
        return FixedPoint([3.0]).sample(t)

class Untitled(FixedPoint):
    pass

class NotAWidget:
    title = "not a widget"

    @classmethod
    def from_params(cls, params, context):
        return cls()
"""


def test_module_class_is_imported_from_a_search_folder(plugins: Path) -> None:
    module = _plugin(plugins, "pf_plugin_good", GOOD)
    registry = _registry()
    cls = registry.get(f"{module}:Sprocket", search=[plugins])
    assert cls.__name__ == "Sprocket" and cls().sample(0.0).Xd[0] == 3.0
    assert str(plugins.resolve()) not in sys.path  # the folder is searched meanwhile only
    assert registry.names() == ["gear", "wheel"]  # looked up, not registered


def test_module_not_found_in_the_search_folders(plugins: Path) -> None:
    with pytest.raises(ScenarioError) as info:
        _registry().get("pf_plugin_absent:Thing", search=[plugins])
    message = _one_line(info)
    assert "widget type 'pf_plugin_absent:Thing': module 'pf_plugin_absent' does not import" in message
    assert "ModuleNotFoundError" in message and f"looked for in {plugins}, sys.path" in message


def test_a_module_that_fails_to_import(plugins: Path) -> None:
    module = _plugin(plugins, "pf_plugin_broken", "import math\nRATIO = 1 / 0\n")
    with pytest.raises(ScenarioError) as info:
        _registry().get(f"{module}:Sprocket", search=[plugins])
    message = _one_line(info)
    assert f"module '{module}' does not import (ZeroDivisionError: division by zero)" in message
    assert str(plugins.resolve()) not in sys.path


def test_a_missing_class(plugins: Path) -> None:
    module = _plugin(plugins, "pf_plugin_missing", GOOD)
    with pytest.raises(ScenarioError) as info:
        _registry().get(f"{module}:Pinion", search=[plugins])
    assert _one_line(info) == f"widget type '{module}:Pinion': module '{module}' has no 'Pinion'"


def test_a_class_that_is_not_a_subclass(plugins: Path) -> None:
    module = _plugin(plugins, "pf_plugin_foreign", GOOD)
    with pytest.raises(ScenarioError) as info:
        _registry().get(f"{module}:NotAWidget", search=[plugins])
    message = _one_line(info)
    assert f"widget type '{module}:NotAWidget' is <class '{module}.NotAWidget'>" in message
    assert "not a subclass of pinforce's Trajectory" in message


def test_a_subclass_without_title_or_from_params(plugins: Path) -> None:
    module = _plugin(plugins, "pf_plugin_untitled", GOOD)
    registry = _registry()
    # Untitled(FixedPoint) inherits both from FixedPoint, a type of its own: that is defined, so accepted.
    assert registry.get(f"{module}:Untitled", search=[plugins]).title == "fixed point"
    with pytest.raises(ScenarioError) as info:
        registry.add("untitled", Untitled)  # inherits them from the base class only
    assert _one_line(info) == "widget type 'untitled' (Untitled) does not define title, from_params"


def test_a_subclass_with_abstract_methods() -> None:
    with pytest.raises(ScenarioError) as info:
        _registry().add("abstract", Abstract)
    assert _one_line(info) == "widget type 'abstract' (Abstract) does not define p, sample"


def test_a_name_without_module_or_class() -> None:
    for spec in (":Gear", "module:"):
        with pytest.raises(ScenarioError, match=f"'{spec}' is not of the form 'module:Class'"):
            _registry().get(spec)


class _EntryPoint:
    """What importlib.metadata.entry_points yields: a name, a value, and load()."""

    def __init__(self, name: str, value: str, load) -> None:
        self.name, self.value, self._load = name, value, load

    def load(self):
        return self._load()


def _broken_load():
    raise ImportError("No module named 'widgets_extra'")


def test_installed_plugins_are_registered_and_a_broken_one_only_warns(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    asked: list[str | None] = []

    def entry_points(group=None):
        asked.append(group)
        return [
            _EntryPoint("sprocket", "widgets.sprocket:Sprocket", lambda: Wheel),
            _EntryPoint("broken", "widgets_extra.broken:Broken", _broken_load),
            _EntryPoint("gear", "widgets.other:Gear", lambda: Wheel),  # a taken name: skipped
        ]

    monkeypatch.setattr(importlib.metadata, "entry_points", entry_points)
    registry = _registry()
    with pytest.warns(PluginWarning) as caught:
        names = registry.names()
    assert names == ["gear", "sprocket", "wheel"]
    assert asked == [GROUP]
    (warning,) = caught
    message = str(warning.message)
    assert "widget plug-in 'broken'" in message and "widgets_extra.broken:Broken" in message
    assert GROUP in message and "ImportError: No module named 'widgets_extra'" in message
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # loaded once: no second warning
        assert registry.get("sprocket") is Wheel and registry.get("gear") is Gear
        assert registry.get("wheel") is Wheel
        with pytest.raises(
            ScenarioError, match="unknown widget type 'broken'; the registered ones are: gear, sprocket"
        ):
            registry.get("broken")
    assert asked == [GROUP]


def test_a_plugin_that_is_not_a_type_only_warns(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(
        importlib.metadata,
        "entry_points",
        lambda group=None: [
            _EntryPoint("abstract", "widgets:Abstract", lambda: Abstract),
            _EntryPoint("thing", "widgets:thing", lambda: object()),
        ],
    )
    registry = _registry()
    with pytest.warns(PluginWarning) as caught:
        assert registry.get("gear") is Gear  # a lookup of another name works
    messages = sorted(str(w.message) for w in caught)
    assert len(messages) == 2
    assert "'abstract'" in messages[0] and "does not define p, sample" in messages[0]
    assert "'thing'" in messages[1] and "not a subclass of pinforce's Trajectory" in messages[1]
    assert registry.names() == ["gear", "wheel"]
