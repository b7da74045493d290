"""What an arm is, for ``pinforce inspect``: its joints, bodies and frames, its reach, and a starter
scenario that runs as is.

The starter circle lies at the end effector's position in a start posture (mid-way
in the joint limits, else zero), small enough to be reached along its whole length;
the gains are moderate, and the step is the one the step-size preflight suggests for
the starter scenario (:mod:`pinforce.scenario.preflight`), at most 1 ms.
"""

from __future__ import annotations

import json
import math
from collections.abc import Collection
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

from pinforce.errors import PinforceError
from pinforce.robot.gripper import frames_moved_by, gripper_joints, is_gripper_frame, lock_values
from pinforce.robot.model import Robot

TIP_WORDS = ("tcp", "tip", "tool", "ee", "end", "hand", "flange")
KP, KV, LAMBDA = 2000.0, 200.0, 10.0  # starter gains [N/m], [N·s/m], [1/s], as the shipped arms use
KP_NULL, KV_NULL = 20.0, 4.0  # the posture term of a redundant arm [N·m/rad], [N·m·s/rad]
REACH_SAMPLES = 2000


@dataclass
class Inspection:
    """What :func:`inspect_arm` found; :meth:`text` and :meth:`toml` print it."""

    source: str  # the URDF path or catalogue name, as given
    by_name: bool
    name: str
    joints: list[dict[str, Any]]
    bodies: list[dict[str, Any]]
    frames: list[str]
    end_effector: str
    task_axes: str
    q0: list[float]
    tip: list[float]  # [m], world, at q0
    reach: float  # [m], the largest distance from the base to the tip over sampled postures
    circle: dict[str, Any] = field(default_factory=dict)
    dt: float = 1e-3
    locked: tuple[tuple[str, float], ...] = ()  # the gripper's joints, held in the starter [rad or m]

    @property
    def total_mass(self) -> float:
        return float(sum(b["mass_kg"] for b in self.bodies))

    def text(self) -> str:
        """The inspection, for the terminal."""
        out = [f"{self.name}: {len(self.joints)} joints, total mass {self.total_mass:.3g} kg", "joints:"]
        for j in self.joints:
            limits = "unbounded" if j["lower"] is None else f"[{j['lower']:.4g}, {j['upper']:.4g}]"
            out.append(
                f"  {j['name']:<24} {j['type']:<10} position {limits}, effort {j['effort']:.4g}, "
                f"velocity {j['velocity']:.4g}"
            )
        out.append("bodies (mass moved by each joint, fixed links merged):")
        out += [f"  {b['joint']:<24} {b['mass_kg']:.4g} kg" for b in self.bodies]
        if self.locked:
            held = ", ".join(f"{name} at {value:g}" for name, value in self.locked)
            out.append(f"gripper joints, locked in the starter ([robot] locked_joints): {held}")
        out.append(f"frames: {', '.join(self.frames)}")
        tip = ", ".join(f"{x:.3f}" for x in self.tip)
        out += [
            f"suggested end effector: {self.end_effector} (at [{tip}] m in the start posture)",
            f"task axes: {self.task_axes}; reach about {self.reach:.3f} m from the base",
            f"a reachable circle: centre {self.circle['center']} m, radius {self.circle['radius']} m "
            f"(checked by inverse kinematics along it); dt = {self.dt:g} s",
            "pinforce inspect ... --toml prints a scenario that runs as is",
        ]
        return "\n".join(out)

    def toml(self) -> str:
        """A starter scenario: the arm tracing the reachable circle in free space under law (8)."""
        robot = f'name = "{self.source}"' if self.by_name else f'urdf = "{urdf_key(Path(self.source))}"'
        p = len(self.task_axes)
        circle = self.circle
        trajectory = (
            f'type = "circle"\ncenter = {circle["center"]}\nradius = {circle["radius"]}\n'
            if p == 2
            else f'type = "circle3d"\ncenter = {circle["center"]}\nnormal = {circle["normal"]}\n'
            f"radius = {circle['radius']}\n"
        )
        nullspace = (
            "\n[controller.nullspace]\nenabled = true        # the arm is redundant: hold its posture\n"
            f"Kp = {KP_NULL}\nKv = {KV_NULL}\n"
            if len(self.joints) > p
            else ""
        )
        locked = ", ".join(f"{json.dumps(name)} = {value!r}" for name, value in self.locked)
        if locked:
            robot += f"\nlocked_joints = {{{locked}}}  # the gripper, held still"
        return (
            f"# A starter scenario for {self.name}, from `pinforce inspect`: it runs as is.\n"
            f'name = "{_safe(self.name)}_starter"\n\n'
            f'[robot]\n{robot}\nend_effector = "{self.end_effector}"\ntask_axes = "{self.task_axes}"\n'
            f"start_posture = {[round(x, 6) for x in self.q0]}\n\n"
            f"[trajectory]\n{trajectory}start_angle_deg = 0.0\nsweep_deg = 360.0\nduration = 2.0\n\n"
            f'[controller]\ntype = "robust"\nKp = {KP}\nKv = {KV}\nLambda = {LAMBDA}\nK = 0.0\n{nullspace}\n'
            f'[environment]\ntype = "none"\n\n'
            f"[simulation]\nduration = 2.5\ndt = {self.dt:g}\n"
        )


