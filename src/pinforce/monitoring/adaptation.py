"""An adaptive option: Kp (and Kv) scheduled upward so that condition (10) keeps a margin.

With the lower bound m̲ of the margin of (10) for the scenario's Kp
(:mod:`~pinforce.monitoring.margin`), the schedule adds δ I to Kp, so that
λ_min(Kp + δI − K̂e) − z s = m̲ + δ ≥ m* (``adaptation.margin``):

    δ_k = min(δ_max, δ_(k−1) + r Δt, max(δ_(k−1), m* − m̲_k))      δ_0 = 0

monotone (never lowered), at most r [N/m/s] (``rate``; 0: at once), and capped by
δ_max = Kp_max − λ_max(Kp). With ``keep_damping_ratio``, Kv is scaled by
s = √(λ_min(Kp + δI) / λ_min(Kp)), which keeps ζ = Kv / (2√(Kp m)) of each task axis,
capped so that λ_max(s Kv) ≤ Kv_max. The command is law (8) with those gains, i.e.
the law's own command plus

    U_adapt = Jᵀ [δ e + (s − 1) Kv ė]                              (n,) [N·m]

The argument (docs/monitor.md): δ is non-decreasing and bounded, so it is constant
after some time t*; from t* on the gains are fixed and, if the estimate is right,
(10) holds with margin m*, so the paper's Lyapunov argument (17)/(24) applies with
K1 = Kp + δ I − Ke − ΔKe from the state at t*. Unproven: that the state at t* is
still in the region where that argument applies (the growth before t* is bounded
only through V̇ ≤ ½ ẎᵀΔK̇p Y), and that the estimate is right. The sampled loop at the
caps Kp_max and Kv_max is checked before the run by the step-size preflight
(:func:`pinforce.monitoring.monitor.at_cap`); between the scenario's gains and the
caps it is not.
"""

from __future__ import annotations

import copy
import math

import numpy as np

from pinforce.control.base import Term
from pinforce.errors import InvalidGain
from pinforce.matrices import min_eigenvalue

TERMS = (
    Term("U_adapt", "N·m", "Jᵀ[δ e + (s − 1) Kv ė], the scheduled gains' addition"),
    Term("Kp_added", "N/m", "δ, added to every eigenvalue of Kp", "1"),
    Term("Kv_scale", "", "s, the factor on Kv", "1"),
)


class GainSchedule:
    """δ and s of the module, one update per control period dt [s]."""

    def __init__(
        self,
        Kp: np.ndarray,
        Kv: np.ndarray,
        margin: float,
        Kp_max: float,
        Kv_max: float,
        rate: float,
        keep_damping_ratio: bool,
        dt: float,
    ) -> None:
        kp_high = float(np.linalg.eigvalsh(Kp).max())
        if kp_high > Kp_max:
            raise InvalidGain(
                f"adaptation.Kp_max = {Kp_max:g} N/m is below Kp's largest eigenvalue {kp_high:g}"
            )
        self.Kp, self.Kv = Kp, Kv
        self.kp_low = min_eigenvalue(Kp)
        self.kv_high = float(np.linalg.eigvalsh(Kv).max())
        if self.kv_high > Kv_max:
            raise InvalidGain(
                f"adaptation.Kv_max = {Kv_max:g} N·s/m is below Kv's largest eigenvalue {self.kv_high:g}"
            )
        self.margin = float(margin)
        self.delta_max = Kp_max - kp_high
        self.Kv_max = float(Kv_max)
        self.step = rate * dt if rate > 0.0 else math.inf
        self.keep_damping_ratio = keep_damping_ratio and self.kp_low > 0.0
        self.delta = 0.0
        self.scale = 1.0

    def update(self, margin_low: float) -> tuple[float, float]:
        """δ [N/m] and s after the lower bound ``margin_low`` [N/m] (NaN: no estimate, no change)."""
        if math.isfinite(margin_low):
            wanted = max(self.delta, self.margin - margin_low)
            self.delta = min(self.delta_max, self.delta + self.step, wanted)
        if self.keep_damping_ratio:
            ratio = math.sqrt((self.kp_low + self.delta) / self.kp_low)
            self.scale = min(ratio, self.Kv_max / self.kv_high)
        return self.delta, self.scale

    def at_cap(self) -> GainSchedule:
        """A copy held at the largest gains the schedule can reach: δ = δ_max and its s."""
        capped = copy.copy(self)
        capped.delta, capped.step = self.delta_max, 0.0
        if self.keep_damping_ratio:
            capped.scale = min(
                math.sqrt((self.kp_low + self.delta_max) / self.kp_low), self.Kv_max / self.kv_high
            )
        return capped

    def command(self, J: np.ndarray, e: np.ndarray, e_dot: np.ndarray) -> np.ndarray:
        """U_adapt (n,) [N·m] for the error e (p,) [m] and its rate ė (p,) [m/s]."""
        return (self.delta * e + (self.scale - 1.0) * self.Kv.dot(e_dot)).dot(J)
