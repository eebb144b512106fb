# Shallower and wider than the paper's 16 x 40 (the size ablation: 4 x 80 and 2 x 80 beat
# 16 x 40 on NE39 at 3,000 trajectories), on the symmetric angle_trig inputs.
name: trig_4x80
depth: 4
width: 80
activation: tanh
residual: false
output: linear
input: angle_trig
angle_indices: null   # the system's angle_indices (NE39: delta_1..delta_10 = 1, 3, ..., 19)
dtype: float64