def urdf_key(path: Path) -> str:
    """What ``[robot] urdf`` says of a file: ``example-robot-data:PATH`` for a file of the installed
    example-robot-data (a scenario that holds no machine's path), else the absolute path."""
    from pinforce.robot.catalog import EXAMPLE_ROBOT_DATA, example_robot_data_file

    path = path.resolve()
    for ancestor in path.parents:
        relative = path.relative_to(ancestor).as_posix()
        found = example_robot_data_file(relative)
        if found is not None and found[0] == path:
            return EXAMPLE_ROBOT_DATA + relative
    return path.as_posix()


def _safe(name: str) -> str:
    cleaned = "".join(c if c.isalnum() or c in "._-" else "_" for c in name).strip("._-")
    return cleaned or "arm"


def _joint_rows(robot: Robot) -> list[dict[str, Any]]:
    model = robot.model
    lower, upper = robot.position_limits
    rows = []
    for j in range(1, model.njoints):
        joint = model.joints[j]
        i, v = joint.idx_q, joint.idx_v
        bounded = math.isfinite(lower[i]) and math.isfinite(upper[i])
        rows.append(
            {
                "name": model.names[j],
                "type": joint.shortname().replace("JointModel", ""),
                "lower": float(lower[i]) if bounded else None,
                "upper": float(upper[i]) if bounded else None,
                "effort": float(model.effortLimit[v]),
                "velocity": float(model.velocityLimit[v]),
            }
        )
    return rows


def suggest_end_effector(model: pin.Model, exclude: Collection[str] = ()) -> str:
    """A frame on the last joint of the chain, the farthest from it, preferring tool-like names to
    others and any name to a gripper's (a jaw, a finger); never one of ``exclude``."""
    depth = [0] * model.njoints
    for j in range(1, model.njoints):
        depth[j] = depth[model.parents[j]] + 1
    deepest = max(range(model.njoints), key=lambda j: depth[j])
    kinds = (pin.FrameType.BODY, pin.FrameType.OP_FRAME)  # links and added frames, not joints
    frames = [f for f in model.frames if f.parentJoint == deepest and f.type in kinds]
    frames = [f for f in frames if f.name not in exclude] or frames

    def score(frame: pin.Frame) -> tuple[bool, bool, float]:
        named = any(word in frame.name.lower() for word in TIP_WORDS)
        return not is_gripper_frame(frame.name), named, float(np.linalg.norm(frame.placement.translation))

    return max(frames, key=score).name


def inspect_arm(source: str, end_effector: str = "", lock_gripper: bool = True) -> Inspection:
    """Inspect a URDF file (a path) or a catalogue arm (a name); a URDF's gripper joints
    (:func:`~pinforce.robot.gripper.gripper_joints`) are locked unless ``lock_gripper`` is False."""
    from pinforce.robot.catalog import ARMS, load_arm
    from pinforce.robot.reach import check_reachable
    from pinforce.world.trajectories.circle import CircleArc
    from pinforce.world.trajectories.circle3d import Circle3D

    by_name = source in ARMS
    locked: tuple[tuple[str, float], ...] = ()
    if by_name:
        robot = load_arm(source, end_effector)
    elif Path(source).is_file():
        robot, locked = _urdf_arm(Path(source), end_effector, lock_gripper)
    else:
        raise PinforceError(
            f"'{source}' is neither a URDF file nor an arm of the catalogue (see pinforce robots)"
        )
    task_axes = _task_axes(robot)
    if task_axes != robot.task_axes:
        robot = Robot(robot.model, robot.end_effector, task_axes, name=robot.name, source=robot.source)
    q0, reach = _start_posture(robot)
    tip = _tip(robot, q0)
    X0 = robot.position(q0)
    radius = round(max(0.02, 0.1 * reach), 3)
    for _ in range(6):  # the largest of a few radii that the arm follows all along
        center = (X0 - np.eye(robot.p)[0] * radius).round(4)  # the circle passes through the tip at q0
        circle: CircleArc | Circle3D
        if robot.p == 2:
            circle = CircleArc(center, radius, 0.0, 2 * math.pi, 2.0)
            normal: list[float] = []
        else:
            circle = Circle3D(center, [0.0, 0.0, 1.0], radius, 0.0, 2 * math.pi, 2.0)
            normal = [0.0, 0.0, 1.0]
        try:
            check_reachable(robot, circle, q0, 2.0, samples=60)
            break
        except PinforceError:
            radius = round(radius / 2, 4)
    else:
        raise PinforceError(f"found no reachable circle near the tip of '{robot.name}' in its start posture")
    found = Inspection(
        source=source,
        by_name=by_name,
        name=robot.name,
        joints=_joint_rows(robot),
        bodies=[
            {"joint": robot.model.names[j], "mass_kg": float(robot.model.inertias[j].mass)}
            for j in range(1, robot.model.njoints)
        ],
        frames=[f.name for f in robot.model.frames],
        end_effector=robot.end_effector,
        task_axes=task_axes,
        q0=q0.tolist(),
        tip=tip.tolist(),
        reach=reach,
        circle={"center": center.tolist(), "radius": radius, "normal": normal},
        locked=locked,
    )
    found.dt = _stable_step(found)
    return found


