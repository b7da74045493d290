"""What no real arm has is refused before Pinocchio sees it, naming the link or joint and the accepted
range: 1e300 or 1e-300 masses, moments of inertia, limits, efforts and velocities, and non-finite
ones; what published arms write (a massless tool frame, 1e-9 kg links) passes."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

import pinforce
from helpers import PAPER, PLANAR3
from pinforce.cli.main import main
from pinforce.robot.urdf import check_urdf_text

# (the pattern of planar3's first occurrence, its replacement, what the one line says)
CASES = {
    "mass 1e300": (r'<mass value="[0-9.]+"', '<mass value="1e300"', "link 'link1' has mass 1e+300 kg"),
    "mass 1e-300": (r'<mass value="[0-9.]+"', '<mass value="1e-300"', "link 'link1' has mass 1e-300 kg"),
    "inertia 1e300": (
        r'ixx="[0-9.e-]+" ixy="0" ixz="0" iyy="[0-9.e-]+" iyz="0" izz="[0-9.e-]+"',
        'ixx="1e300" ixy="0" ixz="0" iyy="1e300" iyz="0" izz="1e300"',
        "link 'link1' has principal moments of inertia [1e+300, 1e+300, 1e+300] kg·m²",
    ),
    "inertia 1e-300": (
        r'ixx="[0-9.e-]+" ixy="0" ixz="0" iyy="[0-9.e-]+" iyz="0" izz="[0-9.e-]+"',
        'ixx="1e-300" ixy="0" ixz="0" iyy="1e-300" iyz="0" izz="1e-300"',
        "link 'link1' has principal moments of inertia [1e-300, 1e-300, 1e-300] kg·m²",
    ),
    "upper limit 1e300": (
        r'upper="[0-9.]+"',
        'upper="1e300"',
        "joint 'shoulder' has position limit 1e+300 rad",
    ),
    "lower limit -1e-300": (
        r'lower="-[0-9.]+"',
        'lower="-1e-300"',
        "joint 'shoulder' has position limit -1e-300 rad",
    ),
    "effort 1e300": (r'effort="[0-9.]+"', 'effort="1e300"', "joint 'shoulder' has effort limit 1e+300 N·m"),
    "effort 1e-300": (r'effort="[0-9.]+"', 'effort="1e-300"', "joint 'shoulder' has effort limit 1e-300 N·m"),
    "velocity 1e300": (
        r'velocity="[0-9.]+"',
        'velocity="1e300"',
        "joint 'shoulder' has velocity limit 1e+300 rad/s",
    ),
    "velocity 1e-300": (
        r'velocity="[0-9.]+"',
        'velocity="1e-300"',
        "joint 'shoulder' has velocity limit 1e-300 rad/s",
    ),
    "velocity inf": (r'velocity="[0-9.]+"', 'velocity="inf"', "joint 'shoulder' has a non-finite limit"),
    "effort nan": (r'effort="[0-9.]+"', 'effort="nan"', "joint 'shoulder' has a non-finite limit"),
    "origin 1e300": (
        r'xyz="0.40 0 0"',
        'xyz="1e300 0 0"',
        "joint 'elbow' has origin xyz [1e+300, 0.0, 0.0] m",
    ),
    "mass inf": (r'<mass value="[0-9.]+"', '<mass value="inf"', "link 'link1' has a non-finite mass"),
}
RANGES = {  # what the message gives as the accepted range, by the quantity
    "mass": "[1e-12, 1e+06] kg",
    "inertia": "[1e-30, 1e+06] kg·m²",
    "limit": "[1e-12, 1e+16] rad",
    "effort": "[1e-06, 1e+07] N·m",
    "velocity": "[1e-06, 100000] rad/s",
    "origin": "within 1000 m",
}


def _changed(case: str) -> str:
    pattern, replacement, _ = CASES[case]
    text, count = re.subn(pattern, replacement, PLANAR3.read_text(), count=1)
    assert count == 1, case
    return text


@pytest.mark.parametrize("case", list(CASES))
def test_an_unphysical_value_is_refused_naming_the_link_or_joint_and_the_range(case: str) -> None:
    with pytest.raises(pinforce.URDFError) as info:
        check_urdf_text(_changed(case), "arm.urdf")
    message = str(info.value)
    assert CASES[case][2] in message and "\n" not in message, message
    quantity = case.split()[0].replace("upper", "limit").replace("lower", "limit")
    if quantity in RANGES and "non-finite" not in message:
        assert RANGES[quantity] in message, message


@pytest.mark.parametrize("case", ["mass 1e300", "effort 1e-300", "velocity 1e300"])
def test_run_refuses_an_unphysical_arm_in_one_line(
    case: str, tmp_path: Path, capfd: pytest.CaptureFixture[str]
) -> None:
    urdf = tmp_path / "arm.urdf"
    urdf.write_text(_changed(case))
    argv = ["run", str(PAPER), "--no-viewer", "--out", str(tmp_path / "o"), "--set", f"robot.urdf={urdf}"]
    status = main(argv)
    err = capfd.readouterr().err.strip().splitlines()
    assert status == 2 and len(err) == 1 and CASES[case][2] in err[0], err
    assert not (tmp_path / "o").exists()


def test_what_published_arms_write_passes() -> None:
    """A 1e-9 kg link with 1e-21 kg·m² moments (so_arm, icub), a massless frame written as zeros, zero
    effort and velocity on a fixed joint, and position limits of ±1e16 (iris's "unbounded")."""
    tiny = '<link name="dot"><inertial><mass value="1e-9"/><inertia ixx="1e-21" iyy="1e-21" izz="1e-21"/>'
    zeros = (
        '<link name="frame"><inertial><mass value="0"/><inertia ixx="0" iyy="0" izz="0"/></inertial></link>'
    )
    text = PLANAR3.read_text().replace(
        "</robot>",
        f"{tiny}</inertial></link>{zeros}"
        '<joint name="to_dot" type="fixed"><parent link="tip"/><child link="dot"/>'
        '<limit effort="0" velocity="0"/></joint>'
        '<joint name="to_frame" type="revolute"><parent link="tip"/><child link="frame"/>'
        '<limit lower="-1e16" upper="1e16" effort="1" velocity="1"/></joint></robot>',
    )
    check_urdf_text(text, "arm.urdf")  # no error
