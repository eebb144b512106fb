# @package _global_
# ne39_transient with the generator buses 30-39 left out of the fault-on data (faults at the
# load buses 1-29 only): the no-trip CCT cases of ne39_cct are then faults at locations the
# model has never seen (a hold-out by fault location; ne39_cct_holdout measures it).
defaults:
  - ne39_transient

name: ne39_transient_holdout
data:
  fault_on:
    buses: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20, 21, 22,
            23, 24, 25, 26, 27, 28, 29]
    boundary_pairs: 11600  # a third of the 34,800 training states, as in ne39_transient
evaluate:
  export: models/ne39_transient_holdout
tracking:
  experiment: ne39_transient_holdout
