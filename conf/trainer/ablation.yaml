# The paper's recipe (Adam 1e-3, cosine decay, batch 512, MSE) on a budget for the ablation
# sweeps: 150 epochs at most, early stopping after 20 without a better validation loss.
# A 16 x 40 network on ~14k training points (3,000 trajectories, k = 4) runs ~0.2 s per epoch
# on one core here, so one member trains in under ~30 s (see experiments/ablations/README.md).
name: ablation
optimizer: adam
lr: 1.0e-3
lr_min: 1.0e-5
weight_decay: 0.0
batch_size: 512
max_epochs: 150
schedule: cosine
lbfgs_steps: 0
lbfgs_max_iter: 20
early_stopping_patience: 20
seed: 0
loss: mse
pde_weight: 0.0
pde_finetune_epochs: 0   # > 0: data loss first, then these epochs of data + PDE loss
pde_finetune_lr: 1.0e-4  # at this constant learning rate
log_every_n_steps: 50
accelerator: cpu
