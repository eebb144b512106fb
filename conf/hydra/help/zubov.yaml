# `python -m zubov_exp --help`: the experiments and the main keys instead of Hydra's generic
# text. ${zubov_experiments:} is a resolver of zubov_exp.__main__ (conf/experiment/*.yaml with
# the first sentence of each file's comment); ${...} of a key shows its value as composed, so
# `python -m zubov_exp +experiment=ne39 --help` shows ne39's values.
app_name: zubov_exp
header: ""
footer: ""
template: |
  Domains of attraction from Zubov's equation (Kang, Sun & Xu); see README.md.

  Usage:
    python -m zubov_exp +experiment=NAME [key=value ...]      one run
    python -m zubov_exp -m +experiment=NAME key=a,b,c ...     a sweep, one run per value
    python -m zubov_exp +experiment=NAME +profile=small       the same at toy sizes, into outputs/small/

  Experiments (+experiment=NAME, conf/experiment/NAME.yaml):
  ${zubov_experiments:}

  Main keys (key=value; shown as composed with the arguments given):
    stages=${stages}   a list from:
      [${zubov_stages:}]
    zubov.M=${zubov.M}  zubov.alpha=${zubov.alpha}  zubov.delta_I=${zubov.delta_I}   (alpha null = 20 / M)
    sampler.n=${sampler.n}  sampler.kind=${sampler.kind}  sampler.seed=${sampler.seed}
    solver.rtol=${solver.rtol}  solver.atol=${solver.atol}  solver.t_max=${solver.t_max}  solver.device=${solver.device}
    data.n_traj=${data.n_traj}  trainer.max_epochs=${trainer.max_epochs}  evaluate.export=${evaluate.export}
    paths.figures=${paths.figures}
    paths.outputs=${paths.outputs}
    tracking.enabled=${tracking.enabled}  tracking.uri=${tracking.uri}   (null = sqlite:///<paths.outputs>/mlflow.db)
    system.<parameter>=...   e.g. system.mu=2.0 (vdp), system.D=50 (ne39)

  Groups (group=option):
  $APP_CONFIG_GROUPS

  --cfg job prints the whole composed config; --hydra-help shows Hydra's own flags.
  A bad key or value stops the run with one line and exit code 2 (ZUBOV_DEBUG=1: full traceback).
