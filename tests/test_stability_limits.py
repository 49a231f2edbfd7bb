"""docs/MODEL.md §4, linear stability: the limits of x = tau omega of the splittings, derived here
from the literature's coefficients, pinned, and compared with stability.stability_limit.

On the oscillator q'' = -omega^2 q (m = 1) a drift of coefficient c is q += c x p / omega, a kick
of coefficient d is p -= d x omega q; with p scaled by omega both are 2x2 matrices in x alone:
    drift D(c) = [[1, c x], [0, 1]],    kick K(d) = [[1, 0], [-d x, 1]].
SABA2C's corrector p -= g tau^3 H M^-1 f is, with H = omega^2 and f = -omega^2 q, the kick
p += g tau^3 omega^4 q, i.e. C(g) = [[1, 0], [g x^3, 1]].  One step is the product of a
method's stages, every entry a polynomial in x (numpy.polynomial here, exact to rounding), of
determinant 1; the method is stable while |trace| / 2 <= 1, and its limit is the first x > 0
where |trace| / 2 = 1.  Nothing from granular_cli enters the derivation.
"""

import math

import numpy as np
import pytest
from numpy.polynomial import Polynomial as P
from scipy.optimize import brentq

from granular_cli.stability import stability_limit

X = P([0.0, 1.0])
ONE, ZERO = P([1.0]), P([0.0])
S3 = math.sqrt(3.0)

# Laskar & Robutel 2001, SABA2: c1 = 1/2 - sqrt(3)/6, c2 = sqrt(3)/3, d1 = d2 = 1/2;
# the corrector's g = (2 - sqrt 3)/24
C1, C2, G = 0.5 - S3 / 6, S3 / 3, (2 - S3) / 24
# Blanes, Casas, Farres, Laskar, Makazaga & Murua 2013, Table 3, ABA(8,6,4):
# a1 b1 a2 b2 a3 b3 a4 b4 a4 b3 a3 b2 a2 b1 a1 (40 digits as published)
A864 = (0.0711334264982231177779387300061549964174, 0.241153427956640098736487795326289649618,
        0.521411761772814789212136078067994229991, -0.333698616227678005726562603400438876027)
B864 = (0.183083687472197221961703757166430291072, 0.310782859898574869507522291054262796375,
        -0.0265646185119588006972121379164987592663, 0.0653961422823734184559721793911134363710)
# Yoshida 1990 / Forest & Ruth 1990
W1 = 1 / (2 - 2 ** (1 / 3))
W0 = -(2 ** (1 / 3)) * W1
_R = 2 ** (1 / 3)
Y4_C6 = (2 * _R * _R - _R - 2) / (288 * (7 + 2 * _R - 6 * _R * _R))  # = 0.0647541995046776518


def D(c):
    return [[ONE, c * X], [ZERO, ONE]]


def K(d):
    return [[ONE, ZERO], [-d * X, ONE]]


def C(g):
    return [[ONE, ZERO], [g * X ** 3, ONE]]


def product(stages):
    """The one-step matrix: the first stage acts first (rightmost)."""
    M = [[ONE, ZERO], [ZERO, ONE]]
    for S in stages:
        M = [[S[i][0] * M[0][j] + S[i][1] * M[1][j] for j in range(2)] for i in range(2)]
    return M


def aba(drifts, kicks):
    """a1 b1 .. ak bk ak .. b1 a1 from (a1 .. ak) and (b1 .. bk), bk the middle kick."""
    a = list(drifts) + list(reversed(drifts))
    b = list(kicks) + list(reversed(kicks[:-1]))
    stages = []
    for i, bi in enumerate(b):
        stages += [D(a[i]), K(bi)]
    return stages + [D(a[len(b)])]


STAGES = {
    "ABA2": [D(0.5), K(1.0), D(0.5)],
    "SABA2": [D(C1), K(0.5), D(C2), K(0.5), D(C1)],
    "SABA2C": [C(G), D(C1), K(0.5), D(C2), K(0.5), D(C1), C(G)],
    "ABA864": aba(A864, B864),
    "YOSHIDA4": aba((W1 / 2, (W0 + W1) / 2), (W1, W0)),
}

