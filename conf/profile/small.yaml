# @package _global_
# The `small` profile: every study of dvc.yaml at toy sizes, to check the whole pipeline in a
# few minutes (`make run`, i.e. `python experiments/small/run.py`). Add `+profile=small`
# after `+experiment=...`; it wins over the experiment's sizes. Results go to outputs/small/
# (figures, metrics, data, MLflow store), never to paper_figures/ or models/; the numbers
# are not meant to be read, only to show that each stage runs. The profile alone makes any
# experiment small: experiments/small/run.py adds no sizes of its own (it only thins sweeps).
sampler:
  n: 400
levelcurves:
  n: 61
data:
  n_traj: 300
  n_traj_train: 400
  record_n: 121
  boundary_pairs: 100   # ne39's bisection (8,000 pairs x 10 rounds in full)
trainer:
  max_epochs: 4
  lbfgs_steps: 0
evaluate:
  export: null
paths:
  outputs: ${paths.root}/outputs/small
  figures: ${paths.root}/outputs/small/paper_figures
# the MLflow store follows paths.outputs: outputs/small/mlflow.db, artifacts in outputs/small/mlartifacts
profile: small          # figures say "small profile" in their titles
