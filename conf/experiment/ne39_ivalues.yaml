# @package _global_
# Algorithm 1 on the New England 39-bus system (Kang, Sun & Xu, Section 5): 6,000 uniform
# samples of R, M = 250, alpha = 0.08 (= 20 / M), delta_I = 1e-6 (the paper gives delta_I
# only for Example 1). Unstable samples slip poles and reach z = 250 after 45-130 s.
defaults:
  - override /system: ne39
  - override /sampler: uniform

name: ne39
stages: [topology, ivalues]
sampler:
  n: 6000
  seed: 0
zubov:
  M: 250.0
  alpha: 0.08
  delta_I: 1.0e-6
solver:
  t_max: 2000.0   # far past the slowest unstable sample (~130 s); a capped sample is V = 1
