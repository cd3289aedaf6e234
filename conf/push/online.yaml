# The paper's on-line stream (§IV-C): random 0.05 s pushes, 200–450 N (10–22.5 N·s), direction
# uniform in [−45°, 225°] from the forward axis (the sector to the robot's right is left out).
defaults:
  - base_online
  - _self_

duration: 0.05
point: [0.0, 0.0, 0.0]
seed: 0
forces: {min: 200.0, max: 450.0}
directions: {min: -45.0, max: 225.0}
