# @package _global_
# Algorithm 2 on NE39, end to end from nothing: topology, I-value plot, data, training,
# evaluation. Validation set built like the paper's (6,000 trajectories, 4 points each);
# the training set uses what the measurements call for (see experiments/ne39/ALGORITHM2.md).
defaults:
  - ne39_ivalues
  - /network@model.classifier: trig  # classifier: 16 x 40 beat 4 x 80 (ALGORITHM2.md, section 3)
  - override /network: trig_4x80     # regressor: 4 x 80 beat 16 x 40 on the stable part
  - override /trainer: large

name: ne39
stages: [topology, ivalues, generate, train, evaluate]
data:
  n_traj: 6000
  n_traj_train: 30000
  k: 4
  k_train: 8
  boundary_pairs: 8000
  boundary_steps: 10
  calib: true
model:
  kind: classifier_regressor
  threshold: 0.5             # best RMSE; the calibrated safe threshold (0.5 % false stable on
                             # the calibration set) costs far more, see experiments/ne39/ALGORITHM2.md
  false_stable_target: 0.005
evaluate:
  export: models/ne39
tracking:
  experiment: ne39_algorithm2
