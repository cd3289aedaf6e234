# scikit-learn k-nearest-neighbours regression: decision-state features → offset (dx, dy).
name: knn                 # the learner's name in summaries and MLflow
_target_: pushrec.learners.sklearn.SklearnOffset
features: [velocity_angle_cos, velocity_angle_sin, com_speed]
regressor:
  _target_: sklearn.neighbors.KNeighborsRegressor
  n_neighbors: 3
  weights: distance       # uniform | distance
load: null
