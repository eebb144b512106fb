# @package _global_
# Ablation (3): network size, depth x width grid around the paper's 16 x 40, on one data set
# (M = 250, alpha = 0.08; all 16 members share the generated data).
# Sweep (one MLflow experiment, ablation_size; 4 x 4 = 16 members):
#   .venv/bin/python -m zubov_exp -m +experiment=ablation_size   # the sweep: hydra.sweeper.params
# Expected time on 2 busy CPU cores: ~8 min alone, ~15 min beside another training run
# (data once ~30 s; training scales with depth x width^2, the 16 x 80 member is the longest,
# ~1.5 min; ~10 s start-up per member).
# Base: ablation_base (the shared centre point).
defaults:
  - ablation_base

name: abl_size_d${network.depth}_w${network.width}
tracking:
  experiment: ablation_size
# The sweep's members (a command-line sweep of the same key replaces its values; the small
# profile thins it: zubov_exp.profile.ThinSweeps).
hydra:
  sweeper:
    params:
      network.depth: "2,4,8,16"
      network.width: "10,20,40,80"
