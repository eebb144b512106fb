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
# Certified (stage certify_vdp_mu3_formal, --c0-fraction 0.9): level 0.543, 78.8 % of the DOA
# (LyZNet: 85.21 %), with the quadratic region grown by branch and bound on its annulus
# (semi-axes' bounding box 1.05 x 2.47, vs 0.20 x 0.48 from the Taylor bound). The level is
# capped at (-1.11, 0.61) (and its mirror image), where grad r . f is ~0 instead of -0.11:
# the regressor's fit (RMSE 0.043 with the PDE term) limits it, not the proof. c0 at 0.9 of
# min r on the region's boundary: at 0.7 a box inside the region with grad r . f >= 0 and r
# just above c0 (r = 0.083) would cap the level there.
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
  # The Zubov-PDE residual term (grad V . f + alpha W (1 - V^2))^2 at weight 3 makes
  # grad r . f < 0 hold where the formal proof needs it. The first grid point (201 x 201) with
  # grad r . f >= 0 outside the quadratic region, which caps the level, had r = 0.12 with the
  # data loss alone (RMSE 0.013, 6 L-BFGS steps), 0.11 at weight 0.1, 0.53 at weight 1, 0.55 at
  # weight 3, and 0.10 at weight 0.3 with 4 L-BFGS steps. L-BFGS off: with the PDE term it
  # costs ~25 s a step here and did not help.
  pde_weight: 3.0
  lbfgs_steps: 0
evaluate:
  export: models/vdp_mu3
