name: ne39_noslip
stages:
- topology
- ivalues
- generate
- train
- evaluate
system:
  _target_: zubov_exp.systems.ne39.NE39
  D: 100.0
  equilibrium: powerflow
  stability: no_slip
sampler:
  kind: uniform
  'n': 6000
  seed: 0
  low: null
  high: null
solver:
  name: auto
  method: dop853
  rtol: 1.0e-08
  atol: 1.0e-10
  device: cpu
  batch_size: null
  dT: 1.0
  t_max: 2000.0
  x_max: 1000000.0
  compile: false
zubov:
  M: 250.0
  alpha: 0.08
  delta_I: 1.0e-06
levelcurves:
  'n': 201
  levels:
  - 0.7
  - 0.8
  - 0.99
  boundary_margin: 0.02
data:
  n_traj: 6000
  n_traj_train: 480000
  n_traj_calib: 60000
  k: 4
  k_train: 4
  unstable_points_train: 0
  sampler: uniform
  train_seed: 100
  val_seed: 101
  test_seed: 102
  test: false
  calib_seed: 103
  calib: true
  record_n: 241
  record_t: 60.0
  boundary_pairs: 160000
  boundary_steps: 10
  boundary_pairs_max: null
  fault_on: null
  fault_on_per_bus_max: null
network:
  name: trig_4x80
  depth: 4
  width: 80
  activation: tanh
  residual: false
  output: linear
  input: angle_trig
  angle_indices:
  - 1
  - 3
  - 5
  - 7
  - 9
  - 11
  - 13
  - 15
  - 17
  - 19
  dtype: float64
model:
  kind: classifier_regressor
  false_stable_target: 0.005
  threshold: null
  classifier:
    name: trig_3x128
    depth: 3
    width: 128
    activation: tanh
    residual: false
    output: linear
    input: angle_trig
    angle_indices:
    - 1
    - 3
    - 5
    - 7
    - 9
    - 11
    - 13
    - 15
    - 17
    - 19
    dtype: float64
  classifier_trainer:
    name: large
    optimizer: adam
    lr: 0.002
    lr_min: 1.0e-05
    weight_decay: 0.0
    batch_size: 1024
    max_epochs: 30
    schedule: cosine
    lbfgs_steps: 0
    lbfgs_max_iter: 20
    early_stopping_patience: 30
    seed: 0
    loss: mse
    pde_weight: 0.0
    pde_finetune_epochs: 0
    pde_finetune_lr: 0.0001
    pde_normalize: false
    num_threads: 1
    log_every_n_steps: 50
    accelerator: cpu
  false_unstable_target: 0.019
trainer:
  name: large
  optimizer: adam
  lr: 0.002
  lr_min: 1.0e-05
  weight_decay: 0.0
  batch_size: 1024
  max_epochs: 6
  schedule: cosine
  lbfgs_steps: 0
  lbfgs_max_iter: 20
  early_stopping_patience: 30
  seed: 0
  loss: mse
  pde_weight: 0.0
  pde_finetune_epochs: 0
  pde_finetune_lr: 0.0001
  pde_normalize: false
  num_threads: 1
  log_every_n_steps: 50
  accelerator: cpu
evaluate:
  level: 0.99
  export: models/ne39_noslip
cct:
  tol: 0.001
  t_range:
  - 0.01
  - 2.0
  model: models/ne39_transient
  fault_cases:
  - - 30
    - null
  - - 31
    - null
  - - 32
    - null
  - - 33
    - null
  - - 34
    - null
  - - 35
    - null
  - - 36
    - null
  - - 37
    - null
  - - 38
    - null
  - - 39
    - null
  - - 16
    - - 16
      - 17
  - - 4
    - - 4
      - 14
  - - 21
    - - 21
      - 22
  - - 26
    - - 26
      - 29
  - - 15
    - - 15
      - 16
  - - 2
    - - 2
      - 3
  figure_cases:
  - - 31
    - null
  - - 34
    - null
  - - 38
    - null
  - - 16
    - - 16
      - 17
  cases: null
  curve_points: 40
  andes: null
tracking:
  enabled: true
  uri: null
  experiment: ne39_noslip
  run_name: null
executor:
  name: serial
  address: null
  n_workers: 2
  threads_per_worker: 1
  cluster: null
  jobs: 1
progress: true
profile: null
shard_size: 3000
objective: null
