# A few epochs, for tests and smoke runs.
name: tiny
optimizer: adam
lr: 1.0e-2
lr_min: 0.0
weight_decay: 0.0
batch_size: 256
max_epochs: 5
schedule: cosine
lbfgs_steps: 2
lbfgs_max_iter: 5
early_stopping_patience: null
seed: 0
loss: mse
pde_weight: 0.0
pde_finetune_epochs: 0   # > 0: data loss first, then these epochs of data + PDE loss
pde_finetune_lr: 1.0e-4  # at this constant learning rate
log_every_n_steps: 10
accelerator: cpu
