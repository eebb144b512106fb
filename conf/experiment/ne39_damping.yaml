# @package _global_
# How the stable fraction of R depends on the damping D (the paper gives none).
# Sweep: python -m zubov_exp -m +experiment=ne39_damping system.D=50,75,100,110,125,150,200
defaults:
  - ne39_ivalues

name: ne39_D${system.D}
stages: [ivalues]
sampler:
  n: 2000
  seed: 1
tracking:
  experiment: ne39_damping
