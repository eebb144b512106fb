# Sweep members as SLURM jobs through hydra-submitit-launcher (documented, not run here: this
# machine has no SLURM). One member = one job array task with `cpus_per_task` cores, which is
# also the member's torch thread count (zubov_exp.__main__.member_threads); at most
# `array_parallelism` members run at once. Adapt partition, account, memory and time to your site:
#   .venv/bin/python -m zubov_exp -m +experiment=ablation_size network.depth=2,4,8,16 \
#       network.width=10,20,40,80 hydra/launcher=slurm hydra.launcher.partition=short \
#       hydra.launcher.account=myproject tracking.uri=http://mlflow.example.org:5000
# The MLflow store: SQLite on a shared file system does not take writes from many nodes;
# point tracking.uri at an MLflow server (mlflow server --backend-store-uri postgresql://...).
# paths.outputs must be on a file system that every node sees (the data sets are shared).
# The parent run is made by the submitting process before sbatch; every job gets its id.
# Local test of the same launcher, without SLURM: hydra/launcher=submitit_local.
defaults:
  - submitit_slurm

timeout_min: 120              # per member; the ablation members take 1-5 min on one core
cpus_per_task: 2
mem_gb: 8
nodes: 1
tasks_per_node: 1
partition: null
account: null
qos: null
array_parallelism: 32
max_num_timeout: 0            # a member is not resubmitted after a timeout
setup: []                     # lines run in the sbatch script first, e.g. ["module load gcc"]
additional_parameters: {}     # e.g. {mail-user: me@example.org, mail-type: END}
