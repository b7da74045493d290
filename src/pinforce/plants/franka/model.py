"""The FR3 of the simulator franky-sim: its MuJoCo model beside pinforce's, and what differs.

franky-sim ships two files of one arm: ``fr3_clean.urdf``, which a scenario reads
(``package://franky_sim/assets/fr3_clean.urdf``) and the server's gravity compensation uses, and
``fr3.xml``, the MJCF that MuJoCo steps. Pinocchio's model of the URDF with the Franka Hand as
``[robot.payload]`` (examples/scenarios/fr3_table.toml) is compared with the MJCF body by body
by :func:`pinforce.plants.mujoco_model.model_differences`, the fingers locked at the simulator's
opening (``FINGERS``). What the MJCF has and the URDF has not are its drive losses, per joint:

    armature a [kg·m²] (rotor inertia, added to M's diagonal),
    damping D [N·m·s/rad] (viscous, τ = −D q̇),
    frictionloss f_c [N·m] (dry friction, |τ| ≤ f_c, opposing the motion),

and narrower (safe) position limits on six joints. :func:`drive_losses` reads the three from the
MJCF for the force estimate (:mod:`.wrench`), so no value is copied by hand.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

from pinforce.errors import PinforceError
from pinforce.plants.mujoco_model import mujoco_bodies
from pinforce.robot.packages import package_folder

# the MJCF's names of the URDF's links and joints (fr3_link1 is link1)
NAMES = {f"fr3_link{i}": f"link{i}" for i in range(8)} | {f"fr3_joint{i}": f"joint{i}" for i in range(1, 8)}
HAND_WIDTH = 0.04  # [m] the fingers' opening at the simulator's start (franky_sim.constants)
FINGERS = (("finger_joint1", HAND_WIDTH / 2), ("finger_joint2", HAND_WIDTH / 2))  # [m] each


def simulator_assets() -> Path:
    """franky-sim's assets folder; a one-line :class:`PinforceError` if it is not installed."""
    folder = package_folder("franky_sim")
    if folder is None or not (folder / "assets" / "fr3.xml").is_file():
        raise PinforceError("franky-sim is not installed (pip install 'pinforce[franka]')")
    return folder / "assets"


def simulator_model(assets: Path | None = None) -> Any:
    """franky-sim's MuJoCo model of the FR3 and its hand (``fr3.xml``, its meshes found), 1 ms steps as
    the server steps it."""
    import mujoco

    assets = assets or simulator_assets()
    root = ET.parse(assets / "fr3.xml").getroot()
    compiler = root.find("compiler")
    if compiler is not None:
        compiler.set("meshdir", str(assets / "meshes"))
    model = mujoco.MjModel.from_xml_string(ET.tostring(root, encoding="unicode"))
    model.opt.timestep = 1e-3
    return model


def drive_losses(pin_model: pin.Model, mj_model: Any) -> dict[str, list[float]]:
    """The MJCF's ``armature`` [kg·m²], ``damping`` [N·m·s/rad] and ``coulomb`` (frictionloss) [N·m] of
    each joint of ``pin_model``, in its joint order: the :mod:`.wrench` keys of the same names."""
    bodies = mujoco_bodies(mj_model, FINGERS, NAMES)
    by_joint = {body.joint: body.joint_dynamics for body in bodies.values()}
    missing = [name for name in pin_model.names[1:] if name not in by_joint]
    if missing:
        raise PinforceError(f"the MuJoCo model has no joints {missing}; it has {sorted(by_joint)}")
    rows = np.array([by_joint[name] for name in pin_model.names[1:]], dtype=float)
    return {"armature": rows[:, 0].tolist(), "damping": rows[:, 1].tolist(), "coulomb": rows[:, 2].tolist()}
