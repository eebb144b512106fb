# New England 39-bus system around the paper's quoted equilibrium
# delta0 = [-0.0335, 0.0470, 0.1586, 0.1641, 0.1114, 0.1726, 0.2220, 0.1243, 0.2723, -0.1726].
# That delta0 is not an equilibrium of the public data, so Pm_i := Pe_i(delta0) here
# (see experiments/ne39/NOTES.md). Everything else as in ne39.yaml.
_target_: zubov_exp.systems.ne39.NE39
D: 100.0     # damping, pu (the paper gives none; same choice as ne39.yaml)
equilibrium: paper
