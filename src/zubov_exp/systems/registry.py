"""Find systems by name: each ``conf/system/<name>.yaml`` names its class with ``_target_``.

Adding a system is one module plus one config file; no registry edit is needed.
"""

from __future__ import annotations

import inspect
from typing import Any

from omegaconf import DictConfig, OmegaConf

from zubov_exp.paths import CONF_DIR
from zubov_exp.systems.base import System


def available_systems() -> list[str]:
    """Names of every system config in ``conf/system/``."""
    return sorted(p.stem for p in (CONF_DIR / "system").glob("*.yaml"))


def system_config(name: str) -> DictConfig:
    path = CONF_DIR / "system" / f"{name}.yaml"
    if not path.is_file():
        raise ValueError(
            f"unknown system {name!r}; expected one of {available_systems()} "
            f"(configs in {CONF_DIR / 'system'})"
        )
    return OmegaConf.load(path)


def build_system(cfg: Any) -> System:
    """Instantiate a system from a config node with ``_target_`` and its parameters.

    Unknown parameters raise ``ValueError`` naming the parameter and the accepted ones.
    """
    from hydra.utils import get_class

    node = OmegaConf.to_container(cfg, resolve=True) if isinstance(cfg, DictConfig) else dict(cfg)
    target = node.pop("_target_", None)
    if target is None:
        raise ValueError(f"system config needs a _target_ naming the System class, got {node}")
    cls = get_class(target)
    params = inspect.signature(cls.__init__).parameters
    accepted = [p for p in params if p != "self"]
    unknown = [k for k in node if k not in accepted]
    if unknown:
        raise ValueError(
            f"system {cls.__name__}: unknown parameter(s) {unknown}; accepted: {accepted}"
        )
    system = cls(**node)
    if not isinstance(system, System):
        raise TypeError(f"{target} built {type(system).__name__}, which is not a System")
    return system


def load_system(name: str, **overrides: Any) -> System:
    """Build the system ``conf/system/<name>.yaml``, with keyword overrides of its parameters.

    >>> sys = load_system("vdp")
    >>> sys.dim
    2
    """
    cfg = system_config(name)
    unknown = [k for k in overrides if k not in cfg]
    if unknown:
        accepted = [k for k in cfg if k != "_target_"]
        raise ValueError(f"system {name!r}: unknown parameter(s) {unknown}; accepted: {accepted}")
    for k, v in overrides.items():
        cfg[k] = _plain(v)
    return build_system(cfg)


def _plain(v: Any) -> Any:
    """numpy scalars/arrays (and lists of them) as plain Python values, which OmegaConf stores."""
    import numpy as np

    if isinstance(v, (np.ndarray, np.generic)):
        return v.tolist()
    if isinstance(v, (list, tuple)):
        return [_plain(u) for u in v]
    return v
