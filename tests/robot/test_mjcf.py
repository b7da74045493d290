"""model_from_mjcf: the arm of a MuJoCo scene, read by Pinocchio and checked equal to MuJoCo's reading.

The shipped scene is planar3 (the same bars as robots/planar3/planar3.urdf), so Pinocchio's model of
it is checked against the URDF's, an independent file: the same masses, the same tip, the same
dynamics at seeded random configurations. A scene that MuJoCo or Pinocchio cannot read, or that the
two read differently, is one :class:`MJCFError` line naming what is wrong, with nothing on the
terminal from MuJoCo or Pinocchio themselves.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from helpers import PLANAR3, ROOT, random_configurations, ulps
from pinforce.errors import MJCFError
from pinforce.plants.mujoco_model import model_differences
from pinforce.robot.build import visual_geometry
from pinforce.robot.mjcf import mjcf_source, model_from_mjcf, mujoco_model, mujoco_quiet, scene_geoms
from pinforce.robot.model import Robot

SCENE = ROOT / "examples" / "mjcf" / "planar3_scene.xml"


def test_the_shipped_scene_is_planar3_as_its_urdf_gives_it() -> None:
    """Pinocchio's model of the scene and of planar3.urdf: the same joints, limits (the motors'
    actuatorfrcrange is the URDF's effort) and masses, and at seeded random configurations the same
    tip position, mass matrix M(q) and generalized gravity g(q)."""
    scene = Robot.from_source(mjcf_source(SCENE), "tip", "xz")
    urdf = Robot.from_urdf(PLANAR3, "tip", "xz")
    a, b = scene.model, urdf.model
    assert list(a.names) == list(b.names) == ["universe", "shoulder", "elbow", "wrist"]
    for limits in ("lowerPositionLimit", "upperPositionLimit", "effortLimit"):
        np.testing.assert_array_equal(getattr(a, limits), getattr(b, limits))
    for j in range(1, a.njoints):
        assert a.inertias[j].mass == pytest.approx(b.inertias[j].mass, rel=1e-12)
    da, db = a.createData(), b.createData()
    fa, fb = a.getFrameId("tip"), b.getFrameId("tip")
    for q in random_configurations(5, 3, seed=23):
        pin.framesForwardKinematics(a, da, q)
        pin.framesForwardKinematics(b, db, q)
        tip_a, tip_b = da.oMf[fa].translation, db.oMf[fb].translation
        np.testing.assert_allclose(tip_a, tip_b, rtol=0, atol=ulps(tip_a, tip_b, 1.0, n=16))
        Ma, Mb = pin.crba(a, da, q), pin.crba(b, db, q)
        np.testing.assert_allclose(Ma, Mb, rtol=0, atol=1e-12 * np.abs(Mb).max())
        ga, gb = pin.computeGeneralizedGravity(a, da, q), pin.computeGeneralizedGravity(b, db, q)
        np.testing.assert_allclose(ga, gb, rtol=0, atol=1e-12 * np.abs(gb).max())


def test_the_scene_reads_the_same_in_mujoco_and_its_source_names_the_file() -> None:
    mj = mujoco_model(SCENE)
    robot = Robot.from_source(mjcf_source(SCENE), "tip", "xz")
    assert model_differences(robot.model, mj) == []
    assert robot.source is not None and robot.source.mjcf == str(SCENE.resolve())
    assert robot.source.file == robot.source.mjcf and robot.source.urdf == ""
    described = robot.source.describe()
    assert described["robot_mjcf"] == str(SCENE.resolve()) and described["robot_missing_meshes"] == []


def test_the_environment_is_the_geometry_fixed_to_the_world() -> None:
    """The floor, the table and the pedestal are the world's; the bars and the tool move with the arm."""
    assert scene_geoms(mujoco_model(SCENE)) == ["floor", "table", "pedestal"]


def test_the_viewer_draws_the_scene_geometry() -> None:
    robot = Robot.from_source(mjcf_source(SCENE), "tip", "xz")
    assert robot.source is not None
    names = {g.name for g in visual_geometry(robot.source).geometryObjects}
    assert {"table", "link1", "link2", "link3", "tool"} <= names


Edit = Callable[[str], str]


