"""benchmarks/bench_pose_ik.py: pink's warnings go to logging, counted, and reach the terminal only
with --verbose; no timing is asserted."""

from __future__ import annotations

import importlib.util
from types import ModuleType

import pytest

from helpers import ROOT
from pinforce.robot.pink_ik import LOG


@pytest.fixture
def bench() -> ModuleType:
    spec = importlib.util.spec_from_file_location("bench_pose_ik", ROOT / "benchmarks" / "bench_pose_ik.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    handlers, level = LOG.handlers[:], LOG.level
    yield module
    LOG.handlers[:] = handlers
    LOG.setLevel(level)


def _pink_warns() -> None:
    """What pinforce logs when pink warns at a step out of the joint limits (robot/pink_ik.py)."""
    LOG.debug("pink: Value %f at index %d is out of limits: [%f, %f]", -3.0718, 3, -3.0718, -0.0698)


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
    assert (
        "DEBUG:pinforce.robot.pink_ik: pink: Value -3.071800 at index 3 is out of limits"
        in capsys.readouterr().err
    )


def test_a_run_prints_its_figures_and_the_warning_count_and_no_warning(bench, capsys) -> None:
    bench.ARMS = {"ur5": bench.ARMS["ur5"]}  # one arm, one pose: the script's path, in a second
    bench.main(["--targets", "1"])
    out, err = capsys.readouterr()
    assert "ur5_dls_then_pink: {'solved'" in out and "logged_warnings: " in out
    assert "WARNING" not in err
