"""Which plug-in raised: the innermost frame of a plug-in's package in the traceback names it; pinforce's
own errors stay bugs, and a stray SystemExit becomes one."""

from __future__ import annotations

import types

import pytest

from pinforce.errors import ScenarioError
from pinforce.study.plugins import PluginFailure, guarded, plugin_packages

TABLE = {"controller": {"type": "my_laws.pid:Pid"}, "environment": {"type": "wall"}}


def _module(name: str, source: str) -> types.ModuleType:
    """A module ``name`` made from ``source``, as a plug-in's would be imported (not kept in sys.modules)."""
    module = types.ModuleType(name)
    exec(compile(source, f"<{name}>", "exec"), module.__dict__)
    return module


def test_the_plug_ins_of_a_table_are_named_by_their_top_level_package() -> None:
    assert plugin_packages(TABLE) == {"my_laws": "controller type 'my_laws.pid:Pid'"}
    assert plugin_packages({"controller": {"type": "robust"}}) == {}


def test_an_exception_raised_in_a_plug_in_names_it() -> None:
    laws = _module("my_laws.pid", "def compute():\n    raise SystemExit(0)\n")
    with pytest.raises(PluginFailure, match=r"^controller type 'my_laws\.pid:Pid' failed: SystemExit: 0$"):
        with guarded(TABLE):
            laws.compute()


def test_an_exception_of_pinforce_stays_a_bug_and_a_stray_system_exit_becomes_one() -> None:
    with pytest.raises(ZeroDivisionError), guarded(TABLE):
        _ = 1 / 0
    with pytest.raises(RuntimeError, match=r"SystemExit\(0\) raised inside a run"), guarded(TABLE):
        raise SystemExit(0)
    with pytest.raises(ScenarioError, match="bad input"), guarded(TABLE):  # pinforce's own pass as they are
        raise ScenarioError("bad input")
