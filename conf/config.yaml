# Primary config. The schema (zubov_exp.config.AppConfig) comes first so every group below
# merges into typed nodes: a misspelt key or a wrong type fails at start.
defaults:
  - app_schema
  - system: vdp
  - sampler: uniform
  - solver: batched
  - network: paper
  - trainer: paper
  - override hydra/help: zubov   # `--help`: experiments and main keys (conf/hydra/help/)
  - _self_

name: default
stages: [ivalues]
progress: true

hydra:
  run:
    dir: ${paths.outputs}/${name}/hydra
  sweep:
    dir: ${paths.outputs}/multirun/${name}
    subdir: ${hydra.job.num}
  job:
    chdir: false
