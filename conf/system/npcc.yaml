# NPCC 140-bus system (48 machines: 21 GENCLS and 27 GENROU), classical model. Case: ANDES
# 2.0.0 npcc/npcc.xlsx: network, dispatch and each machine's M, D and xd1 (a GENROU taken as
# classical from these three), converted to the 100 MVA system base; machines in the order
# of the case's generator numbering (the static generators' idx 1..48). See
# src/zubov_exp/systems/grid.py.
_target_: zubov_exp.systems.SwingGrid
name: npcc
source: "NPCC 140-bus system from andes npcc/npcc.xlsx (GENCLS and GENROU taken as classical)"
network: andes:npcc/npcc.xlsx
# The 27 GENROU machines have D = 0 (no asymptotic stability, so Algorithm 1 could not
# converge); they get D_i = 2 H_i * 0.5, the ratio D = M / 2 of the case's own GENCLS rows.
D: null
D_missing: 0.5
equilibrium: powerflow
stability: resync
