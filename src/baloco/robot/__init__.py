"""Robot models, kinematic limits and whole-body execution of a CoM plan (needs the ``robot`` extra)."""
