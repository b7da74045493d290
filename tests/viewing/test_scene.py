"""The viewer's scene, rebuilt from a run folder alone: the robot, the environment's surface as the
run saved it (``metadata["surface"]``, task coordinates), whatever the environment's type, the tool
frame and, for a pose task, the desired frame (Xd, R_d)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import pinforce
from helpers import PAPER, POSE_TURN, ROOT, UR5_POSE
from pinforce.viewing.recording import build_scene
from pinforce.viewing.scene import DESIRED_AXES, DESIRED_OPACITY, TOOL_AXES, WALL_HEIGHT, Scene
from pinforce.viewing.spec import SceneSpec

SEGMENT = ROOT / "examples" / "scenarios" / "double_pendulum_segment.toml"
RUNS = {  # name: scenario file, environment type (None: the file's)
    "wall": (PAPER, None),
    "none": (PAPER, "none"),
    "paper-model": (PAPER, "paper-model"),
    "plane": (SEGMENT, None),
}


@pytest.fixture(scope="module")
def runs(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """The first 0.2 s of each run of RUNS, written as run folders."""
    folders = {}
    for name, (path, environment) in RUNS.items():
        scenario = pinforce.load_scenario(path, environment, overrides={"simulation.duration": 0.2})
        setup = pinforce.build(scenario)
        out = tmp_path_factory.mktemp(name)
        pinforce.write_outputs(pinforce.run_simulation(setup), setup, out)
        folders[name] = out
    return folders


def _objects(scene: Scene) -> dict[str, object]:
    """The scene's objects by path: what its SetObject commands add."""
    return {c.path.lower(): c.object for c in scene.commands if type(c).__name__ == "SetObject"}


def _wall_vertices(scene: Scene) -> np.ndarray:
    """World vertices (m, 3) [m] of the scene's wall."""
    return np.asarray(_objects(scene)["/meshcat/wall"].geometry.vertices, dtype=float)


def test_run_folder_records_the_scene(runs: dict[str, Path]) -> None:
    """The paper's wall run: the robot, and the wall's circle |X| = 0.76 m as the viewer's surface."""
    summary = json.loads((runs["wall"] / "summary.json").read_text())
    assert Path(summary["urdf"]).is_absolute() and Path(summary["urdf"]).is_file()
    assert summary["end_effector"] == "tip" and summary["task_axes"] == "xz"
    assert summary["environment"] == "wall" and summary["environment_title"] == "circular wall"
    params = summary["environment_params"]
    assert params["center"] == [0.0, 0.0] and params["radius"] == 0.76
    assert "wall" not in summary and "plane" not in summary
    vertices, faces = np.array(summary["surface"]["vertices"]), np.array(summary["surface"]["faces"])
    assert vertices.shape[1] == 2 and faces.shape[1] == 2  # segments of a 2-D task
    np.testing.assert_allclose(np.linalg.norm(vertices, axis=1), 0.76, rtol=1e-12)
    spec = SceneSpec.from_metadata(pinforce.Result.load(runs["wall"]).metadata)
    assert spec.surface is not None and spec.end_effector == "tip" and spec.task_axes == "xz"
    np.testing.assert_array_equal(spec.surface.vertices, vertices)
    np.testing.assert_array_equal(spec.surface.faces, faces)


def test_a_wall_runs_scene_draws_the_wall_where_it_is(runs: dict[str, Path]) -> None:
    """The circle swept WALL_HEIGHT across the task plane x-z, at 0.76 m from the shoulder."""
    scene = build_scene(pinforce.Result.load(runs["wall"]))
    objects = _objects(scene)
    assert "/meshcat/wall" in objects and "/meshcat/desired" in objects
    assert any(p.startswith("/meshcat/arm/") for p in objects)
    world = _wall_vertices(scene)
    np.testing.assert_allclose(np.linalg.norm(world[:, [0, 2]], axis=1), 0.76, rtol=1e-6)
    across = world[:, 1] - scene.plane[1]  # world y: across the task plane
    np.testing.assert_allclose(np.sort(np.unique(np.round(across, 9))), [-WALL_HEIGHT / 2, WALL_HEIGHT / 2])


def test_a_plane_walls_scene_draws_its_segment(runs: dict[str, Path]) -> None:
    """The double pendulum's ceiling z = 0.22 m in the task plane y-z: a band along y at that height."""
    result = pinforce.Result.load(runs["plane"])
    assert result.metadata["environment"] == "plane" and result.metadata["task_axes"] == "yz"
    world = _wall_vertices(build_scene(result))
    np.testing.assert_allclose(world[:, 2], 0.22, atol=1e-12)
    assert np.ptp(world[:, 1]) > 0.1 and np.ptp(world[:, 0]) == pytest.approx(WALL_HEIGHT)


@pytest.mark.parametrize("name", ["none", "paper-model"])
def test_a_run_without_a_surface_has_no_wall(runs: dict[str, Path], name: str) -> None:
    """Free space and force model (7) have no surface: the scene shows the arm and the path, no wall."""
    result = pinforce.Result.load(runs[name])
    assert result.metadata["environment"] == name and result.metadata["surface"] is None
    assert SceneSpec.from_metadata(result.metadata).surface is None
    objects = _objects(build_scene(result))
    assert "/meshcat/wall" not in objects
    assert "/meshcat/desired" in objects and "/meshcat/force/shaft" in objects
    assert any(p.startswith("/meshcat/arm/") for p in objects)


