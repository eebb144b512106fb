# @package _global_
# Ablation (2): M, with alpha = 20 / M (the paper's rule, zubov.alpha=null) and with alpha
# fixed at 0.08. The converged cluster of NE39 ends at I = 56.6 (paper_figures/metrics/ne39/
# ivalues.json), so M = 40 lies inside it (stable samples labelled V = 1) and M >= 60 in the gap.
# Sweep (one MLflow experiment, ablation_M; 5 x 2 = 10 members):
#   .venv/bin/python -m zubov_exp -m +experiment=ablation_M   # the sweep: hydra.sweeper.params
# Expected time on 2 busy CPU cores: ~12 min alone, ~20-25 min beside another training run
# (10 members x [~30 s data + <= 30 s training + ~10 s start-up]; larger M integrates the
# unstable samples a little longer).
# Base: ablation_base (the shared centre point).
defaults:
  - ablation_base

name: abl_M_${zubov.M}_alpha_${zubov.alpha}
zubov:
  alpha: null         # alpha = 20 / M (the paper's rule); the sweep adds 0.08
tracking:
  experiment: ablation_M
# The sweep's members (a command-line sweep of the same key replaces its values; the small
# profile thins it: zubov_exp.profile.ThinSweeps).
hydra:
  sweeper:
    params:
      zubov.M: "40,60,120,250,1000"
      zubov.alpha: "null,0.08"
