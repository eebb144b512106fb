"""Algorithm 1's stopping rules (zubov_exp.solvers.rules): every status and its precedence,
the same answers on Python scalars, numpy arrays, torch tensors and numba scalars."""

import numpy as np
import pytest
import torch

from zubov_exp import Status
from zubov_exp.solvers.rules import decide, decide_nb, step_failed, step_failed_nb

P = dict(M=10.0, delta_I=1e-6, t_max=100.0, x_max=1e3)
#: (z, w, dev_x, t, at_chunk, failed, bad_eval, slipped) -> expected (done, status)
CASES = [
    ((1.0, 1e-3, 0.5, 3.0, False, False, False, False), (False, None)),  # nothing yet
    ((1.0, 1e-3, 0.5, 3.0, True, False, False, False), (False, None)),  # chunk end, W too big
    ((1.0, 1e-7, 0.5, 3.0, True, False, False, False), (True, Status.CONVERGED)),
    ((1.0, 1e-7, 0.5, 3.0, False, False, False, False), (False, None)),  # W small off a chunk end
    ((11.0, 1e-3, 0.5, 3.0, False, False, False, False), (True, Status.EXCEEDED_M)),
    ((1.0, 1e-3, 2e3, 3.0, False, False, False, False), (True, Status.DIVERGED)),
    ((1.0, 1e-3, np.nan, 3.0, False, False, False, False), (True, Status.DIVERGED)),
    ((1.0, 1e-3, np.inf, 3.0, False, False, False, False), (True, Status.DIVERGED)),
    ((1.0, 1e-3, 0.5, 3.0, False, True, True, False), (True, Status.DIVERGED)),  # f not finite ahead
    ((1.0, 1e-3, 0.5, 3.0, False, True, False, False), (True, Status.STEP_FAILED)),
    ((1.0, 1e-3, 0.5, 100.0, True, False, False, False), (True, Status.TIME_CAP)),
    ((1.0, 1e-3, 0.5, 100.0, False, False, False, False), (False, None)),  # cap at chunk ends only
    ((1.0, 1e-3, 0.5, 3.0, False, False, False, True), (True, Status.POLE_SLIP)),
    # precedence: diverged > pole slip > z > M > converged > time cap > step failed
    ((11.0, 1e-7, 2e3, 100.0, True, True, False, True), (True, Status.DIVERGED)),
    ((11.0, 1e-7, 0.5, 100.0, True, True, False, True), (True, Status.POLE_SLIP)),
    ((11.0, 1e-7, 0.5, 100.0, True, True, False, False), (True, Status.EXCEEDED_M)),
    ((1.0, 1e-7, 0.5, 100.0, True, True, False, False), (True, Status.CONVERGED)),
    ((1.0, 1e-3, 0.5, 100.0, True, True, False, False), (True, Status.TIME_CAP)),
]


def _check(done, st, want):
    assert bool(done) == want[0]
    if want[0]:
        assert int(st) == int(want[1])


@pytest.mark.parametrize("args,want", CASES)
def test_every_status_on_python_and_numba_scalars(args, want):
    _check(*decide(*args, **P), want)
    _check(*decide_nb(*args, *P.values()), want)


def test_arrays_and_tensors_give_the_scalar_answers():
    cols = list(zip(*(a for a, _ in CASES)))
    np_args = [np.array(c) for c in cols]
    t_args = [torch.tensor(c) for c in cols]
    for done, st in (decide(*np_args, **P), decide(*t_args, **P)):
        done, st = np.asarray(done), np.asarray(st)
        for k, (_, want) in enumerate(CASES):
            _check(done[k], st[k], want)


def test_no_event_is_a_plain_false_for_every_kind():
    z, w, dev, t = (torch.tensor([1.0, 11.0]), torch.tensor([1e-7, 1e-7]),
                    torch.tensor([0.5, 0.5]), torch.tensor([3.0, 3.0]))
    at = torch.tensor([True, False])
    done, st = decide(z, w, dev, t, at, torch.tensor([False, False]), torch.tensor([False, False]),
                      False, **P)
    assert done.tolist() == [True, True]
    assert st.tolist() == [Status.CONVERGED, Status.EXCEEDED_M]


@pytest.mark.parametrize("h,t,want", [(1e-14, 0.0, True), (1e-12, 0.0, False),
                                      (1e-12, 1e2, True), (1e-10, 1e2, False),
                                      (1e-12, -1e2, True), (np.nan, 1.0, True)])
def test_step_failed_is_h_below_1e13_max_abs_t_1(h, t, want):
    assert bool(step_failed(h, t)) is want
    assert bool(step_failed_nb(h, t)) is want
    assert bool(step_failed(torch.tensor([h]), torch.tensor([t]))[0]) is want
