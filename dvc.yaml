# DVC pipeline: every figure and metrics file in paper_figures/ and the exported models.
#
#   .venv/bin/dvc repro            # all stages that are out of date (66 min from a fresh clone on 2 CPU cores, measured)
#   .venv/bin/dvc repro vdp        # one stage; `dvc dag` shows the graph
#
# Commands call .venv/bin/python explicitly: DVC runs `cmd` in a shell with the caller's PATH
# (checked: `.venv/bin/dvc repro` does not put .venv/bin on it), so this works with or
# without an activated venv. The Hydra configs are composed by the app, not by DVC (DVC
# composes them only under `dvc exp run`), so every conf file a stage composes is declared
# here as a params file (whole file: any value change reruns the stage, comments do not).
# Outputs are committed to git (cache: false); fixed paths only (hydra.run.dir is fixed in
# conf/config.yaml, long computations resume from outputs/, which is not tracked).
# Code deps: each stage lists exactly the files of src/zubov_exp its commands can run (the
# import closure of its entry module, of the app stages its config selects and of its system
# class; tests/test_dvc.py checks it, `python tests/test_dvc.py` rewrites those lists), so a
# change stales only the stages that run the changed file. Data sets under outputs/ are no
# deps (a fresh clone has none): a stage reading another's data depends on the metrics file
# that names it (paper_figures/metrics/ne39/generate.json).
# Run times: experiments/ablations/README.md and the comments below (2 CPU cores).
stages:

  # Example 1 (reversed van der Pol), Algorithm 1: tanh, I-value plot, level curves.
  # < 1 min (3,000 samples + a 201 x 201 grid, ~1e-4 s per point).
  vdp:
    cmd: .venv/bin/python -m zubov_exp +experiment=vdp paths.publish=true
    deps:
      - src/zubov_exp/__init__.py
      - src/zubov_exp/__main__.py
      - src/zubov_exp/analysis.py
      - src/zubov_exp/app
      - src/zubov_exp/checks.py
      - src/zubov_exp/config.py
      - src/zubov_exp/data
      - src/zubov_exp/errors.py
      - src/zubov_exp/executors.py
      - src/zubov_exp/interrupts.py
      - src/zubov_exp/keys.py
      - src/zubov_exp/models
      - src/zubov_exp/paths.py
      - src/zubov_exp/plotting
      - src/zubov_exp/point_kinds.py
      - src/zubov_exp/profile.py
      - src/zubov_exp/samplers.py
      - src/zubov_exp/solvers
      - src/zubov_exp/sweeps.py
      - src/zubov_exp/systems
      - src/zubov_exp/tracking.py
    params:
      - conf/config.yaml:
      - conf/experiment/vdp.yaml:
      - conf/system/vdp.yaml:
      - conf/sampler/uniform.yaml:
      - conf/solver/auto.yaml:
    outs:
      - paper_figures/tanh.png:
          cache: false
      - paper_figures/vdp_ivalues.png:
          cache: false
      - paper_figures/vdp_levelcurves.png:
          cache: false
      - paper_figures/metrics/vdp/tanh.json:
          cache: false
      - paper_figures/metrics/vdp/ivalues.json:
          cache: false
      - paper_figures/metrics/vdp/levelcurves.json:
          cache: false

  # Example 1, Algorithm 2 (16 x 40 tanh, MSE); shares paper_figures/metrics/vdp/ with
  # stage vdp (name: vdp), file by file. ~1-2 min (~8k training points, <= 300 epochs).
  vdp_nn:
    cmd: .venv/bin/python -m zubov_exp +experiment=vdp_nn paths.publish=true
    deps:
      - src/zubov_exp/__init__.py
      - src/zubov_exp/__main__.py
      - src/zubov_exp/analysis.py
      - src/zubov_exp/app
      - src/zubov_exp/checks.py
      - src/zubov_exp/config.py
      - src/zubov_exp/data
      - src/zubov_exp/errors.py
      - src/zubov_exp/executors.py
      - src/zubov_exp/interrupts.py
      - src/zubov_exp/keys.py
      - src/zubov_exp/metrics
      - src/zubov_exp/models
      - src/zubov_exp/paths.py
      - src/zubov_exp/plotting
      - src/zubov_exp/point_kinds.py
      - src/zubov_exp/profile.py
      - src/zubov_exp/samplers.py
      - src/zubov_exp/solvers
      - src/zubov_exp/sweeps.py
      - src/zubov_exp/systems
      - src/zubov_exp/tracking.py
    params:
      - conf/config.yaml:
      - conf/experiment/vdp_nn.yaml:
      - conf/experiment/vdp.yaml:
      - conf/system/vdp.yaml:
      - conf/sampler/uniform.yaml:
      - conf/solver/auto.yaml:
      - conf/network/vdp_4x64.yaml:
      - conf/trainer/large.yaml:
    outs:
      - paper_figures/vdp_V_histogram.png:
          cache: false
      - paper_figures/vdp_learning_curves.png:
          cache: false
      - paper_figures/vdp_learning_curves_classifier.png:
          cache: false
      - paper_figures/vdp_network.png:
          cache: false
      - paper_figures/vdp_error_hist_box.png:
          cache: false
      - paper_figures/vdp_levelcurves_nn.png:
          cache: false
      - models/vdp:
          cache: false
      - paper_figures/metrics/vdp/generate.json:
          cache: false
      - paper_figures/metrics/vdp/train.json:
          cache: false
      - paper_figures/metrics/vdp/evaluate.json:
          cache: false

  # NE39, Algorithm 1: one-line diagram and I-value plot (6,000 samples, M = 250).
  # ~2-3 min (~0.02 s per sample).
  ne39_ivalues:
    cmd: .venv/bin/python -m zubov_exp +experiment=ne39_ivalues paths.publish=true
    deps:
      - src/zubov_exp/__init__.py
      - src/zubov_exp/__main__.py
      - src/zubov_exp/analysis.py
      - src/zubov_exp/app
      - src/zubov_exp/checks.py
      - src/zubov_exp/config.py
      - src/zubov_exp/data
      - src/zubov_exp/errors.py
      - src/zubov_exp/executors.py
      - src/zubov_exp/interrupts.py
      - src/zubov_exp/keys.py
      - src/zubov_exp/models
      - src/zubov_exp/paths.py
      - src/zubov_exp/plotting
      - src/zubov_exp/point_kinds.py
      - src/zubov_exp/profile.py
      - src/zubov_exp/samplers.py
      - src/zubov_exp/solvers
      - src/zubov_exp/sweeps.py
      - src/zubov_exp/systems
      - src/zubov_exp/tracking.py
    params:
      - conf/config.yaml:
      - conf/experiment/ne39_ivalues.yaml:
      - conf/system/ne39.yaml:
      - conf/sampler/uniform.yaml:
      - conf/solver/auto.yaml:
    outs:
      - paper_figures/ne39_topology.png:
          cache: false
      - paper_figures/ne39_ivalues.png:
          cache: false
      - paper_figures/metrics/ne39/topology.json:
          cache: false
      - paper_figures/metrics/ne39/ivalues.json:
          cache: false

  # Stable fraction of R against the damping D: a Hydra multirun (one MLflow
  # experiment, ne39_damping), then the summary. ~40 s on the kernel (7 x 2,000 samples,
  # 0.0009-0.003 s each, 2026-12-25).
  ne39_damping:
    cmd:
      - .venv/bin/python -m zubov_exp -m +experiment=ne39_damping paths.publish=true
      - .venv/bin/python -m zubov_exp.studies.summarize_damping
    deps:
      - src/zubov_exp/__init__.py
      - src/zubov_exp/__main__.py
      - src/zubov_exp/analysis.py
      - src/zubov_exp/app
      - src/zubov_exp/checks.py
      - src/zubov_exp/config.py
      - src/zubov_exp/data
      - src/zubov_exp/errors.py
      - src/zubov_exp/executors.py
      - src/zubov_exp/interrupts.py
      - src/zubov_exp/keys.py
      - src/zubov_exp/models
      - src/zubov_exp/paths.py
      - src/zubov_exp/plotting
      - src/zubov_exp/point_kinds.py
      - src/zubov_exp/profile.py
      - src/zubov_exp/samplers.py
      - src/zubov_exp/solvers
      - src/zubov_exp/studies
      - src/zubov_exp/sweeps.py
      - src/zubov_exp/systems
      - src/zubov_exp/tracking.py
    params:
      - conf/config.yaml:
      - conf/experiment/ne39_damping.yaml:
      - conf/experiment/ne39_ivalues.yaml:
      - conf/system/ne39.yaml:
      - conf/sampler/uniform.yaml:
      - conf/solver/auto.yaml:
    outs:
      - paper_figures/ne39_stable_fraction_vs_D.png:
          cache: false
      - paper_figures/ne39_D50_ivalues.png:
          cache: false
      - paper_figures/ne39_D75_ivalues.png:
          cache: false
      - paper_figures/ne39_D100_ivalues.png:
          cache: false
      - paper_figures/ne39_D110_ivalues.png:
          cache: false
      - paper_figures/ne39_D125_ivalues.png:
          cache: false
      - paper_figures/ne39_D150_ivalues.png:
          cache: false
      - paper_figures/ne39_D200_ivalues.png:
          cache: false
      - paper_figures/metrics/ne39_damping.json:
          cache: false
      - paper_figures/metrics/ne39_D50:
          cache: false
      - paper_figures/metrics/ne39_D75:
          cache: false
      - paper_figures/metrics/ne39_D100:
          cache: false
      - paper_figures/metrics/ne39_D110:
          cache: false
      - paper_figures/metrics/ne39_D125:
          cache: false
      - paper_figures/metrics/ne39_D150:
          cache: false
      - paper_figures/metrics/ne39_D200:
          cache: false

  # NE39, Algorithm 2 exactly as the paper describes it (6,000 trajectories per set,
  # 16 x 40 tanh on the state). ~3-5 min (data ~70 s, training ~45-120 s).
  ne39_recipe:
    cmd: .venv/bin/python -m zubov_exp +experiment=ne39_recipe paths.publish=true
    deps:
      - src/zubov_exp/__init__.py
      - src/zubov_exp/__main__.py
      - src/zubov_exp/analysis.py
      - src/zubov_exp/app
      - src/zubov_exp/checks.py
      - src/zubov_exp/config.py
      - src/zubov_exp/data
      - src/zubov_exp/errors.py
      - src/zubov_exp/executors.py
      - src/zubov_exp/interrupts.py
      - src/zubov_exp/keys.py
      - src/zubov_exp/metrics
      - src/zubov_exp/models
      - src/zubov_exp/paths.py
      - src/zubov_exp/plotting
      - src/zubov_exp/point_kinds.py
      - src/zubov_exp/profile.py
      - src/zubov_exp/samplers.py
      - src/zubov_exp/solvers
      - src/zubov_exp/sweeps.py
      - src/zubov_exp/systems
      - src/zubov_exp/tracking.py
    params:
      - conf/config.yaml:
      - conf/experiment/ne39_recipe.yaml:
      - conf/experiment/ne39_ivalues.yaml:
      - conf/system/ne39.yaml:
      - conf/sampler/uniform.yaml:
      - conf/solver/auto.yaml:
      - conf/network/paper.yaml:
      - conf/trainer/paper.yaml:
    outs:
      - paper_figures/ne39_recipe_V_histogram.png:
          cache: false
      - paper_figures/ne39_recipe_learning_curves.png:
          cache: false
      - paper_figures/ne39_recipe_network.png:
          cache: false
      - paper_figures/ne39_recipe_error_hist_box.png:
          cache: false
      - paper_figures/metrics/ne39_recipe/generate.json:
          cache: false
      - paper_figures/metrics/ne39_recipe/train.json:
          cache: false
      - paper_figures/metrics/ne39_recipe/evaluate.json:
          cache: false

  # NE39, Algorithm 2, the project's setting (conf/experiment/ne39.yaml: 30,000 training
  # trajectories x 8 points, boundary bisection points, a classifier beside the regressor,
  # 4 x 80 tanh regressor and 16 x 40 tanh classifier on angle-difference features).
  # Topology and I-values: stage ne39_ivalues. ~25 min (data ~4 min + bisection ~8 min, two networks).
  # tests/test_dvc.py checks these outs against ne39.yaml (model.kind adds a figure).
  ne39:
    cmd: .venv/bin/python -m zubov_exp +experiment=ne39 paths.publish=true 'stages=[generate,train,evaluate]'
    deps:
      - src/zubov_exp/__init__.py
      - src/zubov_exp/__main__.py
      - src/zubov_exp/analysis.py
      - src/zubov_exp/app
      - src/zubov_exp/checks.py
      - src/zubov_exp/config.py
      - src/zubov_exp/data
      - src/zubov_exp/errors.py
      - src/zubov_exp/executors.py
      - src/zubov_exp/interrupts.py
      - src/zubov_exp/keys.py
      - src/zubov_exp/metrics
      - src/zubov_exp/models
      - src/zubov_exp/paths.py
      - src/zubov_exp/plotting
      - src/zubov_exp/point_kinds.py
      - src/zubov_exp/profile.py
      - src/zubov_exp/samplers.py
      - src/zubov_exp/solvers
      - src/zubov_exp/sweeps.py
      - src/zubov_exp/systems
      - src/zubov_exp/tracking.py
    params:
      - conf/config.yaml:
      - conf/experiment/ne39.yaml:
      - conf/experiment/ne39_ivalues.yaml:
      - conf/system/ne39.yaml:
      - conf/sampler/uniform.yaml:
      - conf/solver/auto.yaml:
      - conf/network/trig_4x80.yaml:
      - conf/network/trig.yaml:
      - conf/trainer/large.yaml:
    outs:
      - paper_figures/ne39_V_histogram.png:
          cache: false
      - paper_figures/ne39_learning_curves.png:
          cache: false
      - paper_figures/ne39_learning_curves_classifier.png:
          cache: false
      - paper_figures/ne39_network.png:
          cache: false
      - paper_figures/ne39_error_hist_box.png:
          cache: false
      - models/ne39:
          cache: false
      - paper_figures/metrics/ne39/generate.json:
          cache: false
      - paper_figures/metrics/ne39/train.json:
          cache: false
      - paper_figures/metrics/ne39/evaluate.json:
          cache: false

  # NE39 in the no-slip stability notion (conf/experiment/ne39_noslip.yaml, issue 11): a pole
  # slip is instability; 48,000 training trajectories x 4 points + 16,000 boundary pairs, a
  # 3 x 128 classifier whose threshold leaves 1.5 % of the calibration set's stable samples
  # called unstable, the 4 x 80 regressor. ~30 min on one core (data ~12 min, two networks).
  ne39_noslip:
    cmd: .venv/bin/python -m zubov_exp +experiment=ne39_noslip paths.publish=true 'stages=[generate,train,evaluate]'
    deps:
      - src/zubov_exp/__init__.py
      - src/zubov_exp/__main__.py
      - src/zubov_exp/analysis.py
      - src/zubov_exp/app
      - src/zubov_exp/checks.py
      - src/zubov_exp/config.py
      - src/zubov_exp/data
      - src/zubov_exp/errors.py
      - src/zubov_exp/executors.py
      - src/zubov_exp/interrupts.py
      - src/zubov_exp/keys.py
      - src/zubov_exp/metrics
      - src/zubov_exp/models
      - src/zubov_exp/paths.py
      - src/zubov_exp/plotting
      - src/zubov_exp/point_kinds.py
      - src/zubov_exp/profile.py
      - src/zubov_exp/samplers.py
      - src/zubov_exp/solvers
      - src/zubov_exp/sweeps.py
      - src/zubov_exp/systems
      - src/zubov_exp/tracking.py
    params:
      - conf/config.yaml:
      - conf/experiment/ne39_noslip.yaml:
      - conf/experiment/ne39.yaml:
      - conf/experiment/ne39_ivalues.yaml:
      - conf/system/ne39.yaml:
      - conf/sampler/uniform.yaml:
      - conf/solver/auto.yaml:
      - conf/network/trig_4x80.yaml:
      - conf/network/trig_3x128.yaml:
      - conf/trainer/large.yaml:
    outs:
      - paper_figures/ne39_noslip_V_histogram.png:
          cache: false
      - paper_figures/ne39_noslip_learning_curves.png:
          cache: false
      - paper_figures/ne39_noslip_learning_curves_classifier.png:
          cache: false
      - paper_figures/ne39_noslip_network.png:
          cache: false
      - paper_figures/ne39_noslip_error_hist_box.png:
          cache: false
      - models/ne39_noslip:
          cache: false
      - paper_figures/metrics/ne39_noslip/generate.json:
          cache: false
      - paper_figures/metrics/ne39_noslip/train.json:
          cache: false
      - paper_figures/metrics/ne39_noslip/evaluate.json:
          cache: false

  # V_NN for transient stability (issue 12): the no-slip model's data and networks plus states
  # along fault-on trajectories of faults at every bus, started from perturbed pre-fault
  # states (not the trajectories ne39_cct judges; conf/experiment/ne39_transient.yaml).
  ne39_transient:
    cmd: .venv/bin/python -m zubov_exp +experiment=ne39_transient paths.publish=true 'stages=[generate,generate_fault_on,train,evaluate]'
    deps:
      - src/zubov_exp/__init__.py
      - src/zubov_exp/__main__.py
      - src/zubov_exp/analysis.py
      - src/zubov_exp/app
      - src/zubov_exp/checks.py
      - src/zubov_exp/config.py
      - src/zubov_exp/data
      - src/zubov_exp/errors.py
      - src/zubov_exp/executors.py
      - src/zubov_exp/interrupts.py
      - src/zubov_exp/keys.py
      - src/zubov_exp/metrics
      - src/zubov_exp/models
      - src/zubov_exp/paths.py
      - src/zubov_exp/plotting
      - src/zubov_exp/point_kinds.py
      - src/zubov_exp/profile.py
      - src/zubov_exp/samplers.py
      - src/zubov_exp/solvers
      - src/zubov_exp/sweeps.py
      - src/zubov_exp/systems
      - src/zubov_exp/tracking.py
    params:
      - conf/config.yaml:
      - conf/experiment/ne39_transient.yaml:
      - conf/experiment/ne39_noslip.yaml:
      - conf/experiment/ne39.yaml:
      - conf/experiment/ne39_ivalues.yaml:
      - conf/system/ne39.yaml:
      - conf/sampler/uniform.yaml:
      - conf/solver/auto.yaml:
      - conf/network/trig_4x80.yaml:
      - conf/network/trig_3x128.yaml:
      - conf/trainer/large.yaml:
    outs:
      - paper_figures/ne39_transient_V_histogram.png:
          cache: false
      - paper_figures/ne39_transient_learning_curves.png:
          cache: false
      - paper_figures/ne39_transient_learning_curves_classifier.png:
          cache: false
      - paper_figures/ne39_transient_network.png:
          cache: false
      - paper_figures/ne39_transient_error_hist_box.png:
          cache: false
      - models/ne39_transient:
          cache: false
      - paper_figures/metrics/ne39_transient/generate.json:
          cache: false
      - paper_figures/metrics/ne39_transient/generate_fault_on.json:
          cache: false
      - paper_figures/metrics/ne39_transient/train.json:
          cache: false
      - paper_figures/metrics/ne39_transient/evaluate.json:
          cache: false

  # The same with the generator buses left out of the fault-on data (a hold-out by fault
  # location for the CCT study ne39_cct_holdout).
  ne39_transient_holdout:
    cmd: .venv/bin/python -m zubov_exp +experiment=ne39_transient_holdout paths.publish=true 'stages=[generate,generate_fault_on,train,evaluate]'
    deps:
      - src/zubov_exp/__init__.py
      - src/zubov_exp/__main__.py
      - src/zubov_exp/analysis.py
      - src/zubov_exp/app
      - src/zubov_exp/checks.py
      - src/zubov_exp/config.py
      - src/zubov_exp/data
      - src/zubov_exp/errors.py
      - src/zubov_exp/executors.py
      - src/zubov_exp/interrupts.py
      - src/zubov_exp/keys.py
      - src/zubov_exp/metrics
      - src/zubov_exp/models
      - src/zubov_exp/paths.py
      - src/zubov_exp/plotting
      - src/zubov_exp/point_kinds.py
      - src/zubov_exp/profile.py
      - src/zubov_exp/samplers.py
      - src/zubov_exp/solvers
      - src/zubov_exp/sweeps.py
      - src/zubov_exp/systems
      - src/zubov_exp/tracking.py
    params:
      - conf/config.yaml:
      - conf/experiment/ne39_transient_holdout.yaml:
      - conf/experiment/ne39_transient.yaml:
      - conf/experiment/ne39_noslip.yaml:
      - conf/experiment/ne39.yaml:
      - conf/experiment/ne39_ivalues.yaml:
      - conf/system/ne39.yaml:
      - conf/sampler/uniform.yaml:
      - conf/solver/auto.yaml:
      - conf/network/trig_4x80.yaml:
      - conf/network/trig_3x128.yaml:
      - conf/trainer/large.yaml:
    outs:
      - paper_figures/ne39_transient_holdout_V_histogram.png:
          cache: false
      - paper_figures/ne39_transient_holdout_learning_curves.png:
          cache: false
      - paper_figures/ne39_transient_holdout_learning_curves_classifier.png:
          cache: false
      - paper_figures/ne39_transient_holdout_network.png:
          cache: false
      - paper_figures/ne39_transient_holdout_error_hist_box.png:
          cache: false
      - models/ne39_transient_holdout:
          cache: false
      - paper_figures/metrics/ne39_transient_holdout/generate.json:
          cache: false
      - paper_figures/metrics/ne39_transient_holdout/generate_fault_on.json:
          cache: false
      - paper_figures/metrics/ne39_transient_holdout/train.json:
          cache: false
      - paper_figures/metrics/ne39_transient_holdout/evaluate.json:
          cache: false

  # Layered DAGs of the swing equation and of W (paper Figs. fig_Pei, fig_z) and their
  # compositional features |V|, r_max, L_max (zubov_exp.plotting.dag). ~10 s.
  dags:
    cmd: .venv/bin/python -m zubov_exp +experiment=ne39_ivalues paths.publish=true 'stages=[dags]' name=ne39
    deps:
      - src/zubov_exp/__init__.py
      - src/zubov_exp/__main__.py
      - src/zubov_exp/analysis.py
      - src/zubov_exp/app
      - src/zubov_exp/checks.py
      - src/zubov_exp/config.py
      - src/zubov_exp/errors.py
      - src/zubov_exp/executors.py
      - src/zubov_exp/interrupts.py
      - src/zubov_exp/keys.py
      - src/zubov_exp/models
      - src/zubov_exp/paths.py
      - src/zubov_exp/plotting
      - src/zubov_exp/profile.py
      - src/zubov_exp/samplers.py
      - src/zubov_exp/solvers
      - src/zubov_exp/sweeps.py
      - src/zubov_exp/systems
      - src/zubov_exp/tracking.py
    params:
      - conf/config.yaml:
      - conf/experiment/ne39_ivalues.yaml:
      - conf/system/ne39.yaml:
    outs:
      - paper_figures/ne39_dag_f.png:
          cache: false
      - paper_figures/ne39_dag_augmented.png:
          cache: false
      - paper_figures/metrics/ne39/dags.json:
          cache: false

  # Ablation (1): alpha at M = 250. 3.5 min in the full repro.
  # One Hydra multirun, one MLflow experiment (ablation_alpha); each member's metrics
  # in paper_figures/metrics/<name>/. Its per-member figures stay in MLflow only: the
  # rm drops them from paper_figures/ (4 PNGs, ~0.7 MB, per member).
  ablation_alpha:
    cmd:
      - .venv/bin/python -m zubov_exp -m +experiment=ablation_alpha paths.publish=true hydra/launcher=joblib hydra.launcher.n_jobs=2
      - .venv/bin/python -m zubov_exp.cli clean 'paper_figures/abl_alpha_*.png'
    deps:
      - src/zubov_exp/__init__.py
      - src/zubov_exp/__main__.py
      - src/zubov_exp/analysis.py
      - src/zubov_exp/app
      - src/zubov_exp/checks.py
      - src/zubov_exp/cli.py
      - src/zubov_exp/config.py
      - src/zubov_exp/data
      - src/zubov_exp/errors.py
      - src/zubov_exp/executors.py
      - src/zubov_exp/interrupts.py
      - src/zubov_exp/keys.py
      - src/zubov_exp/metrics
      - src/zubov_exp/models
      - src/zubov_exp/paths.py
      - src/zubov_exp/plotting
      - src/zubov_exp/point_kinds.py
      - src/zubov_exp/profile.py
      - src/zubov_exp/samplers.py
      - src/zubov_exp/solvers
      - src/zubov_exp/sweeps.py
      - src/zubov_exp/systems
      - src/zubov_exp/tracking.py
    params:
      - conf/config.yaml:
      - conf/experiment/ablation_alpha.yaml:
      - conf/experiment/ablation_base.yaml:
      - conf/experiment/ne39_recipe.yaml:
      - conf/experiment/ne39_ivalues.yaml:
      - conf/system/ne39.yaml:
      - conf/sampler/uniform.yaml:
      - conf/solver/auto.yaml:
      - conf/network/trig.yaml:
      - conf/trainer/ablation.yaml:
    outs:
      - paper_figures/metrics/abl_alpha_0.02:
          cache: false
      - paper_figures/metrics/abl_alpha_0.04:
          cache: false
      - paper_figures/metrics/abl_alpha_0.08:
          cache: false
      - paper_figures/metrics/abl_alpha_0.16:
          cache: false
      - paper_figures/metrics/abl_alpha_0.32:
          cache: false

  # Ablation (2): M with alpha = 20 / M and with alpha = 0.08. 7.8 min in the full repro.
  # One Hydra multirun, one MLflow experiment (ablation_M); each member's metrics
  # in paper_figures/metrics/<name>/. Its per-member figures stay in MLflow only: the
  # rm drops them from paper_figures/ (4 PNGs, ~0.7 MB, per member).
  ablation_M:
    cmd:
      - .venv/bin/python -m zubov_exp -m +experiment=ablation_M paths.publish=true hydra/launcher=joblib hydra.launcher.n_jobs=2
      - .venv/bin/python -m zubov_exp.cli clean 'paper_figures/abl_M_*.png'
    deps:
      - src/zubov_exp/__init__.py
      - src/zubov_exp/__main__.py
      - src/zubov_exp/analysis.py
      - src/zubov_exp/app
      - src/zubov_exp/checks.py
      - src/zubov_exp/cli.py
      - src/zubov_exp/config.py
      - src/zubov_exp/data
      - src/zubov_exp/errors.py
      - src/zubov_exp/executors.py
      - src/zubov_exp/interrupts.py
      - src/zubov_exp/keys.py
      - src/zubov_exp/metrics
      - src/zubov_exp/models
      - src/zubov_exp/paths.py
      - src/zubov_exp/plotting
      - src/zubov_exp/point_kinds.py
      - src/zubov_exp/profile.py
      - src/zubov_exp/samplers.py
      - src/zubov_exp/solvers
      - src/zubov_exp/sweeps.py
      - src/zubov_exp/systems
      - src/zubov_exp/tracking.py
    params:
      - conf/config.yaml:
      - conf/experiment/ablation_M.yaml:
      - conf/experiment/ablation_base.yaml:
      - conf/experiment/ne39_recipe.yaml:
      - conf/experiment/ne39_ivalues.yaml:
      - conf/system/ne39.yaml:
      - conf/sampler/uniform.yaml:
      - conf/solver/auto.yaml:
      - conf/network/trig.yaml:
      - conf/trainer/ablation.yaml:
    outs:
      - paper_figures/metrics/abl_M_40.0_alpha_None:
          cache: false
      - paper_figures/metrics/abl_M_40.0_alpha_0.08:
          cache: false
      - paper_figures/metrics/abl_M_60.0_alpha_None:
          cache: false
      - paper_figures/metrics/abl_M_60.0_alpha_0.08:
          cache: false
      - paper_figures/metrics/abl_M_120.0_alpha_None:
          cache: false
      - paper_figures/metrics/abl_M_120.0_alpha_0.08:
          cache: false
      - paper_figures/metrics/abl_M_250.0_alpha_None:
          cache: false
      - paper_figures/metrics/abl_M_250.0_alpha_0.08:
          cache: false
      - paper_figures/metrics/abl_M_1000.0_alpha_None:
          cache: false
      - paper_figures/metrics/abl_M_1000.0_alpha_0.08:
          cache: false

  # Ablation (3): depth x width around the paper's 16 x 40. 6.0 min in the full repro.
  # One Hydra multirun, one MLflow experiment (ablation_size); each member's metrics
  # in paper_figures/metrics/<name>/. Its per-member figures stay in MLflow only: the
  # rm drops them from paper_figures/ (4 PNGs, ~0.7 MB, per member).
  ablation_size:
    cmd:
      - .venv/bin/python -m zubov_exp -m +experiment=ablation_size paths.publish=true hydra/launcher=joblib hydra.launcher.n_jobs=2
      - .venv/bin/python -m zubov_exp.cli clean 'paper_figures/abl_size_*.png'
    deps:
      - src/zubov_exp/__init__.py
      - src/zubov_exp/__main__.py
      - src/zubov_exp/analysis.py
      - src/zubov_exp/app
      - src/zubov_exp/checks.py
      - src/zubov_exp/cli.py
      - src/zubov_exp/config.py
      - src/zubov_exp/data
      - src/zubov_exp/errors.py
      - src/zubov_exp/executors.py
      - src/zubov_exp/interrupts.py
      - src/zubov_exp/keys.py
      - src/zubov_exp/metrics
      - src/zubov_exp/models
      - src/zubov_exp/paths.py
      - src/zubov_exp/plotting
      - src/zubov_exp/point_kinds.py
      - src/zubov_exp/profile.py
      - src/zubov_exp/samplers.py
      - src/zubov_exp/solvers
      - src/zubov_exp/sweeps.py
      - src/zubov_exp/systems
      - src/zubov_exp/tracking.py
    params:
      - conf/config.yaml:
      - conf/experiment/ablation_size.yaml:
      - conf/experiment/ablation_base.yaml:
      - conf/experiment/ne39_recipe.yaml:
      - conf/experiment/ne39_ivalues.yaml:
      - conf/system/ne39.yaml:
      - conf/sampler/uniform.yaml:
      - conf/solver/auto.yaml:
      - conf/network/trig.yaml:
      - conf/trainer/ablation.yaml:
    outs:
      - paper_figures/metrics/abl_size_d2_w10:
          cache: false
      - paper_figures/metrics/abl_size_d2_w20:
          cache: false
      - paper_figures/metrics/abl_size_d2_w40:
          cache: false
      - paper_figures/metrics/abl_size_d2_w80:
          cache: false
      - paper_figures/metrics/abl_size_d4_w10:
          cache: false
      - paper_figures/metrics/abl_size_d4_w20:
          cache: false
      - paper_figures/metrics/abl_size_d4_w40:
          cache: false
      - paper_figures/metrics/abl_size_d4_w80:
          cache: false
      - paper_figures/metrics/abl_size_d8_w10:
          cache: false
      - paper_figures/metrics/abl_size_d8_w20:
          cache: false
      - paper_figures/metrics/abl_size_d8_w40:
          cache: false
      - paper_figures/metrics/abl_size_d8_w80:
          cache: false
      - paper_figures/metrics/abl_size_d16_w10:
          cache: false
      - paper_figures/metrics/abl_size_d16_w20:
          cache: false
      - paper_figures/metrics/abl_size_d16_w40:
          cache: false
      - paper_figures/metrics/abl_size_d16_w80:
          cache: false

  # Ablation (4): training-set size n (the RMSE-vs-n slope). 3.8 min in the full repro.
  # One Hydra multirun, one MLflow experiment (ablation_data); each member's metrics
  # in paper_figures/metrics/<name>/. Its per-member figures stay in MLflow only: the
  # rm drops them from paper_figures/ (4 PNGs, ~0.7 MB, per member).
  ablation_data:
    cmd:
      - .venv/bin/python -m zubov_exp -m +experiment=ablation_data paths.publish=true hydra/launcher=joblib hydra.launcher.n_jobs=2
      - .venv/bin/python -m zubov_exp.cli clean 'paper_figures/abl_data_*.png'
    deps:
      - src/zubov_exp/__init__.py
      - src/zubov_exp/__main__.py
      - src/zubov_exp/analysis.py
      - src/zubov_exp/app
      - src/zubov_exp/checks.py
      - src/zubov_exp/cli.py
      - src/zubov_exp/config.py
      - src/zubov_exp/data
      - src/zubov_exp/errors.py
      - src/zubov_exp/executors.py
      - src/zubov_exp/interrupts.py
      - src/zubov_exp/keys.py
      - src/zubov_exp/metrics
      - src/zubov_exp/models
      - src/zubov_exp/paths.py
      - src/zubov_exp/plotting
      - src/zubov_exp/point_kinds.py
      - src/zubov_exp/profile.py
      - src/zubov_exp/samplers.py
      - src/zubov_exp/solvers
      - src/zubov_exp/sweeps.py
      - src/zubov_exp/systems
      - src/zubov_exp/tracking.py
    params:
      - conf/config.yaml:
      - conf/experiment/ablation_data.yaml:
      - conf/experiment/ablation_base.yaml:
      - conf/experiment/ne39_recipe.yaml:
      - conf/experiment/ne39_ivalues.yaml:
      - conf/system/ne39.yaml:
      - conf/sampler/uniform.yaml:
      - conf/solver/auto.yaml:
      - conf/network/trig.yaml:
      - conf/trainer/ablation.yaml:
    outs:
      - paper_figures/metrics/abl_data_n750:
          cache: false
      - paper_figures/metrics/abl_data_n1500:
          cache: false
      - paper_figures/metrics/abl_data_n3000:
          cache: false
      - paper_figures/metrics/abl_data_n6000:
          cache: false
      - paper_figures/metrics/abl_data_n12000:
          cache: false

  # The four ablation figures and the table with the data-size slope and its 95 % CI. ~10 s.
  ablations_summary:
    cmd: .venv/bin/python -m zubov_exp.studies.summarize_ablations
    deps:
      - src/zubov_exp/__init__.py
      - src/zubov_exp/analysis.py
      - src/zubov_exp/checks.py
      - src/zubov_exp/errors.py
      - src/zubov_exp/executors.py
      - src/zubov_exp/keys.py
      - src/zubov_exp/models
      - src/zubov_exp/paths.py
      - src/zubov_exp/plotting
      - src/zubov_exp/profile.py
      - src/zubov_exp/solvers
      - src/zubov_exp/studies
      - src/zubov_exp/systems
      - paper_figures/metrics/abl_alpha_0.02
      - paper_figures/metrics/abl_alpha_0.04
      - paper_figures/metrics/abl_alpha_0.08
      - paper_figures/metrics/abl_alpha_0.16
      - paper_figures/metrics/abl_alpha_0.32
      - paper_figures/metrics/abl_M_40.0_alpha_None
      - paper_figures/metrics/abl_M_40.0_alpha_0.08
      - paper_figures/metrics/abl_M_60.0_alpha_None
      - paper_figures/metrics/abl_M_60.0_alpha_0.08
      - paper_figures/metrics/abl_M_120.0_alpha_None
      - paper_figures/metrics/abl_M_120.0_alpha_0.08
      - paper_figures/metrics/abl_M_250.0_alpha_None
      - paper_figures/metrics/abl_M_250.0_alpha_0.08
      - paper_figures/metrics/abl_M_1000.0_alpha_None
      - paper_figures/metrics/abl_M_1000.0_alpha_0.08
      - paper_figures/metrics/abl_size_d2_w10
      - paper_figures/metrics/abl_size_d2_w20
      - paper_figures/metrics/abl_size_d2_w40
      - paper_figures/metrics/abl_size_d2_w80
      - paper_figures/metrics/abl_size_d4_w10
      - paper_figures/metrics/abl_size_d4_w20
      - paper_figures/metrics/abl_size_d4_w40
      - paper_figures/metrics/abl_size_d4_w80
      - paper_figures/metrics/abl_size_d8_w10
      - paper_figures/metrics/abl_size_d8_w20
      - paper_figures/metrics/abl_size_d8_w40
      - paper_figures/metrics/abl_size_d8_w80
      - paper_figures/metrics/abl_size_d16_w10
      - paper_figures/metrics/abl_size_d16_w20
      - paper_figures/metrics/abl_size_d16_w40
      - paper_figures/metrics/abl_size_d16_w80
      - paper_figures/metrics/abl_data_n750
      - paper_figures/metrics/abl_data_n1500
      - paper_figures/metrics/abl_data_n3000
      - paper_figures/metrics/abl_data_n6000
      - paper_figures/metrics/abl_data_n12000
    outs:
      - paper_figures/ablation_alpha.png:
          cache: false
      - paper_figures/ablation_M.png:
          cache: false
      - paper_figures/ablation_size.png:
          cache: false
      - paper_figures/ablation_data.png:
          cache: false
      - paper_figures/metrics/ablations.json:
          cache: false

  # The NE39 studies (src/zubov_exp/studies/, experiments/ne39/ALGORITHM2.md section 4) that
  # ALGORITHM2.md and the README quote: each reads the shipped model and/or the data sets of
  # stage ne39 (named in its generate.json; a missing data set is regenerated, keyed, by the
  # app) and writes its JSON to paper_figures/metrics/studies/. Times on the 2 CPU cores.
  # The classifier threshold against RMSE and false stable. Seconds.
  study_threshold:
    cmd: .venv/bin/python -m zubov_exp.studies.threshold
    deps:
      - src/zubov_exp/__init__.py
      - src/zubov_exp/analysis.py
      - src/zubov_exp/checks.py
      - src/zubov_exp/errors.py
      - src/zubov_exp/executors.py
      - src/zubov_exp/keys.py
      - src/zubov_exp/models
      - src/zubov_exp/paths.py
      - src/zubov_exp/point_kinds.py
      - src/zubov_exp/profile.py
      - src/zubov_exp/solvers
      - src/zubov_exp/studies
      - src/zubov_exp/systems
      - models/ne39
      - paper_figures/metrics/ne39/generate.json
    outs:
      - paper_figures/metrics/studies/threshold.json:
          cache: false

  # The V = 1 labels rerun with M = 1e5, t_max = 3,000 s. ~5 min.
  study_label_check:
    cmd: .venv/bin/python -m zubov_exp.studies.label_check
    deps:
      - src/zubov_exp/__init__.py
      - src/zubov_exp/analysis.py
      - src/zubov_exp/checks.py
      - src/zubov_exp/errors.py
      - src/zubov_exp/executors.py
      - src/zubov_exp/keys.py
      - src/zubov_exp/models
      - src/zubov_exp/paths.py
      - src/zubov_exp/point_kinds.py
      - src/zubov_exp/profile.py
      - src/zubov_exp/solvers
      - src/zubov_exp/studies
      - src/zubov_exp/systems
      - paper_figures/metrics/ne39/generate.json
    params:
      - conf/system/ne39.yaml:
    outs:
      - paper_figures/metrics/studies/label_check.json:
          cache: false

  # z after a short integration as a verdict (ROC AUC, cost per state). ~10 s.
  study_short_horizon:
    cmd: .venv/bin/python -m zubov_exp.studies.short_horizon
    deps:
      - src/zubov_exp/__init__.py
      - src/zubov_exp/analysis.py
      - src/zubov_exp/checks.py
      - src/zubov_exp/errors.py
      - src/zubov_exp/executors.py
      - src/zubov_exp/keys.py
      - src/zubov_exp/models
      - src/zubov_exp/paths.py
      - src/zubov_exp/point_kinds.py
      - src/zubov_exp/profile.py
      - src/zubov_exp/solvers
      - src/zubov_exp/studies
      - src/zubov_exp/systems
      - paper_figures/metrics/ne39/generate.json
    params:
      - conf/system/ne39.yaml:
    outs:
      - paper_figures/metrics/studies/short_horizon.json:
          cache: false

  # The transient energy as a feature (ROC AUC). Seconds.
  study_energy_feature:
    cmd: .venv/bin/python -m zubov_exp.studies.energy_feature
    deps:
      - src/zubov_exp/__init__.py
      - src/zubov_exp/analysis.py
      - src/zubov_exp/checks.py
      - src/zubov_exp/errors.py
      - src/zubov_exp/executors.py
      - src/zubov_exp/keys.py
      - src/zubov_exp/models
      - src/zubov_exp/paths.py
      - src/zubov_exp/point_kinds.py
      - src/zubov_exp/profile.py
      - src/zubov_exp/solvers
      - src/zubov_exp/studies
      - src/zubov_exp/systems
      - paper_figures/metrics/ne39/generate.json
    params:
      - conf/system/ne39.yaml:
    outs:
      - paper_figures/metrics/studies/energy_feature.json:
          cache: false

  # The shipped classifier retrained on 1/4 and 1/2 of the training set (the n^-0.6 law).
  # ~8 min (203 s + 283 s of training, one thread).
  study_classifier_scaling:
    cmd: .venv/bin/python -m zubov_exp.studies.classifier_scaling
    deps:
      - src/zubov_exp/__init__.py
      - src/zubov_exp/analysis.py
      - src/zubov_exp/checks.py
      - src/zubov_exp/errors.py
      - src/zubov_exp/executors.py
      - src/zubov_exp/keys.py
      - src/zubov_exp/models
      - src/zubov_exp/paths.py
      - src/zubov_exp/point_kinds.py
      - src/zubov_exp/profile.py
      - src/zubov_exp/solvers
      - src/zubov_exp/studies
      - src/zubov_exp/systems
      - models/ne39
      - paper_figures/metrics/ne39/generate.json
    outs:
      - paper_figures/metrics/studies/classifier_scaling.json:
          cache: false

  # The same for the no-slip model (issue 11: false stable against training-set size): the
  # classifier of models/ne39_noslip retrained on a quarter and a half of its training set with
  # the same number of steps. ~20 min on one core.
  study_classifier_scaling_ne39_noslip:
    cmd: .venv/bin/python -m zubov_exp.studies.classifier_scaling --experiment ne39_noslip
    deps:
      - src/zubov_exp/__init__.py
      - src/zubov_exp/analysis.py
      - src/zubov_exp/checks.py
      - src/zubov_exp/errors.py
      - src/zubov_exp/executors.py
      - src/zubov_exp/keys.py
      - src/zubov_exp/models
      - src/zubov_exp/paths.py
      - src/zubov_exp/point_kinds.py
      - src/zubov_exp/profile.py
      - src/zubov_exp/solvers
      - src/zubov_exp/studies
      - src/zubov_exp/systems
      - models/ne39_noslip
      - paper_figures/metrics/ne39_noslip/generate.json
    outs:
      - paper_figures/metrics/studies/classifier_scaling_ne39_noslip.json:
          cache: false

  # Critical clearing times of 16 NE39 faults (issue 12): time-domain simulation (the
  # reference), Algorithm 1 (no-slip) on grids of clearing times, V_NN of models/ne39_noslip along
  # the fault-on trajectory (no-trip cases). Resumable case by case (cct_cases.json).
  ne39_cct:
    cmd: .venv/bin/python -m zubov_exp +experiment=ne39_cct paths.publish=true
    deps:
      - src/zubov_exp/__init__.py
      - src/zubov_exp/__main__.py
      - src/zubov_exp/analysis.py
      - src/zubov_exp/app
      - src/zubov_exp/checks.py
      - src/zubov_exp/config.py
      - src/zubov_exp/errors.py
      - src/zubov_exp/executors.py
      - src/zubov_exp/interrupts.py
      - src/zubov_exp/keys.py
      - src/zubov_exp/models
      - src/zubov_exp/paths.py
      - src/zubov_exp/plotting
      - src/zubov_exp/profile.py
      - src/zubov_exp/samplers.py
      - src/zubov_exp/solvers
      - src/zubov_exp/sweeps.py
      - src/zubov_exp/systems
      - src/zubov_exp/tracking.py
      - src/zubov_exp/transient
      - models/ne39_transient
    params:
      - conf/config.yaml:
      - conf/experiment/ne39_cct.yaml:
      - conf/system/ne39.yaml:
    outs:
      - paper_figures/metrics/ne39_cct/cct.json:
          cache: false
      - paper_figures/metrics/ne39_cct/cct_cases.json:
          cache: false
      - paper_figures/ne39_cct_V.png:
          cache: false
      - paper_figures/ne39_cct_bars.png:
          cache: false

  # The no-trip cases with the hold-out model (no generator-bus fault in its data).
  ne39_cct_holdout:
    cmd: .venv/bin/python -m zubov_exp +experiment=ne39_cct_holdout paths.publish=true
    deps:
      - src/zubov_exp/__init__.py
      - src/zubov_exp/__main__.py
      - src/zubov_exp/analysis.py
      - src/zubov_exp/app
      - src/zubov_exp/checks.py
      - src/zubov_exp/config.py
      - src/zubov_exp/errors.py
      - src/zubov_exp/executors.py
      - src/zubov_exp/interrupts.py
      - src/zubov_exp/keys.py
      - src/zubov_exp/models
      - src/zubov_exp/paths.py
      - src/zubov_exp/plotting
      - src/zubov_exp/profile.py
      - src/zubov_exp/samplers.py
      - src/zubov_exp/solvers
      - src/zubov_exp/sweeps.py
      - src/zubov_exp/systems
      - src/zubov_exp/tracking.py
      - src/zubov_exp/transient
      - models/ne39_transient_holdout
    params:
      - conf/config.yaml:
      - conf/experiment/ne39_cct_holdout.yaml:
      - conf/experiment/ne39_cct.yaml:
      - conf/system/ne39.yaml:
    outs:
      - paper_figures/metrics/ne39_cct_holdout/cct.json:
          cache: false
      - paper_figures/metrics/ne39_cct_holdout/cct_cases.json:
          cache: false
      - paper_figures/ne39_cct_holdout_V.png:
          cache: false
      - paper_figures/ne39_cct_holdout_bars.png:
          cache: false

  # Statistical certificates (issue 11, item 4): on 20,000 fresh uniform Algorithm 1 samples
  # of R (seed 20261216, used by no data set), the largest level c with the one-sided 95 %
  # Clopper-Pearson bound on P(unstable | V_NN <= c) at most 1 % (src/zubov_exp/certify/).
  certify_ne39:
    cmd: .venv/bin/python -m zubov_exp.certify --model models/ne39 --system ne39 --kind statistical --n 20000 --out paper_figures/metrics/ne39/certificate.json --figure paper_figures/ne39_certificate.png
    deps:
      - src/zubov_exp/__init__.py
      - src/zubov_exp/analysis.py
      - src/zubov_exp/certify
      - src/zubov_exp/checks.py
      - src/zubov_exp/errors.py
      - src/zubov_exp/executors.py
      - src/zubov_exp/keys.py
      - src/zubov_exp/metrics
      - src/zubov_exp/models
      - src/zubov_exp/paths.py
      - src/zubov_exp/point_kinds.py
      - src/zubov_exp/samplers.py
      - src/zubov_exp/solvers
      - src/zubov_exp/systems
      - models/ne39
    params:
      - conf/system/ne39.yaml:
    outs:
      - paper_figures/metrics/ne39/certificate.json:
          cache: false
      - paper_figures/ne39_certificate.png:
          cache: false

  # The no-slip model's statistical certificate: 20,000 fresh samples labelled by Algorithm 1 in
  # the no-slip notion (the system parameters the model was trained with, from its config.yaml).
  certify_ne39_noslip:
    cmd: .venv/bin/python -m zubov_exp.certify --model models/ne39_noslip --system ne39 --kind statistical --n 20000 --out paper_figures/metrics/ne39_noslip/certificate.json --figure paper_figures/ne39_noslip_certificate.png
    deps:
      - src/zubov_exp/__init__.py
      - src/zubov_exp/analysis.py
      - src/zubov_exp/certify
      - src/zubov_exp/checks.py
      - src/zubov_exp/errors.py
      - src/zubov_exp/executors.py
      - src/zubov_exp/keys.py
      - src/zubov_exp/metrics
      - src/zubov_exp/models
      - src/zubov_exp/paths.py
      - src/zubov_exp/point_kinds.py
      - src/zubov_exp/samplers.py
      - src/zubov_exp/solvers
      - src/zubov_exp/systems
      - models/ne39_noslip
    params:
      - conf/system/ne39.yaml:
    outs:
      - paper_figures/metrics/ne39_noslip/certificate.json:
          cache: false
      - paper_figures/ne39_noslip_certificate.png:
          cache: false

  certify_vdp:
    cmd: .venv/bin/python -m zubov_exp.certify --model models/vdp --system vdp --kind statistical --n 20000 --out paper_figures/metrics/vdp/certificate_statistical.json --figure paper_figures/vdp_certificate_statistical.png
    deps:
      - src/zubov_exp/__init__.py
      - src/zubov_exp/analysis.py
      - src/zubov_exp/certify
      - src/zubov_exp/checks.py
      - src/zubov_exp/errors.py
      - src/zubov_exp/executors.py
      - src/zubov_exp/keys.py
      - src/zubov_exp/metrics
      - src/zubov_exp/models
      - src/zubov_exp/paths.py
      - src/zubov_exp/point_kinds.py
      - src/zubov_exp/samplers.py
      - src/zubov_exp/solvers
      - src/zubov_exp/systems
      - models/vdp
    params:
      - conf/system/vdp.yaml:
    outs:
      - paper_figures/metrics/vdp/certificate_statistical.json:
          cache: false
      - paper_figures/vdp_certificate_statistical.png:
          cache: false

  # Formal certificate of models/vdp (issue 11 item 4): a proof by interval branch and bound
  # that {V_NN <= c} lies in the DOA (src/zubov_exp/certify/formal.py; ~9 min on one core).
  # --attach: also models/vdp.certificate.json, beside models/vdp (vdp_nn's out, which no other
  # stage may write into), so that load_model("models/vdp").predict_doa uses the proven level.
  certify_vdp_formal:
    cmd: .venv/bin/python -m zubov_exp.certify --model models/vdp --system vdp --kind formal --max-seconds 1800 --out paper_figures/metrics/vdp/certificate.json --figure paper_figures/vdp_certificate.png --attach
    deps:
      - src/zubov_exp/__init__.py
      - src/zubov_exp/analysis.py
      - src/zubov_exp/certify
      - src/zubov_exp/checks.py
      - src/zubov_exp/errors.py
      - src/zubov_exp/executors.py
      - src/zubov_exp/keys.py
      - src/zubov_exp/metrics
      - src/zubov_exp/models
      - src/zubov_exp/paths.py
      - src/zubov_exp/point_kinds.py
      - src/zubov_exp/samplers.py
      - src/zubov_exp/solvers
      - src/zubov_exp/systems
      - models/vdp
    params:
      - conf/system/vdp.yaml:
    outs:
      - paper_figures/metrics/vdp/certificate.json:
          cache: false
      - paper_figures/vdp_certificate.png:
          cache: false
      - models/vdp.certificate.json:
          cache: false

  # LyZNet's two-machine power system from its equations (issue 24; conf/system/two_machine.yaml,
  # conf/experiment/two_machine.yaml), Algorithm 1: I-value plot and level curves. ~1 min.
  two_machine:
    cmd: .venv/bin/python -m zubov_exp +experiment=two_machine stages=[ivalues,levelcurves] paths.publish=true
    deps:
      - src/zubov_exp/__init__.py
      - src/zubov_exp/__main__.py
      - src/zubov_exp/analysis.py
      - src/zubov_exp/app
      - src/zubov_exp/checks.py
      - src/zubov_exp/config.py
      - src/zubov_exp/data
      - src/zubov_exp/errors.py
      - src/zubov_exp/executors.py
      - src/zubov_exp/interrupts.py
      - src/zubov_exp/keys.py
      - src/zubov_exp/models
      - src/zubov_exp/paths.py
      - src/zubov_exp/plotting
      - src/zubov_exp/point_kinds.py
      - src/zubov_exp/profile.py
      - src/zubov_exp/samplers.py
      - src/zubov_exp/solvers
      - src/zubov_exp/sweeps.py
      - src/zubov_exp/systems
      - src/zubov_exp/tracking.py
    params:
      - conf/config.yaml:
      - conf/experiment/two_machine.yaml:
      - conf/experiment/vdp_nn.yaml:
      - conf/experiment/vdp.yaml:
      - conf/system/two_machine.yaml:
      - conf/sampler/uniform.yaml:
      - conf/solver/auto.yaml:
      - conf/network/vdp_4x64.yaml:
      - conf/trainer/large.yaml:
    outs:
      - paper_figures/two_machine_ivalues.png:
          cache: false
      - paper_figures/two_machine_levelcurves.png:
          cache: false
      - paper_figures/metrics/two_machine/ivalues.json:
          cache: false
      - paper_figures/metrics/two_machine/levelcurves.json:
          cache: false

  # two_machine, Algorithm 2: one 3 x 48 regressor (models/two_machine), with a Zubov-PDE
  # fine-tuning phase. ~10 min. Its formal certificate: stage certify_two_machine_formal.
  two_machine_nn:
    cmd: .venv/bin/python -m zubov_exp +experiment=two_machine paths.publish=true
    deps:
      - src/zubov_exp/__init__.py
      - src/zubov_exp/__main__.py
      - src/zubov_exp/analysis.py
      - src/zubov_exp/app
      - src/zubov_exp/checks.py
      - src/zubov_exp/config.py
      - src/zubov_exp/data
      - src/zubov_exp/errors.py
      - src/zubov_exp/executors.py
      - src/zubov_exp/interrupts.py
      - src/zubov_exp/keys.py
      - src/zubov_exp/metrics
      - src/zubov_exp/models
      - src/zubov_exp/paths.py
      - src/zubov_exp/plotting
      - src/zubov_exp/point_kinds.py
      - src/zubov_exp/profile.py
      - src/zubov_exp/samplers.py
      - src/zubov_exp/solvers
      - src/zubov_exp/sweeps.py
      - src/zubov_exp/systems
      - src/zubov_exp/tracking.py
    params:
      - conf/config.yaml:
      - conf/experiment/two_machine.yaml:
      - conf/experiment/vdp_nn.yaml:
      - conf/experiment/vdp.yaml:
      - conf/system/two_machine.yaml:
      - conf/sampler/uniform.yaml:
      - conf/solver/auto.yaml:
      - conf/network/vdp_4x64.yaml:
      - conf/trainer/large.yaml:
    outs:
      - paper_figures/two_machine_V_histogram.png:
          cache: false
      - paper_figures/two_machine_learning_curves.png:
          cache: false
      - paper_figures/two_machine_network.png:
          cache: false
      - paper_figures/two_machine_error_hist_box.png:
          cache: false
      - paper_figures/two_machine_levelcurves_nn.png:
          cache: false
      - models/two_machine:
          cache: false
      - paper_figures/metrics/two_machine/generate.json:
          cache: false
      - paper_figures/metrics/two_machine/train.json:
          cache: false
      - paper_figures/metrics/two_machine/evaluate.json:
          cache: false

  # LyZNet's reversed van der Pol with mu = 3 from its equations (issue 24; conf/system/vdp_mu3.yaml,
  # conf/experiment/vdp_mu3.yaml), Algorithm 1: I-value plot and level curves. ~1.5 min.
  vdp_mu3:
    cmd: .venv/bin/python -m zubov_exp +experiment=vdp_mu3 stages=[ivalues,levelcurves] paths.publish=true
    deps:
      - src/zubov_exp/__init__.py
      - src/zubov_exp/__main__.py
      - src/zubov_exp/analysis.py
      - src/zubov_exp/app
      - src/zubov_exp/checks.py
      - src/zubov_exp/config.py
      - src/zubov_exp/data
      - src/zubov_exp/errors.py
      - src/zubov_exp/executors.py
      - src/zubov_exp/interrupts.py
      - src/zubov_exp/keys.py
      - src/zubov_exp/models
      - src/zubov_exp/paths.py
      - src/zubov_exp/plotting
      - src/zubov_exp/point_kinds.py
      - src/zubov_exp/profile.py
      - src/zubov_exp/samplers.py
      - src/zubov_exp/solvers
      - src/zubov_exp/sweeps.py
      - src/zubov_exp/systems
      - src/zubov_exp/tracking.py
    params:
      - conf/config.yaml:
      - conf/experiment/vdp_mu3.yaml:
      - conf/experiment/vdp_nn.yaml:
      - conf/experiment/vdp.yaml:
      - conf/system/vdp_mu3.yaml:
      - conf/sampler/uniform.yaml:
      - conf/solver/auto.yaml:
      - conf/network/vdp_4x64.yaml:
      - conf/trainer/large.yaml:
    outs:
      - paper_figures/vdp_mu3_ivalues.png:
          cache: false
      - paper_figures/vdp_mu3_levelcurves.png:
          cache: false
      - paper_figures/metrics/vdp_mu3/ivalues.json:
          cache: false
      - paper_figures/metrics/vdp_mu3/levelcurves.json:
          cache: false

  # vdp_mu3, Algorithm 2: vdp's classifier + regressor recipe (models/vdp_mu3). ~12 min. Its
  # formal certificate: stage certify_vdp_mu3_formal.
  vdp_mu3_nn:
    cmd: .venv/bin/python -m zubov_exp +experiment=vdp_mu3 paths.publish=true
    deps:
      - src/zubov_exp/__init__.py
      - src/zubov_exp/__main__.py
      - src/zubov_exp/analysis.py
      - src/zubov_exp/app
      - src/zubov_exp/checks.py
      - src/zubov_exp/config.py
      - src/zubov_exp/data
      - src/zubov_exp/errors.py
      - src/zubov_exp/executors.py
      - src/zubov_exp/interrupts.py
      - src/zubov_exp/keys.py
      - src/zubov_exp/metrics
      - src/zubov_exp/models
      - src/zubov_exp/paths.py
      - src/zubov_exp/plotting
      - src/zubov_exp/point_kinds.py
      - src/zubov_exp/profile.py
      - src/zubov_exp/samplers.py
      - src/zubov_exp/solvers
      - src/zubov_exp/sweeps.py
      - src/zubov_exp/systems
      - src/zubov_exp/tracking.py
    params:
      - conf/config.yaml:
      - conf/experiment/vdp_mu3.yaml:
      - conf/experiment/vdp_nn.yaml:
      - conf/experiment/vdp.yaml:
      - conf/system/vdp_mu3.yaml:
      - conf/sampler/uniform.yaml:
      - conf/solver/auto.yaml:
      - conf/network/vdp_4x64.yaml:
      - conf/trainer/large.yaml:
    outs:
      - paper_figures/vdp_mu3_V_histogram.png:
          cache: false
      - paper_figures/vdp_mu3_learning_curves.png:
          cache: false
      - paper_figures/vdp_mu3_learning_curves_classifier.png:
          cache: false
      - paper_figures/vdp_mu3_network.png:
          cache: false
      - paper_figures/vdp_mu3_error_hist_box.png:
          cache: false
      - paper_figures/vdp_mu3_levelcurves_nn.png:
          cache: false
      - models/vdp_mu3:
          cache: false
      - paper_figures/metrics/vdp_mu3/generate.json:
          cache: false
      - paper_figures/metrics/vdp_mu3/train.json:
          cache: false
      - paper_figures/metrics/vdp_mu3/evaluate.json:
          cache: false

  # Formal certificate of vdp_mu3 from its equations (issue 24): interval branch and bound with
  # the quadratic region grown on its annulus (certify.fields.grow_quadratic_region), the
  # classifier part re-checked in Arb as for vdp. ~75 s.
  certify_vdp_mu3_formal:
    cmd: .venv/bin/python -m zubov_exp.certify --model models/vdp_mu3 --system vdp_mu3 --kind formal --c0-fraction 0.9 --max-seconds 900 --out paper_figures/metrics/vdp_mu3/certificate.json --figure paper_figures/vdp_mu3_certificate.png --attach
    deps:
      - src/zubov_exp/__init__.py
      - src/zubov_exp/analysis.py
      - src/zubov_exp/certify
      - src/zubov_exp/checks.py
      - src/zubov_exp/errors.py
      - src/zubov_exp/executors.py
      - src/zubov_exp/keys.py
      - src/zubov_exp/metrics
      - src/zubov_exp/models
      - src/zubov_exp/paths.py
      - src/zubov_exp/point_kinds.py
      - src/zubov_exp/samplers.py
      - src/zubov_exp/solvers
      - src/zubov_exp/systems
      - models/vdp_mu3
    params:
      - conf/system/vdp_mu3.yaml:
    outs:
      - paper_figures/metrics/vdp_mu3/certificate.json:
          cache: false
      - paper_figures/vdp_mu3_certificate.png:
          cache: false
      - models/vdp_mu3.certificate.json:
          cache: false

  # Formal certificate of two_machine from its equations (issue 24): a single network on its
  # whole box (the DOA leaves it: boundary boxes close where the flow enters the box), closed
  # with the affine-form enclosures of V_NN, grad V_NN and grad V_NN . f; float64 outward-
  # rounded bounds (tanh, sin, cos without libm), the quadratic region in Arb. ~2-4 min.
  certify_two_machine_formal:
    cmd: .venv/bin/python -m zubov_exp.certify --model models/two_machine --system two_machine --kind formal --enclosure affine --min-width 5e-4 --c0-fraction 0.9 --max-seconds 900 --out paper_figures/metrics/two_machine/certificate.json --figure paper_figures/two_machine_certificate.png --attach
    deps:
      - src/zubov_exp/__init__.py
      - src/zubov_exp/analysis.py
      - src/zubov_exp/certify
      - src/zubov_exp/checks.py
      - src/zubov_exp/errors.py
      - src/zubov_exp/executors.py
      - src/zubov_exp/keys.py
      - src/zubov_exp/metrics
      - src/zubov_exp/models
      - src/zubov_exp/paths.py
      - src/zubov_exp/point_kinds.py
      - src/zubov_exp/samplers.py
      - src/zubov_exp/solvers
      - src/zubov_exp/systems
      - models/two_machine
    params:
      - conf/system/two_machine.yaml:
    outs:
      - paper_figures/metrics/two_machine/certificate.json:
          cache: false
      - paper_figures/two_machine_certificate.png:
          cache: false
      - models/two_machine.certificate.json:
          cache: false

  # The headline numbers, one small file per result with shared keys, for `dvc metrics show`.
  # < 1 s.
  headline:
    cmd: .venv/bin/python -m zubov_exp.studies.headline
    deps:
      - src/zubov_exp/__init__.py
      - src/zubov_exp/analysis.py
      - src/zubov_exp/checks.py
      - src/zubov_exp/errors.py
      - src/zubov_exp/executors.py
      - src/zubov_exp/keys.py
      - src/zubov_exp/models
      - src/zubov_exp/paths.py
      - src/zubov_exp/profile.py
      - src/zubov_exp/solvers
      - src/zubov_exp/studies
      - src/zubov_exp/systems
      - paper_figures/metrics/vdp/ivalues.json
      - paper_figures/metrics/vdp/levelcurves.json
      - paper_figures/metrics/vdp/evaluate.json
      - paper_figures/metrics/ne39/ivalues.json
      - paper_figures/metrics/ne39_recipe/evaluate.json
      - paper_figures/metrics/ne39/evaluate.json
      - paper_figures/metrics/ablations.json
    outs:
      - paper_figures/metrics/headline/vdp_stable_fraction.json:
          cache: false
      - paper_figures/metrics/headline/vdp_suggested_M.json:
          cache: false
      - paper_figures/metrics/headline/vdp_misclassified.json:
          cache: false
      - paper_figures/metrics/headline/ne39_ivalues_stable_fraction.json:
          cache: false
      - paper_figures/metrics/headline/ne39_ivalues_suggested_M.json:
          cache: false
      - paper_figures/metrics/headline/vdp_nn_rmse.json:
          cache: false
      - paper_figures/metrics/headline/vdp_nn_max_abs.json:
          cache: false
      - paper_figures/metrics/headline/vdp_nn_false_stable.json:
          cache: false
      - paper_figures/metrics/headline/ne39_recipe_rmse.json:
          cache: false
      - paper_figures/metrics/headline/ne39_recipe_max_abs.json:
          cache: false
      - paper_figures/metrics/headline/ne39_recipe_false_stable.json:
          cache: false
      - paper_figures/metrics/headline/ne39_rmse.json:
          cache: false
      - paper_figures/metrics/headline/ne39_max_abs.json:
          cache: false
      - paper_figures/metrics/headline/ne39_false_stable.json:
          cache: false
      - paper_figures/metrics/headline/ablation_data_slope.json:
          cache: false
      - paper_figures/metrics/headline/ablation_data_slope_ci_low.json:
          cache: false
      - paper_figures/metrics/headline/ablation_data_slope_ci_high.json:
          cache: false

  # Theorem 3 put to the test (issue 27): V_NN's validation error against the number of
  # machines m (wscc9, kundur, ieee14, ne39, wecc, npcc in the no-slip notion; ne39 resync as
  # the reference) and neurons n (depth 2, widths 8-128), two training budgets, fits with 95 %
  # intervals; ships models/wecc. Resumes from outputs/scaling/members/. ~30 min on 2 cores.
  scaling:
    cmd: .venv/bin/python -m zubov_exp.studies.scaling
    deps:
      - src/zubov_exp/__init__.py
      - src/zubov_exp/analysis.py
      - src/zubov_exp/checks.py
      - src/zubov_exp/config.py
      - src/zubov_exp/data
      - src/zubov_exp/errors.py
      - src/zubov_exp/executors.py
      - src/zubov_exp/keys.py
      - src/zubov_exp/metrics
      - src/zubov_exp/models
      - src/zubov_exp/paths.py
      - src/zubov_exp/plotting
      - src/zubov_exp/point_kinds.py
      - src/zubov_exp/profile.py
      - src/zubov_exp/samplers.py
      - src/zubov_exp/solvers
      - src/zubov_exp/studies
      - src/zubov_exp/systems
    params:
      - conf/system/wscc9.yaml:
      - conf/system/kundur.yaml:
      - conf/system/ieee14.yaml:
      - conf/system/ne39.yaml:
      - conf/system/wecc.yaml:
      - conf/system/npcc.yaml:
    outs:
      - paper_figures/metrics/scaling/scaling.json:
          cache: false
      - paper_figures/scaling_vs_m.png:
          cache: false
      - paper_figures/scaling_vs_neurons.png:
          cache: false
      - models/wecc:
          cache: false

  # The 29-machine model's statistical certificate (issue 27): fresh uniform samples of R
  # labelled by Algorithm 1 in the no-slip notion (models/wecc/config.yaml), with the
  # confusion matrix of V_NN's verdict at its level.
  certify_wecc:
    cmd: .venv/bin/python -m zubov_exp.certify --model models/wecc --system wecc --kind statistical --n 5000 --out paper_figures/metrics/wecc/certificate.json
    deps:
      - src/zubov_exp/__init__.py
      - src/zubov_exp/analysis.py
      - src/zubov_exp/certify
      - src/zubov_exp/checks.py
      - src/zubov_exp/errors.py
      - src/zubov_exp/executors.py
      - src/zubov_exp/keys.py
      - src/zubov_exp/metrics
      - src/zubov_exp/models
      - src/zubov_exp/paths.py
      - src/zubov_exp/point_kinds.py
      - src/zubov_exp/samplers.py
      - src/zubov_exp/solvers
      - src/zubov_exp/systems
      - models/wecc
    params:
      - conf/system/wecc.yaml:
    outs:
      - paper_figures/metrics/wecc/certificate.json:
          cache: false

  # The results document (paper_figures/RESULTS.md) from the metrics JSON it reads (deps: the
  # files zubov_exp.studies.results.files_read lists, checked by tests/test_results_doc.py). < 1 s.
  results:
    cmd: .venv/bin/python -m zubov_exp.studies.results
    deps:
      - src/zubov_exp/__init__.py
      - src/zubov_exp/analysis.py
      - src/zubov_exp/checks.py
      - src/zubov_exp/errors.py
      - src/zubov_exp/executors.py
      - src/zubov_exp/keys.py
      - src/zubov_exp/models
      - src/zubov_exp/paths.py
      - src/zubov_exp/profile.py
      - src/zubov_exp/solvers
      - src/zubov_exp/studies
      - src/zubov_exp/systems
      - paper_figures/metrics/ablations.json
      - paper_figures/metrics/ne39/certificate.json
      - paper_figures/metrics/ne39/evaluate.json
      - paper_figures/metrics/ne39/ivalues.json
      - paper_figures/metrics/ne39_cct/cct.json
      - paper_figures/metrics/ne39_cct_holdout/cct.json
      - paper_figures/metrics/ne39_damping.json
      - paper_figures/metrics/ne39_noslip/certificate.json
      - paper_figures/metrics/ne39_noslip/evaluate.json
      - paper_figures/metrics/ne39_recipe/evaluate.json
      - paper_figures/metrics/ne39_transient/evaluate.json
      - paper_figures/metrics/scaling/scaling.json
      - paper_figures/metrics/studies/classifier_scaling.json
      - paper_figures/metrics/studies/classifier_scaling_ne39_noslip.json
      - paper_figures/metrics/studies/label_check.json
      - paper_figures/metrics/studies/threshold.json
      - paper_figures/metrics/two_machine/certificate.json
      - paper_figures/metrics/two_machine/evaluate.json
      - paper_figures/metrics/two_machine/ivalues.json
      - paper_figures/metrics/vdp/certificate.json
      - paper_figures/metrics/vdp/certificate_statistical.json
      - paper_figures/metrics/vdp/evaluate.json
      - paper_figures/metrics/vdp/ivalues.json
      - paper_figures/metrics/vdp/levelcurves.json
      - paper_figures/metrics/vdp_mu3/certificate.json
      - paper_figures/metrics/vdp_mu3/evaluate.json
      - paper_figures/metrics/vdp_mu3/ivalues.json
      - paper_figures/metrics/wecc/certificate.json
      - paper_figures/metrics/wecc_cct/cct.json
    outs:
      - paper_figures/RESULTS.md:
          cache: false

  # wecc CCTs by our time-domain search against ANDES's own simulation of the case (issue 24;
  # src/zubov_exp/studies/andes_check.py): 11 faults, about 10 min (ANDES ~7 s per run).
  wecc_andes_check:
    cmd: .venv/bin/python -m zubov_exp.studies.andes_check
    deps:
      - src/zubov_exp/__init__.py
      - src/zubov_exp/analysis.py
      - src/zubov_exp/checks.py
      - src/zubov_exp/errors.py
      - src/zubov_exp/executors.py
      - src/zubov_exp/keys.py
      - src/zubov_exp/models
      - src/zubov_exp/paths.py
      - src/zubov_exp/profile.py
      - src/zubov_exp/solvers
      - src/zubov_exp/studies
      - src/zubov_exp/systems
      - conf/system/wecc.yaml
    outs:
      - paper_figures/metrics/wecc/andes_cct.json:
          cache: false

  # The CCT study on wecc, all three methods (nn: models/wecc), beside ANDES's seconds per CCT
  # from wecc_andes_check's JSON (ANDES is not rerun).
  wecc_cct:
    cmd: .venv/bin/python -m zubov_exp +experiment=wecc_cct paths.publish=true
    deps:
      - src/zubov_exp/__init__.py
      - src/zubov_exp/__main__.py
      - src/zubov_exp/analysis.py
      - src/zubov_exp/app
      - src/zubov_exp/checks.py
      - src/zubov_exp/config.py
      - src/zubov_exp/errors.py
      - src/zubov_exp/executors.py
      - src/zubov_exp/interrupts.py
      - src/zubov_exp/keys.py
      - src/zubov_exp/models
      - src/zubov_exp/paths.py
      - src/zubov_exp/plotting
      - src/zubov_exp/profile.py
      - src/zubov_exp/samplers.py
      - src/zubov_exp/solvers
      - src/zubov_exp/sweeps.py
      - src/zubov_exp/systems
      - src/zubov_exp/tracking.py
      - src/zubov_exp/transient
      - models/wecc
      - paper_figures/metrics/wecc/andes_cct.json
    params:
      - conf/config.yaml:
      - conf/experiment/wecc_cct.yaml:
      - conf/system/wecc.yaml:
    outs:
      - paper_figures/metrics/wecc_cct/cct.json:
          cache: false
      - paper_figures/metrics/wecc_cct/cct_cases.json:
          cache: false
      - paper_figures/wecc_cct_V.png:
          cache: false
      - paper_figures/wecc_cct_bars.png:
          cache: false

