# @package _global_
# Algorithm 2 on Example 1: the paper's recipe (16 x 40 tanh, MSE) on van der Pol data,
# level curves of V_NN beside those of Algorithm 1.
defaults:
  - vdp
  - override /network: paper
  - override /trainer: paper

name: vdp
stages: [generate, train, evaluate]
data:
  n_traj: 3000
  k: 4
  record_t: 40.0
evaluate:
  export: models/vdp
