"""The parameters protocol (pinforce/parameters.py): numbers by path, copies with others, states."""

from __future__ import annotations

import numpy as np

import pinforce
from helpers import PAPER, ROOT
from pinforce.control.uncertainty import Saturated
from pinforce.parameters import parameters, set_states, states, with_parameters


def test_a_wrapped_law_s_numbers_are_named_by_their_path_and_replaced_in_a_copy() -> None:
    law = pinforce.build(pinforce.load_scenario(PAPER)).controller
    wrapped = Saturated(law, np.full(3, 40.0))
    values = parameters(wrapped)
    assert {"limits", "inner.gains.Kp", "inner.gains.K"} <= set(values)
    other = with_parameters(wrapped, {"limits": np.full(3, 7.0), "inner.gains.K": 2.5})
    assert other.limits.tolist() == [7.0] * 3 and other.inner.gains.K == 2.5
    assert wrapped.limits.tolist() == [40.0] * 3 and wrapped.inner.gains.K == law.gains.K  # untouched


def test_a_law_s_state_is_no_parameter_and_is_set_in_place() -> None:
    setup = pinforce.build(pinforce.load_scenario(ROOT / "examples" / "plugins" / "joint_pd_on_ball.toml"))
    law = setup.controller
    assert "q_d" not in parameters(law) and {"Kp", "Kv"} <= set(parameters(law))
    (path,) = states(law)
    assert path.endswith("q_d")
    before = states(law)[path].copy()
    setup.loop.evaluate(0.0, setup.q0, np.zeros(setup.robot.n))  # a call moves it: one IK step
    moved = states(law)[path]
    assert not np.array_equal(moved, before)
    set_states(law, {path: before})
    assert np.array_equal(states(law)[path], before)
