# The compiled per-sample numba kernel (zubov_exp.solvers.kernel), CPU only, for systems with
# a numba right-hand side (System.numba_rhs); dop853 at SOLVERS["compiled"] (1e-8, 1e-10).
name: compiled
method: ${solver_default:compiled,method}
rtol: ${solver_default:compiled,rtol}
atol: ${solver_default:compiled,atol}
batch_size: null   # all rows of a shard at once
dT: 1.0            # chunk length of Algorithm 1 (the paper leaves it open)
t_max: 1.0e4       # time cap: a capped sample gets V = 1, never "stable"
x_max: 1.0e6       # divergence guard on |x - x_e|_inf
device: cpu
