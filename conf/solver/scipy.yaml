# Reference: scipy solve_ivp, one sample at a time (zubov_exp.solvers.reference).
name: scipy
method: DOP853
rtol: 1.0e-12
atol: 1.0e-12
device: cpu
batch_size: null
dT: 1.0
t_max: 1.0e4
x_max: 1.0e6
