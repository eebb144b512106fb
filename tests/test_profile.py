"""zubov_exp.profile: one switch (ZUBOV_EXP_PROFILE=small or +profile=small) that every kind
of entry point honours by itself: the Hydra app, its sweeps, the certificates, the summaries,
the scaling study and the console script."""

from __future__ import annotations

import json
import sys
from types import SimpleNamespace

import pytest
from hydra import compose, initialize_config_dir
from hydra._internal.core_plugins.basic_sweeper import BasicSweeper
from hydra.core.override_parser.overrides_parser import OverridesParser
from omegaconf import OmegaConf

from zubov_exp import profile
from zubov_exp.config import register
from zubov_exp.paths import CONF_DIR, REPO_ROOT

#: the sweeps dvc.yaml spelled on its command lines before they moved into the experiment
#: configs (hydra.sweeper.params): the full multirun must still run these members
OLD_COMMAND_SWEEPS = {
    "ablation_alpha": ["zubov.alpha=0.02,0.04,0.08,0.16,0.32"],
    "ablation_M": ["zubov.M=40,60,120,250,1000", "zubov.alpha=null,0.08"],
    "ablation_size": ["network.depth=2,4,8,16", "network.width=10,20,40,80"],
    "ablation_data": ["data.n_traj_train=750,1500,3000,6000,12000"],
    "ne39_damping": ["system.D=50,75,100,110,125,150,200"],
}
#: what experiments/small/run.py made of those command lines when it rewrote them (first,
#: middle and last of one swept key, first and last of each key of a grid, data sizes / 10)
OLD_SMALL_SWEEPS = {
    "ablation_alpha": ["zubov.alpha=0.02,0.08,0.32"],
    "ablation_M": ["zubov.M=40,1000", "zubov.alpha=null,0.08"],
    "ablation_size": ["network.depth=2,16", "network.width=10,80"],
    "ablation_data": ["data.n_traj_train=75,300,1200"],
    "ne39_damping": ["system.D=50,110,200"],
}


@pytest.fixture
def small_env(monkeypatch):
    monkeypatch.setenv(profile.ENV, "small")


@pytest.fixture
def tmp_repo(monkeypatch, tmp_path):
    """The profile's folders under tmp_path (its REPO_ROOT), so that nothing lands in the tree."""
    monkeypatch.setattr(profile, "REPO_ROOT", tmp_path)
    return tmp_path


def _compose(*overrides: str):
    register()
    with initialize_config_dir(str(CONF_DIR), version_base="1.3"):
        return compose("config", overrides=list(overrides), return_hydra_config=True)


def members(params: dict, arguments: list[str] = ()) -> list[list[str]]:
    """The members Hydra's basic sweeper runs for ``params`` (hydra.sweeper.params) and the
    command line's ``arguments``: its own parsing and splitting (BasicSweeper.sweep)."""
    lines = [f"{k}={v}" for k, v in params.items()] + list(arguments)
    overrides = OverridesParser.create().parse_overrides(lines)
    return [list(m) for chunk in BasicSweeper.split_arguments(overrides, None) for m in chunk]


def _thinned(cfg):
    profile.ThinSweeps().on_multirun_start(cfg)
    return OmegaConf.to_container(cfg.hydra.sweeper.params)


# --- the switch ------------------------------------------------------------------------------------

def test_no_variable_no_profile(monkeypatch):
    monkeypatch.delenv(profile.ENV, raising=False)
    assert profile.active() is None and not profile.is_small()
    argv = ["+experiment=vdp", "paths.publish=true"]
    assert profile.hydra_overrides(argv) == argv
    assert profile.cap(20000, profile.CERTIFY_N) == 20000
    assert profile.figures_root() == REPO_ROOT / "paper_figures"
    assert profile.output_path("paper_figures/x.json") == profile.Path("paper_figures/x.json")


def test_unknown_profile_is_one_line_and_exit_2(monkeypatch, capsys):
    monkeypatch.setenv(profile.ENV, "big")
    with pytest.raises(SystemExit) as exc:
        profile.active()
    err = capsys.readouterr().err
    assert exc.value.code == 2 and err.count("\n") == 1
    assert "ZUBOV_EXP_PROFILE='big': expected one of [small] or unset" in err


