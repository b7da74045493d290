"""The reference runs that tests/scenario/test_reference_runs.py reproduces to 1e-12.

Every shipped scenario, and the paper's scenario under each controller, environment,
integrator and uncertainty decorator. The first five were recorded before the loop
was optimised (issue 6), the others before the seams were opened (issue 9), the pose
tasks' (ur5_table_pose ... kinova_table_pose) when they were shipped (issue 12), fr3_table
when it was (issue 24), each from the code of its day: do not re-record to make a failing comparison pass.

Usage: python tests/data/record_reference.py LABEL ...  (adds or replaces those runs
in tests/data/reference_runs.npz; a new label only)
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

import numpy as np

import pinforce

HERE = Path(__file__).resolve().parent
SCENARIOS = HERE.parents[1] / "examples" / "scenarios"
REFERENCE = HERE / "reference_runs.npz"
PAPER = "paper.toml"
UNCERTAIN = {
    "simulation.control_period": 1e-3,
    "uncertainty.noise_q": 1e-4,
    "uncertainty.noise_v": 1e-3,
    "uncertainty.mass_scale": 1.1,
    "uncertainty.torque_limit": 40.0,
    "uncertainty.seed": 3,
}
# label: (scenario file, overrides, stride of the kept samples)
RUNS: dict[str, tuple[str, dict[str, Any], int]] = {
    "rk4_wall": (PAPER, {}, 20),
    "rk4_paper_model": (PAPER, {"environment.type": "paper-model"}, 20),
    "euler_wall": (PAPER, {"simulation.integrator": "euler"}, 20),
    "euler_paper_model": (PAPER, {"environment.type": "paper-model", "simulation.integrator": "euler"}, 20),
    "rk4_held_paper_model": (
        PAPER,
        {"environment.type": "paper-model", "simulation.control_period": 1e-3, "simulation.duration": 0.5},
        20,
    ),
    "paper_nullspace": ("paper_nullspace.toml", {}, 10),
    "ur5_table": ("ur5_table.toml", {}, 10),
    "panda_table": ("panda_table.toml", {}, 10),
    "double_pendulum_segment": ("double_pendulum_segment.toml", {}, 10),
    "ur5_table_pose": ("ur5_table_pose.toml", {}, 20),
    "ur5_table_tilted": ("ur5_table_tilted.toml", {}, 20),
    "ur5_table_turning": ("ur5_table_turning.toml", {}, 20),
    "panda_table_pose": ("panda_table_pose.toml", {}, 20),
    "kinova_table_pose": ("kinova_table_pose.toml", {}, 40),
    "fr3_table": ("fr3_table.toml", {}, 20),  # issue 24: franky-sim's FR3 (its URDF a package's)
    "paper_none": (PAPER, {"environment.type": "none", "simulation.duration": 0.5}, 10),
    "paper_pd": (PAPER, {"controller.type": "pd"}, 10),
    "paper_impedance": (PAPER, {"controller.type": "impedance"}, 10),
    "paper_impedance_nofb": (
        PAPER,
        {"controller.type": "impedance", "controller.force_feedback": False, "simulation.duration": 0.5},
        10,
    ),
    "paper_sliding_mode": (PAPER, {"controller.type": "sliding-mode", "controller.boundary_layer": 0.05}, 10),
    "paper_force_position": (PAPER, {"controller.type": "force-position"}, 10),
    "paper_friction": (PAPER, {"environment.friction": 0.3, "simulation.duration": 0.5}, 10),
    "paper_uncertain": (PAPER, UNCERTAIN, 10),
    "paper_delay": (
        PAPER,
        {"simulation.control_period": 5e-4, "uncertainty.delay_steps": 1, "simulation.duration": 0.5},
        10,
    ),
    "paper_impedance_uncertain": (
        PAPER,
        {
            "controller.type": "impedance",
            "simulation.control_period": 1e-3,
            "uncertainty.noise_q": 1e-4,
            "uncertainty.mass_scale": 0.9,
            "uncertainty.seed": 5,
            "simulation.duration": 0.5,
        },
        10,
    ),
    "paper_euler_held": (
        PAPER,
        {"simulation.integrator": "euler", "simulation.control_period": 1e-3, "simulation.duration": 0.5},
        10,
    ),
    "ur5_force_position": (
        "ur5_table.toml",
        {"controller.type": "force-position", "simulation.duration": 1.0},
        10,
    ),
    "ur5_friction": ("ur5_table.toml", {"environment.friction": 0.3, "simulation.duration": 1.0}, 10),
    "ur5_paper_model": (
        "ur5_table.toml",
        {"environment.type": "paper-model", "simulation.duration": 1.0},
        10,
    ),
}


def run(label: str) -> pinforce.Result:
    """Run ``label`` of :data:`RUNS` with today's code, on the Python path (the compiled one is held to
    it by tests/compiled/test_run.py)."""
    file, overrides, _ = RUNS[label]
    scenario = pinforce.load_scenario(SCENARIOS / file, overrides=overrides)
    return pinforce.run_simulation(pinforce.build(scenario, allow_unstable=True), backend="python")


def main(labels: list[str]) -> None:
    with np.load(REFERENCE) as old:
        arrays = {key: old[key] for key in old.files}
    for label in labels:
        if any(key.startswith(f"{label}/") for key in arrays):
            raise SystemExit(f"{label} is recorded already; a reference is never re-recorded")
        result = run(label)
        if result.status != "completed":
            raise SystemExit(f"{label}: {result.status} {result.message}")
        stride = RUNS[label][2]
        arrays[f"{label}/stride"] = np.array(stride)
        for name, values in result.arrays().items():
            arrays[f"{label}/{name}"] = values[::stride]
        print(f"{label}: {result.steps} steps, {result.wall_time_s:.2f} s wall")
    np.savez_compressed(REFERENCE, **arrays)


if __name__ == "__main__":
    main(sys.argv[1:])
