# Algorithm 1's shards on a SLURM cluster through dask-jobqueue (documented, not run here:
# this machine has no SLURM). Each SLURM job is one Dask worker with `cores` threads; `jobs`
# jobs are requested at start. Adapt queue, account, memory and walltime to your site:
#   .venv/bin/python -m zubov_exp +experiment=ne39 executor=slurm executor.jobs=20 \
#       executor.cluster.queue=short executor.cluster.account=myproject
name: dask
address: null
jobs: 4
cluster:
  _target_: dask_jobqueue.SLURMCluster
  queue: null            # the partition
  account: null
  cores: 1               # threads of one worker (= torch threads)
  processes: 1
  memory: 4GB
  walltime: "02:00:00"
  log_directory: ${paths.outputs}/dask-logs
