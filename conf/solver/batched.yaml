# Our batched Dormand-Prince 5(4) in torch float64 (zubov_exp.solvers.batched); method and
# tolerances are the solver's defaults (zubov_exp.solvers.choices.SOLVERS: dopri5, 1e-8, 1e-10).
name: batched
method: ${solver_default:batched,method}
rtol: ${solver_default:batched,rtol}
atol: ${solver_default:batched,atol}
device: cpu        # "cuda" on a GPU machine
batch_size: null   # all rows of a shard at once
dT: 1.0            # chunk length of Algorithm 1 (the paper leaves it open)
t_max: 1.0e4       # time cap: a capped sample gets V = 1, never "stable"
x_max: 1.0e6       # divergence guard on |x - x_e|_inf
compile: false     # true: the torch.compile-d fused step (faster; equal up to round-off)
