# @package _global_
# V_NN for transient stability (issue 12): the no-slip NE39 model (ne39_noslip: the same box
# data, networks and training) plus states along fault-on trajectories of bolted faults at
# every bus (data.fault_on, src/zubov_exp/data/fault_on.py), where the states at clearing
# of a CCT study lie: speeds up to ~10 rad/s above nominal, far outside the box R (+-1.5
# rad/s). Each fault's states come from 24 trajectories started from perturbed pre-fault
# states (0.3 rad/s, 0.03 rad per machine), none from the equilibrium itself, so the
# trajectories that ne39_cct judges are not in the data; the states carry noise around their
# trajectory. ne39_transient_holdout leaves the generator buses out altogether.
# See experiments/ne39_transient/README.md.
defaults:
  - ne39_noslip

name: ne39_transient
# The box part keeps the sizes and training of ne39_noslip before it grew 10x (issue 26):
# this recipe was built and measured with them.
data:
  n_traj_train: 48000
  boundary_pairs: 16000
  n_traj_calib: null   # as n_traj (ne39_noslip's 60,000 came later)
  fault_on:
    buses: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20, 21, 22,
            23, 24, 25, 26, 27, 28, 29, 30, 31, 32, 33, 34, 35, 36, 37, 38, 39]
    n_per_bus: 1200        # training: 46,800 states, each with k_train points along its trajectory
    n_per_bus_eval: 240    # validation and calibration: 9,360 states each
    boundary_pairs: 15600  # bisections between stable and unstable fault-on training states
    starts: 24
    start_omega: 0.3
    start_delta: 0.03
    clean_fraction: 0.0
trainer:
  max_epochs: 40
model:
  false_unstable_target: 0.015
  classifier_trainer:
    max_epochs: 60
evaluate:
  export: models/ne39_transient
tracking:
  experiment: ne39_transient
