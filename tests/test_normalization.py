"""docs/MODEL.md §2: the normalization numbers and the normalized chain coefficients."""

import math

import numpy as np
import pytest

from granular_cli.chain import HARMONIC, HERTZ, HERTZ_F0, build_chain, draw_radii, units
from granular_cli.spec import ChainSpec


def test_default_units_match_spec_delta_and_time_unit():
    u = units(ChainSpec())  # R = 0.01 m, F = 1 N, E = 193 GPa, nu = 0.3, rho = 8000, alpha = 2
    assert u.mean_radius_m == pytest.approx(0.015)
    assert u.delta_tilde_m == pytest.approx(1.9e-7, rel=0.02)
    assert u.time_s == pytest.approx(60e-6, rel=0.02)
    # the energy unit is m~ omega~^2 delta~^2 = 6 F delta~ (force unit 6 F, since A~ delta~^3/2 = F)
    assert u.energy_J == pytest.approx(6 * 1.0 * u.delta_tilde_m, rel=1e-12)
    assert u.A_tilde * u.delta_tilde_m ** 1.5 == pytest.approx(1.0, rel=1e-12)


def test_homogeneous_chain_is_unit_chain():
    c = build_chain(np.ones(12), 1.0, HERTZ)
    np.testing.assert_allclose(c.A[1:], 1 / 6, rtol=1e-15)
    np.testing.assert_allclose(c.delta[1:], 1.0, rtol=1e-15)
    np.testing.assert_allclose(c.K[1:], 0.25, rtol=1e-15)
    np.testing.assert_allclose(c.invm[1:-1], 1.0, rtol=1e-15)
    # cutoff frequency of the homogeneous linear chain: omega_c = 2 sqrt(K/m) = 1
    assert 2 * math.sqrt(c.K[1] * c.invm[1]) == pytest.approx(1.0)


def test_every_contact_carries_static_force_one_sixth_and_K_is_three_halves_A_sqrt_delta():
    r = draw_radii(500, 3.0, 1, 0)
    assert r.min() >= 1.0 and r.max() <= 3.0
    c = build_chain(r, 3.0, HERTZ)
    np.testing.assert_allclose(c.A[1:] * c.delta[1:] ** 1.5, 1 / 6, rtol=1e-13)
    np.testing.assert_allclose(c.K[1:], 1.5 * c.A[1:] * np.sqrt(c.delta[1:]), rtol=1e-13)
    # masses in units of m~ = mass of a bead of radius R~ = (alpha+1)R/2
    np.testing.assert_allclose(1 / c.invm[1:-1], (r[1:-1] / 2.0) ** 3, rtol=1e-13)
    assert build_chain(r, 3.0, HERTZ_F0).delta.max() == 0.0
    np.testing.assert_array_equal(build_chain(r, 3.0, HARMONIC).K, c.K)


def test_contact_coefficient_follows_hertz_law_in_si_units():
    """a_n = A_n / A~ with A_n = (2/3) E sqrt(R_{n-1} R_n / (R_{n-1}+R_n)) / (1 - nu^2)."""
    spec = ChainSpec(alpha=2.0)
    u = units(spec)
    r = np.array([1.0, 1.7, 1.2])
    c = build_chain(r, 2.0, HERTZ)
    R = r * spec.radius_m
    A_si = (2 / 3) * spec.youngs_modulus_Pa * np.sqrt(R[:-1] * R[1:] / (R[:-1] + R[1:])) / (
        1 - spec.poisson_ratio ** 2)
    np.testing.assert_allclose(6 * c.A[1:] * u.A_tilde, A_si, rtol=1e-13)


def test_radii_depend_only_on_seed_and_realization():
    a = draw_radii(100, 2.0, 5, 3)
    np.testing.assert_array_equal(a, draw_radii(100, 2.0, 5, 3))
    assert not np.array_equal(a, draw_radii(100, 2.0, 5, 4))
    assert not np.array_equal(a, draw_radii(100, 2.0, 6, 3))
