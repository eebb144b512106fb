"""The one registry of app stages: ``@stage("name")`` binds a function ``run(ctx) -> dict``
to a name of :data:`zubov_exp.config.STAGES` (the list the typed config validates against).

The stage modules (``app/stages.py``, ``app/learning.py``, ``app/fault_on.py``,
``app/topology.py``, ``app/dags.py``, ``app/cct.py``) feed it when imported;
``app/main.py`` imports them and reads :data:`STAGE_FUNCTIONS`.
"""

from __future__ import annotations

from typing import Callable

from zubov_exp.config import STAGES

#: stage name -> function, filled by :func:`stage`
STAGE_FUNCTIONS: dict[str, Callable] = {}


def stage(name: str) -> Callable[[Callable], Callable]:
    """Register the decorated function as the app stage ``name``."""
    if name not in STAGES:
        raise ValueError(f"stage {name!r} is not declared in zubov_exp.config.STAGES {list(STAGES)}")

    def bind(fn: Callable) -> Callable:
        if name in STAGE_FUNCTIONS:
            raise ValueError(f"stage {name!r} registered twice ({STAGE_FUNCTIONS[name].__qualname__} "
                             f"and {fn.__qualname__})")
        STAGE_FUNCTIONS[name] = fn
        return fn

    return bind


def stage_functions() -> dict[str, Callable]:
    """Every declared stage with its function; raises if a declared stage has none."""
    missing = [s for s in STAGES if s not in STAGE_FUNCTIONS]
    if missing:
        raise RuntimeError(f"stage(s) {missing} declared in zubov_exp.config.STAGES but not registered")
    return dict(STAGE_FUNCTIONS)
