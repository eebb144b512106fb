# @package _global_
# The `small` profile: every study of dvc.yaml at toy sizes, to check the whole pipeline
# (`make run`, i.e. `python experiments/small/run.py`, which runs dvc.yaml's commands as they are
# written with ZUBOV_EXP_PROFILE=small; the app then adds `+profile=small` itself, after
# `+experiment=...`, so it wins over the experiment's sizes). What the profile means for the
# other commands (certificates, summaries) is in src/zubov_exp/profile.py. Results go to
# outputs/small/ (figures, metrics, data, MLflow store), never to paper_figures/ or models/, even
# though the dvc.yaml commands say paths.publish=true (a profile never publishes: the app's
# Context.publish; command-line values beat a profile's, so the rule is in code); the numbers
# are not meant to be read, only to show that each stage runs. The profile alone makes any
# experiment small; a sweep in the experiment's hydra.sweeper.params keeps its first, middle and
# last values (the callback below; a sweep given on the command line runs as given).
sampler:
  n: 400
levelcurves:
  n: 61
data:
  n_traj: 150
  n_traj_train: 200
  n_traj_calib: null   # calibration states as n_traj (ne39_noslip: 60,000 in full)
  record_n: 121
  boundary_pairs_max: 40  # bisection pairs, if the experiment has any (ne39: 8,000 in full)
  boundary_steps: 5
  fault_on_per_bus_max: 4  # fault-on states per fault and split, if the experiment has any
trainer:
  max_epochs: 4
  lbfgs_steps: 0
evaluate:
  export: null
paths:
  outputs: ${paths.root}/outputs/small
  figures: ${paths.outputs}/paper_figures   # follows paths.outputs (a test's tmp folder)
# the MLflow store follows paths.outputs: outputs/small/mlflow.db, artifacts in outputs/small/mlartifacts
profile: small          # figures say "small profile" in their titles
hydra:
  callbacks:
    small_profile:   # thins hydra.sweeper.params before the sweep starts
      _target_: zubov_exp.profile.ThinSweeps
