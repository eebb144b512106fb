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
# Certified (stage certify_vdp_mu3_formal, --c0-fraction 0.9): see trainer below for the
# measured ladder; with the quadratic region grown by branch and bound on its annulus. The
# level is capped where grad r . f >= 0 first, next to the DOA boundary near (+-1.1, -+0.6)
# (the regressor's fit limits it, not the proof): there the true V rises from ~0.5 to 1 within
# ~0.01 of the limit cycle. c0 at 0.9 of min r on the region's boundary: at 0.7 a box inside
# the region with grad r . f >= 0 and r just above c0 would cap the level there.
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
data:
  # Twice vdp_nn's bisection pairs: more labels in the thin layer at the DOA boundary where
  # V rises to 1, which is where the certificate's level is capped (min r on the boundary
  # points of the bisections: 0.640 with 4,000 pairs, 0.687 with 12,000). 4,000 pairs: 84.3 %;
  # 8,000: 86.5 %; 12,000: no certificate (grad r . f >= 0 at r ~ 0.15-0.18 next to the
  # quadratic region, validation RMSE 0.074).
  boundary_pairs: 8000
trainer:
  # The Zubov-PDE residual term (grad V . f + alpha W (1 - V^2))^2 makes grad r . f < 0 hold
  # where the formal proof needs it, in a second phase (issue 24): Adam fits the data loss
  # alone (150 epochs), then 100 epochs of Adam at 3e-4 fit data + 10 x PDE. The level's cap
  # (the first point outside the quadratic region with grad r . f >= 0) was at r = 0.12 with
  # the data loss alone, at r = 0.55 with the PDE term at weight 3 from the start (certified
  # level 0.543, 78.8 % of the DOA). Ladder with this phase (certified fraction of the DOA,
  # level, validation RMSE; LyZNet: 85.21 %), 4,000 bisection pairs and 100 epochs: weight 3:
  # 83.7 % (0.579); 10: 84.3 % (0.621, RMSE 0.058); 20: 84.8 % (0.660, 0.097); 30: 85.0 %
  # (RMSE 0.130); weight 10 with a 4 x 128 regressor: 84.2 % (0.624, 0.063). The phase's
  # first epoch lifts the regressor's RMSE on the stable validation points from 0.017 to
  # 0.15-0.17, and it falls back slowly: with 8,000 pairs (data above), 100 epochs: 86.5 %
  # (0.662, RMSE 0.073, shipped); 300 epochs win the fit back (RMSE 0.058, and at 0.677 the
  # first grad r . f >= 0 on a 1201^2 grid, ~89 % of the DOA below it), but there the proof
  # does not close near {r = c0} at --c0-fraction 0.9 (not tried at other fractions).
  # L-BFGS off: with the PDE term it costs ~25 s a step here and did not help.
  pde_weight: 10.0
  lbfgs_steps: 0
  pde_finetune_epochs: 100
  pde_finetune_lr: 3.0e-4
evaluate:
  export: models/vdp_mu3
