# New England 39-bus system around the paper's quoted equilibrium
# delta0 = [-0.0335, 0.0470, 0.1586, 0.1641, 0.1114, 0.1726, 0.2220, 0.1243, 0.2723, -0.1726].
# That delta0 is not an equilibrium of the public data, so Pm_i := Pe_i(delta0) here
# (see experiments/ne39/NOTES.md). Everything else as in ne39.yaml.
_target_: zubov_exp.systems.ne39.NE39   # a SwingGrid of pypower:case39 (systems/grid.py)
D: 100.0     # damping, pu (the paper gives none; same choice as ne39.yaml)
equilibrium: paper
# What counts as stable: "resync" (the paper's: W = f'f/1000, a trajectory that slips a pole
# and resynchronises 2 pi away converges) or "no_slip" (stopped as unstable, V = 1, at the
# first pole slip: a COI-relative angle more than 2 pi from its equilibrium value;
# W = |J (x - x_e)|^2 / 1000). See the NE39 class docstring.
stability: resync