def _urdf_arm(
    path: Path, end_effector: str, lock_gripper: bool
) -> tuple[Robot, tuple[tuple[str, float], ...]]:
    """The arm of a URDF file (read once) with its gripper locked, and the locked joints' values;
    the suggested end effector is none of the frames the gripper's joints moved."""
    from pinforce.robot.build import build_model
    from pinforce.robot.sources import RobotSource, find_package_dirs
    from pinforce.robot.urdf import model_from_urdf_text, read_urdf
    from pinforce.robot.urdf_tree import check_tree, read_tree

    text = read_urdf(path)
    tree = read_tree(text, path)
    check_tree(tree, path)  # a tree, before it is walked
    gripper = gripper_joints(tree) if lock_gripper else []
    full = model_from_urdf_text(text, path, gripper)
    locked = lock_values(full, gripper)
    source = RobotSource(str(path.resolve()), find_package_dirs(path, (), text), locked_joints=locked)
    model = build_model(source, text)
    frame = end_effector or suggest_end_effector(model, frames_moved_by(full, gripper))
    return Robot(model, frame, "xyz", name=model.name, source=source), locked


def _task_axes(robot: Robot) -> str:
    """The world axes the tip can move along: "xyz", or the plane of a planar arm."""
    rng = np.random.default_rng(0)
    lower, upper = robot.position_limits
    spans = []
    for _ in range(20):
        q = rng.uniform(np.maximum(lower, -np.pi), np.minimum(upper, np.pi))
        J = pin.computeFrameJacobian(robot.model, robot.data, q, robot.frame_id, pin.LOCAL_WORLD_ALIGNED)[:3]
        spans.append(np.abs(J).sum(axis=1))
    moving = np.array(spans).max(axis=0) > 1e-9
    return "".join(axis for axis, m in zip("xyz", moving, strict=True) if m) if moving.sum() == 2 else "xyz"


def _tip(robot: Robot, q: np.ndarray) -> np.ndarray:
    pin.forwardKinematics(robot.model, robot.data, q)
    return pin.updateFramePlacement(robot.model, robot.data, robot.frame_id).translation.copy()


def _start_posture(robot: Robot) -> tuple[np.ndarray, float]:
    """A start posture well inside the workspace, and the reach [m].

    Over random postures within the limits, the reach is the largest distance from the
    base to the tip; the start is the posture of largest manipulability √det(J Jᵀ) among
    those whose tip lies between 0.4 and 0.8 of the reach.
    """
    rng = np.random.default_rng(0)
    lower, upper = robot.position_limits
    base = robot.model.jointPlacements[1].translation
    postures = rng.uniform(
        np.maximum(lower, -np.pi), np.minimum(upper, np.pi), size=(REACH_SAMPLES, robot.model.nq)
    )
    distance = np.array([np.linalg.norm(_tip(robot, q) - base) for q in postures])
    reach = float(distance.max())
    inside = [q for q, d in zip(postures, distance, strict=True) if 0.4 * reach <= d <= 0.8 * reach] or list(
        postures
    )

    def manipulability(q: np.ndarray) -> float:
        J = robot.jacobian(q)
        return float(np.sqrt(max(np.linalg.det(J @ J.T), 0.0)))

    return max(inside, key=manipulability), reach


def _stable_step(found: Inspection) -> float:
    """The starter's step, at most 1 ms: the step-size preflight's suggestion for the starter
    scenario itself (:func:`pinforce.scenario.preflight.suggest`, a round step within its safety
    margin of the largest stable one)."""
    from pinforce.scenario.build import build
    from pinforce.scenario.load import parse_scenario
    from pinforce.scenario.preflight import check_step, suggest
    from pinforce.scenario.toml import tomllib

    setup = build(
        parse_scenario(tomllib.loads(found.toml()), Path("starter.toml").resolve()), allow_unstable=True
    )
    sim = setup.scenario.simulation
    step = check_step(
        setup.loop, setup.q0, duration=sim.duration, dt=sim.dt, integrator=sim.integrator, control_period=None
    )
    return min(1e-3, suggest(step.dt_max, sim.duration))
