# A small off-line protocol for tests and CI: 2 × 2 training pushes on a 5 × 5 grid (100
# trials), 2 × 4 test pushes. Its trials include both stopped and fallen outcomes.
defaults:
  - base_offline
  - _self_

duration: 0.05
point: [0.0, 0.0, 0.0]
train:
  forces: {min: 150.0, max: 350.0, count: 2}
  directions: 2
  first_direction: 0.0
offsets:
  n: 5
  span: 0.15
target:                  # a training push's learning target: centroid (the paper's: of the
  rule: reachable        # offsets that stopped) | reachable (of those whose foot landed within
  tolerance: 0.02        # tolerance m of the desired step) | deepest (the reached one farthest
                         # from the offsets that failed)
  fallback: none         # a push the rule gives no target: none (it teaches nothing) |
                         # least_error (the reached step that stood with the least Eq. 1 error)
test:
  forces: {min: 150.0, max: 350.0, count: 2}
  directions: 4
  first_direction: 0.0
  random:                # a random test set beside the grid: push.test.random.enabled=true
    enabled: false       # forces uniform in [forces.min, forces.max], directions uniform over
    count: 8             # a full turn [first_direction, first_direction + 360), its own seed
    seed: 11
