"""``pinforce demo`` and ``python -m pinforce.demo``: the shipped circle_track.py, with the flags given."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from helpers import ROOT
from pinforce.demo import SCRIPT, run_demo


def test_the_demo_is_what_make_demo_runs() -> None:
    makefile = (ROOT / "Makefile").read_text()
    assert f"$(BIN)/python {SCRIPT} $(ARGS)" in makefile


def test_the_demo_s_bad_input_is_the_script_s_exit_2(tmp_path: Path, capsys) -> None:
    status = run_demo(["--no-viewer", "--out", str(tmp_path / "d"), "--env", "nowhere"])
    err = capsys.readouterr().err
    assert status == 2 and len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert "nowhere" in err and not (tmp_path / "d" / "summary.json").exists()
    assert sys.argv[0] != str(ROOT / SCRIPT)  # the caller's command line is given back


def test_python_m_pinforce_demo_help_is_the_script_s() -> None:
    proc = subprocess.run(
        [sys.executable, "-m", "pinforce.demo", "--help"], capture_output=True, text=True, timeout=120
    )
    assert proc.returncode == 0, proc.stderr
    assert "circle_track.py" in proc.stdout and "--no-viewer" in proc.stdout


@pytest.mark.parametrize("code, status", [(None, 0), (4, 4), ("a message", 1)])
def test_the_script_s_exit_becomes_the_status(tmp_path: Path, monkeypatch, code, status) -> None:
    script = tmp_path / "examples" / "circle_track.py"
    script.parent.mkdir()
    script.write_text(f"import sys\nsys.exit({code!r})\n")
    monkeypatch.setattr("pinforce.demo.root", lambda: tmp_path)
    assert run_demo([]) == status