def test_the_app_appends_the_profile_once_after_the_experiment(small_env):
    argv = ["-m", "+experiment=ablation_alpha", "paths.publish=true", "hydra.launcher.n_jobs=2"]
    assert profile.hydra_overrides(argv) == [*argv, "+profile=small"]
    given = ["+experiment=vdp", "+profile=small"]
    assert profile.hydra_overrides(given) == given  # chosen on the command line: not twice


def test_app_main_adds_the_profile_itself(small_env, monkeypatch):
    """__main__.main, the one place: the Hydra app sees +profile=small on its command line."""
    import zubov_exp.__main__ as entry

    seen = {}
    monkeypatch.setattr(entry, "app", lambda: seen.setdefault("argv", list(sys.argv[1:])))
    monkeypatch.setattr(sys, "argv", ["zubov_exp", "+experiment=vdp", "paths.publish=true"])
    entry.main()
    assert seen["argv"] == ["+experiment=vdp", "paths.publish=true", "+profile=small"]


def test_the_variable_composes_the_small_profile(small_env):
    cfg = _compose(*profile.hydra_overrides(["+experiment=vdp_nn", "paths.publish=true"]))
    full = _compose("+experiment=vdp_nn", "paths.publish=true")
    assert cfg.profile == "small" and full.profile is None
    assert cfg.paths.outputs.endswith("outputs/small")
    assert cfg.paths.figures.endswith("outputs/small/paper_figures")
    assert cfg.evaluate.export is None and full.evaluate.export is not None
    assert cfg.trainer.max_epochs == 4 < full.trainer.max_epochs


def test_output_paths_move_under_outputs_small(small_env, tmp_repo, tmp_path_factory):
    assert profile.output_path(tmp_repo / "paper_figures/metrics/vdp/c.json") == \
        tmp_repo / "outputs/small/paper_figures/metrics/vdp/c.json"
    assert profile.output_path(tmp_repo / "models/wecc") == tmp_repo / "outputs/small/models/wecc"
    assert profile.output_path(tmp_repo / "outputs/x.json") == tmp_repo / "outputs/x.json"
    elsewhere = tmp_path_factory.mktemp("elsewhere") / "c.json"
    assert profile.output_path(elsewhere) == elsewhere
    assert profile.figures_root() == tmp_repo / "outputs/small/paper_figures"


# --- sweeps ----------------------------------------------------------------------------------------

@pytest.mark.parametrize("experiment", sorted(OLD_COMMAND_SWEEPS))
def test_full_sweep_has_the_old_commands_members(experiment):
    """The sweeps moved from dvc.yaml's commands into the experiment configs: the full multirun
    runs the same members, in the same order, as the old command line did."""
    cfg = _compose(f"+experiment={experiment}")
    params = OmegaConf.to_container(cfg.hydra.sweeper.params)
    assert members(params) == members({}, OLD_COMMAND_SWEEPS[experiment])
    # the command line still beats the config for the same key (Hydra's rule)
    key = next(iter(params))
    got = members(params, [f"{key}=7"])
    rest = members({k: v for k, v in params.items() if k != key}, [f"{key}=7"])
    assert sorted(map(sorted, got)) == sorted(map(sorted, rest))


@pytest.mark.parametrize("experiment", sorted(OLD_SMALL_SWEEPS))
def test_small_profile_thins_the_sweeps_as_run_py_did(experiment):
    cfg = _compose(f"+experiment={experiment}", "+profile=small")
    assert "small_profile" in cfg.hydra.callbacks
    assert members(_thinned(cfg)) == members({}, OLD_SMALL_SWEEPS[experiment])


def test_without_the_profile_no_sweep_is_thinned():
    cfg = _compose("+experiment=ablation_alpha")
    assert "small_profile" not in cfg.hydra.callbacks


def test_thinning_rule():
    assert profile.thin(list("abcde"), 3) == ["a", "c", "e"]
    assert profile.thin(list("abcd"), 2) == ["a", "d"]
    assert profile.thin(["a", "b"], 3) == ["a", "b"]
    with pytest.raises(ValueError, match="keep must be 2 or 3, got 4"):
        profile.thin(list("abcde"), 4)
    assert profile.thin_params({"x": "1", "y": "range(1,8)"}) == {"x": "1", "y": "1,4,7"}


