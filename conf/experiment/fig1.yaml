# @package _global_
# The paper's Fig. 1: one push, pure LIPM above, the learned offset below, as two film strips.
#   pushrec experiment=fig1 push.force=550 push.angle_deg=0
#   pushrec experiment=fig1 learner.load=outputs/runs/…/learner.pkl
# Without learner.load, the learner of the latest off-line run under fig1.runs is used; the
# learner's type comes from that run's own config (.hydra/config.yaml), so any learner loads.
defaults:
  - override /learner: cubic

experiment:
  name: fig1
  _target_: pushrec.experiments.fig1.run
fig1:
  runs: outputs/runs      # searched for the latest off-line run with a saved learner
push:
  force: 550.0            # N, the paper's Fig. 1 push
  angle_deg: 0.0
filmstrip:
  frame_interval: 0.08    # s
  frames: 10
  columns: 10             # one row per strip
  width: 240
  height: 300
