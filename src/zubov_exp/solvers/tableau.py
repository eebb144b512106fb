"""Butcher tableaus of embedded explicit Runge--Kutta pairs.

A new method is a new :class:`Tableau` instance: the stepping core in
:mod:`zubov_exp.solvers.rk` reads nothing else.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Tableau:
    """An embedded explicit RK pair.

    Attributes
    ----------
    name : str
    order : int
        Order of the propagated solution (``b``).
    error_order : int
        Order of the embedded solution; the step controller uses
        ``exponent = 1 / (min(order, error_order) + 1)``.
    c, a, b : arrays
        Nodes, the strictly lower-triangular stage matrix (s x s) and the weights.
    e : array
        ``b - b_hat``: the local error estimate is ``h * sum_i e_i k_i``.
    fsal : bool
        First-same-as-last: the last stage is ``f(y_new)`` and is reused as the next ``k_1``.
    dense : array or None
        Continuous extension, where the pair has one of this form: ``y(t0 + u h)`` is the
        cubic Hermite interpolant of ``(y, f)`` at the step's ends plus
        ``u^2 (1 - u)^2 h sum_i dense_i k_i``.
    """

    name: str
    order: int
    error_order: int
    c: np.ndarray
    a: np.ndarray
    b: np.ndarray
    e: np.ndarray
    fsal: bool
    dense: np.ndarray | None = None

    @property
    def stages(self) -> int:
        return int(self.b.size)

    def check(self, tol: float = 1e-14) -> None:
        """Consistency conditions: row sums of ``a`` equal ``c``; ``b`` and ``b_hat`` sum to 1."""
        if not np.allclose(self.a.sum(1), self.c, atol=tol):
            raise ValueError(f"{self.name}: row sums of a differ from c")
        if abs(self.b.sum() - 1) > tol or abs((self.b - self.e).sum() - 1) > tol:
            raise ValueError(f"{self.name}: weights do not sum to 1")


def _dopri5() -> Tableau:
    # Dormand & Prince (1980), "A family of embedded Runge-Kutta formulae",
    # J. Comput. Appl. Math. 6(1), 19-26; the 5(4) pair of Hairer-Norsett-Wanner, Table 5.2.
    c = np.array([0, 1 / 5, 3 / 10, 4 / 5, 8 / 9, 1, 1])
    a = np.zeros((7, 7))
    a[1, :1] = [1 / 5]
    a[2, :2] = [3 / 40, 9 / 40]
    a[3, :3] = [44 / 45, -56 / 15, 32 / 9]
    a[4, :4] = [19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729]
    a[5, :5] = [9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656]
    a[6, :6] = [35 / 384, 0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84]
    b = a[6].copy()
    b_hat = np.array(
        [5179 / 57600, 0, 7571 / 16695, 393 / 640, -92097 / 339200, 187 / 2100, 1 / 40]
    )
    # its 4th-order dense output: Hairer, Norsett & Wanner, Solving ODEs I, II.6 (dopri5's CONTD5)
    dense = np.array([-12715105075 / 11282082432, 0, 87487479700 / 32700410799,
                      -10690763975 / 1880347072, 701980252875 / 199316789632,
                      -1453857185 / 822651844, 69997945 / 29380423])
    return Tableau("dopri5", 5, 4, c, a, b, b - b_hat, fsal=True, dense=dense)


def _tsit5() -> Tableau:
    # Tsitouras (2011), "Runge-Kutta pairs of order 5(4) satisfying only the first column
    # simplifying assumption", Comput. Math. Appl. 62(2), 770-775 (coefficients of Table 1).
    c = np.array([0, 0.161, 0.327, 0.9, 0.9800255409045097, 1, 1])
    a = np.zeros((7, 7))
    a[1, :1] = [0.161]
    a[2, :2] = [-0.008480655492356989, 0.335480655492357]
    a[3, :3] = [2.897153057105493, -6.359448489975075, 4.3622954328695815]
    a[4, :4] = [5.325864828439257, -11.748883564062828, 7.4955393428898365,
                -0.09249506636175525]
    a[5, :5] = [5.86145544294642, -12.92096931784711, 8.159367898576159,
                -0.071584973281401, -0.028269050394068383]
    a[6, :6] = [0.09646076681806523, 0.01, 0.4798896504144996, 1.379008574103742,
                -3.290069515436081, 2.324710524099774]
    b = a[6].copy()
    e = np.array([-0.00178001105222577714, -0.0008164344596567469, 0.007880878010261995,
                  -0.1447110071732629, 0.5823571654525552, -0.45808210592918697,
                  1 / 66])
    return Tableau("tsit5", 5, 4, c, a, b, e, fsal=True)


TABLEAUS: dict[str, Tableau] = {t.name: t for t in (_dopri5(), _tsit5())}


def get_tableau(name: str) -> Tableau:
    try:
        return TABLEAUS[name]
    except KeyError:
        raise ValueError(f"unknown Runge-Kutta method {name!r}; expected one of {sorted(TABLEAUS)}") from None
