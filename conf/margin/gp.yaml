# Capturability margin (issue 16): P(one step stops the robot) at the decision event, from a
# scikit-learn Gaussian-process classifier on the decision state, fitted on the off-line
# training sweep and scored on the test pushes (summary test.margin.*, fig_margin_calibration.png):
#   pushrec experiment=offline margin=gp
name: gp
_target_: pushrec.learners.margin.CapturabilityMargin
features: [velocity_angle_cos, velocity_angle_sin, com_speed, lipm_x, lipm_y]
classifier:
  _target_: sklearn.gaussian_process.GaussianProcessClassifier
  kernel:
    _target_: sklearn.gaussian_process.kernels.Product
    k1: {_target_: sklearn.gaussian_process.kernels.ConstantKernel, constant_value: 1.0}
    k2: {_target_: sklearn.gaussian_process.kernels.RBF, length_scale: 1.0}
  n_restarts_optimizer: 2
  random_state: 0
calibration_bins: 10
# The label of a training push: the training grid's trials within label_radius of the
# learner's offset vote (the foot lands ~1.8 cm from the desired step; a 3 cm disc holds about
# 6 trials of the 15 x 15 grid, 2.1 cm apart); "one step stops" when at least label_fraction
# of them stopped. 0: the nearest trial alone (stops 29-36).
label_radius: 0.03    # m
label_fraction: 0.5
