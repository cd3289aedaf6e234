# scikit-learn Gaussian process regression: decision-state features → offset (dx, dy).
name: gp                 # the learner's name in summaries and MLflow
_target_: pushrec.learners.sklearn.SklearnOffset
features: [velocity_angle_cos, velocity_angle_sin, com_speed, lipm_x, lipm_y]
regressor:
  _target_: sklearn.gaussian_process.GaussianProcessRegressor
  kernel:
    _target_: sklearn.gaussian_process.kernels.Sum
    k1:
      _target_: sklearn.gaussian_process.kernels.Product
      k1: {_target_: sklearn.gaussian_process.kernels.ConstantKernel, constant_value: 0.01}
      k2: {_target_: sklearn.gaussian_process.kernels.RBF, length_scale: 1.0}
    k2: {_target_: sklearn.gaussian_process.kernels.WhiteKernel, noise_level: 0.001}
  normalize_y: true
  n_restarts_optimizer: 2
  random_state: 0
online_features: [lipm_x, lipm_y, com_distance]   # on-line: the RBF memory's input + CoM distance
learning_gain: 0.6   # K of Eq. 4 (on-line)
max_correction: 0.1   # m, cap on |ΔV| per update (null: Eq. 4 unbounded, as the paper)
anti_windup: 0.05    # m: a foot that landed farther from the desired step: the update starts from
                      # the step taken (null: off, as the paper; README, "On-line learning")
learn_from: single_step  # trial.max_steps > 1, on-line: what a trial teaches the first
                      # step's offset: single_step (only a trial that ended in its first stance;
                      # one that handed over may have failed by its follow-ups) | outcome (the
                      # trial's outcome) | first_step (a hand-over is the first step's failure).
                      # Full circle, 3 steps, no fall after learning, seeds 0-3: 97.9 / 98.6 /
                      # 97.5 / 98.8 % against outcome's 97.6 / 98.0 / 96.9 / 98.0; but with 3
                      # steps single_step leaves ~1 update in 2,000 trials (README, stop 42)
refit_every: 100     # on-line refits are O(n³): every 100 pairs...
max_pairs: 400       # ...on the last 400
load: null   # a saved learner.skops to start from (checked at start)
