"""Run folders: a fresh one per run with 'latest', --out never mixing two runs, one writer at a time, and a
previous run kept whole until its replacement is complete."""

from __future__ import annotations

import os
import re
from pathlib import Path

import pytest

import pinforce
from pinforce.files import UnwritableFolder
from pinforce.scenario import folder
from pinforce.scenario.folder import LOCK, RUN_FILES, STAGING, RunFolder, check_name


def _write_run(where: Path, text: str, names: tuple[str, ...] = RUN_FILES[:2]) -> None:
    for name in names:
        (where / name).write_text(f"{text} {name}")


def _siblings(path: Path) -> list[str]:
    return sorted(p.name for p in path.parent.iterdir())


def test_a_fresh_folder_per_run_and_latest_points_at_the_newest_with_a_run(
    tmp_path: Path, monkeypatch
) -> None:
    monkeypatch.setattr(folder.time, "strftime", lambda fmt: "20261214-120000")
    with RunFolder(None, "paper", root=tmp_path) as first:
        assert first.path == tmp_path / "paper" / f"20261214-120000-{os.getpid()}" and first.path.is_dir()
        assert (first.path / LOCK).read_text() == f"{os.getpid()}\n"
        _write_run(first.files, "first")
        assert first.commit() == first.path
    assert not (first.path / LOCK).exists()
    latest = tmp_path / "paper" / "latest"
    assert latest.is_symlink() and latest.resolve() == first.path.resolve()
    with RunFolder(None, "paper", root=tmp_path) as second:  # the same second: a suffix, not the same folder
        assert second.path == first.path.with_name(f"{first.path.name}-2")
    assert latest.resolve() == first.path.resolve()  # the second wrote no run: latest stays
    assert not second.path.exists() and _siblings(first.path) == [first.path.name, "latest"]


def test_the_files_are_staged_beside_the_folder_and_moved_in_at_commit(tmp_path: Path) -> None:
    out = tmp_path / "out"
    with RunFolder(out, "paper") as run:
        assert run.files.parent == tmp_path and run.files.name == f".out{STAGING}{os.getpid()}"
        _write_run(run.files, "new")
        assert sorted(p.name for p in out.iterdir()) == [LOCK]  # nothing in the folder before the commit
        run.commit()
        assert (out / RUN_FILES[0]).read_text() == f"new {RUN_FILES[0]}"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]


def test_out_holding_another_run_is_refused_without_overwrite(tmp_path: Path) -> None:
    out = tmp_path / "a" / "b"
    out.mkdir(parents=True)
    _write_run(out, "old")
    with pytest.raises(
        pinforce.PinforceError, match=r"holds another run \(summary.json, trajectory.npz\); pass --overwrite"
    ):
        RunFolder(out, "paper").open()
    assert not (out / LOCK).exists()  # a refused folder is not left locked
    assert _siblings(out) == ["b"]  # nor staged


def test_overwrite_keeps_the_previous_run_whole_until_the_new_one_is_committed(tmp_path: Path) -> None:
    """Until commit the old files are untouched; at commit the new run's files replace them, the old run's
    files that the new one lacks go, and files that are not pinforce's stay."""
    out = tmp_path / "out"
    out.mkdir()
    _write_run(out, "old", (*RUN_FILES[:2], "fig6_orientation.png"))
    (out / "notes.txt").write_text("mine")
    with RunFolder(out, "paper", overwrite=True) as run:
        assert run.previous == ["summary.json", "trajectory.npz", "fig6_orientation.png"]
        _write_run(run.files, "new")
        assert (out / "summary.json").read_text() == "old summary.json"
        assert (out / "fig6_orientation.png").exists()
        run.commit()
    assert sorted(p.name for p in out.iterdir()) == ["notes.txt", "summary.json", "trajectory.npz"]
    assert (out / "summary.json").read_text() == "new summary.json"
    assert _siblings(out) == ["out"]


