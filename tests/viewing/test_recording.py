"""animation.html: one standalone page, the same for the same run, written atomically; a pose task's
desired frame animated at (Xd, R_d)."""

from __future__ import annotations

import base64
import re
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import pinforce
from helpers import PAPER, POSE_TURN, UR5_POSE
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


def _animations(page: str) -> dict[str, dict[str, list[dict[str, Any]]]]:
    """The page's animation as it plays: each animated path's tracks (".position", ".quaternion", ...)
    and their keys ({"time": frame, "value": ...}), decoded from the commands the page feeds the viewer."""
    import umsgpack

    commands = [
        umsgpack.unpackb(base64.b64decode(data))
        for data in re.findall(r"data:application/octet-binary;base64,([A-Za-z0-9+/=]+)", page)
    ]
    (animation,) = [c for c in commands if c["type"] == "set_animation"]
    return {
        a["path"]: {track["name"]: track["keys"] for track in a["clip"]["tracks"]}
        for a in animation["animations"]
    }


def test_the_recording_animates_a_pose_tasks_desired_frame_at_xd_and_r_d() -> None:
    """The tool turning (POSE_TURN): the desired frame's keys in animation.html are the reference's Xd and
    R_d at the frames' times; a position task's recording has no desired frame."""
    pytest.importorskip("example_robot_data")
    import meshcat.transformations as tf

    setup = pinforce.build(pinforce.load_scenario(UR5_POSE, overrides=POSE_TURN))
    pose = pinforce.run_simulation(setup)
    scene = build_scene(pose)
    tracks = _animations(recording_html(scene))["/meshcat/tool_desired"]
    frames = len(scene.frames)
    assert [key["time"] for key in tracks[".position"]] == list(range(frames))
    samples = np.minimum(np.searchsorted(pose.t, pose.t[0] + scene.times - 1e-9), len(pose.t) - 1)
    reference = setup.loop.trajectory.sample_many(pose.t[samples])
    assert reference.R_d is not None
    for j in (0, frames // 3, 2 * frames // 3, frames - 1):
        np.testing.assert_allclose(tracks[".position"][j]["value"], reference.Xd[j], atol=1e-12)
        x, y, z, w = tracks[".quaternion"][j]["value"]
        np.testing.assert_allclose(tf.quaternion_matrix([w, x, y, z])[:3, :3], reference.R_d[j], atol=1e-9)
        np.testing.assert_allclose(tracks[".scale"][j]["value"], 1.0, atol=1e-12)


def test_a_position_tasks_recording_has_no_desired_frame(result: pinforce.Result) -> None:
    animated = _animations(recording_html(build_scene(result)))
    assert "/meshcat/tool" in animated and "/meshcat/tool_desired" not in animated
