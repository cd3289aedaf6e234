# @package _global_
# The paper's on-line learning (§IV-C, §V-B): 4000 random pushes; learning off for trials
# 0–999, on for 1000–2999, off for 3000–3999 (the post phase repeats the pre phase's pushes).
#   pushrec experiment=online                (the RBF memory)
#   pushrec experiment=online learner=knn
defaults:
  - override /push: online
  - override /learner: rbf

experiment:
  name: online
  _target_: pushrec.experiments.online.run
trial:
  fall_torso_height: 0.85   # m: the paper stops an on-line trial when the body drops below it
online:
  phases: {pre: 1000, learn: 2000, post: 1000}
  snapshots: [100, 200, 1000]   # learning-phase trials after which the memory is drawn (Fig. 6)
  average_window: 200           # Fig. 5: one point per 200 trials
  running_window: 500           # Fig. 5: forward/reverse 500-trial running average
