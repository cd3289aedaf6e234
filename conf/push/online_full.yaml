# The on-line stream over the full circle (issue 11): the paper's stream (push/online.yaml)
# with directions uniform over 360°, the sector to the robot's right (crossing steps) included.
#   pushrec experiment=online push=online_full
# experiment=online picks push/online in its defaults list; push=online_full on the command
# line overrides that choice (Hydra applies command-line group overrides last).
defaults:
  - base_online
  - _self_

duration: 0.05
point: [0.0, 0.0, 0.0]
seed: 0
forces: {min: 200.0, max: 450.0}
directions: {min: -45.0, max: 315.0}   # degrees: one full turn from the paper's first direction
