"""How deep to press the paper's circle into the wall (docs/choices.md).

    python examples/wall_depth_study.py

Runs the paper scenario against the wall for several depths and prints, as
Markdown, the smallest penetration, the share of the run in contact, the final
force and the tracking error.
"""

from pathlib import Path

import numpy as np

import pinforce

PAPER = Path(__file__).parent / "scenarios" / "paper.toml"
print(
    "| depth [cm] | smallest penetration [mm] | in contact | final force [N] "
    "| max force [N] | rms error [mm] |"
)
print("|---|---|---|---|---|---|")
for depth in (0.01, 0.02, 0.03, 0.04, 0.05, 0.06, 0.08):
    scenario = pinforce.load_scenario(PAPER, environment="wall", overrides={"environment.depth": depth})
    setup = pinforce.build(scenario)
    result = pinforce.run_simulation(setup)
    penetration = setup.environment.penetration(result.X)
    s = result.summary()
    print(
        f"| {100 * depth:g} | {1e3 * penetration.min():.1f} | {100 * np.mean(penetration > 0):.0f} % "
        f"| {s['final_force_n']:.2f} | {s['max_force_n']:.2f} | {1e3 * s['rms_error_m']:.1f} |"
    )
