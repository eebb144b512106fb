# A shallow tanh network for the 2-D van der Pol example (issue 11, item 3): 4 hidden layers x
# 64 tanh neurons on the raw state (normalised to [-1, 1] over the region box inside the
# network). Used for both halves of the vdp composite (classifier and regressor).
name: vdp_4x64
depth: 4
width: 64
activation: tanh
residual: false
output: linear
input: state
angle_indices: null
dtype: float64
