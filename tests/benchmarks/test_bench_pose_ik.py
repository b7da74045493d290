"""benchmarks/bench_pose_ik.py: pink's warnings go to logging, counted, and reach the terminal only
with --verbose; no timing is asserted."""

from __future__ import annotations

import importlib.util
import logging
from types import ModuleType

import pytest

from helpers import ROOT


@pytest.fixture
def bench() -> ModuleType:
    spec = importlib.util.spec_from_file_location("bench_pose_ik", ROOT / "benchmarks" / "bench_pose_ik.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    root = logging.getLogger()
    level = root.level
    yield module
    for handler in root.handlers[:]:  # the bench's own, not pytest's
        formatter = handler.formatter
        if isinstance(handler, module.Counted) or (formatter and formatter._fmt == module.FORMAT):
            root.removeHandler(handler)
    root.setLevel(level)


def _pink_warns() -> None:
    """What pink does at a step out of the joint limits (pink/configuration.py)."""
    logging.warning("Value %f at index %d is out of limits: [%f, %f]", -3.0718, 3, -3.0718, -0.0698)


def test_pink_s_warnings_are_counted_and_kept_off_the_terminal(bench, capsys) -> None:
    counted = bench.route_logging(verbose=False)
    _pink_warns()
    _pink_warns()
    assert counted.count == 2
    assert capsys.readouterr().err == ""


def test_verbose_shows_them(bench, capsys) -> None:
    counted = bench.route_logging(verbose=True)
    _pink_warns()
    assert counted.count == 1
    assert "WARNING:root: Value -3.071800 at index 3 is out of limits" in capsys.readouterr().err


def test_a_run_prints_its_figures_and_the_warning_count_and_no_warning(bench, capsys) -> None:
    bench.ARMS = {"ur5": bench.ARMS["ur5"]}  # one arm, one pose: the script's path, in a second
    bench.main(["--targets", "1"])
    out, err = capsys.readouterr()
    assert "ur5_dls_then_pink: {'solved'" in out and "logged_warnings: " in out
    assert "WARNING" not in err
