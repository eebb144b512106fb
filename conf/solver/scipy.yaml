# Reference: scipy solve_ivp, one sample at a time (zubov_exp.solvers.reference); method and
# tolerances are the solver's defaults (zubov_exp.solvers.choices.SOLVERS: DOP853, 1e-12, 1e-12).
name: scipy
method: ${solver_default:scipy,method}
rtol: ${solver_default:scipy,rtol}
atol: ${solver_default:scipy,atol}
batch_size: null
dT: 1.0
t_max: 1.0e4
x_max: 1.0e6
