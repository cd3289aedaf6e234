# joblib on this machine's cores.
n_jobs: -1       # processes (-1: all cores)
batch_size: 8    # trials per task sent to a worker
