"""Plants: where the law's torques go (pinforce's own, MuJoCo's contact solver, a robot over its
vendor's protocol), behind one seam (:mod:`pinforce.plants.base`)."""
