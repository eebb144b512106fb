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
# region's boundary, so the certificate had no inner level to start from. L-BFGS: 6 outer steps
# (vdp_nn: 60), each ~50 s on the 100k training points here on the shared cores.
# Not yet certified: this model fits V to RMSE 0.013 (vdp's: 0.001), and the formal proof
# stops at c0, grad r . f < 0 not proven near {r = c0} (c0 = 2.1e-4 with the expression field's
# quadratic region, semi-axes 0.50 x 0.15; 1.6e-2 with vdp's hand-written field at mu = 3,
# 1.27 x 0.39): the regressor is not accurate enough near the equilibrium.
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
  lbfgs_steps: 6
evaluate:
  export: models/vdp_mu3
