# The paper's setting as far as it is stated (MSE loss; TensorFlow, optimiser unstated):
# Adam 1e-3 with cosine decay per epoch, batch 512, 300 epochs, no L-BFGS.
name: paper
optimizer: adam
lr: 1.0e-3
lr_min: 0.0
weight_decay: 0.0
batch_size: 512
max_epochs: 300
schedule: cosine
lbfgs_steps: 0
lbfgs_max_iter: 20
early_stopping_patience: 50
seed: 0
loss: mse
pde_weight: 0.0
pde_finetune_epochs: 0   # > 0: data loss first, then these epochs of data + PDE loss
pde_finetune_lr: 1.0e-4  # at this constant learning rate
log_every_n_steps: 50
accelerator: cpu     # cpu | gpu | auto (gpu/auto fall back to the CPU without CUDA)
