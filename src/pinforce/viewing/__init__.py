"""Viewing a run: its figures, the Meshcat scene and viewer, and runs compared side by side.

meshcat is imported only when a scene or a viewer is asked for.
"""
