# The paper's off-line protocol (§IV-B, §V-A). Training: 0.05 s pushes at 150–550 N every 100 N
# (7.5–27.5 N·s) from 10 directions evenly over [0°, 360°), each stepped to every point of a
# 15 × 15 offset grid spanning ±0.15 m around the LIPM capture point: 50 × 225 = 11,250 trials.
# The paper's other reading, 500 force settings and 112,500 trials, is e.g.
# push.train.forces.count=50. Test: 150–550 N every 50 N × 20 directions = 180 pushes.
defaults:
  - base_offline
  - _self_

duration: 0.05             # s
point: [0.0, 0.0, 0.0]     # m, torso frame, relative to the torso CoM
train:
  forces: {min: 150.0, max: 550.0, count: 5}
  directions: 10
  first_direction: 0.0     # degrees
offsets:
  n: 15                    # offsets per axis
  span: 0.15               # m, ±span in x and y around the LIPM point
target:                  # a training push's learning target: centroid (the paper's: of the
  rule: reachable        # offsets that stopped) | reachable (of those whose foot landed within
  tolerance: 0.02        # tolerance m of the desired step) | deepest (the reached one farthest
                         # from the offsets that failed)
  fallback: none         # a push the rule gives no target: none (it teaches nothing) |
                         # least_error (the reached step that stood with the least Eq. 1 error)
test:
  forces: {min: 150.0, max: 550.0, count: 9}
  directions: 20
  first_direction: 0.0
  random:                # a random test set beside the grid: push.test.random.enabled=true
    enabled: false       # forces uniform in [forces.min, forces.max], directions uniform over
    count: 180           # a full turn [first_direction, first_direction + 360), its own seed
    seed: 11
