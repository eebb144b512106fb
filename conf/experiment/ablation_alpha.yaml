# @package _global_
# Ablation (1): alpha with M fixed (M = 250; the paper's alpha = 20 / M = 0.08 is the middle).
# V = tanh(alpha I) on the same trajectories, so alpha only rescales the labels; each alpha
# still generates its own data (the data key includes alpha).
# Sweep (one MLflow experiment, ablation_alpha):
#   .venv/bin/python -m zubov_exp -m +experiment=ablation_alpha   # the sweep: hydra.sweeper.params
# Expected time on 2 busy CPU cores: ~6 min alone, ~12 min beside another training run
# (5 members x [~30 s data + <= 30 s training + ~10 s start-up]).
# Base: ablation_base (the shared centre point).
defaults:
  - ablation_base

name: abl_alpha_${zubov.alpha}
tracking:
  experiment: ablation_alpha
# The sweep's members (a command-line sweep of the same key replaces its values; the small
# profile thins it: zubov_exp.profile.ThinSweeps).
hydra:
  sweeper:
    params:
      zubov.alpha: "0.02,0.04,0.08,0.16,0.32"