# The first x = tau omega with |trace| / 2 = 1 (the half trace h falls through -1 there,
# except for YOSHIDA4):
LIMITS = {
    # 1 - x^2/2 = -1: x = 2 exactly
    "ABA2": 2.0,
    # half trace 1 - x^2/2 + (sqrt 3 - 1) x^4 / 24 (by hand); = -1 at x^2 = 4 sqrt 3
    # (1 - 2 sqrt 3 + (sqrt 3 - 1) 2 = -1), the smaller root: x = 2 * 3^(1/4)
    "SABA2": 2.6321480259049849216,
    # half trace 1 - x^2/2 + x^4/24 + (sqrt 3 - 2) x^6 / 144 + (7 sqrt 3 - 12) x^8 / 1728
    # (sympy, exact in sqrt 3); its first root of h + 1 (sympy nroots, 30 digits)
    "SABA2C": 2.8693318612551637740,
    # degree-14 half trace from the 40-digit coefficients with exact rationals (sympy), its
    # first root of h + 1 (nroots, 30 digits); h + 1 < 0 again until x = 3.1738016658844
    "ABA864": 3.1421771800943022757,
    # half trace 1 - x^2/2 + x^4/24 + c6 x^6 (sympy), c6 = Y4_C6 below > 0: h + 1 has no
    # positive root, h rises through +1 at x^2 = (sqrt(1/576 + 2 c6) - 1/24) / (2 c6) (mpmath)
    "YOSHIDA4": 1.5734019474345400566,
}


def half_trace(name):
    M = product(STAGES[name])
    return M, 0.5 * (M[0][0] + M[1][1])


def first_limit(h, x_max=8.0):
    """First x > 0 where |h(x)| = 1, located on a fine grid and refined by brentq."""
    xs = np.linspace(1e-3, x_max, 80001)
    over = np.abs(h(xs)) > 1
    i = int(np.argmax(over))
    assert over[i] and not over[:i].any()
    s = 1.0 if h(xs[i]) > 1 else -1.0
    return brentq(lambda x: h(x) - s, xs[i - 1], xs[i], xtol=1e-15, rtol=1e-15)


@pytest.mark.parametrize("name", list(LIMITS))
def test_one_step_matrix_is_symplectic_and_consistent(name):
    """det = 1 identically, and the half trace is cos x to the method's order (x^2: 2nd order
    consistent; the 4th-order methods also match x^4 / 24)."""
    M, h = half_trace(name)
    det = M[0][0] * M[1][1] - M[0][1] * M[1][0]
    np.testing.assert_allclose(det.coef, np.r_[1.0, np.zeros(det.coef.size - 1)], atol=1e-13)
    c = np.r_[h.coef, np.zeros(5)]
    assert c[0] == pytest.approx(1.0, abs=1e-14) and c[2] == pytest.approx(-0.5, abs=1e-14)
    assert abs(c[1]) < 1e-14 and abs(c[3]) < 1e-14
    if name in ("SABA2C", "ABA864", "YOSHIDA4"):
        assert c[4] == pytest.approx(1 / 24, abs=1e-13)
    else:
        assert abs(c[4] - 1 / 24) > 1e-3


def test_half_traces_by_hand():
    """The closed forms written at LIMITS, against the product of the stage matrices."""
    x = np.linspace(0, 4, 41)
    hand = {"ABA2": 1 - x ** 2 / 2,
            "SABA2": 1 - x ** 2 / 2 + (S3 - 1) * x ** 4 / 24,
            "SABA2C": (1 - x ** 2 / 2 + x ** 4 / 24 + (S3 - 2) * x ** 6 / 144
                       + (7 * S3 - 12) * x ** 8 / 1728),
            "YOSHIDA4": 1 - x ** 2 / 2 + x ** 4 / 24 + Y4_C6 * x ** 6}
    for name, h in hand.items():
        np.testing.assert_allclose(half_trace(name)[1](x), h, rtol=1e-11, atol=1e-12)
    assert 2 * 3 ** 0.25 == pytest.approx(LIMITS["SABA2"], abs=1e-15)
    y = 4 * S3
    assert 1 - y / 2 + (S3 - 1) * y * y / 24 == pytest.approx(-1.0, abs=1e-14)
    y = (math.sqrt(1 / 576 + 2 * Y4_C6) - 1 / 24) / (2 * Y4_C6)
    assert math.sqrt(y) == pytest.approx(LIMITS["YOSHIDA4"], abs=1e-12)  # c6 loses 3 digits


@pytest.mark.parametrize("name", list(LIMITS))
def test_stability_limit_derived_here(name):
    """The first |trace|/2 = 1 of the product of the stage matrices is the pinned literal."""
    _, h = half_trace(name)
    x = first_limit(h)
    assert x == pytest.approx(LIMITS[name], abs=1e-12)
    # a crossing, not a touch: unstable just beyond, stable just below
    assert abs(h(x + 1e-6)) > 1 and abs(h(x - 1e-6)) < 1


@pytest.mark.parametrize("name", list(LIMITS))
def test_stability_limit_of_the_code_is_the_derived_one(name):
    assert stability_limit(name) == pytest.approx(LIMITS[name], abs=1e-9)
