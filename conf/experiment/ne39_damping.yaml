# @package _global_
# How the stable fraction of R depends on the damping D (the paper gives none).
# Sweep: python -m zubov_exp -m +experiment=ne39_damping   # the sweep: hydra.sweeper.params
defaults:
  - ne39_ivalues

name: ne39_D${system.D}
stages: [ivalues]
sampler:
  n: 2000
  seed: 1
tracking:
  experiment: ne39_damping
# The sweep's members (a command-line sweep of the same key replaces its values; the small
# profile thins it: zubov_exp.profile.ThinSweeps).
hydra:
  sweeper:
    params:
      system.D: "50,75,100,110,125,150,200"
