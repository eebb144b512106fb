# Primary config. The schema (zubov_exp.config.AppConfig) comes first so every group below
# merges into typed nodes: a misspelt key or a wrong type fails at start.
defaults:
  - app_schema
  - system: vdp
  - sampler: uniform
  - solver: auto              # the compiled kernel where the system has one (conf/solver/auto.yaml)
  - network: paper
  - trainer: paper
  - executor: serial          # where Algorithm 1's shards run: serial | dask (conf/executor/)
  - override hydra/help: zubov   # `--help`: experiments and main keys (conf/hydra/help/)
  - _self_

name: default
stages: [ivalues]
progress: true
paths:
  # false: figures and metrics to ${paths.outputs}/figures (or paths.figures), the trained
  # model stays in ${paths.outputs}/<name>/model. true (the dvc.yaml stages only): the
  # committed paper_figures/ and evaluate.export (models/...). A profile never publishes.
  publish: false
  figures: null   # null: paper_figures/ if publishing, else ${paths.outputs}/figures

hydra:
  run:
    dir: ${paths.outputs}/${name}/hydra
  sweep:
    dir: ${paths.outputs}/multirun/${name}
    subdir: ${hydra.job.num}
  job:
    chdir: false
  # One MLflow parent run per sweep, made before any member starts, its members' children in
  # whatever process the launcher runs them (zubov_exp.tracking.SweepCallback). `prepare`:
  # stages run once for the sweep's base config first (the ablations: [generate], so that
  # members sharing a data set do not make it side by side).
  callbacks:
    sweep:
      _target_: zubov_exp.sweeps.SweepCallback
      prepare: []
  # Launchers: basic (default, one member after another), joblib (members side by side on
  # this machine: hydra/launcher=joblib hydra.launcher.n_jobs=2), submitit_local, slurm
  # (conf/hydra/launcher/slurm.yaml). Each member runs torch on cores / n_jobs threads.
