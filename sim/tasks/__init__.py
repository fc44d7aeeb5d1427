"""Tasks run in the simulator, one module each: a scene, its protocol and its physical outcome.

- :mod:`sim.tasks.pour`: grasp, lift, tilt and place a squeezable bottle with the Hey-5-like hand (seed 001);
- :mod:`sim.tasks.routes` and :mod:`sim.tasks.pick_place`: gripper routes and pick-and-place / shake trials
  of the parallel gripper with fingertip F/T sensors (seed 000);
- :mod:`sim.tasks.impedance_grasp`: an object put into the three-fingertip impedance hand, and the slip
  monitor (seed 002);
- :mod:`sim.tasks.sheet`: the thin-sheet workcell of the soft gripper and its motion primitives (seed 003);
- :mod:`sim.tasks.rotation`: the gravity rotation of a held flat object in the soft gripper (seed 003).
"""
