# Test on PyBullet (learn on the configured backend): its config is conf/backend/pybullet.yaml.
defaults:
  - /backend/pybullet@_here_
