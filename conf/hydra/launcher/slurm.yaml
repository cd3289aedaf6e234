# Multirun jobs on a SLURM cluster through Hydra's submitit launcher (one SLURM job per job of
# the multirun; each runs its trials on the cores it was given, parallel=local):
#   pushrec -m hydra/launcher=slurm hydra.launcher.partition=PARTITION \
#     experiment=offline learner=cubic,gp,knn tracking.uri=http://MLFLOW_HOST:5000 \
#     cache.dir=/local/disk/of/each/node/pushrec-cache
# The results store is SQLite: never put cache.dir on a network file system (see README,
# "Scaling"). Every other key of submitit_slurm can be set the same way (hydra.launcher.KEY=…).
defaults:
  - submitit_slurm
  - _self_

partition: ???        # the SLURM partition (sbatch --partition): required
timeout_min: 120      # min of wall time per job (sbatch --time); the paper-scale sweep: ~5 min on 2 cores
cpus_per_task: 16     # cores per job (sbatch --cpus-per-task); parallel.n_jobs=-1 uses them all
mem_gb: 16            # GB per job (sbatch --mem); a worker process peaks near 100 MiB
nodes: 1
tasks_per_node: 1     # one pushrec process per job; its joblib workers fill cpus_per_task
gpus_per_node: 0      # no GPU: the simulators run on CPUs
array_parallelism: 64 # jobs of one multirun running at once
