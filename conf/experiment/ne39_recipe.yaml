# @package _global_
# Algorithm 2 on NE39 exactly as the paper describes it: 6,000 trajectories per set, 4 extra
# points along each stable one, M = 250, alpha = 0.08, 16 hidden layers x 40 tanh, linear
# output, MSE loss (Adam + cosine decay: the paper names TensorFlow but no optimiser).
defaults:
  - ne39_ivalues
  - override /network: paper
  - override /trainer: paper

name: ne39_recipe
stages: [generate, train, evaluate]
data:
  n_traj: 6000
  k: 4
tracking:
  experiment: ne39_algorithm2
