"""What every stage gets: the typed config, the system, output folders and the tracker."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

from zubov_exp.config import AppConfig
from zubov_exp.executors import Executor, make_executor
from zubov_exp.systems.base import Box, System
from zubov_exp.tracking import Tracker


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
        return Path(self.cfg.paths.figures)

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
        """``paper_figures/metrics/<name>/<stage>.json``; also sent to MLflow."""
        path = self.figures / "metrics" / self.cfg.name / f"{stage}.json"
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps(metrics, indent=2, sort_keys=True) + "\n")
        self.tracker.metrics({f"{stage}.{k}": v for k, v in metrics.items()})
        self.tracker.artifact(path, "metrics")
        return path
