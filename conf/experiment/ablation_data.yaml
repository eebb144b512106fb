# @package _global_
# Ablation (4): data size, the number of training trajectories n (k = 4 points along each
# stable one), the validation set fixed (2,000 trajectories). The summariser fits
# log RMSE = a + b log n and compares b with -1/2 (the paper's Theorem 3 states that rate for the
# number of neurons, not of samples; the size sweep gets the fit against neurons too).
# Sweep (one MLflow experiment, ablation_data):
#   .venv/bin/python -m zubov_exp -m +experiment=ablation_data   # the sweep: hydra.sweeper.params
# Expected time on 2 busy CPU cores: ~7 min alone, ~15 min beside another training run
# (data ~6 ms per trajectory: ~2.5 min for all 23,250; training ~14 us per point and epoch for
# 16 x 40, at most 150 epochs: <= ~4 min; ~10 s start-up per member).
# The trainer is the same for every n (150 epochs at most, batch 512), so small n also get
# fewer optimiser steps: the summary records epochs_run and the training-set size.
# Base: ablation_base (the shared centre point).
defaults:
  - ablation_base

name: abl_data_n${data.n_traj_train}
tracking:
  experiment: ablation_data
# The sweep's members (a command-line sweep of the same key replaces its values; the small
# profile thins it: zubov_exp.profile.ThinSweeps).
hydra:
  sweeper:
    params:
      data.n_traj_train: "750,1500,3000,6000,12000"
