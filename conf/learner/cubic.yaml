# The paper's off-line fit (§IV-B, Fig. 3): offset magnitude cubic in the CoM velocity angle at
# the decision event; offset angle cubic for velocity angles < 0, linear for > 0.
name: cubic                 # the learner's name in summaries and MLflow
_target_: pushrec.learners.cubic.CubicOffset
magnitude_degree: 3
negative_degree: 3
positive_degree: 1
outlier_threshold: 2.5      # robust standard deviations of the residuals
max_outlier_fraction: 0.2   # at most this share of the points is dropped per curve
load: null                  # a saved learner.json to start from (checked at start)
