# @package _global_
# One trial: pushrec experiment=trial push.force=550 push.angle_deg=0
experiment:
  name: trial
  _target_: pushrec.experiments.trial.run