@pytest.mark.parametrize("how", ["failed", "discarded"])
def test_a_run_that_fails_leaves_the_previous_run_and_no_staging(tmp_path: Path, how: str) -> None:
    out = tmp_path / "out"
    out.mkdir()
    _write_run(out, "old")
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    with pytest.raises(pinforce.UnstableGains), RunFolder(out, "paper", overwrite=True) as run:
        _write_run(run.files, "new")
        if how == "discarded":
            run.discard()
            assert run.files == out
        raise pinforce.UnstableGains("condition (10) is broken")
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before and _siblings(out) == ["out"]


def test_an_incomplete_run_does_not_replace_a_previous_one(tmp_path: Path) -> None:
    """A diverged or interrupted run beside a previous run is kept in out.partial (then out.partial-2)."""
    out = tmp_path / "out"
    out.mkdir()
    _write_run(out, "old")
    for k, name in enumerate(["out.partial", "out.partial-2"]):
        with RunFolder(out, "paper", overwrite=True) as run:
            _write_run(run.files, f"diverged {k}")
            assert run.commit(complete=False) == tmp_path / name
        assert (tmp_path / name / "summary.json").read_text() == f"diverged {k} summary.json"
    assert (out / "summary.json").read_text() == "old summary.json" and not (out / LOCK).exists()
    with RunFolder(tmp_path / "new", "paper") as run:  # no previous run: an incomplete run is the run
        _write_run(run.files, "diverged")
        assert run.commit(complete=False) == tmp_path / "new"


def test_a_commit_that_fails_is_one_error_and_keeps_the_previous_run(tmp_path: Path, monkeypatch) -> None:
    import errno

    out = tmp_path / "out"
    out.mkdir()
    _write_run(out, "old")

    replace, calls = os.replace, []

    def full(src: str, dst: str) -> None:  # the first file goes in, the second cannot
        calls.append(dst)
        if len(calls) > 1:
            raise OSError(errno.ENOSPC, "No space left on device")
        replace(src, dst)

    with RunFolder(out, "paper", overwrite=True) as run:
        _write_run(run.files, "new")
        monkeypatch.setattr(folder.os, "replace", full)
        with pytest.raises(
            UnwritableFolder, match=rf"cannot move the run's files into {re.escape(str(out))}"
        ):
            run.commit()
        monkeypatch.undo()
    assert len(calls) == 2  # one new file was in, and was moved back out
    assert {p.name: p.read_text() for p in out.iterdir()} == {n: f"old {n}" for n in RUN_FILES[:2]}
    assert _siblings(out) == ["out"]


def test_staging_folders_of_killed_writers_are_removed(tmp_path: Path) -> None:
    out = tmp_path / "out"
    (tmp_path / f".out{STAGING}99999999").mkdir(parents=True)
    (out / f"{STAGING}99999998").mkdir(parents=True)
    (tmp_path / f".other{STAGING}99999997").mkdir()  # another folder's: left alone
    with RunFolder(out, "paper"):
        pass
    assert sorted(p.name for p in tmp_path.iterdir()) == [f".other{STAGING}99999997", "out"]
    assert list(out.iterdir()) == []


def test_out_that_is_a_file_is_refused(tmp_path: Path) -> None:
    out = tmp_path / "file"
    out.write_text("x")
    with pytest.raises(pinforce.PinforceError, match=r"--out .*file is a file, not a folder"):
        RunFolder(out, "paper").open()


def test_the_lock_is_released_and_the_folder_removed_when_the_run_fails(tmp_path: Path) -> None:
    out = tmp_path / "run"
    with pytest.raises(pinforce.UnstableGains), RunFolder(out, "paper"):
        raise pinforce.UnstableGains("condition (10) is broken")
    assert not out.exists() and list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("name", ["", "a/b", "..", ".", ".hidden", "a b", "../up"])
def test_names_that_cannot_name_a_folder_are_refused(name: str, tmp_path: Path) -> None:
    with pytest.raises(pinforce.PinforceError, match="cannot name a run folder"):
        check_name(name, "scenario name")
    with pytest.raises(
        pinforce.PinforceError, match=re.escape(f"scenario name {name!r} cannot name a run folder")
    ):
        RunFolder(None, name, root=tmp_path)


@pytest.mark.parametrize("name", ["paper", "ur5_table", "v1.2+test-3"])
def test_good_names(name: str) -> None:
    assert check_name(name, "scenario name") == name
