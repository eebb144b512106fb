"""Transient stability of NE39 faults: fault cases, post-fault systems, CCT search.

- :func:`critical_clearing_time` -> :class:`CCTResult` (methods ``time_domain``, ``zubov``,
  ``nn``); :func:`critical_clearing_times` for a list of faults (``nn``: all at once)
- :func:`post_fault_system`, :class:`PostFaultNE39` -- the post-fault system as a System
  (with a tripped branch: in the frame rotating at the steady frequency offset)
- :func:`fault_case`, :class:`FaultCase` -- a checked fault and its fault-on trajectory
- :func:`no_slip_verdict` -- the time-domain reference verdict of one trajectory

This room sits beside the systems: it builds Systems and calls the solvers and models;
the network code stays in :mod:`zubov_exp.systems.ne39_fault`.
"""

from zubov_exp.transient.cct import CCTResult, critical_clearing_time, critical_clearing_times
from zubov_exp.transient.criterion import Verdict, no_slip_verdict
from zubov_exp.transient.faults import FaultCase, fault_case
from zubov_exp.transient.postfault import PostFaultNE39, post_fault_system

__all__ = ["CCTResult", "FaultCase", "PostFaultNE39", "Verdict", "critical_clearing_time",
           "critical_clearing_times",
           "fault_case", "no_slip_verdict", "post_fault_system"]
