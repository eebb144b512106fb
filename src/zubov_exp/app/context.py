"""What every stage gets: the typed config, the system, output folders and the tracker.

Where results go: a run publishes (writes the committed ``paper_figures/`` and exports the
trained model to ``evaluate.export`` under ``models/``) only with ``paths.publish=true``, which
the dvc.yaml stages pass, and never with a profile. Any other run writes its figures and
metrics to ``paths.figures`` or, if that is null, ``<paths.outputs>/figures``.
"""

from __future__ import annotations

import json
import logging
from dataclasses import dataclass, field
from pathlib import Path

from zubov_exp.config import AppConfig
from zubov_exp.errors import ConfigError
from zubov_exp.executors import Executor, make_executor
from zubov_exp.systems.base import Box, System
from zubov_exp.tracking import Tracker

log = logging.getLogger(__name__)


@dataclass
class Context:
    cfg: AppConfig
    system: System
    tracker: Tracker = field(default_factory=Tracker)
    _executor: Executor | None = field(default=None, init=False, repr=False)

    def __post_init__(self) -> None:
        # the angle inputs of the networks read the system's angle indices (a system fact)
        self.cfg.network = self.cfg.network.for_system(self.system)
        if self.cfg.model.classifier is not None:
            self.cfg.model.classifier = self.cfg.model.classifier.for_system(self.system)
        paths = self.cfg.paths
        if paths.publish and not self.publish:
            log.info("profile %s: paths.publish=true ignored (a profile never publishes); "
                     "figures and metrics go to %s", self.cfg.profile, self.figures)
        folder = paths.published_folder(self.figures)
        if folder is not None and not self.publish:
            raise ConfigError(
                f"paths.figures={paths.figures} lies in the committed {folder}/, which only a "
                f"publishing run writes (paths.publish=true, the dvc.yaml stages"
                f"{'; never a profile' if self.cfg.profile else ''}); name a folder outside it")

    @property
    def publish(self) -> bool:
        """Whether this run writes the committed results: ``paths.publish`` and no profile
        (command-line overrides beat a profile's values, so a profile cannot unset the flag
        that the dvc.yaml commands it reuses pass)."""
        return self.cfg.paths.publish and self.cfg.profile is None

    def executor(self) -> Executor:
        """Where Algorithm 1's shards run (``executor.*``), started on first use."""
        if self._executor is None:
            self._executor, _ = make_executor(self.cfg.executor)
        return self._executor

    def close(self) -> None:
        """Stop what the run started (a Dask cluster)."""
        if self._executor is not None:
            self._executor.close()
            self._executor = None

    @property
    def figures(self) -> Path:
        """Figures and ``metrics/``: ``paper_figures/`` when publishing, else
        ``<paths.outputs>/figures`` (``paths.figures`` overrides either)."""
        return self.cfg.paths.figures_dir(self.publish)

    @property
    def outputs(self) -> Path:
        return Path(self.cfg.paths.outputs) / self.cfg.name

    def sampling_box(self) -> Box:
        s = self.cfg.sampler
        if s.low is None:
            return self.system.region
        if len(s.low) != self.system.dim:
            raise ValueError(
                f"sampler.low/high have {len(s.low)} entries but system '{self.system.name}' "
                f"has dim {self.system.dim}"
            )
        return Box(s.low, s.high)

    def solver_kwargs(self) -> dict:
        s, z = self.cfg.solver, self.cfg.zubov
        return dict(M=z.M, alpha=z.alpha, delta_I=z.delta_I, solver=s.name, method=s.method,
                    rtol=s.rtol, atol=s.atol, dT=s.dT, t_max=s.t_max, x_max=s.x_max,
                    device=s.device, batch_size=s.batch_size,
                    **({"compile": True} if s.compile else {}))  # absent when off: same keys

    def figure(self, stem: str) -> Path:
        return self.figures / f"{stem}.png"

    def write_metrics(self, stage: str, metrics: dict) -> Path:
        """``<figures>/metrics/<name>/<stage>.json``; also sent to MLflow."""
        path = self.figures / "metrics" / self.cfg.name / f"{stage}.json"
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps(metrics, indent=2, sort_keys=True) + "\n")
        self.tracker.metrics({f"{stage}.{k}": v for k, v in metrics.items()})
        self.tracker.artifact(path, "metrics")
        return path
