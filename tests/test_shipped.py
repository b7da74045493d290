"""What pinforce ships beside its code: robots/ and examples/ found by name, written out, and
packaged by setup.py as pinforce.shipped reads them (.ci/check-wheel installs the real wheel)."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import pytest

from helpers import PAPER, PLANAR3, ROOT
from pinforce import shipped
from pinforce.cli.main import main
from pinforce.errors import PinforceError, ScenarioError, SweepError
from pinforce.scenario.load import load_scenario


def _status(argv: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str, str]:
    try:
        status = main(argv)
    except SystemExit as exc:
        status = int(exc.code or 0)
    out, err = capsys.readouterr()
    return status, out, err


def test_a_checkout_reads_the_repository_s_own_folders() -> None:
    assert shipped.root() == ROOT
    assert shipped.robot_file("planar3/planar3.urdf") == PLANAR3


def test_shipped_names_are_the_files_of_the_examples() -> None:
    scenarios = shipped.names()
    assert scenarios["paper"] == PAPER
    assert {"ur5_table", "joint_pd_on_ball", "monitor_step"} <= set(scenarios)
    assert shipped.names("sweep")["tiny"] == ROOT / "examples" / "sweeps" / "tiny.toml"


def test_a_name_finds_the_shipped_file_and_a_path_stays_a_path(tmp_path: Path, monkeypatch) -> None:
    assert shipped.find("paper") == PAPER
    assert shipped.find(Path("paper")) == PAPER
    assert shipped.find("tiny", "sweep").name == "tiny.toml"
    assert shipped.find("elsewhere/paper.toml") == Path("elsewhere/paper.toml")  # the loader says not found
    monkeypatch.chdir(tmp_path)
    (tmp_path / "paper").write_text("")  # a file of that name is what the user meant
    assert shipped.find("paper") == Path("paper")


@pytest.mark.parametrize("kind, error", [("scenario", ScenarioError), ("sweep", SweepError)])
def test_an_unknown_name_is_refused_naming_the_shipped_ones(kind: str, error: type) -> None:
    with pytest.raises(error, match=r"'papr' is neither a .* file nor a shipped .*the shipped ones are: .*"):
        shipped.find("papr", kind)
    with pytest.raises(error) as caught:
        shipped.find("papr", kind)
    assert ("paper" if kind == "scenario" else "tiny") in str(caught.value)


def test_a_missing_robot_file_says_where_it_looked() -> None:
    with pytest.raises(PinforceError, match=r"pinforce ships no robot file nope\.urdf"):
        shipped.robot_file("nope.urdf")


def test_written_examples_run_as_they_do_in_the_repository(tmp_path: Path) -> None:
    written = shipped.write_examples(tmp_path / "mine")
    assert {p.relative_to(tmp_path / "mine") for p in written} == set(shipped.shipped_files())
    paper = load_scenario(tmp_path / "mine" / "examples" / "scenarios" / "paper.toml")
    urdf = paper.resolve(paper.robot.urdf)
    assert urdf.resolve() == (tmp_path / "mine" / "robots" / "planar3" / "planar3.urdf")
    assert urdf.read_bytes() == PLANAR3.read_bytes()


def test_run_by_name_runs_the_shipped_paper(tmp_path: Path, capsys) -> None:
    out = tmp_path / "run"
    argv = ["run", "paper", "--no-viewer", "--out", str(out), "--set", "simulation.duration=0.02"]
    status, _, err = _status(argv, capsys)
    assert status == 0, err
    summary = json.loads((out / "summary.json").read_text())
    assert (summary["scenario"], summary["robot"]) == ("paper", "planar3")


def test_run_of_an_unknown_name_is_one_line_naming_the_shipped_ones(tmp_path: Path, capsys) -> None:
    status, _, err = _status(["run", "papr", "--no-viewer", "--out", str(tmp_path / "r")], capsys)
    assert status == 2 and len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert "shipped ones are:" in err and "paper" in err
    assert not (tmp_path / "r").exists()


def _setup_py():
    spec = importlib.util.spec_from_file_location("pinforce_setup", ROOT / "setup.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)  # setup() runs only as __main__, as the build backend runs it
    return module


def test_the_wheel_packages_what_pinforce_shipped_reads() -> None:
    """setup.py copies into pinforce/data/ exactly the files pinforce.shipped finds, at the same
    relative places (so a scenario's ../../robots/... resolves in the installed package)."""
    setup = _setup_py()
    assert setup.SHIPPED == shipped.FOLDERS and setup.SUFFIXES == shipped.SUFFIXES
    assert sorted(setup.shipped_files()) == sorted(shipped.shipped_files())
    assert Path("robots/planar3/planar3.urdf") in setup.shipped_files()
    assert Path("examples/circle_track.py") in setup.shipped_files()


def test_an_installed_package_reads_its_data_folder(tmp_path: Path, monkeypatch) -> None:
    """A package folder with data/robots and data/examples (as the wheel installs it) is preferred."""
    package = tmp_path / "site-packages" / "pinforce"
    for folder in shipped.FOLDERS:
        (package / "data" / folder).mkdir(parents=True)
    monkeypatch.setattr(shipped, "__file__", str(package / "shipped.py"))
    assert shipped.root() == package / "data"
    (package / "data" / "robots").rmdir()
    with pytest.raises(PinforceError, match="shipped robots and examples are missing"):
        shipped.root()
