# @package _global_
# Example 1 of Kang, Sun & Xu: reversed van der Pol, N = 3,000 uniform samples on [-3, 3]^2
# (the paper does not state its box), delta_I = 1e-6, M = 200, alpha = 0.1 (= 20 / M).
defaults:
  - override /system: vdp
  - override /sampler: uniform

name: vdp
stages: [tanh, ivalues, levelcurves]
sampler:
  n: 3000
  seed: 0
zubov:
  M: 200.0
  alpha: 0.1
  delta_I: 1.0e-6
levelcurves:
  n: 201
  levels: [0.7, 0.8, 0.99]