def test_other_sweepers_are_left_alone():
    cfg = OmegaConf.create({"hydra": {"sweeper": {"_target_": "hydra_plugins.optuna.OptunaSweeper",
                                                  "params": {"zubov.alpha": "interval(0.01,1)"}}}})
    profile.ThinSweeps().on_multirun_start(cfg)
    assert cfg.hydra.sweeper.params["zubov.alpha"] == "interval(0.01,1)"


# --- the non-Hydra commands -------------------------------------------------------------------------

def test_certify_takes_its_small_sizes_and_never_attaches(small_env, tmp_repo, monkeypatch):
    import zubov_exp.certify as certify
    import zubov_exp.models.io as io
    from zubov_exp.certify.__main__ import main

    seen = {}

    def statistical(model, system, n, **kw):
        seen["n"] = n
        return SimpleNamespace(to_dict=lambda: {"kind": "statistical", "level": 0.5, "n": n})

    monkeypatch.setattr(certify, "certify_statistical", statistical)
    monkeypatch.setattr(io, "attach_certificate", lambda *a: pytest.fail("attached under the profile"))
    out = tmp_repo / "paper_figures/metrics/vdp/c.json"
    rc = main(["--model", str(REPO_ROOT / "models/vdp"), "--system", "vdp", "--kind", "statistical",
               "--n", "20000", "--out", str(out), "--attach"])
    assert rc == 0 and seen["n"] == profile.CERTIFY_N
    small_out = tmp_repo / "outputs/small/paper_figures/metrics/vdp/c.json"
    assert json.loads(small_out.read_text())["n"] == profile.CERTIFY_N
    assert not (tmp_repo / "paper_figures").exists()


def test_certify_formal_small_form(small_env, tmp_repo):
    from zubov_exp.certify.__main__ import small_profile

    args = SimpleNamespace(n=20000, min_width=None, out=str(tmp_repo / "paper_figures/m/f.json"),
                           figure=str(tmp_repo / "paper_figures/f.png"), attach=False, model="models/vdp")
    small_profile(args)
    assert args.min_width == pytest.approx(profile.CERTIFY_MIN_WIDTH, rel=0, abs=1e-15)
    assert args.figure == str(tmp_repo / "outputs/small/paper_figures/f.png")
    args.min_width = 0.05  # coarser than the profile's: kept
    small_profile(args)
    assert args.min_width == pytest.approx(0.05, rel=0, abs=1e-15)


def test_summaries_read_and_write_the_profiles_folder(small_env, tmp_repo):
    from zubov_exp.studies import summarize_damping

    figs = tmp_repo / "outputs/small/paper_figures"
    for D, k in ((50, 300), (200, 360)):
        run = figs / "metrics" / f"ne39_D{D}"
        run.mkdir(parents=True)
        (run / "ivalues.json").write_text(json.dumps({
            "n_converged": k, "n_samples": 400, "stable_fraction": k / 400, "suggested_M": 60.0,
            "seconds_per_point": 0.01}))
    out = summarize_damping.main([])
    assert [r["D"] for r in out["rows"]] == [50.0, 200.0]
    assert (figs / "metrics/ne39_damping.json").is_file()
    assert (figs / "ne39_stable_fraction_vs_D.png").is_file()
    assert not (tmp_repo / "paper_figures").exists()


def test_ablation_summary_defaults_to_the_profiles_folder(small_env, tmp_repo, monkeypatch):
    from zubov_exp.studies import summarize_ablations

    seen = {}
    monkeypatch.setattr(summarize_ablations, "main", lambda m, f: seen.update(metrics=m, figures=f))
    summarize_ablations.cli([])
    assert seen == {"metrics": tmp_repo / "outputs/small/paper_figures/metrics",
                    "figures": tmp_repo / "outputs/small/paper_figures"}
    summarize_ablations.cli(["--figures", str(tmp_repo / "paper_figures")])  # moved, never there
    assert seen["figures"] == tmp_repo / "outputs/small/paper_figures"


