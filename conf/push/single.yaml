# One push on the torso (experiment=trial). Override e.g. push.force=550 push.angle_deg=0.
defaults:
  - base_push
  - _self_

force: 0.0             # N (0: undisturbed)
angle_deg: 0.0         # degrees from the forward axis, counter-clockwise seen from above
duration: 0.05         # s
point: [0.0, 0.0, 0.0] # m, torso frame, relative to the torso CoM
