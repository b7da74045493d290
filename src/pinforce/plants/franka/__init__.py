"""A Franka arm (FR3, Panda) over libfranka: the plant, its safety supervisor and its timing."""
