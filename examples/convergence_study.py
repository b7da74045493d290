"""Convergence study of the stepping loop on the paper's scenario (docs/convergence.md).

    python examples/convergence_study.py [--quick]

For each environment and integrator, runs the scenario at halving steps and
compares each run with scipy's adaptive DOP853 at rtol = atol = 1e-12 on a
common 2 ms grid; then the zero-order-hold control periods. Prints Markdown.
"""

import argparse
from pathlib import Path

import numpy as np

import pinforce
from pinforce.scenario.preflight import check_step

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--quick", action="store_true", help="fewer steps, for a smoke test")
args = parser.parse_args()
PAPER = Path(__file__).parent / "scenarios" / "paper.toml"
GRID = 2e-3  # every run is compared on this grid [s]
steps = [2e-3, 1e-3, 5e-4] if args.quick else [2e-3, 1e-3, 5e-4, 2.5e-4, 1.25e-4]

for environment in ("paper-model", "wall"):
    setup = pinforce.build(pinforce.load_scenario(PAPER, environment=environment))
    sim = setup.scenario.simulation
    ref = pinforce.simulate_adaptive(
        setup.loop, setup.q0, duration=sim.duration, dt=GRID, rtol=1e-12, atol=1e-12
    )
    print(f"\n### {environment}\n")
    for integrator in ("rk4", "euler"):
        step = check_step(
            setup.loop, setup.q0, duration=sim.duration, dt=sim.dt, integrator=integrator, control_period=None
        )
        print(
            f"- step-size preflight, {integrator}: largest stable step {1e3 * step.dt_max:.3g} ms "
            f"(the closed loop's fastest mode, |λ| = {step.fastest_mode:.0f} 1/s, "
            f"binds at t = {step.t_worst:g} s)"
        )
    print()
    print(
        "| integrator | dt [s] | status | max abs(q − q_ref) [rad] | max abs(X − X_ref) [m] "
        "| ratio | wall [s] |"
    )
    print("|---|---|---|---|---|---|---|")
    for integrator in ("rk4", "euler"):
        previous = None
        for dt in steps:
            res = pinforce.simulate(setup.loop, setup.q0, duration=sim.duration, dt=dt, integrator=integrator)
            if res.status != "completed":
                print(f"| {integrator} | {dt:g} | {res.message} | | | | |")
                previous = None
                continue
            stride = round(GRID / dt)
            q_gap = np.abs(res.q[::stride] - ref.q).max()
            X_gap = np.linalg.norm(res.X[::stride] - ref.X, axis=1).max()
            ratio = f"{previous / q_gap:.1f}" if previous else ""
            wall = res.wall_time_s
            print(f"| {integrator} | {dt:g} | ok | {q_gap:.2e} | {X_gap:.2e} | {ratio} | {wall:.2f} |")
            previous = q_gap

print("\n### Sampled control (zero-order hold), RK4 at dt = 5e-4 s, paper-model\n")
setup = pinforce.build(pinforce.load_scenario(PAPER, environment="paper-model"))
hold = check_step(setup.loop, setup.q0, duration=1.5, dt=5e-4, integrator="rk4", control_period=2e-3)
print(f"- step-size preflight: largest stable control period at dt = 5e-4 s, {hold.period_max:g} s\n")
print("| control period [s] | status | max abs(X − X_continuous) [m] |")
print("|---|---|---|")
continuous = pinforce.simulate(setup.loop, setup.q0, duration=1.5, dt=5e-4)
for period in (5e-4, 1e-3, 2e-3):
    res = pinforce.simulate(setup.loop, setup.q0, duration=1.5, dt=5e-4, control_period=period)
    gap = np.linalg.norm(res.X - continuous.X[: len(res.X)], axis=1).max()
    print(f"| {period:g} | {res.status if res.status == 'completed' else res.message} | {gap:.2e} |")
