"""examples/plugins/: a controller and an environment of the user's own, each one file beside the
scenario, run without any edit under src/."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np

import pinforce
from helpers import ROOT

PLUGINS = ROOT / "examples" / "plugins"
SCENARIO = PLUGINS / "joint_pd_on_ball.toml"


def test_the_plugin_scenario_runs_a_law_and_an_environment_pinforce_does_not_have(tmp_path: Path) -> None:
    out = tmp_path / "run"
    proc = subprocess.run(
        [sys.executable, "-m", "pinforce", "run", str(SCENARIO), "--no-viewer", "--out", str(out)],
        capture_output=True,
        text=True,
        cwd=tmp_path,  # the plug-ins are found from the scenario's folder, not the working directory
    )
    assert proc.returncode == 0, proc.stderr
    assert "joint-space PD" in proc.stdout and "against ball" in proc.stdout
    summary = json.loads((out / "summary.json").read_text())
    assert summary["controller"] == "joint_pd:JointPD" and summary["environment"] == "ball:Ball"
    assert [t["name"] for t in summary["terms"]] == ["U_joint_pd", "joint_error"]
    assert summary["preconditions"] == {} and "condition_10" not in summary
    assert summary["surface"] is not None  # the ball says what to draw
    with np.load(out / "trajectory.npz") as npz:
        X, F, t = npz["X"], npz["F"], npz["t"]
        assert npz["U_joint_pd"].shape == npz["U"].shape and npz["joint_error"].shape == t.shape
    center, radius = np.array([0.55, -0.35]), 0.25
    depth = radius - np.linalg.norm(X - center, axis=1)
    moving = (t > 0.2) & (t < 2.0)
    assert np.all(depth[moving] > 0.0) and np.all(depth[moving] < 5e-3)  # on the ball, pressing in
    assert np.all(np.linalg.norm(F[moving], axis=1) > 1.0)  # and in contact all along
    assert (out / "fig1_path.png").stat().st_size > 10_000


def test_nothing_in_pinforce_knows_the_plugins() -> None:
    names = {n for registry in (pinforce.CONTROLLERS, pinforce.ENVIRONMENTS) for n in registry.names()}
    assert not {"joint_pd", "ball", "JointPD", "Ball"} & names
    sources = "\n".join(p.read_text() for p in (ROOT / "src").rglob("*.py"))
    assert "JointPD" not in sources and "joint_pd" not in sources and "ball:Ball" not in sources


def test_the_ball_s_hook_builds_it_on_the_mujoco_plant() -> None:
    """ball.py's mujoco_geometry: a sphere on the spring Ke + ΔKe (2500 N/m), the tool pressed 1 cm
    in while it strokes the top; MuJoCo's normal force within 10 % of pinforce's on average and
    the path within 2 mm (measured: +3 % and 1.1 mm)."""
    from pinforce.plants.drive import drive
    from pinforce.simulation.simulate import simulate

    setup = pinforce.build(pinforce.load_scenario(SCENARIO, overrides={"plant.type": "mujoco"}))
    sim = setup.scenario.simulation
    ours = simulate(setup.loop, setup.q0, duration=sim.duration, dt=sim.dt, control_period=sim.dt)
    assert setup.plant is not None
    theirs = drive(setup.loop, setup.plant, setup.q0, duration=sim.duration, period=sim.dt)
    assert theirs.status == "completed"
    force_ours, force_theirs = np.linalg.norm(ours.F, axis=1), np.linalg.norm(theirs.F, axis=1)
    assert abs(force_theirs.mean() / force_ours.mean() - 1.0) <= 0.1
    assert np.linalg.norm(theirs.X - ours.X, axis=1).max() <= 2e-3
