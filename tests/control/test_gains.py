"""Gains of law (8) as a validated value object, and condition (10)."""

from __future__ import annotations

import numpy as np
import pytest

import pinforce


def test_paper_gains_satisfy_condition_10(paper_gains: pinforce.RobustGains) -> None:
    c = pinforce.condition_10(paper_gains.Kp, paper_gains.Kv, np.diag([100.0, 100.0]), np.diag([20.0, 50.0]))
    assert c.holds
    assert c.margin == pytest.approx(180.0)  # min(300 − 120, 500 − 150)
    np.testing.assert_allclose(c.eigenvalues, [180.0, 350.0])
    assert "smallest eigenvalue of Kv = 200" in c.detail
    assert (c.key, c.title, c.hint) == ("condition_10", "condition (10)", "raise Kp")
    assert c.summary() == {"holds": True, "margin": 180.0, "eigenvalues": [180.0, 350.0]}


def test_condition_10_needs_kv_positive_definite(paper_gains: pinforce.RobustGains) -> None:
    c = pinforce.condition_10(
        paper_gains.Kp, np.diag([200.0, -1.0]), np.diag([100.0, 100.0]), np.zeros((2, 2))
    )
    assert not c.holds and c.margin == pytest.approx(200.0)  # K1 > 0, but Kv is not
    assert "smallest eigenvalue of Kv = -1" in c.detail


def test_condition_10_breaks_when_stiffness_uncertainty_exceeds_kp(paper_gains: pinforce.RobustGains) -> None:
    c = pinforce.condition_10(paper_gains.Kp, paper_gains.Kv, np.diag([100.0, 100.0]), np.diag([250.0, 50.0]))
    assert not c.holds and c.margin == pytest.approx(-50.0)
    assert "is broken" in c.describe() and "-50" in c.describe()
    np.testing.assert_allclose(c.eigenvalues, [-50.0, 350.0])


def test_per_axis_scalar_and_matrix_forms_agree() -> None:
    a = pinforce.RobustGains.from_values(2, [300, 500], [200, 350], 10, 30, [1, 1])
    b = pinforce.RobustGains.from_values(2, [[300, 0], [0, 500]], np.diag([200, 350]), [10, 10], 30, 1)
    for name in ("Kp", "Kv", "Lambda", "C"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))


@pytest.mark.parametrize(
    "changes, pattern",
    [
        (dict(Kp=[1.0, 2.0, 3.0]), r"gain Kp has shape \(3,\); expected 2 diagonal entries"),
        (dict(Kv=[[1.0, 2.0, 3.0]]), r"gain Kv has shape \(1, 3\)"),
        (dict(C=[1.0, 1.0, 1.0]), r"gain C has shape \(3,\); expected \(2,\)"),
        (dict(K=[1.0, 2.0]), "gain K must be a scalar"),
        (dict(Kv=[200.0, -1.0]), "Kv must be positive definite"),
        (dict(Lambda=[0.0, 1.0]), "Lambda must be positive definite"),
        (dict(K=-1.0), "K must be a finite scalar >= 0"),
        (dict(Kp=[[300.0, 1.0], [0.0, 500.0]]), "Kp must be symmetric"),
    ],
)
def test_bad_gains_name_the_gain(changes: dict, pattern: str) -> None:
    values = dict(Kp=[300, 500], Kv=[200, 350], Lambda=[10, 10], K=30, C=[1, 1])
    values.update(changes)
    with pytest.raises(pinforce.InvalidGain, match=pattern):
        pinforce.RobustGains.from_values(2, **values)
