"""Typed (structured) configs for the Hydra app.

The YAML groups in ``conf/`` merge into these dataclasses, so a misspelt key or a value of
the wrong type fails at composition, and :func:`validate` (which builds the dataclasses,
running their ``__post_init__`` checks) rejects out-of-range values before any work starts.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Optional

from hydra.core.config_store import ConfigStore
from omegaconf import MISSING, DictConfig, OmegaConf

from zubov_exp.analysis import alpha_for
from zubov_exp.checks import choices_text, require_positive
from zubov_exp.errors import ConfigError
from zubov_exp.models.config import NetworkConfig, TrainerConfig
from zubov_exp.models.io import DEFAULT_LEVEL
from zubov_exp.paths import REPO_ROOT
from zubov_exp.samplers import SAMPLERS
from zubov_exp.solvers.choices import SOLVERS


def _positive(owner: str, **values: Any) -> None:
    for key, v in values.items():
        if v is not None:
            require_positive(f"{owner}.{key}", v, ConfigError)


def _one_of(key: str, value: Any, choices) -> None:
    if value not in choices:
        raise ConfigError(f"{key} must be {choices_text(choices)}, got {value!r}")


@dataclass
class SamplerConfig:
    """Initial states in a box (default: the system's region); ``kind`` names one of
    :data:`zubov_exp.samplers.SAMPLERS` (``uniform``, ``sobol``)."""

    kind: str = "uniform"
    n: int = 3000
    seed: int = 0
    low: Optional[list[float]] = None
    high: Optional[list[float]] = None

    def __post_init__(self) -> None:
        _one_of("sampler.kind", self.kind, SAMPLERS)
        if self.n < 1:
            raise ConfigError(f"sampler.n must be >= 1, got {self.n}")
        if (self.low is None) != (self.high is None):
            raise ConfigError("sampler.low and sampler.high must be given together (or neither)")
        if self.low is not None:
            if len(self.low) != len(self.high):
                raise ConfigError(
                    f"sampler.low has {len(self.low)} entries but sampler.high has {len(self.high)}"
                )
            for i, (lo, hi) in enumerate(zip(self.low, self.high)):
                if not lo < hi:
                    raise ConfigError(
                        f"sampler region needs low < high; coordinate {i} has low={lo} >= high={hi}"
                    )


@dataclass
class SolverConfig:
    """Algorithm 1 solver: ``name`` is one of :data:`zubov_exp.solvers.choices.SOLVERS`
    (``auto``, the default: the compiled kernel where the system has one, else ``batched``;
    ``batched``: ours, torch; ``scipy``: solve_ivp per sample); ``method``, ``rtol`` and
    ``atol`` default to that solver's (``conf/solver/*.yaml`` reads them with the
    ``solver_default`` resolver)."""

    name: str = "auto"  # as conf/config.yaml's defaults list
    method: Optional[str] = None
    rtol: Optional[float] = None
    atol: Optional[float] = None
    device: str = "cpu"
    batch_size: Optional[int] = None
    dT: float = 1.0
    t_max: float = 1.0e4
    x_max: float = 1.0e6
    compile: bool = False  # batched: the torch.compile-d fused step (zubov_values(compile=...))

    def __post_init__(self) -> None:
        _one_of("solver.name", self.name, SOLVERS)
        _positive("solver", rtol=self.rtol, atol=self.atol, dT=self.dT, t_max=self.t_max,
                  x_max=self.x_max, batch_size=self.batch_size)


@dataclass
class ZubovConfig:
    """Algorithm 1's constants. ``alpha: null`` means ``20 / M`` (the paper's rule)."""

    M: float = 200.0
    alpha: Optional[float] = None
    delta_I: float = 1.0e-6

    def __post_init__(self) -> None:
        _positive("zubov", M=self.M, alpha=self.alpha, delta_I=self.delta_I)

    @property
    def alpha_value(self) -> float:
        return alpha_for(self.M, self.alpha)


@dataclass
class LevelCurvesConfig:
    """The level-curve figure of a 2-D system: V on a grid of ``n x n`` points."""

    n: int = 201
    levels: list[float] = field(default_factory=lambda: [0.7, 0.8, 0.99])
    boundary_margin: float = 0.02

    def __post_init__(self) -> None:
        if self.n < 3:
            raise ConfigError(f"levelcurves.n must be >= 3, got {self.n}")
        for v in self.levels:
            if not 0 < v < 1:
                raise ConfigError(f"levelcurves.levels must lie in (0, 1), got {v}")


@dataclass
class ExecutorConfig:
    """Where Algorithm 1's shards run (``conf/executor/``; :mod:`zubov_exp.executors`).

    ``serial``: one after another in this process (the default). ``dask``: as Dask tasks on a
    ``distributed.LocalCluster`` of ``n_workers`` processes with ``threads_per_worker`` torch
    threads each, started for the run; or on the scheduler at ``address``; or on the cluster
    that ``cluster`` instantiates (a ``_target_`` such as ``dask_jobqueue.SLURMCluster``,
    scaled to ``jobs`` jobs). The results do not depend on the executor.
    """

    name: str = "serial"
    address: Optional[str] = None
    n_workers: int = 2
    threads_per_worker: int = 1
    cluster: Optional[dict[str, Any]] = None
    jobs: int = 1

    def __post_init__(self) -> None:
        from zubov_exp.executors import EXECUTORS

        _one_of("executor.name", self.name, EXECUTORS)
        for key in ("n_workers", "threads_per_worker", "jobs"):
            v = getattr(self, key)
            if not isinstance(v, int) or v < 1:
                raise ConfigError(f"executor.{key} must be a positive integer, got {v!r}")


@dataclass
class TrackingConfig:
    """MLflow. ``uri: null`` means a SQLite store ``<paths.outputs>/mlflow.db`` (``outputs/mlflow.db``)."""

    enabled: bool = True
    uri: Optional[str] = None
    experiment: Optional[str] = None
    run_name: Optional[str] = None


@dataclass
class PathsConfig:
    """Where a run writes. ``outputs``: shards, data sets, the trained model, Hydra's logs and
    the MLflow store. ``figures``: figures and ``metrics/<name>/<stage>.json``; null means
    ``<root>/paper_figures`` when the run publishes and ``<outputs>/figures`` otherwise.

    ``publish``: whether the run writes the committed results, ``paper_figures/`` and the
    ``evaluate.export`` folder under ``models/``. Only the dvc.yaml stages set it, so that a
    user's run of the same experiment leaves the repository (and ``dvc status``) untouched; a
    profile (``+profile=small``) never publishes, even with ``paths.publish=true`` on the
    command line (:attr:`zubov_exp.app.context.Context.publish`).
    """

    root: str = str(REPO_ROOT)
    figures: Optional[str] = None
    outputs: str = str(REPO_ROOT / "outputs")
    publish: bool = False

    def figures_dir(self, publish: bool) -> Path:
        """``figures`` if set, else ``paper_figures/`` when publishing, else ``<outputs>/figures``."""
        if self.figures is not None:
            return Path(self.figures)
        return Path(self.root) / "paper_figures" if publish else Path(self.outputs) / "figures"

    def published_folder(self, path: str | Path) -> Optional[str]:
        """The committed result folder under ``root`` (``paper_figures`` or ``models``) that
        ``path`` lies in (a relative path counts from ``root``), or None."""
        p = Path(self.root, path).resolve()
        for name in ("paper_figures", "models"):
            if p.is_relative_to((Path(self.root) / name).resolve()):
                return name
        return None


@dataclass
class FaultOnConfig:
    """Extra Algorithm 2 data along NE39 fault-on trajectories (``data.fault_on``; null: none).

    ``n_per_bus`` states per fault of ``buses`` in the training split (``n_per_bus_eval`` in
    the validation and calibration splits, own seeds), drawn by
    :func:`zubov_exp.data.fault_on.fault_on_states` with the remaining fields, labelled
    by Algorithm 1 like the box samples (``k`` trajectory points each) and added to them;
    ``boundary_pairs`` bisections between its stable and unstable training samples.
    """

    buses: list[int] = field(default_factory=lambda: list(range(1, 30)))
    n_per_bus: int = 1500
    n_per_bus_eval: int = 300
    boundary_pairs: int = 0
    t_max: float = 2.0
    angle_limit: float = 3.141592653589793
    noise_omega: float = 1.0
    noise_delta: float = 0.15
    clean_fraction: float = 0.25
    time_power: float = 0.7
    starts: int = 1
    start_omega: float = 0.0
    start_delta: float = 0.0

    def __post_init__(self) -> None:
        if not self.buses:
            raise ConfigError("data.fault_on.buses must name at least one bus, got []")
        for key in ("n_per_bus", "n_per_bus_eval", "starts"):
            if getattr(self, key) < 1:
                raise ConfigError(f"data.fault_on.{key} must be >= 1, got {getattr(self, key)}")
        if self.boundary_pairs < 0:
            raise ConfigError(f"data.fault_on.boundary_pairs must be >= 0, got {self.boundary_pairs}")
        _positive("data.fault_on", t_max=self.t_max, angle_limit=self.angle_limit,
                  time_power=self.time_power)
        for a, b in (("noise_omega", "noise_delta"), ("start_omega", "start_delta")):
            if getattr(self, a) < 0 or getattr(self, b) < 0:
                raise ConfigError(f"data.fault_on.{a} and {b} must be >= 0, got "
                                  f"{getattr(self, a)} and {getattr(self, b)}")
        if not 0.0 <= self.clean_fraction <= 1.0:
            raise ConfigError(f"data.fault_on.clean_fraction must lie in [0, 1], got {self.clean_fraction}")

    def sampling(self) -> dict:
        """The keyword arguments of ``fault_on_states`` besides system, n and seed."""
        return {k: getattr(self, k) for k in ("t_max", "angle_limit", "noise_omega", "noise_delta",
                                              "clean_fraction", "time_power", "starts",
                                              "start_omega", "start_delta")}


@dataclass
class DataConfig:
    """Algorithm 2 data sets: ``n_traj`` states of S_0 per split plus trajectory points.

    ``k`` points per stable trajectory (the paper: 4) in every split; ``n_traj_train`` and
    ``k_train`` (if set) override them for the training split only (validation stays built
    like the paper's), and ``unstable_points_train`` adds points along
    unstable trajectories (label 1) to training -- both are free labels from trajectories
    that Algorithm 1 computes anyway.
    """

    n_traj: int = 6000
    n_traj_train: Optional[int] = None
    #: states of the calibration split (default ``n_traj``): a classifier's threshold
    #: calibrated on 6,000 states moves the false-unstable rate by ~0.2 % (its sampling error)
    n_traj_calib: Optional[int] = None
    k: int = 4
    k_train: Optional[int] = None
    unstable_points_train: int = 0
    sampler: str = "uniform"
    train_seed: int = 100
    val_seed: int = 101
    test_seed: int = 102
    test: bool = False
    calib_seed: int = 103
    calib: bool = False  # a calibration set for the classifier's threshold (model.kind)
    record_n: int = 241
    record_t: float = 60.0
    #: training only: bisection between this many (stable, unstable) sample pairs, with
    #: every evaluated point added (labels concentrated at the DOA boundary)
    boundary_pairs: int = 0
    boundary_steps: int = 10
    #: at most this many pairs (the small profile's cap; an experiment without bisection
    #: keeps none)
    boundary_pairs_max: Optional[int] = None
    #: states along NE39 fault-on trajectories added to every split (:class:`FaultOnConfig`)
    fault_on: Optional[FaultOnConfig] = None
    #: at most this many fault-on states per fault and split, and at most
    #: ``boundary_pairs_max`` of its bisection pairs (the small profile's caps)
    fault_on_per_bus_max: Optional[int] = None

    def __post_init__(self) -> None:
        if self.n_traj < 1:
            raise ConfigError(f"data.n_traj must be >= 1, got {self.n_traj}")
        for key in ("n_traj_train", "n_traj_calib"):
            v = getattr(self, key)
            if v is not None and v < 1:
                raise ConfigError(f"data.{key} must be >= 1, got {v}")
        for key in ("k", "k_train", "unstable_points_train"):
            v = getattr(self, key)
            if v is not None and v < 0:
                raise ConfigError(f"data.{key} must be >= 0, got {v}")
        _one_of("data.sampler", self.sampler, SAMPLERS)
        if len({self.train_seed, self.val_seed, self.test_seed, self.calib_seed}) < 4:
            raise ConfigError("data.train_seed, val_seed, test_seed and calib_seed must differ "
                              "(independent sets)")
        if self.fault_on_per_bus_max is not None and self.fault_on_per_bus_max < 1:
            raise ConfigError(f"data.fault_on_per_bus_max must be >= 1, got {self.fault_on_per_bus_max}")
        if self.boundary_pairs_max is not None and self.boundary_pairs_max < 0:
            raise ConfigError(f"data.boundary_pairs_max must be >= 0, got {self.boundary_pairs_max}")
        if self.boundary_pairs < 0 or self.boundary_steps < 1:
            raise ConfigError(f"data.boundary_pairs must be >= 0 and data.boundary_steps >= 1, got "
                              f"{self.boundary_pairs} and {self.boundary_steps}")
        if self.record_n < 2:
            raise ConfigError(f"data.record_n must be >= 2, got {self.record_n}")
        _positive("data", record_t=self.record_t)

    @property
    def n_boundary_pairs(self) -> int:
        """``boundary_pairs``, capped by ``boundary_pairs_max``."""
        cap = self.boundary_pairs_max
        return self.boundary_pairs if cap is None else min(self.boundary_pairs, cap)

    def splits(self) -> dict[str, int]:
        out = {"train": self.train_seed, "val": self.val_seed}
        if self.test:
            out["test"] = self.test_seed
        if self.calib:
            out["calib"] = self.calib_seed
        return out


@dataclass
class ModelConfig:
    """``regressor``: one network for V (the paper). ``classifier_regressor``: a classifier of
    ``V = 1`` (the ``network`` architecture with a sigmoid output) beside a regressor trained on
    the stable points. The classifier's threshold is ``threshold`` if set, else calibrated on
    ``data.calib`` so that at most ``false_unstable_target`` of its stable samples are called
    unstable if that is set, else so that at most ``false_stable_target`` of its unstable samples
    are called stable (stage ``study_threshold`` shows the trade-off)."""

    kind: str = "regressor"
    false_stable_target: float = 0.005
    threshold: Optional[float] = None
    #: the classifier's architecture, composed from the ``network`` group (a defaults entry
    #: ``/network@model.classifier: trig``; on the command line ``network@model.classifier=paper``
    #: or ``model.classifier.width=20``); its output is always a sigmoid. null = ``network``
    classifier: Optional[NetworkConfig] = None
    #: how the classifier is fitted, composed from the ``trainer`` group (a defaults entry
    #: ``/trainer@model.classifier_trainer: large``; on the command line
    #: ``model.classifier_trainer.lbfgs_steps=0``); null = ``trainer``, as for the regressor
    classifier_trainer: Optional[TrainerConfig] = None
    #: if set (with ``threshold`` null), ``theta`` is calibrated on the calibration set's stable
    #: uniform samples instead: at most this fraction of them score above it (false unstable),
    #: the operating point of "false stable at a given false-unstable rate"
    false_unstable_target: Optional[float] = None

    def __post_init__(self) -> None:
        if self.kind not in ("regressor", "classifier_regressor"):
            raise ConfigError(
                f"model.kind must be 'regressor' or 'classifier_regressor', got {self.kind!r}")
        if self.threshold is not None and not 0 < self.threshold < 1:
            raise ConfigError(f"model.threshold must lie in (0, 1), got {self.threshold}")
        if self.false_unstable_target is not None:
            if not 0 < self.false_unstable_target < 1:
                raise ConfigError("model.false_unstable_target must lie in (0, 1), got "
                                  f"{self.false_unstable_target}")
            if self.threshold is not None:
                raise ConfigError(f"model.threshold = {self.threshold} and model.false_unstable_target"
                                  f" = {self.false_unstable_target}: set one of them, the other null")
        if not 0 <= self.false_stable_target < 1:
            raise ConfigError(
                f"model.false_stable_target must lie in [0, 1), got {self.false_stable_target}")


@dataclass
class EvaluateConfig:
    """Verdict level: V_NN < level is called stable (0.99 = the paper's outer level curve)."""

    level: float = DEFAULT_LEVEL
    export: Optional[str] = None  # copy the trained model here (e.g. models/ne39)

    def __post_init__(self) -> None:
        if not 0 < self.level <= 1:
            raise ConfigError(f"evaluate.level must lie in (0, 1], got {self.level}")


#: The NE39 study's fault cases (``CCTConfig.fault_cases``' default): a fault at each
#: generator bus 30-39 cleared without a trip, and six faults cleared by opening a branch at
#: the bus; its figure's four cases.
NE39_CCT_CASES = [[b, None] for b in range(30, 40)] + [
    [16, [16, 17]], [4, [4, 14]], [21, [21, 22]], [26, [26, 29]], [15, [15, 16]], [2, [2, 3]]]
NE39_CCT_FIGURE_CASES = [[31, None], [34, None], [38, None], [16, [16, 17]]]


def fault_case_list(key: str, value) -> list[tuple[int, tuple[int, int] | None]]:
    """``value`` (entries ``bus`` or ``[bus, null]`` or ``[bus, [a, b]]``, bus numbers of
    the case file) as ``[(bus, None or (a, b))]``; a ``ConfigError`` naming the bad entry
    otherwise. Whether the buses and branches exist is the grid's to say (at the first case)."""
    def is_int(v):
        return isinstance(v, int) and not isinstance(v, bool)

    items = list(value) if isinstance(value, (list, tuple)) else None
    if not items:
        raise ConfigError(f"{key} must be a non-empty list of faults (bus, or [bus, null], or "
                          f"[bus, [a, b]] with a tripped branch a-b), got {value!r}")
    out = []
    for entry in items:
        entry = list(entry) if isinstance(entry, (list, tuple)) else entry
        if is_int(entry):
            out.append((entry, None))
            continue
        ok = isinstance(entry, list) and len(entry) == 2 and is_int(entry[0])
        line = entry[1] if ok else None
        if ok and line is not None:
            line = list(line) if isinstance(line, (list, tuple)) else line
            ok = isinstance(line, list) and len(line) == 2 and all(is_int(v) for v in line)
        if not ok:
            raise ConfigError(f"{key}: each fault must be a bus number, [bus, null] or [bus, "
                              f"[a, b]] (a tripped branch a-b), got {entry!r}")
        out.append((entry[0], None if line is None else (line[0], line[1])))
    return out


@dataclass
class CCTConfig:
    """Stage ``cct`` (critical clearing times of a grid's faults,
    :mod:`zubov_exp.transient.study`): the cases ``fault_cases`` by ``time_domain``,
    ``zubov`` and (no trip) ``nn`` with ``model``. The defaults are the NE39 study's (its 16
    cases, ``models/ne39_transient``); another grid's experiment sets its own
    (conf/experiment/wecc_cct.yaml). ``tol`` and ``t_range`` default to those of
    ``critical_clearing_time`` (tests/test_cct.py holds them equal); the study's command line
    takes its defaults from here, so that it computes what the ``ne39_cct`` stage does
    (tests/test_cct_study_defaults.py). ``model``: NE39's is the no-slip V_NN trained also on
    fault-on states (conf/experiment/ne39_transient.yaml); the states at clearing lie far
    outside the region of the plain ``models/ne39``, whose verdict there is an
    extrapolation. ``andes``: the JSON of ANDES's CCTs of the same grid that
    :mod:`zubov_exp.studies.andes_check` wrote; the summary sets ANDES's seconds per CCT
    beside the three methods' (the study does not rerun ANDES)."""

    tol: float = 1e-3                # final bracket width (s)
    t_range: list[float] = field(default_factory=lambda: [0.01, 2.0])  # clearing times searched (s)
    model: Optional[str] = "models/ne39_transient"  # V_NN folder for method nn (null: nn skipped)
    # faults: bus, [bus, null] (no trip) or [bus, [a, b]] (branch a-b opened at clearing)
    fault_cases: list[Any] = field(default_factory=lambda: [list(c) for c in NE39_CCT_CASES])
    # the four cases of the V(x_f(t_c)) figure (those missing from the table are left out)
    figure_cases: list[Any] = field(
        default_factory=lambda: [list(c) for c in NE39_CCT_FIGURE_CASES])
    cases: Optional[int] = None      # the first N of fault_cases only (null: all)
    curve_points: int = 40           # clearing times per V(x_f(t_c)) curve of the figure
    andes: Optional[str] = None      # andes_check's JSON of ANDES CCTs (null: no comparison)

    def __post_init__(self) -> None:
        if len(self.t_range) != 2 or not 0 < self.t_range[0] < self.t_range[1]:
            raise ConfigError(f"cct.t_range must be [lo, hi] clearing times with 0 < lo < hi s, "
                              f"got {list(self.t_range)}")
        if not 0 < self.tol < self.t_range[1] - self.t_range[0]:
            raise ConfigError(f"cct.tol must lie in (0, {self.t_range[1] - self.t_range[0]:g}) s "
                              f"(the range's width), got {self.tol}")
        _positive("cct", cases=self.cases, curve_points=self.curve_points)
        fault_case_list("cct.fault_cases", self.fault_cases)
        fault_case_list("cct.figure_cases", self.figure_cases)
        if self.andes is not None and not (REPO_ROOT / self.andes).is_file():
            raise ConfigError(f"cct.andes must be the JSON file of ANDES CCTs that "
                              f"studies/andes_check wrote (e.g. paper_figures/metrics/wecc/"
                              f"andes_cct.json), got {self.andes!r}: no such file")


STAGES = ("ivalues", "tanh", "levelcurves", "topology", "dags", "generate", "generate_fault_on",
          "train", "evaluate", "cct")


@dataclass
class AppConfig:
    name: str = "default"
    stages: list[str] = field(default_factory=lambda: ["ivalues"])
    system: Any = MISSING
    sampler: SamplerConfig = field(default_factory=SamplerConfig)
    solver: SolverConfig = field(default_factory=SolverConfig)
    zubov: ZubovConfig = field(default_factory=ZubovConfig)
    levelcurves: LevelCurvesConfig = field(default_factory=LevelCurvesConfig)
    data: DataConfig = field(default_factory=DataConfig)
    network: NetworkConfig = field(default_factory=NetworkConfig)
    model: ModelConfig = field(default_factory=ModelConfig)
    trainer: TrainerConfig = field(default_factory=TrainerConfig)
    evaluate: EvaluateConfig = field(default_factory=EvaluateConfig)
    cct: CCTConfig = field(default_factory=CCTConfig)
    tracking: TrackingConfig = field(default_factory=TrackingConfig)
    executor: ExecutorConfig = field(default_factory=ExecutorConfig)
    paths: PathsConfig = field(default_factory=PathsConfig)
    progress: bool = True
    #: set by conf/profile/<name>.yaml (``small``): figures carry it in their titles
    profile: Optional[str] = None
    #: rows per resumable shard: larger shards run the slow tail of unstable samples fewer
    #: times; smaller ones lose less on interruption
    shard_size: int = 3000
    #: ``stage.metric`` (e.g. ``evaluate.val_rmse``) that the run returns to Hydra, the value
    #: an Optuna sweep minimises; null returns the last stage's ``stable_fraction``
    objective: Optional[str] = None

    def __post_init__(self) -> None:
        if self.model.kind == "classifier_regressor" and not self.data.calib:
            raise ConfigError("model.kind=classifier_regressor needs data.calib=true "
                              "(a calibration set for the classifier's threshold)")
        if self.shard_size < 1:
            raise ConfigError(f"shard_size must be >= 1, got {self.shard_size}")
        bad = [s for s in self.stages if s not in STAGES]
        if bad:
            raise ConfigError(f"unknown stage(s) {bad}; expected a list from {list(STAGES)}")


def _solver_default(name: str, key: str):
    if name not in SOLVERS:
        raise ConfigError(f"solver_default: solver must be {choices_text(SOLVERS)}, got {name!r}")
    return getattr(SOLVERS[name], key)


def register() -> None:
    """Put the schema in Hydra's ConfigStore (``conf/config.yaml`` lists it first) and the
    ``solver_default`` resolver (``${solver_default:batched,rtol}``) in OmegaConf."""
    ConfigStore.instance().store(name="app_schema", node=AppConfig)
    OmegaConf.register_new_resolver("solver_default", _solver_default, replace=True)


def validate(cfg: DictConfig) -> AppConfig:
    """Build the typed config, running every range check; raises :class:`ConfigError`."""
    try:
        obj = OmegaConf.to_object(cfg)
    except ConfigError:
        raise
    except Exception as exc:  # OmegaConf wraps errors raised in __post_init__
        cause = exc
        while cause.__cause__ is not None or cause.__context__ is not None:
            nxt = cause.__cause__ or cause.__context__
            if isinstance(nxt, ConfigError):
                raise nxt from None
            cause = nxt
        raise ConfigError(str(exc)) from exc
    return obj
