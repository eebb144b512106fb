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
# Not yet certified: with the data loss alone (RMSE 0.016) grad V_NN . f >= 0 at V_NN = 0.21
# just outside the quadratic region (grown by branch and bound on its annulus: bounding box
# 0.78 x 0.63, vs 0.30 x 0.24 from the Taylor bound), which capped any level there. With the
# PDE term (trainer below; RMSE 0.022) the first such point of a 201 x 201 grid is at
# V_NN = 0.75 (87.7 % of the DOA lies in {V_NN <= 0.8}). The formal proof needs boxes of
# 5e-4 near x_e, where grad V_NN . f is ~ -0.01 (at 1e-3 it stops at c0); with
# --min-width 5e-4 --c0-fraction 0.9 its branch and bound reaches level 0.189 only (24 % of the
# DOA, 1.9e6 boxes, 81 s), capped at (0.341, 0.425), where the interval enclosure of
# grad V_NN . f still reaches 5e-8 above 0; the affine-form enclosure (the composite's)
# reaches level 0.666 (39 s) but has no Arb re-check, and the Arb re-check of the interval
# run's 1.9e6 boxes ran past 15 min here.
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
  # the Zubov-PDE residual term, as vdp_mu3's: the data loss alone left grad V_NN . f >= 0
  # at V_NN = 0.21 just outside the quadratic region; L-BFGS off (minutes a step with it)
  pde_weight: 1.0
  lbfgs_steps: 0
evaluate:
  export: models/two_machine
