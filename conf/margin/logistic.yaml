# Capturability margin (issue 16) from a logistic regression on the CoM velocity's direction
# and speed at the decision event: fewer degrees of freedom than margin=gp, for a training sweep
# of 50 pushes with a handful of failures. Fitted on the off-line training sweep and scored on
# the test pushes like margin=gp (summary test.margin.*, fig_margin_calibration.png):
#   pushrec experiment=offline margin=logistic
name: logistic
_target_: pushrec.learners.margin.CapturabilityMargin
features: [velocity_angle_cos, velocity_angle_sin, com_speed]
classifier:
  _target_: sklearn.linear_model.LogisticRegression
  C: 1.0                 # inverse L2 strength on the standardised features
calibration_bins: 10
# The label of a training push: the training grid's trials within label_radius of the
# learner's offset vote (the foot lands ~1.8 cm from the desired step; a 3 cm disc holds about
# 6 trials of the 15 x 15 grid, 2.1 cm apart); "one step stops" when at least label_fraction
# of them stopped. 0: the nearest trial alone (stops 29-36).
label_radius: 0.03    # m
label_fraction: 0.5
