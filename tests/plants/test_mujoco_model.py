"""check_same_model: the same arm in Pinocchio and MuJoCo compares equal, body by body, whichever
side lumps fixed links; a planted change is caught, naming the body, the quantity and both values."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from collections.abc import Callable
from pathlib import Path

import mujoco
import pinocchio as pin
import pytest

from helpers import PLANAR3
from pinforce.errors import PinforceError
from pinforce.plants.mujoco_model import check_same_model, model_differences
from pinforce.robot.catalog import load_arm
from pinforce.robot.model import Robot
from pinforce.robot.sources import RobotSource, resolve_mesh

Edit = Callable[[ET.Element], None]


def mujoco_of(source: RobotSource, fusestatic: bool = True, edit: Edit | None = None) -> mujoco.MjModel:
    """MuJoCo's model of the source's URDF, meshes resolved, fixed links fused or kept as bodies;
    ``edit`` changes the URDF first (the planted difference)."""
    root = ET.parse(source.urdf).getroot()
    for mesh in root.iter("mesh"):
        mesh.set(
            "filename", str(resolve_mesh(mesh.get("filename", ""), Path(source.urdf), source.package_dirs))
        )
    mj = ET.SubElement(root, "mujoco")
    ET.SubElement(mj, "compiler", fusestatic=str(fusestatic).lower(), discardvisual="true")
    if edit is not None:
        edit(root)
    return mujoco.MjModel.from_xml_string(ET.tostring(root, encoding="unicode"))


def link(root: ET.Element, name: str) -> ET.Element:
    return next(e for e in root.iter("link") if e.get("name") == name)


def joint(root: ET.Element, name: str) -> ET.Element:
    return next(e for e in root.iter("joint") if e.get("name") == name)


@pytest.mark.parametrize("arm", ["planar3", "ur5", "panda"])
@pytest.mark.parametrize("fusestatic", [True, False])
def test_an_arm_equals_itself_in_mujoco_whoever_lumps_its_fixed_links(arm: str, fusestatic: bool) -> None:
    robot = load_arm(arm)
    assert robot.source is not None
    mj = mujoco_of(robot.source, fusestatic)
    assert model_differences(robot.model, mj, locked_joints=robot.source.locked_joints) == []
    check_same_model(robot.model, mj, locked_joints=robot.source.locked_joints)
    if arm != "planar3":  # the fixed links are bodies of their own, or merged into their joint's body
        welded = [b for b in range(1, mj.nbody) if mj.body_jntnum[b] == 0]
        assert bool(welded) == (not fusestatic)


def _scale(element: ET.Element | None, key: str, factor: float) -> None:
    assert element is not None
    element.set(key, repr(float(element.get(key, "0")) * factor))


def _move_wrist(root: ET.Element, dz: float) -> None:
    """The wrist's axis moved by dz [m] along z, link3's centre of mass kept where it was."""
    joint(root, "wrist").find("origin").set("xyz", f"0.35 0 {dz!r}")  # type: ignore[union-attr]
    link(root, "link3").find("inertial/origin").set("xyz", f"0.125 0 {-dz!r}")  # type: ignore[union-attr]


PLANTED: list[tuple[str, Edit, str]] = [
    (
        "mass",
        lambda r: _scale(link(r, "link2").find("inertial/mass"), "value", 1 + 1e-6),
        "body 'link2': mass [kg] differs: Pinocchio [1.157625], MuJoCo [1.15762615762]",
    ),
    (
        "inertia",
        lambda r: link(r, "link3").find("inertial/inertia").set("ixz", "1e-6"),  # type: ignore[union-attr]
        "body 'link3' (with tip rigidly attached): inertia about the centre of mass [kg·m²] differs",
    ),
    (
        "centre of mass",
        lambda r: link(r, "link1").find("inertial/origin").set("xyz", "0.2 0 1e-6"),  # type: ignore[union-attr]
        "body 'link1': centre of mass [m] differs",
    ),
    (
        "axis",
        lambda r: joint(r, "elbow").find("axis").set("xyz", "0 1 0"),  # type: ignore[union-attr]
        "body 'link2': twist of joint 'elbow' (its axis line) differs",
    ),
    (
        "axis line",
        lambda r: _move_wrist(r, 1e-6),
        "body 'link3' (with tip rigidly attached): twist of joint 'wrist' (its axis line) differs",
    ),
    (
        "limits",
        lambda r: joint(r, "wrist").find("limit").set("upper", "3.1"),  # type: ignore[union-attr]
        "body 'link3' (with tip rigidly attached): limits of joint 'wrist' [rad or m] differs",
    ),
]


@pytest.mark.parametrize(("what", "edit", "message"), PLANTED, ids=[p[0] for p in PLANTED])
def test_a_planted_difference_is_one_line_naming_the_body_and_both_values(
    what: str, edit: Edit, message: str
) -> None:
    robot = Robot.from_urdf(PLANAR3, "tip", "xz")
    assert robot.source is not None
    mj = mujoco_of(robot.source, edit=edit)
    with pytest.raises(PinforceError) as caught:
        check_same_model(robot.model, mj)
    text = str(caught.value)
    assert text.startswith(message) and "\n" not in text
    assert "Pinocchio [" in text and "MuJoCo [" in text
    assert len(model_differences(robot.model, mj)) == 1  # the change, nothing else


def test_the_tolerance_is_relative_to_the_magnitude() -> None:
    """A 1e-7 relative change of the elbow's mass fails at 1e-9 and passes at 1e-6, for a light
    arm (masses scaled by 1e-6) as for the real one."""
    robot = Robot.from_urdf(PLANAR3, "tip", "xz")
    assert robot.source is not None
    mj = mujoco_of(
        robot.source, edit=lambda r: _scale(link(r, "link2").find("inertial/mass"), "value", 1 + 1e-7)
    )
    assert model_differences(robot.model, mj, tol=1e-9)
    assert model_differences(robot.model, mj, tol=1e-6) == []
    light = robot.model.copy()
    for j in range(1, light.njoints):
        body = light.inertias[j]
        light.inertias[j] = pin.Inertia(body.mass * 1e-6, body.lever, body.inertia * 1e-6)
    for b in range(1, mj.nbody):
        mj.body_mass[b] *= 1e-6
        mj.body_inertia[b] *= 1e-6
    assert any("mass" in line for line in model_differences(light, mj, tol=1e-9))
    assert model_differences(light, mj, tol=1e-6) == []


def test_a_hand_lumped_into_the_last_link_is_named_with_it() -> None:
    """A change to the Panda's hand, a fixed link, is a change of panda_link7's lumped body."""
    robot = load_arm("panda")
    assert robot.source is not None
    mj = mujoco_of(
        robot.source,
        fusestatic=False,
        edit=lambda r: _scale(link(r, "panda_hand").find("inertial/mass"), "value", 1.01),
    )
    with pytest.raises(
        PinforceError, match=r"^body 'panda_link7' \(with .*panda_hand.*\): mass \[kg\] differs"
    ):
        check_same_model(robot.model, mj, locked_joints=robot.source.locked_joints)


def test_joints_mujoco_has_and_pinocchio_locked_are_bodies_of_mujoco_only() -> None:
    robot = load_arm("panda")
    assert robot.source is not None
    found = model_differences(robot.model, mujoco_of(robot.source))
    assert {line.split("'")[1] for line in found if "MuJoCo only" in line} == {
        "panda_leftfinger",
        "panda_rightfinger",
    }
    with pytest.raises(
        PinforceError, match="locked joints \\['gripper'\\] are not joints of the MuJoCo model"
    ):
        model_differences(robot.model, mujoco_of(robot.source), locked_joints=[("gripper", 0.0)])


BALL = """<mujoco><compiler angle="radian"/><worldbody><body name="link1"><joint name="shoulder" type="ball"/>
<inertial pos="0 0 0" mass="1" diaginertia="1 1 1"/></body></worldbody></mujoco>"""


def test_a_joint_an_arm_does_not_have_is_refused_in_one_line() -> None:
    robot = Robot.from_urdf(PLANAR3, "tip", "xz")
    with pytest.raises(
        PinforceError, match=r"^MuJoCo joint 'shoulder' of body 'link1' is neither a hinge nor a slide"
    ):
        check_same_model(robot.model, mujoco.MjModel.from_xml_string(BALL))
    ref = BALL.replace('type="ball"', 'type="hinge" ref="0.5"')
    with pytest.raises(
        PinforceError, match=r"has ref 0\.5; pinforce reads joints whose reference position is 0"
    ):
        check_same_model(robot.model, mujoco.MjModel.from_xml_string(ref))


def test_franky_sims_fr3_differs_from_pinforces_in_what_issue_24_lists_only() -> None:
    """franky-sim's MuJoCo FR3 (fr3.xml) against pinforce's (fr3_clean.urdf, the same package): the
    same kinematics to 1e-9; its inertials rounded to six digits (equal to 1e-4); and, expected,
    its joints' armature, damping and friction, its narrower (safe) limits but on joint 3, and the
    hand and fingers lumped into link7, which the URDF does not have."""
    franky_sim = pytest.importorskip("franky_sim")
    assets = Path(franky_sim.__file__).parent / "assets"
    root = ET.parse(assets / "fr3.xml").getroot()
    root.find("compiler").set("meshdir", str(assets / "meshes"))  # type: ignore[union-attr]
    mj = mujoco.MjModel.from_xml_string(ET.tostring(root, encoding="unicode"))
    robot = Robot.from_urdf(assets / "fr3_clean.urdf", "link7")
    names = {f"fr3_link{i}": f"link{i}" for i in range(8)} | {
        f"fr3_joint{i}": f"joint{i}" for i in range(1, 8)
    }
    fingers = [("finger_joint1", 0.0), ("finger_joint2", 0.0)]
    exact = model_differences(robot.model, mj, names=names, locked_joints=fingers)
    assert not [
        line for line in exact if "twist" in line or "MuJoCo only" in line or "Pinocchio only" in line
    ]
    found = model_differences(robot.model, mj, names=names, locked_joints=fingers, tol=1e-4)
    kinds = {(line.split("'")[1], line.split(": ")[1].split(" differs")[0]) for line in found}
    expected = {(f"link{i}", f"{what} of joint 'joint{i}'") for i in range(1, 8) for what in _JOINT_DYNAMICS}
    expected |= {(f"link{i}", f"limits of joint 'joint{i}' [rad or m]") for i in (1, 2, 4, 5, 6, 7)}
    expected |= {
        ("link7", q) for q in ("mass [kg]", "centre of mass [m]", "inertia about the centre of mass [kg·m²]")
    }
    assert kinds == expected
    hand = next(line for line in found if line.startswith("body 'link7'") and "mass [kg]" in line)
    assert "Pinocchio [0.6271432862], MuJoCo [1.387143]" in hand  # 0.73 kg of hand, 2 × 15 g of fingers


_JOINT_DYNAMICS = ("armature [kg·m² or kg]", "damping [N·m·s/rad or N·s/m]", "friction [N·m or N]")
