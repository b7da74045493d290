"""What one libfranka cycle of a robot run costs pinforce, part by part, on the FR3 table circle.

The states are those of examples/scenarios/fr3_table.toml run on pinforce's own plant (every
``--every``-th sample), so the law sees the contact and the motion of the scenario. At each, the
Python path's per-cycle parts are timed, interleaved, ``--repeat`` times:

- ``law``: the law's kinematics at the state and its command (``robot.update``, the controller);
- ``record``: the driver's forward dynamics of the law's model (T of V (17)), one ABA;
- ``supervisor``: :meth:`pinforce.plants.franka.supervisor.Supervisor.check`;
- ``plant``: the plant's own model terms, G(q) and the tool's position;
- ``force_estimate``: the momentum observer's update and its force (``force_source`` other than
  ``robot``; a real Franka's estimate costs nothing here).

The sum of ``law`` and ``record`` is most of what a run's ``timing.compute_time_s`` measures on the
robot (it also holds the recorder and the loop); the default deadline is 0.5 ms. Prints and writes
JSON: the median and 99th percentile of each part [µs], the CPU and the load average.

    python benchmarks/bench_franka.py [--every 10] [--repeat 20] [--json out.json]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

import pinforce
from pinforce.plants.franka import supervisor
from pinforce.plants.franka.plant import FrankaPlant
from pinforce.schema import check_table

SCENARIO = Path(__file__).resolve().parents[1] / "examples" / "scenarios" / "fr3_table.toml"


def parts(setup: pinforce.Setup, result: Any, k: int) -> dict[str, Callable[[], object]]:
    """The per-cycle parts at sample k of ``result``, each a call of no arguments."""
    loop, robot = setup.loop, setup.robot
    q, v = result.q[k], result.v[k]
    ref = loop.trajectory.sample(float(result.t[k]))
    U = loop.controller.compute(robot.update(q, v), ref).U
    table = {"host": "127.0.0.1", "force_source": "franky_sim"}
    plant = FrankaPlant(check_table(FrankaPlant.KEYS, table, "plant"), robot)
    check = supervisor.Supervisor(plant.supervisor.limits)
    observer = plant.observer
    assert observer is not None
    observer.start(q, v)
    tool, force = plant._tool(q), np.array(result.F[k])
    return {
        "law": lambda: loop.controller.compute(robot.update(q, v), ref),
        "record": lambda: robot.forward_dynamics(q, v, U),
        "supervisor": lambda: check.check(q, v, tool, force, U, check.last_sent, 1e-3, 1e-4),
        "plant": lambda: (plant._gravity(q), plant._tool(q)),
        "force_estimate": lambda: observer.contact(q, observer.update(q, v, U, 1e-3)),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--every", type=int, default=10, help="time every N-th sample of the run")
    parser.add_argument("--repeat", type=int, default=20, help="timings of each part at each sample")
    parser.add_argument("--json", type=Path, help="write the figures here too")
    args = parser.parse_args()
    setup = pinforce.build(pinforce.load_scenario(SCENARIO))
    result = pinforce.run_simulation(setup, backend="python")
    times: dict[str, list[float]] = {}
    for k in range(0, len(result.t), args.every):
        calls = parts(setup, result, k)
        for _ in range(args.repeat):
            for name, call in calls.items():  # interleaved: a slow moment of the machine hits every part
                start = time.perf_counter()
                call()
                times.setdefault(name, []).append(time.perf_counter() - start)
    figures: dict[str, Any] = {
        name: {"median_us": 1e6 * float(np.median(t)), "p99_us": 1e6 * float(np.percentile(t, 99))}
        for name, t in times.items()
    }
    figures["samples"] = len(next(iter(times.values())))
    figures["cpu"] = platform.processor() or platform.machine()
    figures["load_average"] = os.getloadavg()[0]
    for name, f in figures.items():
        if isinstance(f, dict):
            print(f"{name:<15} median {f['median_us']:7.1f} µs   p99 {f['p99_us']:7.1f} µs")
    print(f"({figures['samples']} timings each; load average {figures['load_average']:.2f})")
    if args.json:
        args.json.write_text(json.dumps(figures, indent=1))


if __name__ == "__main__":
    main()
