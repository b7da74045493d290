"""Comparing finished runs: the table holds each run's own figures; bad folders are refused."""

from __future__ import annotations

import csv
import json
import shutil
from pathlib import Path

import pytest

import pinforce
from helpers import PAPER
from pinforce.cli.main import main
from pinforce.viewing.compare import COLUMNS, labels_of


@pytest.fixture(scope="module")
def two_runs(tmp_path_factory: pytest.TempPathFactory) -> list[Path]:
    """The paper's first 0.2 s under law (8) and under impedance control, written as run folders."""
    folders = []
    for kind in ("robust", "impedance"):
        changes = {"controller.type": kind, "simulation.duration": 0.2}
        scenario = pinforce.load_scenario(PAPER, overrides=changes)
        setup = pinforce.build(scenario)
        out = tmp_path_factory.mktemp(kind)
        pinforce.write_outputs(pinforce.run_simulation(setup), setup, out)
        folders.append(out)
    return folders


def test_the_table_is_each_runs_summary(two_runs: list[Path], tmp_path: Path, capsys) -> None:
    assert main(["compare", *map(str, two_runs), "--out", str(tmp_path)]) == 0
    printed = capsys.readouterr().out
    print(printed)
    with (tmp_path / "compare.csv").open() as f:
        rows = list(csv.DictReader(f))
    assert [r["controller"] for r in rows] == ["robust", "impedance"]
    for row, folder in zip(rows, two_runs, strict=True):
        summary = json.loads((folder / "summary.json").read_text())
        assert row["status"] == "completed" and row["scenario"] == "paper"
        for key, *_ in COLUMNS:
            assert float(row[key]) == pytest.approx(summary[key], rel=1e-12), key
    assert (tmp_path / "compare.png").stat().st_size > 10_000
    assert all(folder.name in printed for folder in two_runs)
    assert [line.split()[1] for line in printed.splitlines()[1:3]] == ["robust", "impedance"]


def test_alike_folder_names_get_their_parents() -> None:
    assert labels_of([Path("a/run"), Path("b/run")]) == ["a/run", "b/run"]
    assert labels_of([Path("a/x"), Path("b/y")]) == ["x", "y"]


def test_bad_folders_are_refused(two_runs: list[Path], tmp_path: Path, capsys) -> None:
    assert main(["compare", str(two_runs[0]), str(tmp_path), "--out", str(tmp_path / "o")]) == 2
    assert "is not a run folder" in capsys.readouterr().err
    assert main(["compare", str(two_runs[0]), "--out", str(tmp_path / "o")]) == 2
    assert "at least two run folders" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()


CORRUPT = {  # what is done to a copy of a run folder: the file then named, and a fragment of the line
    "truncated arrays": ("trajectory.npz", lambda data: data[:1000], "is not a run's arrays"),
    "summary not JSON": ("summary.json", lambda data: b"{", "is not a run's summary"),
}


@pytest.mark.parametrize("case", sorted(CORRUPT))
def test_a_corrupt_run_folder_is_one_line(
    two_runs: list[Path], tmp_path: Path, capsys: pytest.CaptureFixture[str], case: str
) -> None:
    name, damage, fragment = CORRUPT[case]
    broken = tmp_path / "broken"
    shutil.copytree(two_runs[0], broken)
    (broken / name).write_bytes(damage((broken / name).read_bytes()))
    assert main(["compare", str(broken), str(two_runs[1]), "--out", str(tmp_path / "o")]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and str(broken / name) in lines[0] and fragment in lines[0], lines
    assert not (tmp_path / "o").exists()
    assert main(["view", str(broken), "--html"]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and str(broken / name) in lines[0] and fragment in lines[0], lines
    assert not (broken / "animation.html").exists()


def test_a_pose_run_adds_the_orientation_columns_and_a_position_run_shows_a_dash(
    two_runs: list[Path], tmp_path: Path, capsys
) -> None:
    from helpers import ROOT

    scenario = pinforce.load_scenario(
        ROOT / "examples" / "scenarios" / "ur5_table_pose.toml", overrides={"simulation.duration": 0.2}
    )
    setup = pinforce.build(scenario)
    pose = tmp_path / "pose"
    pinforce.write_outputs(pinforce.run_simulation(setup), setup, pose)
    assert main(["compare", str(two_runs[0]), str(pose), "--out", str(tmp_path / "out")]) == 0
    printed = capsys.readouterr().out
    print(printed)
    head, position, oriented = printed.splitlines()[:3]
    assert "rms orientation [rad]" in head and "max orientation [rad]" in head
    assert position.split()[-2:] == ["-", "-"]
    summary = json.loads((pose / "summary.json").read_text())
    assert float(oriented.split()[-1]) == pytest.approx(summary["max_orientation_error_rad"], abs=1e-4)
    with (tmp_path / "out" / "compare.csv").open() as f:
        rows = list(csv.DictReader(f))
    assert float(rows[1]["rms_orientation_error_rad"]) == pytest.approx(summary["rms_orientation_error_rad"])
