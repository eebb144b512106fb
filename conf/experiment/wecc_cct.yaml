# @package _global_
# Critical clearing times of WECC faults (issue 24, item 2): the CCT study of ne39_cct on the
# 179-bus, 29-machine WECC case, with all three methods, and ANDES's own seconds per CCT beside
# them (from the wecc_andes_check stage's JSON; ANDES is not rerun here).
# - fault_cases: bolted faults at the eleven buses of paper_figures/metrics/wecc/andes_cct.json
#   cleared without a trip (ANDES has CCTs for six of them: 2, 31, 75, 160, 40, 170), and five
#   faults cleared by opening a branch at the bus (branches whose loss leaves the network in
#   one piece with a post-fault equilibrium);
# - t_range 0.01-1 s and tol 1 ms: those of the ANDES check (all its CCTs lie below 0.6 s);
# - model: models/wecc, the no-slip V_NN of the scaling study (trained on the box R only,
#   per machine +-1.5 rad/s and +-0.4 pi; the states at clearing leave it, and outside it
#   V_NN counts them unstable, so its CCTs err early).
# Table: paper_figures/metrics/wecc_cct/cct_cases.json, summary cct.json; figures
# paper_figures/wecc_cct_V.png and wecc_cct_bars.png. See src/zubov_exp/transient/study.py.
defaults:
  - override /system: wecc

name: wecc_cct
cct:
  model: models/wecc
  t_range: [0.01, 1.0]
  tol: 1.0e-3
  fault_cases: [2, 31, 75, 160, 40, 140, 170, 130, 90, 14, 50,
                [75, [75, 76]], [160, [160, 166]], [170, [170, 171]], [14, [14, 21]],
                [50, [50, 57]]]
  figure_cases: [31, 2, 40, [160, [160, 166]]]
  andes: paper_figures/metrics/wecc/andes_cct.json
stages: [cct]
tracking:
  experiment: wecc_cct
