"""Data on disk: resumable sharded computation and Algorithm 2's labelled data sets."""

from zubov_exp.data.boundary import add_boundary_points
from zubov_exp.data.datasets import DataSets, dataset_hash, finished_file
from zubov_exp.data.generate import build_dataset, generate_rows, label_trajectories
from zubov_exp.data.shards import config_key, run_sharded

__all__ = ["DataSets", "add_boundary_points", "build_dataset", "config_key", "dataset_hash",
           "finished_file", "generate_rows", "label_trajectories", "run_sharded"]