def test_the_scene_draws_the_saved_surface_whatever_the_environment(runs: dict[str, Path]) -> None:
    """The scene reads only metadata["surface"]: a surface given to a free-space run is drawn, and a wall
    run whose surface is taken away shows none."""
    free = pinforce.Result.load(runs["none"])
    free.metadata["surface"] = {"vertices": [[0.5, -0.1], [0.5, 0.1]], "faces": [[0, 1]]}
    world = _wall_vertices(build_scene(free))
    np.testing.assert_allclose(world[:, 0], 0.5)
    np.testing.assert_allclose(np.sort(np.unique(world[:, 2])), [-0.1, 0.1])
    wall = pinforce.Result.load(runs["wall"])
    wall.metadata["surface"] = None
    assert "/meshcat/wall" not in _objects(build_scene(wall))


def test_the_same_run_gives_the_same_scene(runs: dict[str, Path]) -> None:
    """Object ids derive from names, so the commands of two scenes of one run are equal."""
    first, second = (build_scene(pinforce.Result.load(runs["wall"])) for _ in range(2))
    assert [c.lower() for c in first.commands] == [c.lower() for c in second.commands]


def test_the_scene_draws_the_tool_frame_where_the_end_effector_is_in_every_frame(
    runs: dict[str, Path],
) -> None:
    """The end-effector frame's axes follow the arm: each frame's transform is the frame's placement
    at that sample's q, so a user sees which way the tool points."""
    import pinocchio as pin

    result = pinforce.Result.load(runs["wall"])
    scene = build_scene(result)
    assert "/meshcat/tool" in _objects(scene)
    model = pinforce.Robot.from_urdf(result.metadata["urdf"], "tip", "xz").model
    data, frame = model.createData(), model.getFrameId("tip")
    samples = np.minimum(np.searchsorted(result.t, result.t[0] + scene.times - 1e-9), len(result.t) - 1)
    for j in (0, len(scene.frames) // 2, len(scene.frames) - 1):
        (tool,) = [u.matrix for u in scene.frames[j] if u.path == "/meshcat/tool"]
        pin.framesForwardKinematics(model, data, result.q[samples[j]])
        np.testing.assert_allclose(tool, data.oMf[frame].homogeneous, atol=1e-12)


@pytest.fixture(scope="module")
def pose_run(tmp_path_factory: pytest.TempPathFactory) -> tuple[pinforce.Setup, Path]:
    """The UR5 pose task with its tool turning (POSE_TURN, 0.4 s), written as a run folder."""
    pytest.importorskip("example_robot_data")
    setup = pinforce.build(pinforce.load_scenario(UR5_POSE, overrides=POSE_TURN))
    out = tmp_path_factory.mktemp("pose")
    pinforce.write_outputs(pinforce.run_simulation(setup), setup, out)
    return setup, out


def _samples(result: pinforce.Result, scene: Scene) -> np.ndarray:
    """The sample of the run that each frame of the scene shows."""
    return np.minimum(np.searchsorted(result.t, result.t[0] + scene.times - 1e-9), len(result.t) - 1)


def test_a_pose_tasks_scene_draws_the_desired_frame_at_xd_and_r_d(
    pose_run: tuple[pinforce.Setup, Path],
) -> None:
    """From the run folder alone (R_d = exp(log(R_d Rᵀ)) R): in every frame, the desired frame's transform
    is the reference's (Xd, R_d) at that frame's time, while the tool's frame lags behind it."""
    setup, out = pose_run
    result = pinforce.Result.load(out)
    scene = build_scene(result)
    objects = _objects(scene)
    desired, tool = objects["/meshcat/tool_desired"], objects["/meshcat/tool"]
    assert (
        desired.material.lower({})["opacity"] == DESIRED_OPACITY and desired.material.lower({})["transparent"]
    )
    assert tool.material.lower({})["opacity"] == 1.0 and not tool.material.lower({})["transparent"]
    np.testing.assert_allclose(np.abs(desired.geometry.position).max(), DESIRED_AXES, rtol=1e-6)
    np.testing.assert_allclose(np.abs(tool.geometry.position).max(), TOOL_AXES, rtol=1e-6)
    samples = _samples(result, scene)
    reference = setup.loop.trajectory.sample_many(result.t[samples])
    assert reference.R_d is not None
    lag = []
    for j, updates in enumerate(scene.frames):
        (frame,) = [u.matrix for u in updates if u.path == "/meshcat/tool_desired"]
        (tool_frame,) = [u.matrix for u in updates if u.path == "/meshcat/tool"]
        np.testing.assert_allclose(frame[:3, :3], reference.R_d[j], atol=1e-12)
        np.testing.assert_allclose(frame[:3, 3], reference.Xd[j], atol=1e-12)
        np.testing.assert_array_equal(frame[3], [0.0, 0.0, 0.0, 1.0])
        lag.append(np.linalg.norm(frame[:3, :3] - tool_frame[:3, :3]))
    assert max(lag) > 0.01  # the tool lags: the desired frame is not the tool's
    turned = reference.R_d[-1] @ reference.R_d[0].T
    assert np.degrees(np.arccos((np.trace(turned) - 1) / 2)) > 10.0  # and R_d moved


@pytest.mark.parametrize("name", ["wall", "plane"])
def test_a_position_tasks_scene_has_no_desired_frame(runs: dict[str, Path], name: str) -> None:
    scene = build_scene(pinforce.Result.load(runs[name]))
    assert scene.desired is None and "/meshcat/tool_desired" not in _objects(scene)
    assert not any(u.path == "/meshcat/tool_desired" for updates in scene.frames for u in updates)
