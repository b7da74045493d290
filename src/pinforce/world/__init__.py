"""The world the arm moves in: the desired motion (trajectories) and what it touches (environments)."""
