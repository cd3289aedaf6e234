# @package _global_
# A short on-line stream for tests and CI.
defaults:
  - override /push: online
  - override /learner: rbf

experiment:
  name: online_smoke
  _target_: pushrec.experiments.online.run
trial:
  fall_torso_height: 0.85
online:
  phases: {pre: 20, learn: 40, post: 20}
  snapshots: [10, 20, 40]
  average_window: 10
  running_window: 20
