# @package _global_
# Ablation (1): alpha with M fixed (M = 250; the paper's alpha = 20 / M = 0.08 is the middle).
# V = tanh(alpha I) on the same trajectories, so alpha only rescales the labels; each alpha
# still generates its own data (the data key includes alpha).
# Sweep (one MLflow experiment, ablation_alpha):
#   .venv/bin/python -m zubov_exp -m +experiment=ablation_alpha zubov.alpha=0.02,0.04,0.08,0.16,0.32
# Expected time on 2 busy CPU cores: ~6 min alone, ~12 min beside another training run
# (5 members x [~30 s data + <= 30 s training + ~10 s start-up]).
# Base: the paper's recipe (ne39_recipe: one regressor, MSE) with ne39's angle-difference
# input (network trig) and a short trainer; validation 2,000 trajectories, training 3,000.
defaults:
  - ne39_recipe
  - override /network: trig
  - override /trainer: ablation

name: abl_alpha_${zubov.alpha}
stages: [generate, train, evaluate]
zubov:
  M: 250.0
  alpha: 0.08
data:
  n_traj: 2000         # validation trajectories (4 points along each stable one)
  n_traj_train: 3000
  k: 4
model:
  kind: regressor      # one network for V, as in the paper
evaluate:
  export: null         # never overwrite models/ne39
tracking:
  experiment: ablation_alpha
