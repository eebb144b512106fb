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
data:
  n_traj_train: 480000
  k_train: 4
  boundary_pairs: 160000
trainer:
  max_epochs: 6
model:
  threshold: null               # calibrated instead: at most 1.8 % of the calibration set's
  false_unstable_target: 0.018  # stable samples called unstable (the acceptance bar is 2 %;
                                # 5,334 stable calibration samples: +-0.2 % sampling error)
  classifier_trainer:
    max_epochs: 10
evaluate:
  export: models/ne39_noslip
tracking:
  experiment: ne39_noslip
