"""URDF files: checked before Pinocchio sees them (one-line errors naming the file), and loaded with
one coordinate per joint (a continuous joint becomes a revolute joint without limits)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import pinforce
from helpers import PLANAR3, random_configurations, ulps
from pinforce.robot.urdf import check_urdf, model_from_urdf


def test_missing_urdf_is_a_clear_error(tmp_path: Path) -> None:
    with pytest.raises(pinforce.URDFError, match="URDF file not found"):
        pinforce.Robot.from_urdf(tmp_path / "none.urdf", "tip")


@pytest.mark.parametrize(
    "text, reason",
    [
        ("<robot name='x'><link name='a'>", "malformed URDF"),
        ("not xml at all", "malformed URDF"),
        ("<robot name='x'><link name='a'/></robot>", "no movable joint"),
    ],
)
def test_malformed_urdf_is_a_clear_error(tmp_path: Path, text: str, reason: str) -> None:
    path = tmp_path / "bad.urdf"
    path.write_text(text)
    with pytest.raises(pinforce.URDFError, match=reason) as info:
        pinforce.Robot.from_urdf(path, "tip")
    assert str(path) in str(info.value) and "\n" not in str(info.value)


_LIMIT = "<axis xyz='0 0 1'/><limit effort='1' velocity='1' lower='0' upper='1'/>"


@pytest.mark.parametrize(
    "body, reason",
    [
        (
            "<link name='a'/><joint name='j' type='revolute'><parent link='a'/><child link='b'/>"
            + _LIMIT
            + "</joint>",
            "child link 'b'",
        ),
        (
            "<link name='a'/><link name='b'/><joint name='j' type='weird'><parent link='a'/>"
            "<child link='b'/></joint>",
            "type",
        ),
        (
            "<link name='a'><inertial><mass value='abc'/></inertial></link><link name='b'/>"
            "<joint name='j' type='revolute'><parent link='a'/><child link='b'/>" + _LIMIT + "</joint>",
            "abc",
        ),
    ],
)
def test_structurally_broken_urdf_is_caught_before_pinocchio(
    tmp_path: Path, capfd: pytest.CaptureFixture[str], body: str, reason: str
) -> None:
    path = tmp_path / "broken.urdf"
    path.write_text(f"<robot name='x'>{body}</robot>")
    with pytest.raises(pinforce.URDFError, match=reason):
        pinforce.Robot.from_urdf(path, "b")
    assert capfd.readouterr().err == ""  # urdfdom never got to print its own errors


def test_a_continuous_joint_is_one_angle(tmp_path: Path, robot: pinforce.Robot) -> None:
    """planar3 with a continuous wrist: q keeps three angles, the dynamics and limits are the same."""
    urdf = tmp_path / "planar3_continuous.urdf"
    text = PLANAR3.read_text()
    urdf.write_text(text.replace('name="wrist" type="revolute"', 'name="wrist" type="continuous"'))
    assert pin.buildModelFromUrdf(str(urdf)).nq == 4  # Pinocchio's own: (cos, sin) for the wrist
    wrist = pinforce.Robot.from_urdf(urdf, "tip", "xz")
    assert (wrist.model.nq, wrist.model.nv) == (3, 3)
    np.testing.assert_array_equal(wrist.effort_limit, robot.effort_limit)
    lower, upper = wrist.position_limits
    assert np.isneginf(lower[2]) and np.isposinf(upper[2])
    np.testing.assert_array_equal(lower[:2], robot.position_limits[0][:2])
    for q, v in zip(random_configurations(5, 3), random_configurations(5, 3, seed=1), strict=True):
        s, s_ref = wrist.update(q, v), robot.update(q, v)
        np.testing.assert_allclose(s.X, s_ref.X, atol=ulps(s_ref.X, n=64))
        np.testing.assert_allclose(s.J, s_ref.J, atol=ulps(s_ref.J, n=64))
        tau = np.array([1.0, -2.0, 0.5])
        a, a_ref = wrist.forward_dynamics(q, v, tau), robot.forward_dynamics(q, v, tau)
        np.testing.assert_allclose(a, a_ref, atol=1e-10)


@pytest.mark.parametrize(
    "text, reason",
    [
        ("<urdf name='x'/>", "the root element is <urdf>, not <robot>"),
        ("<robot name='x'></robot>", "declares no <link>"),
        (
            "<robot name='x'><link name='a'/><link name='b'/><link name='c'/>"
            "<joint name='j' type='revolute'><parent link='a'/><child link='b'/>"
            "<axis xyz='0 0 1'/><limit effort='1' velocity='1' lower='0' upper='1'/></joint></robot>",
            r"one tree, found roots \['a', 'c'\]",
        ),
        (
            "<robot name='x'><link name='a'/><link name='b'/>"
            "<joint name='j' type='fixed'><parent link='a'/><child link='b'/></joint></robot>",
            "no movable joint",
        ),
    ],
)
def test_check_urdf_names_the_file_and_the_problem(tmp_path: Path, text: str, reason: str) -> None:
    path = tmp_path / "bad.urdf"
    path.write_text(text)
    with pytest.raises(pinforce.URDFError, match=reason) as info:
        check_urdf(path)
    assert str(path) in str(info.value) and "\n" not in str(info.value)


def test_planar3_passes_the_checks_and_loads_as_is() -> None:
    check_urdf(PLANAR3)  # no error
    model = model_from_urdf(PLANAR3)
    reference = pin.buildModelFromUrdf(str(PLANAR3))
    assert (model.nq, model.nv) == (reference.nq, reference.nv) == (3, 3)
    assert [j.shortname() for j in model.joints] == [j.shortname() for j in reference.joints]


def test_a_file_pinocchio_cannot_load_is_a_urdf_error(tmp_path: Path) -> None:
    path = tmp_path / "missing.urdf"
    with pytest.raises(pinforce.URDFError, match=r"URDF file not found: .*missing\.urdf"):
        model_from_urdf(path)
    damping = '<dynamics damping="abc"/></joint>'  # what pinforce does not read, urdfdom refuses
    path.write_text(PLANAR3.read_text().replace("</joint>", damping, 1))
    with pytest.raises(pinforce.URDFError, match="Pinocchio cannot load URDF"):
        model_from_urdf(path)


def test_a_urdf_file_is_read_once(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """Checked, loaded and scanned for its meshes from one read (it was read three times)."""
    import builtins
    import io

    path = tmp_path / "arm.urdf"
    path.write_text(PLANAR3.read_text())
    reads: list[str] = []
    real_open = io.open

    def counting(file, *args, **kwargs):  # type: ignore[no-untyped-def]
        if isinstance(file, (str, Path)) and Path(file) == path:
            reads.append(str(file))
        return real_open(file, *args, **kwargs)

    monkeypatch.setattr(io, "open", counting)  # what Path.read_text opens with
    monkeypatch.setattr(builtins, "open", counting)  # what ElementTree.parse opens with
    pinforce.Robot.from_urdf(path, "tip", "xz", locked_joints=[("wrist", 0.0)])
    assert len(reads) == 1
