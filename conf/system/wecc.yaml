# WECC 179-bus system (29 machines), classical model. Case: ANDES 2.0.0 wecc/wecc_gencls.xlsx:
# network, dispatch and the GENCLS machines' M, D (4 pu on the machine rating) and xd1,
# converted to the 100 MVA system base. ANDES's time-domain simulation of this case is the
# independent check of its CCTs (src/zubov_exp/studies/andes_check.py). See
# src/zubov_exp/systems/grid.py.
_target_: zubov_exp.systems.SwingGrid
name: wecc
source: "WECC 179-bus system from andes wecc/wecc_gencls.xlsx (GENCLS machines)"
network: andes:wecc/wecc_gencls.xlsx
D: null          # the case's own damping (every machine has D > 0)
D_missing: null
equilibrium: powerflow
stability: resync
