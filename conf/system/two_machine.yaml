# Two-machine power system (LyZNet's example and domain): rotor angle x1
# relative to the equilibrium's, speed x2; the stable equilibrium at the origin, the saddle
# (x1, x2) = (pi/3, 0) and its stable manifold, the DOA's boundary, which leaves the box.
_target_: zubov_exp.systems.ExpressionSystem
name: two_machine
source: "LyZNet two-machine power system, f = [x2, -0.5 x2 - (sin(x1 + pi/3) - sin(pi/3))]"
states: [x1, x2]
params: {damping: 0.5}
f: ["x2", "-damping*x2 - (sin(x1 + pi/3) - sin(pi/3))"]
equilibrium: [0.0, 0.0]
region: {low: [-2.0, -3.0], high: [3.0, 1.5]}
W: quadratic
