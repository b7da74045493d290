"""Every error pinforce raises on purpose is a PinforceError, and says what exists."""

from __future__ import annotations

import inspect

import pytest

import pinforce
from pinforce import errors


def test_every_error_class_derives_from_the_base() -> None:
    classes = [c for _, c in inspect.getmembers(errors, inspect.isclass) if c.__module__ == errors.__name__]
    assert len(classes) >= 10
    assert all(issubclass(c, errors.PinforceError) for c in classes)


def test_a_missing_frame_lists_the_frames_of_the_model(robot: pinforce.Robot) -> None:
    with pytest.raises(errors.FrameNotFound) as info:
        pinforce.Robot(robot.model, "nowhere", "xz")
    message = str(info.value)
    assert "'nowhere' not found" in message and "tip" in message and "\n" not in message


def test_an_unknown_robot_lists_the_catalogue() -> None:
    with pytest.raises(errors.UnknownRobot) as info:
        pinforce.load_arm("r2d2")
    assert "'r2d2'" in str(info.value) and "ur5" in str(info.value) and "urdf = PATH" in str(info.value)
