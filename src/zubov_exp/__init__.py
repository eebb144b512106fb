"""zubov_exp: domains of attraction from Zubov's equation (Kang, Sun & Xu), reproducible.

Public API (stable; documented in the README):

- :func:`load_system` -- build a system from ``conf/system/<name>.yaml``
- :func:`available_systems` -- the names ``load_system`` accepts
- :func:`zubov_values` -- Algorithm 1 on a batch of initial states
- :class:`ZubovResult` -- what ``zubov_values`` returns
- :class:`System`, :class:`Box` -- to write a system of your own
- :func:`load_model` -- a trained V_NN (:class:`ZubovModel`): ``model(x)``, ``model.predict_doa(x)``
- :func:`certify_statistical`, :func:`certify_formal` -- certified level sets of a V_NN
- :func:`critical_clearing_time` -- the CCT of an NE39 fault (:class:`CCTResult`), by time
  domain, Algorithm 1 or V_NN; :func:`critical_clearing_times` -- those of a list of faults
  (by V_NN all at once)
"""

from zubov_exp.systems import Box, System, available_systems, load_system

__all__ = ["Box", "System", "available_systems", "load_system"]
__version__ = "0.1.0"

from zubov_exp.solvers import Status, ZubovParams, ZubovResult, zubov_values  # noqa: E402

__all__ += ["Status", "ZubovParams", "ZubovResult", "zubov_values"]

from zubov_exp.models import ZubovModel, load_model  # noqa: E402

__all__ += ["ZubovModel", "load_model"]

#: attributes imported on first use (PEP 562), so that ``import zubov_exp`` -- and with it
#: every pipeline stage's code closure -- does not pull in the certification and
#: transient-stability rooms, which no app stage runs
_LAZY = {"certify_formal": "zubov_exp.certify", "certify_statistical": "zubov_exp.certify",
         "CCTResult": "zubov_exp.transient", "critical_clearing_time": "zubov_exp.transient",
         "critical_clearing_times": "zubov_exp.transient"}
__all__ += list(_LAZY)


def __getattr__(name: str):
    if name in _LAZY:
        import importlib

        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'zubov_exp' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY))
