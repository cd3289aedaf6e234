# Test on MuJoCo (learn on the configured backend): its config is conf/backend/mujoco.yaml.
defaults:
  - /backend/mujoco@_here_
