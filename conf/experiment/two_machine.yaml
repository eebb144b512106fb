# @package _global_
# LyZNet's two-machine power system on its domain [-2, 3] x [-3, 1.5]
# (conf/system/two_machine.yaml): Algorithm 1 (stage two_machine), Algorithm 2 (stage
# two_machine_nn, models/two_machine) and the formal certificate (certify_two_machine_formal).
# The DOA is an unbounded band that leaves the box at its lower right corner, so the classifier
# + regressor composite of vdp does not apply: its proof needs a box D around the stable points
# outside which the classifier says unstable, and here D is the whole box, where the regressor
# (trained on stable points only) extrapolates over the unstable half. One regressor on all
# points instead (V = 1 outside the DOA), 3 x 48 tanh, certified by the single-network proof.
# Certified (stage certify_two_machine_formal): level 0.798, 87.8 % of the DOA inside the box
# (LyZNet: 82.34 %), capped at (-0.66, 1.21), where the network's grad V_NN . f reaches 0 (the
# first such point of an 801 x 801 grid outside the quadratic region's {V_NN < c0} is at
# V_NN = 0.799): the fit limits it, not the proof.
# The proof needs the affine-form enclosures (--enclosure affine): grad V_NN . f as the
# product of the gradient's and f's affine forms, which keeps their correlation across a box;
# the interval product loses it where |grad V_NN| |f| is ~100 x |grad V_NN . f| (near the DOA's
# boundary; on the weight-10 model below, a 5e-4 box at (0.41, 0.53) had an upper bound +0.036
# with the interval product, -0.041 with the affine one, the network's value -0.045). With the
# interval product the proof of the weight-1 model stopped at level 0.19 (interval enclosure
# throughout) or 0.67 (affine value and gradient).
# Training: the data loss alone left grad V_NN . f >= 0 at V_NN = 0.21 just outside the
# quadratic region; with the PDE term at weight 1 from the start the grid's first such point
# was at V_NN = 0.73; a second phase as vdp_mu3's (trainer below)
# with weight 10 (100 epochs): 0.76, certified level 0.752 (83.6 %); weight 30 (150 epochs):
# 0.799, certified 0.798 (87.8 %), validation RMSE 0.025.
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
  # the Zubov-PDE residual term in a second phase, as vdp_mu3's: Adam on the data loss alone
  # (150 epochs), then 150 epochs of Adam at 3e-4 on data + 30 x PDE (see the top); L-BFGS
  # off (minutes a step with it)
  pde_weight: 30.0
  lbfgs_steps: 0
  pde_finetune_epochs: 150
  pde_finetune_lr: 3.0e-4
evaluate:
  export: models/two_machine
