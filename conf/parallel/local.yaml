# joblib on this machine's cores.
defaults:
  - base_local
  - _self_

_target_: pushrec.cluster.LocalEngine
n_jobs: -1       # processes (-1: all cores)
batch_size: 8    # trials per task sent to a worker
