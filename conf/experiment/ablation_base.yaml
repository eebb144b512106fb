# @package _global_
# The centre point shared by the four ablation sweeps (ablation_alpha, ablation_M, ablation_size,
# ablation_data extend it and change only their name, MLflow experiment and swept key).
# The paper's recipe (ne39_recipe: one regressor, MSE) with ne39's angle-difference input
# (network trig) and a short trainer; M = 250, alpha = 0.08, validation 2,000 trajectories,
# training 3,000 (4 points along each stable one).
defaults:
  - ne39_recipe
  - override /network: trig
  - override /trainer: ablation

name: abl_base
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
  experiment: ablations
# A sweep of an ablation first makes its base config's data set once (the size sweep's 16
# members all share it; the data sweep's share the validation set), then runs the members:
# side by side (hydra/launcher=joblib, as dvc.yaml does) they only read it.
hydra:
  callbacks:
    sweep:
      prepare: [generate]
