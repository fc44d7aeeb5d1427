"""Manipulation tasks run in the simulator: the pour task (seed 001), gripper routes and pick-and-place trials (seed 000)."""
