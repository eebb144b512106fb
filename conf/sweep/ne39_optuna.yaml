# @package _global_
# Optuna search (hydra-optuna-sweeper, TPE) over the network and trainer of the ablation
# centre point, minimising the validation RMSE. Use with ablation_base (or any experiment
# with the stages generate, train, evaluate):
#   .venv/bin/python -m zubov_exp -m +experiment=ablation_base +sweep=ne39_optuna
# 6 trials, 2 at a time (joblib launcher, one torch thread each on 2 cores): ~5 min on 2 quiet
# cores after the shared data set (made once first, by `prepare`). A larger budget:
#   hydra.sweeper.n_trials=40 hydra.sweeper.n_jobs=4 hydra.launcher.n_jobs=4
# Other search spaces: hydra.sweeper.params.trainer.batch_size='choice(256,512,1024)' adds a
# key; a key that the config does not have is an error before any trial runs. MLflow: one
# experiment ne39_optuna, a parent run per search, a child per trial with the metric
# `objective` (= evaluate.val_rmse); the parent gets best_objective and the tag zubov.best_run.
# The trials' figures and metrics go to outputs/ne39_optuna/figures, never to paper_figures/.
defaults:
  - override /hydra/sweeper: optuna
  - override /hydra/launcher: joblib

# one model folder per trial (lr is continuous: two trials never share one)
name: ne39_optuna_d${network.depth}_w${network.width}_e${trainer.max_epochs}_lr${trainer.lr}
objective: evaluate.val_rmse
tracking:
  experiment: ne39_optuna
paths:
  figures: ${paths.outputs}/ne39_optuna/figures
hydra:
  sweep:
    dir: ${paths.outputs}/multirun/ne39_optuna
  sweeper:
    direction: minimize
    study_name: ne39_optuna
    storage: null          # e.g. sqlite:///outputs/ne39_optuna/optuna.db to resume a study
    n_trials: 6
    n_jobs: 2              # trials asked of Optuna per batch (= run side by side)
    sampler:
      seed: 20261216
    params:
      network.depth: choice(2, 4, 8)
      network.width: choice(20, 40, 80)
      trainer.lr: tag(log, interval(3e-4, 1e-2))
      trainer.max_epochs: choice(50, 150)
  launcher:
    n_jobs: 2
  callbacks:
    sweep:
      prepare: [generate]  # the trials share one data set: made once, before them
