# @package _global_
# A small off-line run for tests and CI (well under a minute): 4 training pushes on a 5 × 5
# grid, 8 test pushes.
defaults:
  - override /push: offline_smoke
  - override /learner: cubic

experiment:
  name: offline_smoke
  _target_: pushrec.experiments.offline.run
evaluate:
  oracle_grid: {n: 3, span: null}
