# A gain study: Hydra's Optuna sweeper (hydra-optuna-sweeper) over controller gains. Every
# trial is one run of the composed experiment, tracked in MLflow as its own run; the run
# returns the summary number named by `objective` (a pushrec key), which Optuna maximises.
#   pushrec -m hydra/sweeper=gain_study experiment=offline_smoke objective=test.learned.stopped
# The study itself lives in memory: the sweeper's Optuna (<3) cannot open an SQLite storage
# under SQLAlchemy 2, which MLflow installs (README, "Tracking"). The best trial is written to
# the sweep directory's optimization_results.yaml.
defaults:
  - optuna
  - _self_

direction: maximize
study_name: pushrec-gains
storage: null
n_trials: 8              # trials in the study
n_jobs: 1                # trials per batch (the trials of one batch run one after another)
sampler:
  seed: 0                # the sampler's random seed: same config, same trials
params:                  # the search space: Hydra's sweep grammar
  controller.stopping.cop_gain: interval(1.0, 4.0)        # β of the stopping DCM law
  controller.stepping.step_distance: interval(0.2, 0.4)   # m, touchdown clearance target
