# The no-slip NE39 classifier (conf/experiment/ne39_noslip.yaml): 3 x 128 tanh on the symmetric
# angle_trig inputs, chosen over the 16 x 40 `trig` classifier in a one-off comparison on the
# first 12,000-trajectory no-slip training set (same data, same trainer; not a pipeline stage:
# the commit that added this file gives its numbers).
name: trig_3x128
depth: 3
width: 128
activation: tanh
residual: false
output: linear
input: angle_trig
angle_indices: null   # the system's angle_indices (NE39: delta_1..delta_10 = 1, 3, ..., 19)
dtype: float64
