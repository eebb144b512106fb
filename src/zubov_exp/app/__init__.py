"""The Hydra app: stages as plain functions ``run_x(ctx) -> dict`` (callable from tests)."""

from zubov_exp.app.main import run

__all__ = ["run"]
