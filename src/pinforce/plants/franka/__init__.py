"""A Franka arm (FR3, Panda) over libfranka: the move to the start (:mod:`.approach`) and the contact
force from measured joint torques (:mod:`.wrench`)."""
