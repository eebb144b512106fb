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
# src/zubov_exp is hashed as a folder: a .dvcignore with `__pycache__/` keeps byte-code out.
# Run times: experiments/ablations/README.md and the comments below (2 CPU cores).
stages:

  # Example 1 (reversed van der Pol), Algorithm 1: tanh, I-value plot, level curves.
  # < 1 min (3,000 samples + a 201 x 201 grid, ~1e-4 s per point).
  vdp:
    cmd: .venv/bin/python -m zubov_exp +experiment=vdp
    deps:
      - src/zubov_exp
    params:
      - conf/config.yaml:
      - conf/experiment/vdp.yaml:
      - conf/system/vdp.yaml:
      - conf/sampler/uniform.yaml:
      - conf/solver/batched.yaml:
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
    cmd: .venv/bin/python -m zubov_exp +experiment=vdp_nn
    deps:
      - src/zubov_exp
    params:
      - conf/config.yaml:
      - conf/experiment/vdp_nn.yaml:
      - conf/experiment/vdp.yaml:
      - conf/system/vdp.yaml:
      - conf/sampler/uniform.yaml:
      - conf/solver/batched.yaml:
      - conf/network/paper.yaml:
      - conf/trainer/paper.yaml:
    outs:
      - paper_figures/vdp_V_histogram.png:
          cache: false
      - paper_figures/vdp_learning_curves.png:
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
    cmd: .venv/bin/python -m zubov_exp +experiment=ne39_ivalues
    deps:
      - src/zubov_exp
    params:
      - conf/config.yaml:
      - conf/experiment/ne39_ivalues.yaml:
      - conf/system/ne39.yaml:
      - conf/sampler/uniform.yaml:
      - conf/solver/batched.yaml:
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
  # experiment, ne39_damping), then the summary. ~5 min (7 x 2,000 samples,
  # 0.004-0.03 s each).
  ne39_damping:
    cmd:
      - .venv/bin/python -m zubov_exp -m +experiment=ne39_damping system.D=50,75,100,110,125,150,200
      - .venv/bin/python experiments/ne39/summarize_damping.py
    deps:
      - src/zubov_exp
      - experiments/ne39/summarize_damping.py
    params:
      - conf/config.yaml:
      - conf/experiment/ne39_damping.yaml:
      - conf/experiment/ne39_ivalues.yaml:
      - conf/system/ne39.yaml:
      - conf/sampler/uniform.yaml:
      - conf/solver/batched.yaml:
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
    cmd: .venv/bin/python -m zubov_exp +experiment=ne39_recipe
    deps:
      - src/zubov_exp
    params:
      - conf/config.yaml:
      - conf/experiment/ne39_recipe.yaml:
      - conf/experiment/ne39_ivalues.yaml:
      - conf/system/ne39.yaml:
      - conf/sampler/uniform.yaml:
      - conf/solver/batched.yaml:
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
    cmd: .venv/bin/python -m zubov_exp +experiment=ne39 'stages=[generate,train,evaluate]'
    deps:
      - src/zubov_exp
    params:
      - conf/config.yaml:
      - conf/experiment/ne39.yaml:
      - conf/experiment/ne39_ivalues.yaml:
      - conf/system/ne39.yaml:
      - conf/sampler/uniform.yaml:
      - conf/solver/batched.yaml:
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

  # Layered DAGs of the swing equation and of W (paper Figs. fig_Pei, fig_z) and their
  # compositional features |V|, r_max, L_max (zubov_exp.plotting.dag). ~10 s.
  dags:
    cmd: .venv/bin/python -m zubov_exp +experiment=ne39_ivalues 'stages=[dags]' name=ne39
    deps:
      - src/zubov_exp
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
      - .venv/bin/python -m zubov_exp -m +experiment=ablation_alpha zubov.alpha=0.02,0.04,0.08,0.16,0.32
      - rm -f paper_figures/abl_alpha_*.png
    deps:
      - src/zubov_exp
    params:
      - conf/config.yaml:
      - conf/experiment/ablation_alpha.yaml:
      - conf/experiment/ne39_recipe.yaml:
      - conf/experiment/ne39_ivalues.yaml:
      - conf/system/ne39.yaml:
      - conf/sampler/uniform.yaml:
      - conf/solver/batched.yaml:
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
      - .venv/bin/python -m zubov_exp -m +experiment=ablation_M zubov.M=40,60,120,250,1000 zubov.alpha=null,0.08
      - rm -f paper_figures/abl_M_*.png
    deps:
      - src/zubov_exp
    params:
      - conf/config.yaml:
      - conf/experiment/ablation_M.yaml:
      - conf/experiment/ne39_recipe.yaml:
      - conf/experiment/ne39_ivalues.yaml:
      - conf/system/ne39.yaml:
      - conf/sampler/uniform.yaml:
      - conf/solver/batched.yaml:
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
      - .venv/bin/python -m zubov_exp -m +experiment=ablation_size network.depth=2,4,8,16 network.width=10,20,40,80
      - rm -f paper_figures/abl_size_*.png
    deps:
      - src/zubov_exp
    params:
      - conf/config.yaml:
      - conf/experiment/ablation_size.yaml:
      - conf/experiment/ne39_recipe.yaml:
      - conf/experiment/ne39_ivalues.yaml:
      - conf/system/ne39.yaml:
      - conf/sampler/uniform.yaml:
      - conf/solver/batched.yaml:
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
      - .venv/bin/python -m zubov_exp -m +experiment=ablation_data data.n_traj_train=750,1500,3000,6000,12000
      - rm -f paper_figures/abl_data_*.png
    deps:
      - src/zubov_exp
    params:
      - conf/config.yaml:
      - conf/experiment/ablation_data.yaml:
      - conf/experiment/ne39_recipe.yaml:
      - conf/experiment/ne39_ivalues.yaml:
      - conf/system/ne39.yaml:
      - conf/sampler/uniform.yaml:
      - conf/solver/batched.yaml:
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
    cmd: .venv/bin/python experiments/ablations/summarize.py
    deps:
      - src/zubov_exp
      - experiments/ablations/summarize.py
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

# Numbers for `dvc metrics show` / `dvc metrics diff` (all are stage outputs above).
metrics:
  - paper_figures/metrics/vdp/tanh.json
  - paper_figures/metrics/vdp/ivalues.json
  - paper_figures/metrics/vdp/levelcurves.json
  - paper_figures/metrics/vdp/generate.json
  - paper_figures/metrics/vdp/train.json
  - paper_figures/metrics/vdp/evaluate.json
  - paper_figures/metrics/ne39/topology.json
  - paper_figures/metrics/ne39/ivalues.json
  - paper_figures/metrics/ne39_damping.json
  - paper_figures/metrics/ne39_recipe/generate.json
  - paper_figures/metrics/ne39_recipe/train.json
  - paper_figures/metrics/ne39_recipe/evaluate.json
  - paper_figures/metrics/ne39/generate.json
  - paper_figures/metrics/ne39/train.json
  - paper_figures/metrics/ne39/evaluate.json
  - paper_figures/metrics/ne39/dags.json
  - paper_figures/metrics/ablations.json

# Summary figures for `dvc plots show` (images).
plots:
  - paper_figures/ne39_stable_fraction_vs_D.png
  - paper_figures/ablation_alpha.png
  - paper_figures/ablation_M.png
  - paper_figures/ablation_size.png
  - paper_figures/ablation_data.png
