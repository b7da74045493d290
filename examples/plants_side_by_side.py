"""The paper's wall and ur5_table on pinforce's plant and on MuJoCo's, side by side (docs/plants.md).

    python examples/plants_side_by_side.py [--out docs]

For each scenario, friction off (the scenario's own) and on (μ = 0.3), and for the runs that
test a contact parameter: rms and max tracking error |Xd − X| [mm], the mean normal force and its
std [N], and the path figure (docs/plants/<scenario>.png). Prints the Markdown table.
"""

from __future__ import annotations

import argparse
import warnings
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from pinforce.errors import PinforceError
from pinforce.scenario.build import build
from pinforce.scenario.load import load_scenario
from pinforce.scenario.run import run_simulation
from pinforce.simulation.result import Result

HERE = Path(__file__).resolve().parent
SCENARIOS = {"paper": HERE / "scenarios" / "paper.toml", "ur5_table": HERE / "scenarios" / "ur5_table.toml"}
FRICTION = 0.3
VARIANTS: dict[float, list[tuple[str, dict[str, Any]]]] = {  # μ -> (what it changes, MuJoCo overrides)
    0.0: [
        ("contact = solref (MuJoCo's direct stiffness)", {"plant.contact": "solref"}),
        ("timeconst = 0.004 s (a softer hard contact)", {"plant.timeconst": 0.004}),
        ("integrator = implicitfast", {"plant.integrator": "implicitfast"}),
    ],
    FRICTION: [
        ("timeconst = 0.01 s (a softer hard contact)", {"plant.timeconst": 0.01}),
        ("cone = pyramidal", {"plant.cone": "pyramidal"}),
    ],
}


