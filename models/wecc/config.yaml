name: wecc
study: scaling (python -m zubov_exp.studies.scaling)
system:
  _target_: zubov_exp.systems.SwingGrid
  name: wecc
  source: WECC 179-bus system from andes wecc/wecc_gencls.xlsx (GENCLS machines)
  network: andes:wecc/wecc_gencls.xlsx
  D: null
  D_missing: null
  equilibrium: powerflow
  stability: no_slip
zubov:
  M: 250.0
  alpha: 0.08
network:
  depth: 2
  width: 64
  input: angle_trig
data:
  n_traj_train: 3000
  k: 4
  train_seed: 2700
  n_traj_val: 1000
  val_seed: 2701
trainer:
  epochs: 60
  lr: 0.003
  batch_size: 256
  seed: 0