def _no_inertial(name: str) -> Edit:
    """The body's <inertial> removed and its bar given a mass: MuJoCo infers the inertia from the
    geom, Pinocchio reads none."""

    def edit(text: str) -> str:
        start = text.index(f'<body name="{name}"')
        inertial = re.compile(r"\s*<inertial [^>]*/>")
        found = inertial.search(text, start)
        assert found is not None
        text = text[: found.start()] + text[found.end() :]
        geom = text.index(f'<geom name="{name}"')
        massless = text.index('mass="0"', geom)
        return text[:massless] + 'mass="1"' + text[massless + len('mass="0"') :]

    return edit


def _replace(old: str, new: str) -> Edit:
    def edit(text: str) -> str:
        assert old in text
        return text.replace(old, new, 1)

    return edit


BROKEN: list[tuple[str, Edit, str]] = [
    (
        "a mesh MuJoCo cannot read",
        _replace(
            "<worldbody>",
            '<asset><mesh name="gone" file="gone.stl"/></asset><worldbody>'
            '<geom name="wreck" type="mesh" mesh="gone"/>',
        ),
        "MuJoCo cannot read MJCF",
    ),
    ("malformed XML", _replace("</worldbody>", "</world>"), "MuJoCo cannot read MJCF"),
    ("a ball joint", _replace('type="hinge" axis="0 -1 0" range="-3.1416 3.1416"', 'type="ball"'), "elbow"),
    (
        "a free object",
        _replace(
            "</worldbody>",
            '<body name="ball" pos="1 0 0"><freejoint/><geom type="sphere" size="0.05"/></body></worldbody>',
        ),
        "body 'ball' is neither a hinge nor a slide",
    ),
    ("a mass from the geoms", _no_inertial("link2"), "body 'link2': mass [kg] differs"),
    (
        "a joint reference",
        _replace('axis="0 -1 0" range="-3.1416 3.1416"', 'ref="0.3" axis="0 -1 0"'),
        "ref 0.3",
    ),
    ("another gravity", _replace('gravity="0 0 -9.81"', 'gravity="0 0 -3"'), "gravity [m/s²] differs"),
]


@pytest.mark.parametrize(("what", "edit", "words"), BROKEN, ids=[b[0] for b in BROKEN])
def test_a_scene_that_cannot_be_the_arm_is_one_line(
    tmp_path: Path, capfd: pytest.CaptureFixture[str], what: str, edit: Edit, words: str
) -> None:
    path = tmp_path / "scene.xml"
    path.write_text(edit(SCENE.read_text()))
    with pytest.raises(MJCFError) as caught:
        model_from_mjcf(path)
    message = str(caught.value)
    assert words in message and str(path) in message and "\n" not in message
    out, err = capfd.readouterr()  # file descriptors 1 and 2: MuJoCo and Pinocchio said nothing
    assert out == "" and err == ""


def test_a_missing_scene_is_refused_naming_it(tmp_path: Path) -> None:
    with pytest.raises(MJCFError, match=r"MJCF file not found: .*absent\.xml"):
        model_from_mjcf(tmp_path / "absent.xml")


def test_a_scene_edited_to_the_same_arm_still_passes(tmp_path: Path) -> None:
    """The refusals above are the edits, not the copying: the scene written elsewhere reads as before
    (and a joint's damping, which both read, stays equal)."""
    path = tmp_path / "scene.xml"
    path.write_text(
        SCENE.read_text().replace('actuatorfrcrange="-80 80"', 'actuatorfrcrange="-80 80" damping="0.5"')
    )
    model = model_from_mjcf(path)
    assert model.damping[1] == 0.5


def test_mujoco_is_kept_off_the_terminal_and_out_of_the_folder(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capfd: pytest.CaptureFixture[str]
) -> None:
    """A model MuJoCo warns about (a URDF joint whose limits are equal): the warning is collected,
    not printed, and no MUJOCO_LOG.TXT appears in the working folder; the handler is put back."""
    import mujoco

    urdf = (
        '<robot name="r"><link name="a"/><joint name="j" type="revolute"><parent link="a"/>'
        '<child link="b"/><axis xyz="0 0 1"/><limit lower="0" upper="0" effort="1" velocity="1"/>'
        '</joint><link name="b"><inertial><mass value="1"/>'
        '<inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial></link></robot>'
    )
    monkeypatch.chdir(tmp_path)
    before = mujoco.get_mju_user_warning()
    with mujoco_quiet() as warnings:
        mujoco.MjModel.from_xml_string(urdf)
    assert warnings == ["joint 'j' has equal lower and upper limits, limit ignored"]
    assert list(tmp_path.iterdir()) == [] and capfd.readouterr() == ("", "")
    assert mujoco.get_mju_user_warning() is before
