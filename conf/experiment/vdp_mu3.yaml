# @package _global_
# LyZNet's reversed van der Pol with mu = 3 on its domain [-3, 3] x [-6, 6]
# (conf/system/vdp_mu3.yaml): Algorithm 1 (stage vdp_mu3) and the vdp model recipe, a
# classifier of V = 1 beside a regressor of the stable points (stage vdp_mu3_nn, models/vdp_mu3),
# then the formal certificate (stage certify_vdp_mu3_formal). The DOA is bounded by the
# unstable limit cycle inside the box, as for vdp, so the composite's proof applies unchanged.
# M = 200, alpha = 0.1 (vdp's): Algorithm 1's I-value gap on this box is (14.9, 200] (no sample
# has I in it), so M = 200 separates stable from unstable samples, and alpha = 20 / M keeps V
# below tanh(0.1 * 14.9) = 0.90 on the stable samples: V is not saturated inside the DOA, its
# level sets stay far apart, which the network and the certificate's level both need.
# Data and training as vdp_nn's: a first try with 8,000 training trajectories and 80 epochs
# fitted V to RMSE 0.011 only (vdp: 0.001), and its regressor was negative on the quadratic
# region's boundary, so the certificate had no inner level to start from. No L-BFGS (see
# trainer below).
# Certified (stage certify_vdp_mu3_formal, --c0-fraction 0.9): level 0.621, 84.3 % of the DOA
# (LyZNet: 85.21 %), with the quadratic region grown by branch and bound on its annulus
# (semi-axes' bounding box 1.05 x 2.47, vs 0.20 x 0.48 from the Taylor bound). The level is
# capped at (1.14, -0.60) (and its mirror image), where grad r . f is ~0: the regressor's
# fit limits it, not the proof. c0 at 0.9 of min r on the region's boundary: at 0.7 a box
# inside the region with grad r . f >= 0 and r just above c0 would cap the level there.
defaults:
  - vdp_nn
  - override /system: vdp_mu3

name: vdp_mu3
sampler:
  n: 3000
  seed: 0
zubov:
  M: 200.0
  alpha: 0.1
trainer:
  # The Zubov-PDE residual term (grad V . f + alpha W (1 - V^2))^2 makes grad r . f < 0 hold
  # where the formal proof needs it, in a second phase (issue 24): Adam fits the data loss
  # alone (150 epochs), then 100 epochs of Adam at 3e-4 fit data + 10 x PDE. The level's cap
  # (the first point outside the quadratic region with grad r . f >= 0) was at r = 0.12 with
  # the data loss alone, at r = 0.55 with the PDE term at weight 3 from the start (certified
  # level 0.543, 78.8 % of the DOA), and with this phase at weight 3: level 0.579, 83.7 %;
  # at weight 10: level 0.621, 84.3 %, at the cost of the fit (validation RMSE 0.058 vs 0.043
  # with weight 3 from the start). L-BFGS off: with the PDE term it costs ~25 s a step here
  # and did not help.
  pde_weight: 10.0
  lbfgs_steps: 0
  pde_finetune_epochs: 100
  pde_finetune_lr: 3.0e-4
evaluate:
  export: models/vdp_mu3
