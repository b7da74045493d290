"""A Franka arm (FR3, Panda) over libfranka: the plant, its safety supervisor, its hold and its timing,
the move to the start (:mod:`.approach`) and the contact force from measured joint torques
(:mod:`.wrench`).

Importing it registers the plant type ``franka``; pylibfranka itself is imported only when a plant
connects.
"""

from pinforce.plants.franka.plant import FrankaPlant

__all__ = ["FrankaPlant"]
