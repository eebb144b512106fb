# The fastest path for the system and the batch (zubov_exp.solvers.zubov_values, solver="auto"):
# the compiled per-sample numba kernel (zubov_exp.solvers.kernel) on the CPU for a system with
# a numba right-hand side (System.numba_rhs: vdp, every 60 Hz grid, every system from
# equations), else (and with device: cuda) the batched torch integrator.
# Both run SOLVERS["auto"]: DOP853 8(5,3) at rtol 1e-8, atol 1e-10 (the same pair on both
# paths, so they agree to round-off; compile: true needs method: dopri5 or tsit5).
name: auto
method: ${solver_default:auto,method}
rtol: ${solver_default:auto,rtol}
atol: ${solver_default:auto,atol}
device: cpu        # "cuda": the batched torch integrator on the GPU
batch_size: null   # all rows of a shard at once
dT: 1.0            # chunk length of Algorithm 1 (the paper leaves it open)
t_max: 1.0e4       # time cap: a capped sample gets V = 1, never "stable"
x_max: 1.0e6       # divergence guard on |x - x_e|_inf
compile: false     # true: the torch.compile-d fused step of the batched path
