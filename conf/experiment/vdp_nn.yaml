# @package _global_
# Algorithm 2 on Example 1, made trustworthy (issue 11, item 3): a classifier of V = 1 decides
# the region (its threshold calibrated on a separate set), a regressor trained on the stable
# points only gives V_NN inside, so neither network has to fit the jump to V = 1 at the limit
# cycle. Bisection points between stable and unstable samples pin the limit cycle for the
# classifier. Both 4 x 64 tanh (conf/network/vdp_4x64.yaml). The paper's recipe (one 16 x 40
# regressor on 3,000 trajectories) put the 0.99 curve outside the limit cycle; this one keeps
# predict_doa inside it (evaluate.json: grid_n_outside_far) with RMSE about 1e-3.
# The classifier trains with Adam only: its L-BFGS steps cost minutes each and it needs none.
defaults:
  - vdp
  - /network@model.classifier: vdp_4x64
  - /trainer@model.classifier_trainer: large
  - override /network: vdp_4x64
  - override /trainer: large

name: vdp
stages: [generate, train, evaluate]
data:
  n_traj: 3000            # validation and calibration sets built like the paper's
  n_traj_train: 20000
  k: 4
  k_train: 4
  record_t: 40.0
  boundary_pairs: 4000
  boundary_steps: 12
  calib: true
model:
  kind: classifier_regressor
  threshold: null         # calibrated on the calibration set
  false_stable_target: 0.002
  classifier_trainer:
    max_epochs: 150
    early_stopping_patience: 40
trainer:
  max_epochs: 150
  early_stopping_patience: 40
  lbfgs_steps: 60
evaluate:
  export: models/vdp
