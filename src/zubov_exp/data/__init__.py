"""Data on disk: resumable sharded computation (and, later, Algorithm 2 data sets)."""

from zubov_exp.data.shards import config_key, run_sharded

__all__ = ["config_key", "run_sharded"]
