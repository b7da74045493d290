"""Record the reference runs that tests/test_simulation.py compares the stepping loop against.

Recorded once, before the loop was optimised (issue 6), from the spine's
straightforward loop; do not re-record to make a failing comparison pass.
Usage: python tests/data/record_reference.py  (writes tests/data/reference_runs.npz)
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

import pinforce
from pinforce.result import ARRAYS

HERE = Path(__file__).resolve().parent
PAPER = HERE.parents[1] / "examples" / "scenarios" / "paper.toml"
STRIDE = 20  # keep every 20th sample (every 10 ms at dt = 5e-4 s)
# (label, environment, integrator, control period [s], duration [s])
RUNS = (
    ("rk4_wall", "wall", "rk4", 0.0, 1.5),
    ("rk4_paper_model", "paper-model", "rk4", 0.0, 1.5),
    ("euler_wall", "wall", "euler", 0.0, 1.5),
    ("euler_paper_model", "paper-model", "euler", 0.0, 1.5),
    ("rk4_held_paper_model", "paper-model", "rk4", 1e-3, 0.5),
)


def run(environment: str, integrator: str, control_period: float, duration: float) -> pinforce.Result:
    scenario = pinforce.load_scenario(PAPER, environment=environment)
    scenario.simulation.integrator = integrator
    scenario.simulation.control_period = control_period
    scenario.simulation.duration = duration
    return pinforce.run_simulation(pinforce.build(scenario))


def main() -> None:
    arrays: dict[str, np.ndarray] = {"stride": np.array(STRIDE)}
    for label, environment, integrator, period, duration in RUNS:
        result = run(environment, integrator, period, duration)
        if result.status != "completed":
            raise SystemExit(f"{label}: {result.status} {result.message}")
        for name in ARRAYS:
            arrays[f"{label}/{name}"] = getattr(result, name)[::STRIDE]
        print(f"{label}: {result.steps} steps, {result.wall_time_s:.2f} s wall")
    np.savez_compressed(HERE / "reference_runs.npz", **arrays)


if __name__ == "__main__":
    main()
