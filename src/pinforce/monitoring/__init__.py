"""Beyond the paper: watch condition (10) while the arm moves.

- :mod:`~pinforce.monitoring.rls`: least squares with exponential forgetting;
- :mod:`~pinforce.monitoring.estimators`: the environment's stiffness from the measured
  force and motion (a registry of estimator types);
- :mod:`~pinforce.monitoring.margin`: the margin of (10) with the estimate, and its lower bound;
- :mod:`~pinforce.monitoring.passivity`: a passivity observer (Hannaford & Ryu 2002);
- :mod:`~pinforce.monitoring.adaptation`: Kp (and Kv) scheduled upward to keep (10) with a margin;
- :mod:`~pinforce.monitoring.monitor`: the decorators that put them around a law;
- :mod:`~pinforce.monitoring.keys`: the scenario's [monitor], [passivity] and [adaptation] tables;
- :mod:`~pinforce.monitoring.summary`: warnings and summary fields from the recorded terms;
- :mod:`~pinforce.monitoring.figure`: the monitor's figure.
"""
