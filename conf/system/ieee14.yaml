# IEEE 14-bus system (5 machines), classical model. Case: ANDES 2.0.0
# ieee14/ieee14_full.xlsx: network, dispatch and the GENROU machines' M, D and xd1, each taken
# as classical (their 100 MVA ratings are the system base). See src/zubov_exp/systems/grid.py.
_target_: zubov_exp.systems.SwingGrid
name: ieee14
source: "IEEE 14-bus system from andes ieee14/ieee14_full.xlsx (GENROU taken as classical)"
network: andes:ieee14/ieee14_full.xlsx
# The case's damping is zero (D = 0 for all machines): no asymptotic stability, so Algorithm 1
# could not converge. D_missing = 0.5 1/s: D_i = 2 H_i * 0.5 (as npcc's GENCLS, D = M / 2).
D: null
D_missing: 0.5
equilibrium: powerflow
stability: resync
