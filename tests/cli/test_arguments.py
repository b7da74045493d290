"""The argument types of the command line: a playback speed within its range, or a usage error."""

from __future__ import annotations

import argparse

import pytest

from pinforce.cli.arguments import SPEEDS, playback_speed


@pytest.mark.parametrize("text", ["0.01", "1", "2.5", "100"])
def test_a_speed_in_range_is_its_number(text: str) -> None:
    assert playback_speed(text) == float(text) and SPEEDS[0] <= float(text) <= SPEEDS[1]


@pytest.mark.parametrize("text", ["1e-300", "0", "-0", "-2", "0.0099", "100.5", "nan", "inf", "-inf", "x"])
def test_a_speed_out_of_range_or_no_number_names_the_range(text: str) -> None:
    with pytest.raises(argparse.ArgumentTypeError, match=r"give 0\.01 to 100 \(1 is real time\)$"):
        playback_speed(text)
