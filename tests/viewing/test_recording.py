"""animation.html: one standalone page, the same for the same run, written atomically; a pose task's
desired frame animated at (Xd, R_d)."""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import pinforce
from helpers import PAPER, POSE_TURN, ROOT, UR5_POSE
from pinforce.viewing.recording import RECORDING, build_scene, page_commands, recording_html, write_recording


@pytest.fixture(scope="module")
def result() -> pinforce.Result:
    scenario = pinforce.load_scenario(PAPER, overrides={"simulation.duration": 0.1})
    return pinforce.run_simulation(pinforce.build(scenario))


def test_the_page_is_standalone_and_reproducible(result: pinforce.Result) -> None:
    page = recording_html(build_scene(result), title="pinforce: paper")
    assert page == recording_html(build_scene(result), title="pinforce: paper")  # ids derive from names
    assert "MeshCat.Viewer" in page and "<title>pinforce: paper</title>" in page
    assert not re.search(r'src="https?://|href="https?://', page)  # nothing fetched from the network
    assert len(page_commands(page)) == len(build_scene(result).commands) + 1  # and the animation


def test_the_recording_is_written_whole_into_the_run_folder(result: pinforce.Result, tmp_path: Path) -> None:
    (tmp_path / RECORDING).write_text("an older recording")
    path = write_recording(result, tmp_path)
    assert path == tmp_path / RECORDING and path.read_text().startswith("<!DOCTYPE html>")
    assert sorted(p.name for p in tmp_path.iterdir()) == [RECORDING]  # no temporary left beside it


def _animations(page: str) -> dict[str, dict[str, list[dict[str, Any]]]]:
    """The page's animation as it plays: each animated path's tracks (".position", ".quaternion", ...)
    and their keys ({"time": frame, "value": ...}), decoded from the commands the page feeds the viewer."""
    (animation,) = [c for c in page_commands(page) if c["type"] == "set_animation"]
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


def test_a_7_joint_arms_recording_is_at_most_5_mb(tmp_path: Path) -> None:
    """The Panda (7 joints, 11 meshes of 10.5 MB of Collada) drawing for 4 s: its meshes are in the page
    once, as triangles, and the frames are the scene's 60 per second, not the run's 4000 steps.

    Measured: 16.5 MB for its 5 s run before issue 21 (the meshes' Collada text, uncompressed commands);
    2.75 MB for 4 s after.
    """
    pytest.importorskip("example_robot_data")
    scenario = ROOT / "examples" / "scenarios" / "panda_table.toml"
    setup = pinforce.build(pinforce.load_scenario(scenario, overrides={"simulation.duration": 4.0}))
    result = pinforce.run_simulation(setup)
    scene = build_scene(result)
    page = write_recording(result, tmp_path, scene)
    size = page.stat().st_size
    print(f"{page}: {size / 1e6:.2f} MB, {len(scene.frames)} frames of {len(result.t)} samples")
    assert size <= 5e6
    assert len(scene.frames) == round(4.0 * 60) + 1
    commands = page_commands(page.read_text())
    meshes = [c for c in commands if c["type"] == "set_object" and c["path"].startswith("/meshcat/arm/")]
    assert len(meshes) == len({c["path"] for c in meshes}) == 11  # each mesh once
