# The no-slip NE39 classifier (conf/experiment/ne39_noslip.yaml): 3 x 128 tanh on the symmetric
# angle_trig inputs. On the 12,000-trajectory no-slip training set (same data, same trainer) it
# called 13.3 % of the validation set's unstable samples stable at 2 % false unstable, against
# 24.7 % for the 16 x 40 `trig` classifier (ROC AUC 0.984 against 0.965).
name: trig_3x128
depth: 3
width: 128
activation: tanh
residual: false
output: linear
input: angle_trig
angle_indices: null   # the system's angle_indices (NE39: delta_1..delta_10 = 1, 3, ..., 19)
dtype: float64
