# joblib's Dask backend: trials go to a dask.distributed cluster; the parent still writes the
# results store and MLflow. One thread per worker process (a Simulation is not thread-safe).
#   pushrec experiment=offline parallel=dask                                  # a LocalCluster
#   pushrec experiment=offline parallel=dask parallel.address=tcp://HOST:8786 # a running one
# A running cluster: `dask scheduler` on one machine, `dask worker tcp://HOST:8786 --nthreads 1`
# once per core on each worker machine (pushrec installed there, same version).
defaults:
  - base_dask
  - _self_

_target_: pushrec.cluster.DaskEngine
n_jobs: -1               # ignored: joblib's Dask backend uses every worker of the cluster
batch_size: 8            # trials per task sent to a worker
address: null            # tcp://host:8786 of a running scheduler; null: start a LocalCluster
n_workers: 2             # LocalCluster worker processes (one thread each)
wait_for_workers: 60.0   # s to wait for the first worker to join
