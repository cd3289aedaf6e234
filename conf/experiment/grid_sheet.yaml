# @package _global_
# The capture regions of one push force from several directions, one panel each on one sheet
# (issue 11: 8 directions at 350 N), counted at the desired and at the actual steps:
#   pushrec experiment=grid_sheet                         (350 N, 15 × 15 grid of ±0.15 m)
#   pushrec experiment=grid_sheet push.force=450 grid.n=25 grid.span=0.3
experiment:
  name: grid_sheet
  _target_: pushrec.experiments.grid_sheet.run
push:
  force: 350.0   # N, every panel's push (push.angle_deg is not used: the directions below are)
grid:
  n: 15          # points per axis
  span: 0.15     # m, offsets span ±span around each push's LIPM capture point
grid_sheet:
  directions: [0.0, 45.0, 90.0, 135.0, 180.0, 225.0, 270.0, 315.0]   # degrees, one panel each
  columns: 4     # panels per row
