# Our batched Dormand-Prince 5(4) in torch float64 (zubov_exp.solvers.batched).
name: batched
method: dopri5
rtol: 1.0e-8
atol: 1.0e-10
device: cpu        # "cuda" on a GPU machine
batch_size: null   # all rows of a shard at once
dT: 1.0            # chunk length of Algorithm 1 (the paper leaves it open)
t_max: 1.0e4       # time cap: a capped sample gets V = 1, never "stable"
x_max: 1.0e6       # divergence guard on |x - x_e|_inf