def test_scaling_runs_at_toy_size_in_the_profiles_folders(small_env, tmp_repo, monkeypatch):
    from zubov_exp.studies import scaling

    class Stop(Exception):
        pass

    seen = {}

    def run_members(args, budget, widths, executor=None):
        seen.update(args=args, budget=budget)
        raise Stop

    monkeypatch.setattr(scaling, "run_members", run_members)
    with pytest.raises(Stop):
        scaling.main(["--ship", str(tmp_repo / "models/wecc")])
    args = seen["args"]
    assert args.small and seen["budget"] is scaling.SMALL
    assert args.figures == tmp_repo / "outputs/small/paper_figures"
    assert args.outputs == tmp_repo / "outputs/small"
    assert args.ship == tmp_repo / "outputs/small/models/wecc"


def test_console_script_skips_the_studies_without_a_small_form(small_env, capsys):
    from zubov_exp import cli

    assert cli.main(["study", "threshold"]) == 0
    assert "skipped in the small profile" in capsys.readouterr().err


def test_clean_removes_member_figures_of_the_profiles_folder(small_env, tmp_repo, capsys):
    figs = tmp_repo / "outputs/small/paper_figures"
    figs.mkdir(parents=True)
    for name in ("abl_alpha_0.02_x.png", "abl_alpha_0.32_y.png", "abl_alpha_summary.json", "vdp.png"):
        (figs / name).write_text("x")
    committed = tmp_repo / "paper_figures"
    committed.mkdir()
    (committed / "abl_alpha_0.02_x.png").write_text("x")
    assert profile.clean(["paper_figures/abl_alpha_*.png"]) == 0
    assert sorted(p.name for p in figs.iterdir()) == ["abl_alpha_summary.json", "vdp.png"]
    assert (committed / "abl_alpha_0.02_x.png").exists()  # the profile never touches paper_figures/


def test_clean_without_a_profile_cleans_paper_figures(monkeypatch, tmp_repo):
    monkeypatch.delenv(profile.ENV, raising=False)
    (tmp_repo / "paper_figures").mkdir()
    (tmp_repo / "paper_figures/abl_M_40_x.png").write_text("x")
    assert profile.clean(["paper_figures/abl_M_*.png"]) == 0
    assert not list((tmp_repo / "paper_figures").iterdir())


@pytest.mark.parametrize("pattern", ["abl_*.png", "paper_figures/metrics/*", "paper_figures/../x", "paper_figures/"])
def test_clean_refuses_a_pattern_outside_paper_figures(pattern, capsys):
    assert profile.clean([pattern]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and repr(pattern) in err and "expected paper_figures/PATTERN" in err


def test_clean_checks_every_pattern_before_removing(monkeypatch, tmp_repo, capsys):
    monkeypatch.delenv(profile.ENV, raising=False)
    (tmp_repo / "paper_figures").mkdir()
    (tmp_repo / "paper_figures/abl_M_40_x.png").write_text("x")
    assert profile.clean(["paper_figures/abl_M_*.png", "models/*"]) == 2
    assert (tmp_repo / "paper_figures/abl_M_40_x.png").exists()
    assert profile.clean([]) == 2 and "usage: zubov-exp clean" in capsys.readouterr().out


@pytest.mark.parametrize("module", profile.NO_SMALL_FORM)
def test_a_study_without_a_small_form_refuses_the_profile(module, small_env, monkeypatch, capsys):
    """Run by hand as ``python -m MODULE`` under the profile, a study of the shipped models
    stops before it reads or writes anything (it would write paper_figures/)."""
    import importlib

    main = SimpleNamespace(__spec__=SimpleNamespace(name=module))
    monkeypatch.setitem(sys.modules, "__main__", main)
    with pytest.raises(SystemExit) as exc:
        importlib.import_module(module).main([])
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip()
    assert module in err and profile.ENV in err and len(err.splitlines()) == 1


def test_without_the_profile_a_study_is_not_refused(monkeypatch):
    monkeypatch.delenv(profile.ENV, raising=False)
    monkeypatch.setitem(sys.modules, "__main__", SimpleNamespace(
        __spec__=SimpleNamespace(name="zubov_exp.studies.threshold")))
    profile.refuse_without_small_form()  # returns: nothing to refuse
    assert profile.active() is None
