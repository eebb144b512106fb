# The paper's network (Section 5): 16 hidden layers x 40 tanh neurons, linear output,
# the raw state as input (normalised to [-1, 1] over the region box inside the network).
name: paper
depth: 16
width: 40
activation: tanh
residual: false
output: linear     # linear | sigmoid | clamp
input: state       # state | angle_diff | angle_trig (these two take the system's angle_indices)
angle_indices: null
dtype: float64     # float64 | float32