def run(path: Path, overrides: dict[str, Any]) -> tuple[Result, Any]:
    """The run of a scenario with ``overrides`` (pinforce's plant unless they name another)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        setup = build(load_scenario(path, overrides=overrides))
        return run_simulation(setup), setup


def metrics(result: Result, setup: Any) -> dict[str, float]:
    """rms and max |Xd − X| [mm]; mean and std of the normal force |Fᵀn(X)| [N]; the share of
    samples without contact [%]."""
    error = np.linalg.norm(result.Xd - result.X, axis=1)
    env = setup.environment
    normal = np.array([abs(float(F @ env.normal(X))) for F, X in zip(result.F, result.X, strict=True)])
    return {
        "rms_mm": 1e3 * float(np.sqrt(np.mean(error**2))),
        "max_mm": 1e3 * float(error.max()),
        "mean_n": float(normal.mean()),
        "std_n": float(normal.std()),
        "open_pct": 100.0 * float(np.mean(normal == 0.0)),
        "end_s": float(result.t[-1]),
    }


def row(name: str, m: dict[str, float], base: dict[str, float] | None) -> str:
    """One Markdown row; beside MuJoCo's numbers, their difference from pinforce's plant."""
    diff = ""
    if base is not None:
        d_rms = 100.0 * (m["rms_mm"] / base["rms_mm"] - 1.0)
        d_mean = 100.0 * (m["mean_n"] / base["mean_n"] - 1.0)
        diff = f" | {d_rms:+.1f} % | {d_mean:+.1f} %"
    else:
        diff = " | | "
    if m["end_s"] < base_end(base, m):
        name += f" (diverged at {m['end_s']:.3f} s)"
    values = (m["rms_mm"], m["max_mm"], m["mean_n"], m["std_n"])
    figures = " | ".join(f"{x:.3f}" for x in values) + f" | {m['open_pct']:.1f}"
    return f"| {name} | {figures}{diff} |"


def base_end(base: dict[str, float] | None, m: dict[str, float]) -> float:
    """The end time a run should reach: its baseline's, or its own when it is the baseline."""
    return m["end_s"] if base is None else base["end_s"]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=HERE.parent / "docs", help="folder of docs/plants/*.png")
    args = parser.parse_args()
    figures = args.out / "plants"
    figures.mkdir(parents=True, exist_ok=True)
    lines = [
        "| run | rms error [mm] | max error [mm] | mean normal force [N] | std [N] | no contact [%] "
        "| Δ rms | Δ mean force |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for name, path in SCENARIOS.items():
        paths = {}
        for friction in (0.0, FRICTION):
            own = {"environment.friction": friction}
            mj = {**own, "plant.type": "mujoco"}
            base, setup = run(path, own)
            b = metrics(base, setup)
            lines.append(row(f"{name}, μ = {friction:g}, pinforce", b, None))
            try:
                theirs, _ = run(path, mj)
            except PinforceError as exc:  # what the MuJoCo plant does not build, said in its line
                lines.append(f"| {name}, μ = {friction:g}, mujoco: refused, {exc} | | | | | | | |")
                continue
            lines.append(row(f"{name}, μ = {friction:g}, mujoco", metrics(theirs, setup), b))
            if friction == 0.0:
                paths = {"pinforce": base, "mujoco": theirs}
            for what, extra in VARIANTS[friction]:
                variant, _ = run(path, {**mj, **extra})
                lines.append(row(f"{name}, μ = {friction:g}, mujoco, {what}", metrics(variant, setup), b))
        figure(name, paths, figures / f"{name}.png")
    print("\n".join(lines + sliding_table()))


SLIDER = """<mujoco><option timestep="0.001" integrator="{integrator}" cone="elliptic"/><worldbody>
<geom type="box" size="5 5 0.05" pos="0 0 -0.05" friction="0.3 0 0" condim="3" solref="{timeconst} 1"
 solimp="{solimp}" priority="1"/>
<body pos="0 0 0.002"><joint name="x" type="slide" axis="1 0 0"/><joint name="z" type="slide" axis="0 0 1"/>
<geom type="sphere" size="0.002" mass="1" condim="1" friction="0 0 0"/></body></worldbody></mujoco>"""


def sliding(integrator: str, timeconst: float, solimp: str, speed: float = 0.3) -> float:
    """MuJoCo alone: a 1 kg sphere pressed on a floor fixed to the world (its weight and 6 N) and
    kept sliding at ``speed`` [m/s] against μ = 0.3 for 2 s; the share of steps without contact [%]."""
    import mujoco

    m = mujoco.MjModel.from_xml_string(
        SLIDER.format(integrator=integrator, timeconst=timeconst, solimp=solimp)
    )
    d = mujoco.MjData(m)
    x, z = m.joint("x").dofadr[0], m.joint("z").dofadr[0]
    d.qvel[x], opened = speed, 0
    for _ in range(2000):
        d.qfrc_applied[x], d.qfrc_applied[z] = 0.3 * (9.81 + 6.0), -6.0  # friction cancelled; pressed
        mujoco.mj_step(m, d)
        opened += d.ncon == 0
    return 100.0 * opened / 2000


def sliding_table() -> list[str]:
    """The share of steps a sliding contact is open, MuJoCo alone, by its settings."""
    lines = ["", "| MuJoCo alone: integrator, solref timeconst, solimp | no contact [%] |", "|---|---|"]
    for integrator, timeconst, solimp in [
        ("Euler", 0.02, "0.9 0.95 0.001"),  # MuJoCo's defaults
        ("RK4", 0.02, "0.9 0.95 0.001"),
        ("RK4", 0.002, "0.5 0.999 1e-5"),  # the plant's at dt = 1 ms
        ("RK4", 0.02, "0.5 0.999 1e-5"),
    ]:
        share = sliding(integrator, timeconst, solimp)
        lines.append(f"| {integrator}, {timeconst:g} s, ({solimp}) | {share:.1f} |")
    return lines


def figure(name: str, runs: dict[str, Result], out: Path) -> None:
    """The task-space path of each plant and the reference (the first two task axes), and beside it
    the distance between the two plants' paths over time, |X_mujoco − X_pinforce| [mm]."""
    fig, (ax, gap) = plt.subplots(1, 2, figsize=(10, 4.5))
    first = next(iter(runs.values()))
    ax.plot(first.Xd[:, 0], first.Xd[:, 1], "k--", lw=1, label="reference Xd")
    for label, result in runs.items():
        ax.plot(result.X[:, 0], result.X[:, 1], lw=1.2, label=f"X, {label} plant")
    ax.set_aspect("equal")
    ax.set_xlabel("task axis 1 [m]")
    ax.set_ylabel("task axis 2 [m]")
    ax.set_title(f"{name}: the path on both plants (μ = 0)")
    ax.legend(loc="best", fontsize=8)
    ours, theirs = runs["pinforce"], runs["mujoco"]
    n = min(len(ours.t), len(theirs.t))
    gap.plot(theirs.t[:n], 1e3 * np.linalg.norm(theirs.X[:n] - ours.X[:n], axis=1), lw=1.2)
    gap.set_xlabel("t [s]")
    gap.set_ylabel("|X_mujoco − X_pinforce| [mm]")
    gap.set_title("the two plants' paths apart")
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    main()
