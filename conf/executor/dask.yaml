# Algorithm 1's shards as Dask tasks (zubov_exp.executors.DaskExecutor): on a
# distributed.LocalCluster started for the run, n_workers processes with threads_per_worker
# torch threads each; or, with address=tcp://host:8786, on a scheduler that is already up.
# The data set is bit-identical to executor=serial; finished shards are kept on disk as with
# serial, so a rerun resumes; a shard whose worker dies is recomputed on another worker.
#   .venv/bin/python -m zubov_exp +experiment=ne39 executor=dask executor.n_workers=2
name: dask
address: null
n_workers: 2
threads_per_worker: 1
