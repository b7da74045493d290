"""Simulation: the closed loop, its integrators, the recorded result and the figures of a run."""

from pinforce.simulation.loop import ClosedLoop, Evaluation
from pinforce.simulation.result import Result
from pinforce.simulation.simulate import simulate, simulate_adaptive

__all__ = ["ClosedLoop", "Evaluation", "Result", "simulate", "simulate_adaptive"]
