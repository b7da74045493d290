"""animation.html: one standalone page, the same for the same run, written atomically."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

import pinforce
from helpers import PAPER
from pinforce.viewing.recording import RECORDING, build_scene, recording_html, write_recording


@pytest.fixture(scope="module")
def result() -> pinforce.Result:
    scenario = pinforce.load_scenario(PAPER, overrides={"simulation.duration": 0.1})
    return pinforce.run_simulation(pinforce.build(scenario))


def test_the_page_is_standalone_and_reproducible(result: pinforce.Result) -> None:
    page = recording_html(build_scene(result), title="pinforce: paper")
    assert page == recording_html(build_scene(result), title="pinforce: paper")  # ids derive from names
    assert "MeshCat.Viewer" in page and "<title>pinforce: paper</title>" in page
    assert not re.search(r'src="https?://|href="https?://', page)  # nothing fetched from the network
    assert page.count("data:application/octet-binary;base64,") >= len(build_scene(result).commands)


def test_the_recording_is_written_whole_into_the_run_folder(result: pinforce.Result, tmp_path: Path) -> None:
    (tmp_path / RECORDING).write_text("an older recording")
    path = write_recording(result, tmp_path)
    assert path == tmp_path / RECORDING and path.read_text().startswith("<!DOCTYPE html>")
    assert sorted(p.name for p in tmp_path.iterdir()) == [RECORDING]  # no temporary left beside it
