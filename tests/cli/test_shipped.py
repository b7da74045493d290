"""``pinforce examples DIR`` and ``pinforce demo [FLAGS]`` through the command line's entry point:
exit status, one line on stderr, no traceback, nothing overwritten."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from pinforce.cli.main import main


def _status(argv: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str, str]:
    try:
        status = main(argv)
    except SystemExit as exc:  # argparse's usage errors
        status = int(exc.code or 0)
    out, err = capsys.readouterr()
    return status, out, err


def test_examples_into_a_folder_that_has_them_is_refused_and_changes_nothing(tmp_path, capsys) -> None:
    status, out, _ = _status(["examples", str(tmp_path)], capsys)
    assert status == 0 and f"files in {tmp_path}" in out
    edited = tmp_path / "examples" / "scenarios" / "paper.toml"
    edited.write_text("# mine\n")
    status, _, err = _status(["examples", str(tmp_path)], capsys)
    assert status == 2 and len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert "already exists" in err and "give a new or empty folder" in err
    assert edited.read_text() == "# mine\n"


def test_examples_into_an_unwritable_place_is_one_line(tmp_path: Path, capsys) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("")
    status, _, err = _status(["examples", str(blocker / "sub")], capsys)
    assert status == 2 and len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert "cannot write the examples into" in err


def test_pinforce_demo_passes_its_flags_to_the_script(tmp_path: Path, capsys) -> None:
    out = tmp_path / "demo"
    status = main(["demo", "--no-viewer", "--out", str(out), "--set", "simulation.duration=0.02"])
    assert status == 0, capsys.readouterr().err
    summary = json.loads((out / "summary.json").read_text())
    assert (summary["scenario"], summary["steps"]) == ("paper", 40)
    assert f"results in {out}" in capsys.readouterr().out


def test_pinforce_demo_help_is_circle_track_s(capsys) -> None:
    status, out, _ = _status(["demo", "--help"], capsys)
    assert status == 0 and "circle_track.py" in out and "--scenario" in out


def test_examples_needs_a_folder(capsys) -> None:
    status, _, err = _status(["examples", " "], capsys)
    assert status == 2 and len(err.strip().splitlines()) == 1 and "give a path" in err
