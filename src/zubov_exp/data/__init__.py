"""Data on disk: resumable sharded computation and Algorithm 2's labelled data sets."""

from zubov_exp.data.generate import build_dataset, generate_rows, label_trajectories
from zubov_exp.data.shards import config_key, run_sharded

__all__ = ["build_dataset", "config_key", "generate_rows", "label_trajectories", "run_sharded"]
