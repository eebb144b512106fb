# @package _global_
# LyZNet's two-machine power system on its domain [-2, 3] x [-3, 1.5]
# (conf/system/two_machine.yaml): Algorithm 1 (stage two_machine), Algorithm 2 (stage
# two_machine_nn, models/two_machine) and the formal certificate (certify_two_machine_formal).
# The DOA is an unbounded band that leaves the box at its lower right corner, so the classifier
# + regressor composite of vdp does not apply: its proof needs a box D around the stable points
# outside which the classifier says unstable, and here D is the whole box, where the regressor
# (trained on stable points only) extrapolates over the unstable half. One regressor on all
# points instead (V = 1 outside the DOA), small enough (3 x 48 tanh) for the interval enclosure
# of the single-network proof.
# Not yet certified: the formal proof stops at its inner level c0 (grad V_NN . f < 0 not proven
# near {V_NN = c0}, c0 ~ 6e-3 on a quadratic region of semi-axes 0.32 x 0.20): one regressor on
# all points fits V to RMSE 0.014-0.016 only (3 x 32 on 8,000 trajectories, 3 x 48 on 20,000),
# too coarse near the equilibrium; with a PDE term (pde_weight 0.1, 60 epochs) RMSE 0.062.
# M = 200, alpha = 0.1 (vdp's): Algorithm 1's I-value gap on this box is (20.6, 200] (no sample
# has I in it), so M = 200 separates stable from unstable samples, and alpha = 20 / M keeps V
# below tanh(0.1 * 20.6) = 0.97 on the stable samples (not saturated inside the DOA).
defaults:
  - vdp_nn
  - override /system: two_machine

name: two_machine
sampler:
  n: 3000
  seed: 0
zubov:
  M: 200.0
  alpha: 0.1
network:
  depth: 3
  width: 48
data:
  calib: false
model:
  kind: regressor
trainer:
  max_epochs: 150
  early_stopping_patience: 40
  lbfgs_steps: 6  # each outer step ~50 s on the 100k training points (shared cores)
evaluate:
  export: models/two_machine
