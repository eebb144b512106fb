"""Metrics of Algorithm 2: pure numpy functions of predicted and true ``V``."""

from zubov_exp.metrics.regression import error_stats, split_rmse, verdict_confusion

__all__ = ["error_stats", "split_rmse", "verdict_confusion"]
