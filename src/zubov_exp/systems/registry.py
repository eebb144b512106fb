"""Find systems by name: each ``conf/system/<name>.yaml`` names its class with ``_target_``.

Adding a system is one module plus one config file; no registry edit is needed. A system from
its equations is one YAML file (``_target_: zubov_exp.systems.ExpressionSystem``), in
``conf/system/`` or anywhere: :func:`load_system` takes its path.
"""

from __future__ import annotations

import inspect
import os
from pathlib import Path
from typing import Any

from omegaconf import DictConfig, OmegaConf

from zubov_exp.paths import CONF_DIR
from zubov_exp.systems.base import System


def available_systems() -> list[str]:
    """Names of every system config in ``conf/system/``."""
    return sorted(p.stem for p in (CONF_DIR / "system").glob("*.yaml"))


def is_system_path(name: str) -> bool:
    """Whether ``name`` means a file (``*.yaml`` / ``*.yml`` or a path with a folder), not a
    bare name of ``conf/system/``."""
    s = str(name)
    return s.endswith((".yaml", ".yml")) or "/" in s or os.sep in s


def system_config(name: str | os.PathLike) -> DictConfig:
    """The config of system ``name``: ``conf/system/<name>.yaml``, or the YAML file ``name``
    (a path: it ends in ``.yaml`` / ``.yml`` or names a folder). A system from equations
    (:class:`~zubov_exp.systems.ExpressionSystem`) without a ``name`` key gets the file's stem."""
    if isinstance(name, os.PathLike) or is_system_path(name):
        path = Path(name).expanduser()
        if not path.is_file():
            raise ValueError(f"system file {str(name)!r} not found (a system is a name of "
                             f"{available_systems()} or the path of a YAML file)")
    else:
        path = CONF_DIR / "system" / f"{name}.yaml"
        if not path.is_file():
            raise ValueError(
                f"unknown system {name!r}; expected one of {available_systems()} "
                f"(configs in {CONF_DIR / 'system'}) or the path of a YAML file"
            )
    try:
        cfg = OmegaConf.load(path)
    except Exception as err:  # a YAML syntax error: one line naming the file
        first = next((ln.strip() for ln in str(err).splitlines() if ln.strip()), type(err).__name__)
        raise ValueError(f"system file {str(path)!r} is not valid YAML: {first}") from None
    if not isinstance(cfg, DictConfig):
        raise ValueError(f"system file {str(path)!r} must hold a mapping with _target_, got "
                         f"{type(cfg).__name__}")
    if _is_expression(cfg.get("_target_")) and cfg.get("name") is None:
        cfg.name = path.stem
    return cfg


def _is_expression(target: Any) -> bool:
    return isinstance(target, str) and target.rpartition(".")[2] == "ExpressionSystem"


def build_system(cfg: Any) -> System:
    """Instantiate a system from a config node with ``_target_`` and its parameters.

    Unknown parameters raise ``ValueError`` naming the parameter and the accepted ones.
    """
    from hydra.utils import get_class

    node = OmegaConf.to_container(cfg, resolve=True) if isinstance(cfg, DictConfig) else dict(cfg)
    target = node.pop("_target_", None)
    if target is None:
        raise ValueError(f"system config needs a _target_ naming the System class, got {node}")
    if _is_expression(target) and node.get("name") is None:
        choice = _hydra_system_choice()
        if choice:
            node["name"] = choice
    try:
        cls = get_class(target)
    except Exception as err:
        raise ValueError(f"system config: _target_ {target!r} does not name a class "
                         f"({type(err).__name__})") from None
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


def _hydra_system_choice() -> str | None:
    """The ``system`` option Hydra composed (``system=mine`` -> ``mine``), when inside a run."""
    try:
        from hydra.core.hydra_config import HydraConfig

        if not HydraConfig.initialized():
            return None
        choice = HydraConfig.get().runtime.choices.get("system")
    except Exception:  # not in a Hydra run, or no choices recorded
        return None
    return None if choice is None else Path(str(choice)).stem


def load_system(name: str | os.PathLike, /, **overrides: Any) -> System:
    """Build the system ``conf/system/<name>.yaml`` (or the YAML file ``name``, see
    :func:`system_config`), with keyword overrides of its parameters.

    For a system from equations, an override names a top-level key (``f``, ``region``,
    ``params``, ...) or one of its ``params`` (``load_system("my.yaml", mu=2.0)``).

    >>> sys = load_system("vdp")
    >>> sys.dim
    2
    """
    cfg = system_config(name)
    params = cfg.get("params") if _is_expression(cfg.get("_target_")) else None
    pnames = list(params) if isinstance(params, DictConfig) else []
    unknown = [k for k in overrides if k not in cfg and k not in pnames]
    if unknown:
        accepted = [k for k in cfg if k != "_target_"] + pnames
        raise ValueError(f"system {str(name)!r}: unknown parameter(s) {unknown}; accepted: {accepted}")
    for k, v in overrides.items():
        if k in cfg:
            cfg[k] = _plain(v)
        else:
            cfg.params[k] = _plain(v)
    return build_system(cfg)


def _plain(v: Any) -> Any:
    """numpy scalars/arrays (and lists of them) as plain Python values, which OmegaConf stores."""
    import numpy as np

    if isinstance(v, (np.ndarray, np.generic)):
        return v.tolist()
    if isinstance(v, (list, tuple)):
        return [_plain(u) for u in v]
    return v
