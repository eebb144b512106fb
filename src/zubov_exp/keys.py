"""Stable hashes that name finished work (shards, data sets, a resumable fit).

A leaf module (numpy and the standard library only), so that any layer can key its files
without importing another layer: :mod:`zubov_exp.data` names its shards and data sets with
it, :mod:`zubov_exp.models.train` its resume checkpoint.
"""

from __future__ import annotations

import hashlib
import json

import numpy as np


def config_key(*parts) -> str:
    """A stable hash of JSON-serialisable parts (configs, seeds, array bytes)."""
    h = hashlib.sha256()
    for p in parts:
        if isinstance(p, np.ndarray):
            h.update(np.ascontiguousarray(p).tobytes())
        else:
            h.update(json.dumps(p, sort_keys=True, default=str).encode())
    return h.hexdigest()[:16]


__all__ = ["config_key"]
