# @package _global_
# The paper's off-line learning at paper scale (§IV-B, §V-A): 11,250 training trials, 180 test
# pushes with pure LIPM and with the learned calculator.
#   pushrec experiment=offline                       (learner: cubic, the paper's fit)
#   pushrec -m experiment=offline learner=cubic,gp,knn
defaults:
  - override /push: offline
  - override /learner: cubic

experiment:
  name: offline
  _target_: pushrec.experiments.offline.run
