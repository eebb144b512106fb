"""Butcher tableaus of embedded explicit Runge--Kutta pairs: Dormand--Prince 5(4)
("dopri5"), Tsitouras 5(4) ("tsit5") and Dormand--Prince 8(5,3) ("dop853", with its second
error estimate).

A new method is a new :class:`Tableau` instance: the stepping cores in
:mod:`zubov_exp.solvers.rk` and :mod:`zubov_exp.solvers.kernel` read nothing else.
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
        The error norm goes like ``h^(error_order + 1)``: the embedded solution's order for
        a plain pair, 7 for DOP853's combined norm (see ``e3``). The step controller uses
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
    e3 : array or None
        A second, lower-order error estimate (DOP853's 3rd-order one). Where it is set, the
        error norm is Hairer's ``|err5|^2 / sqrt(|err5|^2 + 0.01 |err3|^2)`` of the two RMS
        norms ``err5`` (from ``e``) and ``err3`` (from ``e3``), see :func:`error_norm`;
        otherwise it is ``|err|`` of ``e`` alone.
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
    e3: np.ndarray | None = None

    @property
    def stages(self) -> int:
        return int(self.b.size)

    def check(self, tol: float = 1e-14) -> None:
        """Consistency conditions: row sums of ``a`` equal ``c``; ``b`` and ``b_hat`` sum to 1."""
        if not np.allclose(self.a.sum(1), self.c, atol=tol):
            raise ValueError(f"{self.name}: row sums of a differ from c")
        if abs(self.b.sum() - 1) > tol or abs((self.b - self.e).sum() - 1) > tol:
            raise ValueError(f"{self.name}: weights do not sum to 1")
        if self.e3 is not None and abs((self.b - self.e3).sum() - 1) > tol:
            raise ValueError(f"{self.name}: weights of the second estimate do not sum to 1")


#: weight of the 3rd-order estimate in DOP853's combined error norm (Hairer's dop853.f)
E3_WEIGHT = 0.01


def error_norm(err5_sq, err3_sq, n):
    """DOP853's combined error norm from the sums of squares of the two scaled estimates
    over ``n`` components: ``err5_sq / sqrt((err5_sq + 0.01 err3_sq) n)``, 0 where both are
    0, NaN where either is (so that a non-finite step is rejected). Why the combination:
    the 5th-order estimate alone underestimates the error of an 8th-order step where it
    is small by cancellation; the 3rd-order one guards that case (Hairer, Norsett &
    Wanner I, II.10). Scalars or arrays (plain operators, like :mod:`.rules`)."""
    den = err5_sq + E3_WEIGHT * err3_sq
    return err5_sq / ((den + (den == 0)) * n) ** 0.5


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


def _dop853() -> Tableau:
    # Hairer, Norsett & Wanner, Solving ODEs I (2nd ed.), II.10: Dormand & Prince's 8(5,3)
    # pair of Hairer's dop853.f, 12 stages and f(y_new) as the FSAL 13th. The coefficients
    # are those of scipy/integrate/_ivp/dop853_coefficients.py (scipy 1.17, rows 0-12 of A,
    # C[:13], E3 and E5), copied as printed there; tests/test_tableau.py checks every order
    # condition up to 8 on them.
    a = np.zeros((13, 13))
    a[1, :1] = [5.26001519587677318785587544488e-2]
    a[2, :2] = [1.97250569845378994544595329183e-2, 5.91751709536136983633785987549e-2]
    a[3, [0, 2]] = [2.95875854768068491816892993775e-2, 8.87627564304205475450678981324e-2]
    a[4, [0, 2, 3]] = [2.41365134159266685502369798665e-1, -8.84549479328286085344864962717e-1,
                       9.24834003261792003115737966543e-1]
    a[5, [0, 3, 4]] = [3.7037037037037037037037037037e-2, 1.70828608729473871279604482173e-1,
                       1.25467687566822425016691814123e-1]
    a[6, [0, 3, 4, 5]] = [3.7109375e-2, 1.70252211019544039314978060272e-1,
                          6.02165389804559606850219397283e-2, -1.7578125e-2]
    a[7, [0, 3, 4, 5, 6]] = [3.70920001185047927108779319836e-2,
                             1.70383925712239993810214054705e-1,
                             1.07262030446373284651809199168e-1,
                             -1.53194377486244017527936158236e-2,
                             8.27378916381402288758473766002e-3]
    a[8, [0, 3, 4, 5, 6, 7]] = [6.24110958716075717114429577812e-1,
                                -3.36089262944694129406857109825,
                                -8.68219346841726006818189891453e-1,
                                2.75920996994467083049415600797e1,
                                2.01540675504778934086186788979e1,
                                -4.34898841810699588477366255144e1]
    a[9, [0, 3, 4, 5, 6, 7, 8]] = [4.77662536438264365890433908527e-1,
                                   -2.48811461997166764192642586468,
                                   -5.90290826836842996371446475743e-1,
                                   2.12300514481811942347288949897e1,
                                   1.52792336328824235832596922938e1,
                                   -3.32882109689848629194453265587e1,
                                   -2.03312017085086261358222928593e-2]
    a[10, [0, 3, 4, 5, 6, 7, 8, 9]] = [-9.3714243008598732571704021658e-1,
                                       5.18637242884406370830023853209,
                                       1.09143734899672957818500254654,
                                       -8.14978701074692612513997267357,
                                       -1.85200656599969598641566180701e1,
                                       2.27394870993505042818970056734e1,
                                       2.49360555267965238987089396762,
                                       -3.0467644718982195003823669022]
    a[11, [0, 3, 4, 5, 6, 7, 8, 9, 10]] = [2.27331014751653820792359768449,
                                           -1.05344954667372501984066689879e1,
                                           -2.00087205822486249909675718444,
                                           -1.79589318631187989172765950534e1,
                                           2.79488845294199600508499808837e1,
                                           -2.85899827713502369474065508674,
                                           -8.87285693353062954433549289258,
                                           1.23605671757943030647266201528e1,
                                           6.43392746015763530355970484046e-1]
    a[12, [0, 5, 6, 7, 8, 9, 10, 11]] = [5.42937341165687622380535766363e-2,
                                         4.45031289275240888144113950566,
                                         1.89151789931450038304281599044,
                                         -5.8012039600105847814672114227,
                                         3.1116436695781989440891606237e-1,
                                         -1.52160949662516078556178806805e-1,
                                         2.01365400804030348374776537501e-1,
                                         4.47106157277725905176885569043e-2]
    c = np.array([0.0, 0.526001519587677318785587544488e-01, 0.789002279381515978178381316732e-01,
                  0.118350341907227396726757197510, 0.281649658092772603273242802490,
                  1 / 3, 0.25, 4 / 13, 127 / 195, 0.6, 6 / 7, 1.0, 1.0])
    b = a[12].copy()
    e3 = b.copy()
    e3[[0, 8, 11]] -= [0.244094488188976377952755905512, 0.733846688281611857341361741547,
                       0.220588235294117647058823529412e-1]
    e5 = np.zeros(13)
    e5[[0, 5, 6, 7, 8, 9, 10, 11]] = [0.1312004499419488073250102996e-1,
                                      -0.1225156446376204440720569753e+1,
                                      -0.4957589496572501915214079952,
                                      0.1664377182454986536961530415e+1,
                                      -0.3503288487499736816886487290,
                                      0.3341791187130174790297318841,
                                      0.8192320648511571246570742613e-1,
                                      -0.2235530786388629525884427845e-1]
    # error_order 7: the combined norm behaves like h^8, and dop853.f steers the step with
    # err^(1/8) (expo1 = 1/8), which Tableau's exponent 1 / (min(order, error_order) + 1) gives
    return Tableau("dop853", 8, 7, c, a, b, e5, fsal=True, e3=e3)


TABLEAUS: dict[str, Tableau] = {t.name: t for t in (_dopri5(), _tsit5(), _dop853())}


def get_tableau(name: str) -> Tableau:
    try:
        return TABLEAUS[name]
    except KeyError:
        raise ValueError(f"unknown Runge-Kutta method {name!r}; expected one of {sorted(TABLEAUS)}") from None
