# Reversed van der Pol oscillator with mu = 3 (LyZNet's example and domain): the DOA is
# bounded by the unstable limit cycle, which reaches |x1| ~ 2.02 and |x2| ~ 5.06 (inside the box).
_target_: zubov_exp.systems.ExpressionSystem
name: vdp_mu3
source: "LyZNet reversed van der Pol, mu = 3: f = [-x2, x1 - 3 (1 - x1^2) x2]"
states: [x1, x2]
params: {mu: 3.0}
f: ["-x2", "x1 - mu*(1 - x1**2)*x2"]
equilibrium: [0.0, 0.0]
region: {low: [-3.0, -6.0], high: [3.0, 6.0]}
W: quadratic
