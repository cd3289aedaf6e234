# @package _global_
# The capture region of one push (paper Fig. 2):
#   pushrec experiment=grid push.force=350 push.angle_deg=90
experiment:
  name: grid
  _target_: pushrec.experiments.grid.run
grid:
  n: 15          # points per axis
  span: 0.15     # m, offsets span ±span around the LIPM capture point
