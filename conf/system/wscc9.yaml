# WSCC 3-machine 9-bus system, classical model. ANDES's wscc9 case has no machine data usable
# for it, so, as ne39 joins pypower's network to machine data:
# - network, loads and dispatch: pypower case9 (the MATPOWER port), solved with runpf;
# - machines: the classical table of P. M. Anderson & A. A. Fouad, Power System Control and
#   Stability (1977; 2nd ed. 2003), Table 2.1 / Example 2.6: H in s and x'_d in pu, both on
#   the 100 MVA system base, in the order of case9's generator table (buses 1, 2, 3).
_target_: zubov_exp.systems.SwingGrid
name: wscc9
source: "WSCC 9-bus system: network from pypower case9, machines from Anderson & Fouad (1977)"
network: pypower:case9
machines:
  H: [23.64, 6.40, 3.01]
  xd: [0.0608, 0.1198, 0.1813]
  frequency: 60.0
# Anderson & Fouad's classical table gives no damping: without it the equilibrium is not
# asymptotically stable and Algorithm 1 cannot converge. D_missing = 0.5 1/s: D_i = 2 H_i * 0.5.
D: null
D_missing: 0.5
equilibrium: powerflow
stability: resync
