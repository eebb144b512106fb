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
data:
  n_traj_train: 48000
  k_train: 4
  boundary_pairs: 16000
trainer:
  max_epochs: 40
model:
  threshold: null               # calibrated instead: at most 1.5 % of the calibration set's
  false_unstable_target: 0.015  # stable samples called unstable (the acceptance bar is 2 %)
  classifier_trainer:
    max_epochs: 60
evaluate:
  export: models/ne39_noslip
tracking:
  experiment: ne39_noslip
