"""Run folders: a fresh one per run with 'latest', --out never mixing two runs, one writer at a time."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

import pinforce
from pinforce.scenario import folder
from pinforce.scenario.folder import LOCK, RUN_FILES, RunFolder, check_name


def _dead_pid() -> int:
    proc = subprocess.Popen([sys.executable, "-c", "pass"])
    proc.wait()
    return proc.pid


def test_a_fresh_folder_per_run_and_latest_points_at_the_newest_with_a_run(
    tmp_path: Path, monkeypatch
) -> None:
    monkeypatch.setattr(folder.time, "strftime", lambda fmt: "20261214-120000")
    with RunFolder(None, "paper", root=tmp_path) as first:
        assert first.path == tmp_path / "paper" / f"20261214-120000-{os.getpid()}" and first.path.is_dir()
        assert (first.path / LOCK).read_text() == f"{os.getpid()}\n"
        (first.path / "summary.json").write_text("{}")
    assert not (first.path / LOCK).exists()
    latest = tmp_path / "paper" / "latest"
    assert latest.is_symlink() and latest.resolve() == first.path.resolve()
    with RunFolder(None, "paper", root=tmp_path) as second:  # the same second: a suffix, not the same folder
        assert second.path == first.path.with_name(f"{first.path.name}-2")
    assert latest.resolve() == first.path.resolve()  # the second wrote no run: latest stays


def test_out_is_used_as_given_and_never_mixes_two_runs(tmp_path: Path) -> None:
    out = tmp_path / "a" / "b"
    with RunFolder(out, "paper") as run:
        assert run.path == out and out.is_dir()
        for name in RUN_FILES[:2]:
            (out / name).write_text("x")
    (out / "notes.txt").write_text("mine")
    with pytest.raises(
        pinforce.PinforceError, match=r"holds another run \(summary.json, trajectory.npz\); pass --overwrite"
    ):
        RunFolder(out, "paper").open()
    assert not (out / LOCK).exists()  # a refused folder is not left locked
    with RunFolder(out, "paper", overwrite=True):
        assert not any((out / name).exists() for name in RUN_FILES)
    assert (out / "notes.txt").read_text() == "mine"  # only pinforce's files are removed
    assert not (out / "latest").exists() and not (tmp_path / "a" / "latest").exists()  # --out: no 'latest'


def test_out_that_is_a_file_is_refused(tmp_path: Path) -> None:
    out = tmp_path / "file"
    out.write_text("x")
    with pytest.raises(pinforce.PinforceError, match=r"--out .*file is a file, not a folder"):
        RunFolder(out, "paper").open()


def test_one_live_writer_at_a_time_and_a_stale_lock_is_taken_over(tmp_path: Path, capsys) -> None:
    out = tmp_path / "run"
    out.mkdir()
    (out / LOCK).write_text(f"{os.getppid()}\n")  # a live process
    with pytest.raises(pinforce.PinforceError, match=rf"another run \(PID {os.getppid()}\) is writing"):
        RunFolder(out, "paper").open()
    assert (out / LOCK).read_text() == f"{os.getppid()}\n"  # not ours: left alone
    dead = _dead_pid()
    (out / LOCK).write_text(f"{dead}\n")
    with RunFolder(out, "paper"):
        assert (out / LOCK).read_text() == f"{os.getpid()}\n"
    assert f"taking over the stale lock of {out} (PID {dead} is gone)" in capsys.readouterr().err


def test_the_lock_is_released_when_the_run_fails(tmp_path: Path) -> None:
    out = tmp_path / "run"
    with pytest.raises(pinforce.UnstableGains), RunFolder(out, "paper"):
        raise pinforce.UnstableGains("condition (10) is broken")
    assert not (out / LOCK).exists()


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
