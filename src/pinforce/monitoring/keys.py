"""The scenario's [monitor], [passivity] and [adaptation] tables, declared key by key.

All three act at control instants: they need ``simulation.control_period`` > 0.
"""

from __future__ import annotations

from pinforce.schema import Key

MONITOR = (
    Key("enabled", "bool", False, doc="estimate the stiffness and watch the margin of condition (10)"),
    Key(
        "estimator",
        "string",
        "auto",
        doc='"normal" (a wall), "matrix" (model (7)), "module:Class"; "auto": by the environment',
    ),
    Key(
        "window",
        "number",
        0.05,
        "s",
        "memory of the estimator: samples this old weigh 1/e",
        minimum=0.0,
        exclusive=True,
        maximum=1e4,
    ),
    Key(
        "min_excitation",
        "number",
        1e-3,
        "m",
        "no estimate while the rms regressor over the window is below this",
        minimum=0.0,
        exclusive=True,
        maximum=10.0,
    ),
    Key(
        "confidence",
        "number",
        3.0,
        "",
        "z: the lower bound is the margin − z standard errors",
        minimum=0.0,
        maximum=10.0,
    ),
    Key(
        "threshold",
        "number",
        10.0,
        "N/m",
        "warn when the margin's lower bound falls below this",
        minimum=-1e9,
        maximum=1e9,
    ),
    Key(
        "noise_F",
        "number",
        0.0,
        "N",
        "standard deviation of the force sensor's noise",
        minimum=0.0,
        maximum=1e6,
    ),
    Key("seed", "integer", 0, doc="seed of the force sensor's noise", minimum=0),
)

PASSIVITY = (
    Key("enabled", "bool", False, doc="observe the energy through the controller and environment ports"),
    Key(
        "energy_threshold",
        "number",
        0.01,
        "J",
        "warn when the watched port has generated more than this",
        minimum=0.0,
        maximum=1e9,
    ),
    Key(
        "window",
        "number",
        0.0,
        "s",
        "forget energy this old (1/e); 0: sum from the start",
        minimum=0.0,
        maximum=1e4,
    ),
)

ADAPTATION = (
    Key("enabled", "bool", False, doc="schedule Kp (and Kv) upward to keep condition (10); needs [monitor]"),
    Key(
        "margin",
        "number",
        50.0,
        "N/m",
        "m*: the margin of (10) kept on the lower bound",
        minimum=0.0,
        maximum=1e9,
    ),
    Key(
        "Kp_max",
        "number",
        5000.0,
        "N/m",
        "largest eigenvalue Kp may reach",
        minimum=0.0,
        exclusive=True,
        maximum=1e9,
    ),
    Key(
        "Kv_max",
        "number",
        1000.0,
        "N·s/m",
        "largest eigenvalue Kv may reach",
        minimum=0.0,
        exclusive=True,
        maximum=1e7,
    ),
    Key("rate", "number", 0.0, "N/m/s", "fastest rise of Kp; 0: at once", minimum=0.0, maximum=1e12),
    Key("keep_damping_ratio", "bool", True, doc="scale Kv by √(Kp's rise) to keep the damping ratio"),
)

TABLES = {"monitor": MONITOR, "passivity": PASSIVITY, "adaptation": ADAPTATION}
