# @package _global_
# Critical clearing times of NE39 faults (issue 12): a bolted fault at each generator bus
# 30-39 cleared without a trip, and six faults cleared by opening a branch at the bus; each
# CCT by time-domain simulation (scipy DOP853 + the no-slip COI criterion, the reference),
# by Algorithm 1 in the no-slip notion on whole grids of clearing times (one batch per
# level), and without a trip by V_NN along the fault-on trajectory (cct.model).
# Table: paper_figures/metrics/ne39_cct/cct_cases.json, summary cct.json; figures
# paper_figures/ne39_cct_V.png and ne39_cct_bars.png. See src/zubov_exp/transient/.
defaults:
  - override /system: ne39

# cct.tol (1 ms) and cct.t_range (0.01-2 s): the defaults of zubov_exp.config.CCTConfig, set
# there only. The V_NN model is the no-slip one trained also on fault-on states (its data:
# conf/experiment/ne39_transient.yaml): the CCT's criterion is no-slip, and the states at
# clearing lie far outside the box R of the plain no-slip model.
name: ne39_cct
cct:
  model: models/ne39_transient
stages: [cct]
tracking:
  experiment: ne39_cct
