# @package _global_
# Algorithm 2 on NE39 in the no-slip stability notion (issue 11, item 2): a sample is
# unstable at its first pole slip (a COI-relative angle more than 2 pi from its equilibrium
# value; Algorithm 1 stops it there, Status.POLE_SLIP, V = 1) and W = |J (x - x_e)|^2 / 1000
# measures the distance from the one equilibrium line, so a slip-and-resync trajectory does
# not converge. Everything else is inherited from the shipped `ne39` experiment (classifier
# + regressor on (sin, cos) angle inputs, bisection points at the boundary, a calibration
# set, validation built like the paper's with 6,000 fresh trajectories); only the training
# budget is smaller, to fit about 15 min on 2 cores (no-slip labels are also cheaper:
# unstable samples stop within a few seconds instead of running until z > M).
defaults:
  - ne39

name: ne39_noslip
system:
  stability: no_slip
data:
  n_traj_train: 12000
  boundary_pairs: 4000
trainer:
  max_epochs: 40
evaluate:
  export: models/ne39_noslip
tracking:
  experiment: ne39_noslip
