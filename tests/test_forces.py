"""docs/MODEL.md §3: contact laws, energies and the exact-rest form of the Hertz force.

The force and the stiffness of a contact are evaluated by the loop kernel the integrator runs
(forces._contact_forces_stiffness, here on a two-bead view: contact 1 between beads 0 and 1,
x = u_0 - u_1), the potential by forces.contact_energy (the observers' kernel).
"""

import numpy as np
import pytest
from numba import njit

from granular_cli.chain import HARMONIC, HERTZ, HERTZ_F0
from granular_cli.forces import _contact_forces, _contact_forces_stiffness, contact_energy


@njit(cache=True)
def _energy(model, x, A, delta, invdelta, K):
    return contact_energy(model, x, A, delta, invdelta, K, 0.0, 0.0)


def _law(model, x, A, delta, invdelta, K):
    u = np.array([x, 0.0])
    Aa, inv, Ka = np.array([0.0, A]), np.array([0.0, invdelta]), np.array([0.0, K])
    c, k, c2, z = np.zeros(2), np.zeros(2), np.zeros(2), np.zeros(2)
    _contact_forces_stiffness(model, u, Aa, inv, Ka, z, z, c, k)
    _contact_forces(model, u, Aa, inv, Ka, z, z, c2)
    assert c2[1] == c[1]  # the kick's loop and the corrector's loop agree exactly
    return c[1], k[1], _energy(model, x, A, delta, invdelta, K)


DELTA = 0.8  # a normalized overlap; every contact carries A delta^3/2 = 1/6
A = 1 / (6 * DELTA ** 1.5)
K = 1.5 * A * DELTA ** 0.5


def law(model, x):
    return _law(model, x, A, DELTA if model != HERTZ_F0 else 0.0,
                1 / DELTA if model != HERTZ_F0 else 0.0, K)


@pytest.mark.parametrize("model", [HERTZ, HERTZ_F0, HARMONIC])
@pytest.mark.parametrize("x", [-0.3, 0.05, 0.4, 2.0])
def test_force_is_minus_derivative_of_energy_and_stiffness_derivative_of_force(model, x):
    h = 1e-6
    f, k, _ = law(model, x)
    fp, _, vp = law(model, x + h)
    fm, _, vm = law(model, x - h)
    # the contact force (static 1/6 removed for HERTZ) is dV/dx, x = u_{n-1} - u_n
    assert (vp - vm) / (2 * h) == pytest.approx(f, rel=1e-7, abs=1e-12)
    assert (fp - fm) / (2 * h) == pytest.approx(k, rel=1e-6, abs=1e-12)


def test_hertz_force_matches_textbook_law_away_from_rest():
    for x in [-2 * DELTA, -0.5 * DELTA, 0.3, 3.0]:
        f, k, v = law(HERTZ, x)
        full = A * max(DELTA + x, 0.0) ** 1.5
        assert f + 1 / 6 == pytest.approx(full, rel=1e-13, abs=1e-15)
        assert k == pytest.approx(1.5 * A * max(DELTA + x, 0) ** 0.5, rel=1e-13, abs=1e-15)
        v_text = 0.4 * A * max(DELTA + x, 0) ** 2.5 - 0.4 * A * DELTA ** 2.5 - A * DELTA ** 1.5 * x
        assert v == pytest.approx(v_text, rel=1e-11)


def test_hertz_exact_rest_and_no_cancellation_for_tiny_compressions():
    f0, k0, v0 = law(HERTZ, 0.0)
    assert f0 == 0.0 and v0 == 0.0 and k0 == pytest.approx(K, rel=1e-15)
    for x in [1e-14, -1e-12, 1e-9]:
        f, _, v = law(HERTZ, x)
        # leading orders: F - 1/6 = K x + ..., V = K x^2 / 2 + ...
        assert f == pytest.approx(K * x, rel=1e-4 * abs(x) / DELTA + 1e-14)
        assert v == pytest.approx(0.5 * K * x * x, rel=1e-4 * abs(x) / DELTA + 1e-14)
    # the textbook form loses all digits at x = 1e-9 (relative to the precompression)
    x = 1e-9
    v_text = 0.4 * A * (DELTA + x) ** 2.5 - 0.4 * A * DELTA ** 2.5 - A * DELTA ** 1.5 * x
    assert abs(v_text - 0.5 * K * x * x) > 1e-3 * 0.5 * K * x * x


def test_hertz_gap_carries_no_force_and_linear_energy():
    x = -1.5 * DELTA
    f, k, v = law(HERTZ, x)
    assert f + 1 / 6 == 0.0 and k == 0.0
    assert v == pytest.approx(-DELTA / 15 - x / 6, rel=1e-14)
    f, k, v = law(HERTZ_F0, -0.2)
    assert f == 0.0 and k == 0.0 and v == 0.0


def test_division_free_hertz_force_is_correctly_rounded_to_a_few_ulp():
    """g(y) = (1+y)^(3/2) - 1 against 50-digit decimal arithmetic, tiny to huge |y|."""
    from decimal import Decimal, getcontext

    from granular_cli.forces import g_hertz

    getcontext().prec = 50
    ys = np.concatenate([np.logspace(-18, 3, 400), -np.logspace(-18, -1e-6, 400),
                         [0.25, 1.25, -0.75, -0.7500001, 1.2499999]])  # around |d| = 1/2
    worst = 0.0
    for y in ys:
        exact = (Decimal(1) + Decimal(float(y))).sqrt() ** 3 - 1
        got = g_hertz(float(y))
        worst = max(worst, abs(float((Decimal(got) - exact) / exact)))
    assert worst < 1e-15
    assert g_hertz(0.0) == 0.0 and g_hertz(-1.0) == -1.0 and g_hertz(-7.0) == -1.0
