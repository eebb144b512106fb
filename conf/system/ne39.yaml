# New England 10-machine 39-bus system, classical model (Kang, Sun & Xu, Section 5).
# Network and dispatch: pypower case39 (Athay, Podmore & Virmani 1979); H, x'_d: andes
# ieee39_full.xlsx, GENROU sheet, on a 1000 MVA machine base. See src/zubov_exp/systems/ne39.py.
_target_: zubov_exp.systems.ne39.NE39   # a SwingGrid of pypower:case39 (systems/grid.py)
# Damping D_i in pu power per pu speed, one value for all machines or a list of 10.
# The paper gives none; its data-set sizes imply ~92 % of R stable (5,523 of 6,000).
# Algorithm 1 (experiments/ne39/NOTES.md, M = 250): D = 100 -> 91.9 % of R stable (6,000 samples),
# D = 50 -> 55.7 %, D = 200 -> 99.4 %. The linearisation is stable for every D > 0.
D: 100.0
# "powerflow": delta0 = internal angles of the solved flow (a true equilibrium of the data);
# "paper": delta0 = the paper's quoted angles, Pm re-set so that they are an equilibrium.
equilibrium: powerflow
# What counts as stable: "resync" (the paper's: W = f'f/1000, a trajectory that slips a pole
# and resynchronises 2 pi away converges) or "no_slip" (stopped as unstable, V = 1, at the
# first pole slip: a COI-relative angle more than 2 pi from its equilibrium value;
# W = |J (x - x_e)|^2 / 1000). See the NE39 class docstring.
stability: resync
