"""The timing of a robot run, per libfranka cycle, and its figures in summary.json.

Per cycle k: the law's compute time c_k [s] (from the state's arrival, the return of ``readOnce``, to
the command handed to the plant: the law, the recording and the loop's own work), the client's cycle
period P_k = t_read,k − t_read,k−1 [s] (wall clock, ``time.perf_counter``), the robot's time step
Δt_k [s] (its own clock, the state's ``time``) and libfranka's command success rate s_k (the share of
the last 100 commands that reached the robot in time). The summary gives p50 / p99 / max of c and P,
the deadline's misses, and the smallest and last s. The compute times are the scenario's cycles
(``cycles``); the periods, the robot's steps and the success rates are every cycle of torque control,
the move to the start's included (the Franka plant reads them all alike).
"""

from __future__ import annotations

from typing import Any

import numpy as np


class CycleTimes:
    """What each cycle of a run took; :meth:`summary` sums it up."""

    def __init__(self, deadline: float) -> None:
        self.deadline = deadline  # [s]
        self.compute: list[float] = []  # c_k [s]
        self.period: list[float] = []  # P_k [s]
        self.robot_step: list[float] = []  # Δt_k [s]
        self.success: list[float] = []  # s_k

    def read(self, wall: float, previous: float | None, robot_step: float, success: float) -> None:
        """A state read at ``wall`` [s] (perf_counter), the one before at ``previous`` (None at first)."""
        if previous is not None:
            self.period.append(wall - previous)
            self.robot_step.append(robot_step)
        self.success.append(success)

    def computed(self, seconds: float) -> None:
        """The law's compute time of a cycle [s]."""
        self.compute.append(seconds)

    def summary(self) -> dict[str, Any]:
        """``timing`` of summary.json: counts, and p50 / p99 / max [s] (null where nothing was measured)."""
        compute = np.array(self.compute)
        return {
            "cycles": len(self.compute),
            "compute_time_s": _percentiles(compute),
            "deadline_s": self.deadline,
            "deadline_misses": int(np.count_nonzero(compute > self.deadline)),
            "cycle_period_s": _percentiles(np.array(self.period)),
            "robot_time_step_s": _percentiles(np.array(self.robot_step)),
            "command_success_rate": {
                "min": min(self.success) if self.success else None,
                "last": self.success[-1] if self.success else None,
            },
        }


def _percentiles(x: np.ndarray) -> dict[str, float | None]:
    if not len(x):
        return {"p50": None, "p99": None, "max": None}
    p50, p99 = np.percentile(x, [50.0, 99.0])
    return {"p50": float(p50), "p99": float(p99), "max": float(x.max())}
