# The paper's 16 x 40 tanh network on symmetric inputs: speeds plus (sin, cos) of the angle
# differences to machine 10, so V_NN is invariant to the common angle shift and 2 pi periodic
# in every angle, as the true V is. For systems with angle_indices (NE39: the 10 rotor angles).
name: trig
depth: 16
width: 40
activation: tanh
residual: false
output: linear
input: angle_trig
angle_indices: null   # the system's angle_indices (NE39: delta_1..delta_10 = 1, 3, ..., 19)
dtype: float64
