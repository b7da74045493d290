"""Sweep specs: expansion into runs, reproducible draws, overrides by dotted key."""

from __future__ import annotations

from pathlib import Path

import pytest
from helpers import PAPER, ROOT
from helpers import TINY_SWEEP as TINY

from pinforce.errors import SweepError
from pinforce.sweep_spec import expand, load_spec, run_seed


def _tasks(tmp_path: Path, text: str = TINY):
    path = tmp_path / "spec.toml"
    path.write_text(text)
    return expand(load_spec(path))


def test_grid_and_samples_expand_into_indexed_runs(tmp_path: Path) -> None:
    tasks = _tasks(tmp_path)
    assert [t.index for t in tasks] == list(range(6))  # 2 × 2 grid, then 2 random samples
    assert [t.part for t in tasks] == ["grid"] * 4 + ["noise"] * 2
    assert {(t.params["controller.type"], t.params["environment.delta_Ke"]) for t in tasks[:4]} == {
        ("robust", 0.0),
        ("robust", 200.0),
        ("pd", 0.0),
        ("pd", 200.0),
    }
    for task in tasks[4:]:
        assert 0.8 <= task.params["uncertainty.mass_scale"] <= 1.2
        assert task.table["uncertainty"]["noise_q"] == 1e-4
    assert all(t.table["simulation"]["duration"] == 0.1 for t in tasks)
    assert [t.table["uncertainty"]["seed"] for t in tasks] == [run_seed(11, i) for i in range(6)]


def test_draws_follow_the_seed(tmp_path: Path) -> None:
    draws = [t.params for t in _tasks(tmp_path)[4:]]
    assert draws == [t.params for t in _tasks(tmp_path)[4:]]
    other = [t.params for t in _tasks(tmp_path, TINY.replace("seed = 11", "seed = 12"))[4:]]
    assert other != draws


@pytest.mark.parametrize(("name", "runs"), [("study", 180), ("table", 20), ("tiny", 4)])
def test_shipped_specs_expand_into_valid_runs(name: str, runs: int) -> None:
    path = ROOT / "examples" / "sweeps" / f"{name}.toml"
    tasks = expand(load_spec(path))  # each run's scenario is validated on the way
    assert len(tasks) == runs
    assert {p.stem for p in path.parent.glob("*.toml")} == {"study", "table", "tiny"}


def test_a_base_scenario_that_is_not_toml_is_named(tmp_path: Path) -> None:
    base = tmp_path / "broken.toml"
    base.write_text("[robot\n")
    text = TINY.replace(f'scenario = "{PAPER.as_posix()}"', f'scenario = "{base.as_posix()}"')
    assert text != TINY
    with pytest.raises(SweepError, match=r"base scenario .*broken\.toml is not valid TOML"):
        _tasks(tmp_path, text)
