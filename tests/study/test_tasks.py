"""A sweep's tasks: the spec expanded into indexed runs, reproducible draws, overrides by dotted key,
and each task self-contained (it carries its URDF; a worker needs no file of the user's)."""

from __future__ import annotations

import pickle
import shutil
import warnings
from pathlib import Path

import pytest

from helpers import PAPER, PLANAR3, ROOT, dump_toml, paper_table
from helpers import TINY_SWEEP as TINY
from pinforce.errors import SweepError
from pinforce.scenario.typed import IgnoredKeyWarning
from pinforce.study.executors import execute
from pinforce.study.spec import load_spec
from pinforce.study.tasks import expand, run_seed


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


@pytest.mark.parametrize(
    ("name", "runs"), [("study", 180), ("table", 20), ("tiny", 4), ("monitor", 101), ("plants", 4)]
)
def test_shipped_specs_expand_into_valid_runs(name: str, runs: int) -> None:
    """Each run's scenario is validated on the way. Only the study's chattering part sets a key that
    some of its runs do not read, knowingly: law (8) is its flat series across the boundary layer."""
    path = ROOT / "examples" / "sweeps" / f"{name}.toml"
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", IgnoredKeyWarning)
        tasks = expand(load_spec(path))
    assert len(tasks) == runs
    expected = ["part chattering: controller.boundary_layer (read by 'sliding-mode', not by 'robust')"]
    assert [str(w.message).partition(", ")[2].partition(" is set")[0] for w in caught] == (
        expected if name == "study" else []
    )
    assert {p.stem for p in path.parent.glob("*.toml")} == {"study", "table", "tiny", "monitor", "plants"}


def test_a_base_scenario_that_is_not_toml_is_named(tmp_path: Path) -> None:
    base = tmp_path / "broken.toml"
    base.write_text("[robot\n")
    text = TINY.replace(f'scenario = "{PAPER.as_posix()}"', f'scenario = "{base.as_posix()}"')
    assert text != TINY
    with pytest.raises(SweepError, match=r"base scenario .*broken\.toml is not valid TOML"):
        _tasks(tmp_path, text)


def test_a_grid_value_refused_at_load_names_its_part_and_run(tmp_path: Path) -> None:
    """What the load checks catch stops the sweep at expansion, naming the run; what only building
    catches becomes an error row (tests/study/test_sweep.py)."""
    text = TINY.replace('"environment.delta_Ke" = [0.0, 200.0]', '"controller.Kv" = [200.0, -1.0]')
    with pytest.raises(
        SweepError, match=r"part 'grid', run 1 \(controller\.type = 'robust', controller\.Kv = -1\.0\)"
    ):
        _tasks(tmp_path, text)
    with pytest.raises(SweepError, match=r"controller\.Kv must be > 0"):
        _tasks(tmp_path, text)


def test_every_run_may_break_its_preconditions_unless_the_spec_says_otherwise(tmp_path: Path) -> None:
    tasks = _tasks(tmp_path)
    assert all(t.table["simulation"]["allow_unstable"] is True for t in tasks)
    strict = _tasks(tmp_path, TINY.replace("[base]\n", '[base]\n"simulation.allow_unstable" = false\n'))
    assert all(t.table["simulation"]["allow_unstable"] is False for t in strict)


def test_a_task_carries_its_urdf_and_runs_after_the_scenario_folder_is_gone(tmp_path: Path) -> None:
    folder = tmp_path / "mine"
    folder.mkdir()
    shutil.copy(PLANAR3, folder / "arm.urdf")
    table = paper_table()
    table["robot"]["urdf"] = "arm.urdf"  # relative to the scenario, as a user writes it
    (folder / "scenario.toml").write_text(dump_toml(table) + "\n")
    spec = folder / "spec.toml"
    spec.write_text(TINY.replace(PAPER.as_posix(), "scenario.toml"))
    tasks = expand(load_spec(spec))
    assert all(t.urdf_text == PLANAR3.read_text() for t in tasks)
    here = execute(tasks[0])
    shutil.rmtree(folder)
    there = execute(tasks[0])  # as on a worker that never had the folder
    assert there["status"] == "completed", there["message"]
    assert {k: v for k, v in there.items() if not k.startswith("_")} == {
        k: v for k, v in here.items() if not k.startswith("_")
    }


@pytest.mark.filterwarnings("ignore::pinforce.scenario.typed.IgnoredKeyWarning")
def test_a_task_is_small() -> None:
    tasks = expand(load_spec(ROOT / "examples" / "sweeps" / "study.toml"))
    sizes = [len(pickle.dumps(t)) for t in tasks]
    assert max(sizes) < 20_000  # bytes: the scenario table and planar3's URDF text
    by_name = expand(load_spec(ROOT / "examples" / "sweeps" / "table.toml"))  # the UR5 by name
    assert all(t.urdf_text is None for t in by_name) and max(len(pickle.dumps(t)) for t in by_name) < 5_000


def test_a_swept_key_that_the_chosen_type_does_not_read_is_one_warning_for_the_sweep(tmp_path: Path) -> None:
    """A grid over law (8)'s K with PD in it: PD's runs would repeat one run under two names. One line
    names the key, the part and the types; the base scenario's own law-(8) keys, unread by PD, are not
    warned of (TINY's grid over laws stays quiet)."""
    spec = TINY.replace('"environment.delta_Ke" = [0.0, 200.0]', '"controller.K" = [10.0, 30.0]')
    with pytest.warns(IgnoredKeyWarning) as caught:
        tasks = _tasks(tmp_path, spec)
    assert len(tasks) == 6
    (line,) = [str(w.message) for w in caught]
    assert "part grid: controller.K (read by " in line and "not by 'pd') is set but changes nothing" in line
    with warnings.catch_warnings():
        warnings.simplefilter("error", IgnoredKeyWarning)
        _tasks(tmp_path)


def test_a_task_of_an_mjcf_robot_is_keyed_by_its_scene(tmp_path: Path) -> None:
    """The scene's text is part of a run's key: a changed scene is a new run for --resume."""
    folder = tmp_path / "mine"
    folder.mkdir()
    scene = ROOT / "examples" / "mjcf"
    shutil.copy(scene / "planar3_scene.xml", folder / "planar3_scene.xml")
    shutil.copy(scene / "planar3_mjcf.toml", folder / "scenario.toml")
    spec = folder / "spec.toml"
    spec.write_text(TINY.replace(PAPER.as_posix(), "scenario.toml"))
    tasks = expand(load_spec(spec))
    assert all(t.urdf_text == (scene / "planar3_scene.xml").read_text() for t in tasks)
    text = (folder / "planar3_scene.xml").read_text()
    (folder / "planar3_scene.xml").write_text(text.replace('size="0.01"', 'size="0.012"'))
    changed = expand(load_spec(spec))
    assert [t.key for t in changed] != [t.key for t in tasks] and len(changed) == len(tasks)
    assert execute(changed[0])["status"] == "completed"
