# @package _global_
# Algorithm 2 on NE39 in the no-slip stability notion (issue 11, item 2): a sample is
# unstable at its first pole slip (a COI-relative angle more than 2 pi from its equilibrium
# value; Algorithm 1 stops it there, Status.POLE_SLIP, V = 1) and W = |J (x - x_e)|^2 / 1000
# measures the distance from the one equilibrium line, so a slip-and-resync trajectory does
# not converge. Inherited from the shipped `ne39` experiment: classifier + regressor on
# (sin, cos) angle inputs, bisection points at the boundary, a calibration set, validation
# built like the paper's (6,000 fresh trajectories). Changed (experiments/ne39/ALGORITHM2.md
# section 5): a 3 x 128 classifier (conf/network/trig_3x128.yaml), its threshold set to
# a false-unstable rate, and 4x the uniform and boundary samples of the first no-slip run,
# which no-slip labels make cheap (unstable samples stop at their first slip, within ~5 s).
defaults:
  - ne39
  - /trainer@model.classifier_trainer: large
  - override /network@model.classifier: trig_3x128

name: ne39_noslip
system:
  stability: no_slip
# Issue 26: 10x the training set of the first no-slip model (480,000 trajectories, 160,000
# boundary pairs; 3.8e6 points), where the data-size curve of classifier_scaling_ne39_noslip
# put a false-stable rate of 1 %. That curve held the number of optimiser steps fixed, so the
# epochs are cut about as the data grow (classifier 60 -> 10, regressor 40 -> 6).
# Issue 26, second round: that model's false-stable rate on 60,000 fresh uniform states of R
# was 1.31 % at 1.8 % false unstable (1.23 % at 2.0 %), so no threshold reaches 1 %: the
# classifier trains 3x the steps (30 epochs), and its threshold is calibrated on 60,000
# states (sampling error of the false-unstable rate ~0.06 %, against ~0.2 % with 6,000).
# Measured (2026-12-25): labels 1,794 s (kernel, beside other jobs), training 3,359 s
# (classifier 46 min); false stable 0.53 % at 1.80 % false unstable on certify_ne39_noslip's
# 20,000 fresh states, 1.006 % at 1.97 % on 60,000 others (seed 4242): 0.89 % at 1.93 %
# over all 80,000 (was 1.19 % / 1.31 % at 1.7-1.8 % with 10 epochs).
data:
  n_traj_train: 480000
  k_train: 4
  boundary_pairs: 160000
  n_traj_calib: 60000
trainer:
  max_epochs: 6
model:
  threshold: null               # calibrated instead: at most 1.9 % of the calibration set's
  false_unstable_target: 0.019  # stable samples called unstable (the acceptance bar is 2 %)
  classifier_trainer:
    max_epochs: 30
evaluate:
  export: models/ne39_noslip
tracking:
  experiment: ne39_noslip
