# pushrec: compose backend, robot, controller, learner, push and experiment.
defaults:
  - base_config
  - _self_               # first, so that experiment files override the values below
  - backend: mujoco
  - test_backend: null   # the off-line test on another simulator: test_backend=pybullet
  - robot: table1
  - controller: default
  - learner: none
  - margin: none         # capturability margin of the off-line test: none | gp | logistic
  - push: single
  - parallel: local      # local (joblib processes) | dask (a dask.distributed cluster)
  - tracking: mlflow
  - experiment: trial

gravity: 9.81            # m/s²: the simulators' and the controllers' model's, the one value
record: false            # write the trial's time series (timeseries.csv)
render: false            # false | true: a film strip (filmstrip.png) | video: trial.mp4
objective: null          # summary key the run returns to a sweeper (Optuna), e.g. test.learned.stopped

trial:
  com_height: 0.92       # m, initial CoM height above the support sole
  lift_height: 0.05      # m, the raised foot's sole above the floor
  settle_time: 1.0       # s of balancing before the state is saved
  push_start: 0.1        # s after the trial starts
  duration: 5.0          # s, time limit of a trial
  fall_com_height: 0.65  # m, a fall (paper §IV-B)
  fall_torso_height: null  # m, torso CoM height that ends a trial as a fall (on-line: 0.85)
  max_com_speed: 5.0     # m/s: no push here gets the CoM past ~3 m/s; faster is a blow-up (error)
  max_steps: 1           # capture steps a trial may take: 1 is the paper's trial; with N > 1 a
                         # stopping stance that cannot stop steps again with the other foot
  second_step:           # the trailing foot back on the floor ends the trial as `stepped`
    force: 5.0           # N of normal force on it
    liftoff_height: 0.01 # m above the support sole: it had lifted off...
    liftoff_timeout: 0.2 # s: ...or this long after touchdown it should have

stopped:                 # Stopped State (paper §II): all below threshold for the dwell
  com_speed: 0.05        # m/s
  angular_momentum: 0.5  # kg·m²/s about the CoM
  com_acceleration: 0.5  # m/s²
  angular_momentum_rate: 2.0  # N·m
  dwell: 0.25            # s

measures:
  lipm_height: 0.9       # m, l of Eq. 1 (the average CoM height)

step:                    # Desired Step Location Calculator
  query: continuous      # once | continuous
  predict: touchdown     # none | touchdown
  freeze: 0.1            # s before the planned touchdown, no more queries
  offset: null           # [dx, dy] m: a fixed offset instead of the learner
  follow_up: learner     # trial.max_steps > 1, the steps after the first: learner (the same
                         # offset source, mirrored for the left foot) | lipm (zero offset). Three
                         # steps, cubic / GP / kNN: 169 / 169 / 169 of 180 test pushes against
                         # 167 / 167 / 166 at the LIPM point (stop 40)

cache:                   # the results store shared by all runs (finished trials are re-used)
  enabled: true
  dir: outputs/cache

evaluate:
  oracle: false          # also sweep an offset grid per test push: what is possible at all
  oracle_grid: {n: null, span: null}  # null: the training grid's points per axis and span
  # With the oracle: the pushes of one sector (a name below) that have no capture point on the
  # oracle grid, stepped to a wider grid (25 × 25 of ±0.3 m: 2.5 cm apart) and drawn on one
  # sheet, fig_oracle_wide_<sector>.png: what one step can do there at all (issue 11).
  oracle_wide: {sector: null, n: 25, span: 0.3, columns: 5}
  figure_push: [350.0, 0.0]     # [force N, direction deg] of the training push drawn in Fig. 2
  # The test report per direction sector (summary test.sector.<name>.*): each the closed arc
  # from start counter-clockwise to end (degrees, 90 = left); a direction on an edge goes to the
  # first sector listed, so right is listed first: 225° and 315° are right (issue 11's
  # [225°, 315°]), 45° forward, 135° left. The sectors must cover the circle without overlap.
  sectors:
    - {name: right, start: 225.0, end: 315.0}      # toward the stance side: the swing crosses
    - {name: forward, start: 315.0, end: 45.0}
    - {name: left, start: 45.0, end: 135.0}
    - {name: backward, start: 135.0, end: 225.0}
  force_bands:           # ... and per force band (summary test.band.<name>.*), [min, max] N
    - {name: 150-250, min: 150.0, max: 250.0}
    - {name: 300-400, min: 300.0, max: 400.0}
    - {name: 450-550, min: 450.0, max: 550.0}
  # A test push whose support foot was off the floor this long (s) or longer during a swing
  # counts as support_lost (summary test.sector.<name>.<who>.support_lost; test.csv has each
  # trial's <who>_support_air_time): three control ticks, longer than an impact's bounce.
  support_lost_after: 0.03

filmstrip:
  frame_interval: 0.04   # s between frames (paper Fig. 1)
  frames: 12
  columns: 6
  width: 320             # px per frame
  height: 400
  camera: {distance: 3.0, azimuth: 135.0, elevation: -10.0, lookat_height: 0.7}

video:                   # render=video (the film strip's camera)
  fps: 25                # frames per second; 1/fps a whole number of control periods
  slow_motion: 4         # the slow part plays 4 × slower (1/(fps·4) s between its frames)
  slow_start: -0.1       # s after the push starts
  slow_duration: 1.2     # s of trial time in slow motion
  width: 512             # px (multiples of 16)
  height: 384

hydra:
  run:
    dir: outputs/runs/${now:%Y-%m-%d}/${now:%H-%M-%S}-${experiment.name}
  sweep:
    dir: outputs/multiruns/${now:%Y-%m-%d}/${now:%H-%M-%S}
    subdir: ${hydra.job.num}
  job:
    chdir: false
