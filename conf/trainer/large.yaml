# For training sets of a few 10^5 points (ne39): larger batches and a shorter cosine
# schedule than the paper's, so that one network trains in about 5-8 min on one core.
name: large
optimizer: adam
lr: 2.0e-3
lr_min: 1.0e-5
weight_decay: 0.0
batch_size: 1024
max_epochs: 100
schedule: cosine
lbfgs_steps: 0
lbfgs_max_iter: 20
early_stopping_patience: 30
seed: 0
loss: mse
pde_weight: 0.0
pde_finetune_epochs: 0   # > 0: data loss first, then these epochs of data + PDE loss
pde_finetune_lr: 1.0e-4  # at this constant learning rate
log_every_n_steps: 50
accelerator: cpu
