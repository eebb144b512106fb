# Kundur's two-area system (4 machines, 10 buses; Kundur, Power System Stability and Control,
# 1994, Example 12.6), classical model. Case: ANDES 2.0.0 kundur/kundur_full.xlsx: network,
# dispatch and the GENROU machines' M, D and xd1, each taken as classical (converted from the
# 900 MVA ratings to the 100 MVA system base). See src/zubov_exp/systems/grid.py.
_target_: zubov_exp.systems.SwingGrid
name: kundur
source: "Kundur two-area system from andes kundur/kundur_full.xlsx (GENROU taken as classical)"
network: andes:kundur/kundur_full.xlsx
# The case's damping is zero (D = 0 for all four machines; kundur_gencls.dyr has D = 0 too):
# without damping the equilibrium is only Lyapunov stable and Algorithm 1 cannot converge.
# D_missing = 0.5 1/s gives D_i = 2 H_i * 0.5 (speed deviations decay at 0.5/s), the ratio
# D = M / 2 of npcc's GENCLS machines. null: the case's own; D: a number or 4 values instead.
D: null
D_missing: 0.5
equilibrium: powerflow
# "resync" or "no_slip", as for ne39 (see the NE39 class docstring).
stability: resync
