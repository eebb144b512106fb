# A shallower, wider residual alternative: 6 x 128 SiLU, h <- h + silu(W h + b) from layer 2
# on (85k parameters on 20 inputs, vs 25k for the paper's net). Smooth activation, so the
# PDE-residual term (trainer.pde_weight) has well-defined gradients.
name: wide
depth: 6
width: 128
activation: silu
residual: true
output: linear
input: state
angle_indices: null
dtype: float64