# `dvc metrics show`: the headline numbers, one row per result (columns value and what); every
# other metrics file is a plain stage out above (cache: false), `dvc metrics show <file>`
# shows any of them.
metrics:
  - paper_figures/metrics/headline/vdp_stable_fraction.json
  - paper_figures/metrics/headline/vdp_suggested_M.json
  - paper_figures/metrics/headline/vdp_misclassified.json
  - paper_figures/metrics/headline/ne39_ivalues_stable_fraction.json
  - paper_figures/metrics/headline/ne39_ivalues_suggested_M.json
  - paper_figures/metrics/headline/vdp_nn_rmse.json
  - paper_figures/metrics/headline/vdp_nn_max_abs.json
  - paper_figures/metrics/headline/vdp_nn_false_stable.json
  - paper_figures/metrics/headline/ne39_recipe_rmse.json
  - paper_figures/metrics/headline/ne39_recipe_max_abs.json
  - paper_figures/metrics/headline/ne39_recipe_false_stable.json
  - paper_figures/metrics/headline/ne39_rmse.json
  - paper_figures/metrics/headline/ne39_max_abs.json
  - paper_figures/metrics/headline/ne39_false_stable.json
  - paper_figures/metrics/headline/ablation_data_slope.json
  - paper_figures/metrics/headline/ablation_data_slope_ci_low.json
  - paper_figures/metrics/headline/ablation_data_slope_ci_high.json

# Summary figures for `dvc plots show` (images).
plots:
  - paper_figures/ne39_stable_fraction_vs_D.png
  - paper_figures/ablation_alpha.png
  - paper_figures/ablation_M.png
  - paper_figures/ablation_size.png
  - paper_figures/ablation_data.png

