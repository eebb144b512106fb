"""Algorithm 1's stopping rules, written once for every integrator.

After each trial step a sample stops

* as ``DIVERGED`` if ``|x - x_e|_inf > x_max``, or that distance is not a number (the state
  is not finite), or the step size has collapsed (:func:`step_failed`) while the error
  estimate was not finite (f is not finite ahead: the state is leaving);
* as ``POLE_SLIP`` if the system's unstable event fired (:meth:`System.unstable_event`);
* as ``EXCEEDED_M`` if ``z > M``;
* as ``CONVERGED`` at a chunk end ``k dT`` if ``dz/dt = W(x(k dT)) < delta_I`` (the paper's
  ``Delta z / Delta t`` in the limit of a small step, so that the rule does not depend on
  the step size);
* as ``TIME_CAP`` at a chunk end past ``t_max`` (V = 1: a cap never calls a sample stable);
* as ``STEP_FAILED`` if the step size collapsed for any other reason;

and where several hold, the first in this list names the status.

Why one function on plain operators instead of a numba ufunc beside a scalar copy:
:func:`decide` uses only ``>``, ``<``, ``==``, ``!=``, ``&``, ``|``, ``+``, ``-``, ``*`` and
``abs``, which mean the same on Python floats and bools, numpy arrays, torch tensors (CPU
and GPU, no host round trip) and numba scalars. So the torch batch paths call it on whole
tensors, the scipy reference on the floats of one sample, and the numba kernel
(:mod:`zubov_exp.solvers.kernel`) calls :data:`decide_nb`, the same source compiled by
``njit``. A numba ``@vectorize`` ufunc would serve numpy arrays only (torch on a GPU would
need a copy to the host per step) and still want a second, scalar form for the kernel.
The status is chosen by arithmetic (``s + (c - s) * flag``) instead of ``where``, which
torch and numba scalars spell differently.
"""

from __future__ import annotations

from numba import njit

from zubov_exp.solvers.result import Status

CONVERGED = int(Status.CONVERGED)
EXCEEDED_M = int(Status.EXCEEDED_M)
DIVERGED = int(Status.DIVERGED)
TIME_CAP = int(Status.TIME_CAP)
STEP_FAILED = int(Status.STEP_FAILED)
POLE_SLIP = int(Status.POLE_SLIP)

#: A step smaller than this times ``max(|t|, 1)`` has collapsed (``Status.STEP_FAILED``).
STEP_FLOOR = 1e-13


def step_failed(h, t):
    """The step size collapsed: ``h < 1e-13 max(|t|, 1)``, or it is not a number (a first
    step from non-finite norms; it would never end otherwise). Scalars or arrays."""
    return (h < STEP_FLOOR) | (h < STEP_FLOOR * abs(t)) | (h != h)


def decide(z, w, dev_x, t, at_chunk, failed, bad_eval, slipped, M, delta_I, t_max, x_max):
    """``(done, status)`` of samples after a step (scalars, numpy arrays or torch tensors).

    ``z``: the Zubov integral so far; ``w``: ``W(x)`` at the current state (read only where
    ``at_chunk``: the state sits at a chunk end); ``dev_x``: ``|x - x_e|_inf`` (NaN where
    the state is not finite); ``t``: the time reached; ``failed``: :func:`step_failed` of
    the proposed next step; ``bad_eval``: the last trial step's error estimate was not
    finite; ``slipped``: the system's unstable event fired (``False`` for systems without
    one). ``status`` is an int (or int64 array) of :class:`Status`, meaningful where
    ``done``. See the module docstring for the rules and their precedence.
    """
    diverged = (dev_x > x_max) | (dev_x != dev_x) | (failed & bad_eval)
    exceeded = z > M
    converged = at_chunk & (w < delta_I)
    capped = at_chunk & (t >= t_max)
    done = diverged | slipped | exceeded | converged | capped | failed
    st = STEP_FAILED
    st = st + (TIME_CAP - st) * capped
    st = st + (CONVERGED - st) * converged
    st = st + (EXCEEDED_M - st) * exceeded
    st = st + (POLE_SLIP - st) * slipped
    st = st + (DIVERGED - st) * diverged
    return done, st


#: :func:`step_failed` and :func:`decide` for numba scalars (the same source, compiled).
step_failed_nb = njit(cache=True)(step_failed)
decide_nb = njit(cache=True)(decide)

__all__ = ["CONVERGED", "DIVERGED", "EXCEEDED_M", "POLE_SLIP", "STEP_FAILED", "STEP_FLOOR",
           "TIME_CAP", "decide", "decide_nb", "step_failed", "step_failed_nb"]
