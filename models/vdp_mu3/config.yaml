name: vdp_mu3
stages:
- generate
- train
- evaluate
system:
  _target_: zubov_exp.systems.ExpressionSystem
  name: vdp_mu3
  source: 'LyZNet reversed van der Pol, mu = 3: f = [-x2, x1 - 3 (1 - x1^2) x2]'
  states:
  - x1
  - x2
  params:
    mu: 3.0
  f:
  - -x2
  - x1 - mu*(1 - x1**2)*x2
  equilibrium:
  - 0.0
  - 0.0
  region:
    low:
    - -3.0
    - -6.0
    high:
    - 3.0
    - 6.0
  W: quadratic
sampler:
  kind: uniform
  'n': 3000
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
  t_max: 10000.0
  x_max: 1000000.0
  compile: false
zubov:
  M: 200.0
  alpha: 0.1
  delta_I: 1.0e-06
levelcurves:
  'n': 201
  levels:
  - 0.7
  - 0.8
  - 0.99
  boundary_margin: 0.02
data:
  n_traj: 3000
  n_traj_train: 20000
  n_traj_calib: null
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
  record_t: 40.0
  boundary_pairs: 8000
  boundary_steps: 12
  boundary_pairs_max: null
  fault_on: null
  fault_on_per_bus_max: null
network:
  name: vdp_4x64
  depth: 4
  width: 64
  activation: tanh
  residual: false
  output: linear
  input: state
  angle_indices: null
  dtype: float64
model:
  kind: classifier_regressor
  false_stable_target: 0.002
  threshold: null
  classifier:
    name: vdp_4x64
    depth: 4
    width: 64
    activation: tanh
    residual: false
    output: linear
    input: state
    angle_indices: null
    dtype: float64
  classifier_trainer:
    name: large
    optimizer: adam
    lr: 0.002
    lr_min: 1.0e-05
    weight_decay: 0.0
    batch_size: 1024
    max_epochs: 150
    schedule: cosine
    lbfgs_steps: 0
    lbfgs_max_iter: 20
    early_stopping_patience: 40
    seed: 0
    loss: mse
    pde_weight: 0.0
    pde_finetune_epochs: 0
    pde_finetune_lr: 0.0001
    num_threads: 1
    log_every_n_steps: 50
    accelerator: cpu
  false_unstable_target: null
trainer:
  name: large
  optimizer: adam
  lr: 0.002
  lr_min: 1.0e-05
  weight_decay: 0.0
  batch_size: 1024
  max_epochs: 150
  schedule: cosine
  lbfgs_steps: 0
  lbfgs_max_iter: 20
  early_stopping_patience: 40
  seed: 0
  loss: mse
  pde_weight: 10.0
  pde_finetune_epochs: 100
  pde_finetune_lr: 0.0003
  num_threads: 1
  log_every_n_steps: 50
  accelerator: cpu
evaluate:
  level: 0.99
  export: models/vdp_mu3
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
  experiment: null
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
