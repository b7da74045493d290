"""First-compile cost of the compiled backend on N-joint serial chains (issue 22, point 6).

A serial chain of N revolute joints (axes z, y, y, z, y, y, ...; links of 0.3/N m),
generated here as URDF text, tracks a fixed target under law (8) and model (7) on the
RK4 loop of :class:`pinforce.compiled.run.CompiledRun`. For each N, measured into an
empty compile cache:

- ``first_compile_s``: building the compiled run (C generation and compilation);
- ``cached_s``: building it again, loaded from the cache;
- ``eval_us`` and ``eval_ratio``: one closed-loop evaluation of the compiled run, and
  its ratio to one bare ``pin.aba`` on the same chain.
"""

from __future__ import annotations

import os
import tempfile
import time
from typing import Any

import numpy as np
import pinocchio as pin

from pinforce import ClosedLoop, FixedPoint, PaperForceModel, Robot, RobustGains, RobustTrackingController
from pinforce.compiled.run import CompiledRun

JOINT_COUNTS = (3, 6, 12, 24)
AXES = ("0 0 1", "0 1 0", "0 1 0")


def chain_urdf(n: int) -> str:
    """URDF text of a serial chain of ``n`` revolute joints ending in the frame ``tip`` (0.3 m long)."""
    length = 0.3 / n
    inertia = '<inertia ixx="1e-3" iyy="1e-3" izz="1e-3" ixy="0" ixz="0" iyz="0"/>'
    parts = [f'<robot name="chain{n}"><link name="base"/>']
    parent = "base"
    for i in range(n):
        origin = "0 0 0" if i == 0 else f"0 0 {length:.6g}"
        parts.append(
            f'<link name="l{i}"><inertial><origin xyz="0 0 {length / 2:.6g}"/><mass value="{1.0 / n:.6g}"/>'
            f"{inertia}</inertial></link>"
            f'<joint name="j{i}" type="revolute"><parent link="{parent}"/><child link="l{i}"/>'
            f'<origin xyz="{origin}"/><axis xyz="{AXES[i % 3]}"/>'
            '<limit lower="-3" upper="3" effort="100" velocity="10"/></joint>'
        )
        parent = f"l{i}"
    parts.append(
        f'<link name="tip"/><joint name="tip_joint" type="fixed"><parent link="{parent}"/>'
        f'<child link="tip"/><origin xyz="0 0 {length:.6g}"/></joint></robot>'
    )
    return "".join(parts)


def chain_loop(n: int) -> tuple[ClosedLoop, np.ndarray]:
    """Law (8) to a fixed target 2 cm from the chain's start pose, under model (7); the loop and q0."""
    robot = Robot.from_urdf_text(chain_urdf(n), "tip", "xyz", label=f"chain{n}")
    q0 = np.linspace(0.1, 0.4, n)
    target = robot.position(q0) + np.array([0.02, -0.01, 0.015])
    gains = RobustGains.from_values(3, [300, 400, 500], [200, 250, 350], 10, 30, 1)
    environment = PaperForceModel([100, 100, 100], [20, 30, 50], 3)
    return ClosedLoop(robot, RobustTrackingController(gains), environment, FixedPoint(target)), q0
