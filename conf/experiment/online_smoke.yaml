# @package _global_
# A short on-line stream for tests and CI: experiment=online with fewer trials.
defaults:
  - online
  - _self_

experiment:
  name: online_smoke
online:
  phases: {pre: 20, learn: 40, post: 20}
  snapshots: [10, 20, 40]
  average_window: 10
  running_window: 20
