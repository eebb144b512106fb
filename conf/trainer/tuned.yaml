# Adam with a higher start and a longer cosine schedule, then full-batch L-BFGS
# (strong-Wolfe) keeping the best weights on the validation set. Not tuned at scale yet.
name: tuned
optimizer: adam
lr: 2.0e-3
lr_min: 1.0e-6
weight_decay: 0.0
batch_size: 512
max_epochs: 500
schedule: cosine
lbfgs_steps: 30
lbfgs_max_iter: 20
early_stopping_patience: 100
seed: 0
loss: mse
pde_weight: 0.0
pde_finetune_epochs: 0   # > 0: data loss first, then these epochs of data + PDE loss
pde_finetune_lr: 1.0e-4  # at this constant learning rate
log_every_n_steps: 50
accelerator: auto
