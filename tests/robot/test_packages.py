"""``package://PKG/PATH`` for a scenario's URDF: an importable Python package first, then a ROS 2 package
on the ament index, then a ROS 1 package on $ROS_PACKAGE_PATH; what is missing said in one line."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

from helpers import dump_toml, paper_table
from pinforce.errors import PinforceError, ScenarioError
from pinforce.robot.packages import package_file, package_folder
from pinforce.scenario.load import load_scenario


def make_file(path: Path, text: str = "<robot/>") -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)
    return path


@pytest.fixture
def clean_env(monkeypatch: pytest.MonkeyPatch) -> pytest.MonkeyPatch:
    monkeypatch.delenv("AMENT_PREFIX_PATH", raising=False)
    monkeypatch.delenv("ROS_PACKAGE_PATH", raising=False)
    return monkeypatch


def test_a_python_package_is_found_without_being_imported(
    tmp_path: Path, clean_env: pytest.MonkeyPatch
) -> None:
    make_file(tmp_path / "site" / "arm_pkg_x" / "__init__.py", "raise RuntimeError('imported')")
    urdf = make_file(tmp_path / "site" / "arm_pkg_x" / "assets" / "arm.urdf")
    clean_env.syspath_prepend(str(tmp_path / "site"))
    assert package_file("package://arm_pkg_x/assets/arm.urdf") == urdf.resolve()
    assert "arm_pkg_x" not in sys.modules


def test_a_ros2_package_on_the_ament_index_and_a_ros1_package(
    tmp_path: Path, clean_env: pytest.MonkeyPatch
) -> None:
    prefix = tmp_path / "install"
    make_file(prefix / "share" / "ament_index" / "resource_index" / "packages" / "arm_description", "")
    urdf = make_file(prefix / "share" / "arm_description" / "urdf" / "arm.urdf")
    clean_env.setenv("AMENT_PREFIX_PATH", str(prefix))
    assert package_file("package://arm_description/urdf/arm.urdf") == urdf.resolve()
    clean_env.delenv("AMENT_PREFIX_PATH")
    assert package_folder("arm_description") is None  # a share/ folder without its index entry is not one
    make_file(tmp_path / "src" / "arm_description" / "package.xml", "<package/>")
    ros1 = make_file(tmp_path / "src" / "arm_description" / "urdf" / "arm.urdf")
    clean_env.setenv("ROS_PACKAGE_PATH", str(tmp_path / "src"))
    assert package_file("package://arm_description/urdf/arm.urdf") == ros1.resolve()


@pytest.mark.parametrize(
    ("uri", "fragment"),
    [
        ("package://no_such_pkg_zz/a.urdf", "no package 'no_such_pkg_zz' is installed"),
        ("package://pinforce/no/such.urdf", "has no file no/such.urdf"),
        (
            "package://pinforce/../etc/passwd",
            "not of the form package://PKG/PATH with PATH inside the package",
        ),
        ("package://pinforce", "not of the form package://PKG/PATH"),
        ("package:///abs.urdf", "not of the form package://PKG/PATH"),
    ],
)
def test_what_cannot_be_found_is_one_line(uri: str, fragment: str, clean_env: pytest.MonkeyPatch) -> None:
    with pytest.raises(PinforceError) as info:
        package_file(uri)
    assert fragment in str(info.value) and "\n" not in str(info.value)


def test_a_scenario_names_its_urdf_by_package_and_is_refused_at_load_when_missing(tmp_path: Path) -> None:
    """franky-sim's FR3 by package (when installed); a package that is not installed: a ScenarioError
    naming robot.urdf, raised by load_scenario, before anything is built."""
    table = paper_table()
    table["robot"] = {"urdf": "package://no_such_pkg_zz/arm.urdf", "end_effector": "tip"}
    path = tmp_path / "s.toml"
    path.write_text(dump_toml(table))
    with pytest.raises(ScenarioError, match=r"robot\.urdf 'package://no_such_pkg_zz/arm\.urdf': no package"):
        load_scenario(path)
    pytest.importorskip("franky_sim")
    table["robot"] = {"urdf": "package://franky_sim/assets/fr3_clean.urdf", "end_effector": "link8"}
    path.write_text(dump_toml(table))
    scenario = load_scenario(path)
    assert scenario.resolve(scenario.robot.urdf).name == "fr3_clean.urdf"
