# @package _global_
# The no-trip cases of ne39_cct (faults at the generator buses 30-39) with the hold-out model
# models/ne39_transient_holdout, whose data holds no fault at a generator bus: how well the
# V_NN CCT carries over to fault locations it has not seen (issue 12; compare ne39_cct).
defaults:
  - ne39_cct

name: ne39_cct_holdout
cct:
  model: models/ne39_transient_holdout
  cases: 10                # the generator-bus faults, no trip (the cases nn can judge)
tracking:
  experiment: ne39_cct_holdout
