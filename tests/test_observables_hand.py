"""Observers and force kernels against states computed by hand (docs/MODEL.md §1-§3, §6).

Every expectation here is written out from the formulas of docs/MODEL.md in plain Python
arithmetic (the textbook forms of §1/§3, not granchain's cancellation-free ones), never
produced by granchain: the normalized chain from the radii (§2), the contact forces,
stiffnesses and potentials (§3), the bead energies of Eq. 3 (each contact shared half-half
by its two beads, the wall contacts too), h_n, m2 about n0, P, the centre energy at n0, the
gap criterion delta'_n + x_n < 0, velocities p/m, one leapfrog step.  The states are chosen
so that a wrong index (n0 + 1), a wrong sign, a missing 1/2, a forgotten delta or a factor
2/3 in a stiffness moves a result far beyond the tolerance (1e-10 relative; rounding is
~1e-15).
"""

import math

import numpy as np
import pytest

from granular_cli import spec_from_dict
from granular_cli.chain import HARMONIC, HERTZ, HERTZ_F0, build_chain
from granular_cli.realization import run_realization
from granular_cli.forces import (Scratch, _contact_forces, _contact_forces_stiffness, corrector,
                                 drift, kick)
from granular_cli.measures import energies, energy_moments, gap_open, total_energy, velocities

from conftest import small_spec

REL = 1e-10

# -- the model of docs/MODEL.md, written out by hand ------------------------------------------

#: radii of beads 0..6 in units of R (N = 5 mobile beads, walls 0 and 6), alpha = 2: R~ = 1.5 R
RADII = [1.2, 1.8, 1.0, 2.0, 1.5, 1.3, 1.9]
ALPHA = 2.0


class Hand:
    """Normalized chain (docs/MODEL.md §2) in plain Python lists; contact n at index n."""

    def __init__(self, radii, alpha, model):
        Rt = (alpha + 1.0) / 2.0
        r = [R / Rt for R in radii]
        self.N = len(radii) - 2
        self.model = model
        self.m = [x ** 3 for x in r]  # m'_n = (R_n / R~)^3
        self.a = [0.0] + [math.sqrt(2.0 * r[n - 1] * r[n] / (r[n - 1] + r[n]))
                          for n in range(1, self.N + 2)]  # a_n = A_n / A~
        self.A = [x / 6.0 for x in self.a]
        self.delta = [0.0] + [x ** (-2.0 / 3.0) if model != HERTZ_F0 else 0.0
                              for x in self.a[1:]]
        self.K = [0.0] + [x ** (2.0 / 3.0) / 4.0 for x in self.a[1:]]

    def x(self, u, n):
        return u[n - 1] - u[n]

    def contact_force(self, u, n):
        """Force of contact n minus its static part A delta^(3/2) (= 1/6 for F > 0)."""
        x, A, d = self.x(u, n), self.A[n], self.delta[n]
        if self.model == HARMONIC:
            return self.K[n] * x
        return A * max(d + x, 0.0) ** 1.5 - A * d ** 1.5

    def stiffness(self, u, n):
        x, A, d = self.x(u, n), self.A[n], self.delta[n]
        if self.model == HARMONIC:
            return self.K[n]
        return 1.5 * A * max(d + x, 0.0) ** 0.5

    def V(self, u, n):
        """Eq. 4: (2/5) A [delta + x]_+^(5/2) - (2/5) A delta^(5/2) - A delta^(3/2) x."""
        x, A, d = self.x(u, n), self.A[n], self.delta[n]
        if self.model == HARMONIC:
            return 0.5 * self.K[n] * x * x
        return 0.4 * A * max(d + x, 0.0) ** 2.5 - 0.4 * A * d ** 2.5 - A * d ** 1.5 * x

    def force(self, u, n):
        """Net force on bead n (Eq. 1 / Eq. 5)."""
        return self.contact_force(u, n) - self.contact_force(u, n + 1)

    def E(self, u, p):
        """Eq. 3: E_n = p_n^2 / (2 m_n) + (V_n + V_{n+1}) / 2, n = 1..N; walls 0."""
        return [0.0] + [p[n] ** 2 / (2.0 * self.m[n]) + 0.5 * (self.V(u, n) + self.V(u, n + 1))
                        for n in range(1, self.N + 1)] + [0.0]

    def H(self, u, p):
        return (sum(p[n] ** 2 / (2.0 * self.m[n]) for n in range(1, self.N + 1))
                + sum(self.V(u, n) for n in range(1, self.N + 2)))

    def moments(self, E, n0):
        s = sum(E)
        h = [e / s for e in E]
        m2 = sum((n - n0) ** 2 * h[n] for n in range(len(E)))
        P = 1.0 / sum(x * x for x in h)
        return s, m2, P, h

    def leapfrog(self, u, p, tau):
        """One ABA2 step: drift tau/2, kick tau, drift tau/2 (docs/MODEL.md §4)."""
        N = self.N
        u1 = [u[n] + (0.5 * tau * p[n] / self.m[n] if 1 <= n <= N else 0.0)
              for n in range(N + 2)]
        p1 = [p[n] + (tau * self.force(u1, n) if 1 <= n <= N else 0.0) for n in range(N + 2)]
        u2 = [u1[n] + (0.5 * tau * p1[n] / self.m[n] if 1 <= n <= N else 0.0)
              for n in range(N + 2)]
        return u2, p1


def code_chain(model, radii=RADII, alpha=ALPHA):
    return build_chain(np.array(radii), alpha, model)


# states of the 5-bead chain (beads 0..6, walls 0): x_n = u_{n-1} - u_n
#   Hertz F > 0: x = -0.31, 0.73, -1.57 (contact 3 a gap: delta'_3 = 1.04), 0.67, 0.75, -0.27
U_HERTZ = [0.0, 0.31, -0.42, 1.15, 0.48, -0.27, 0.0]
#   F = 0: x = 0.31, -0.73 (open), 0.41, 0.0 (touching, closed), -0.32 (open), 0.26
U_F0 = [0.0, -0.31, 0.42, 0.01, 0.01, 0.33, 0.0]
U_HARM = [0.0, 0.23, -0.61, 0.74, 0.12, -0.35, 0.0]
P_STATE = [0.0, 0.2, -0.5, 0.9, 0.35, -0.15, 0.0]
STATES = {HERTZ: U_HERTZ, HERTZ_F0: U_F0, HARMONIC: U_HARM}
MODELS = [HERTZ, HERTZ_F0, HARMONIC]


# -- the normalized chain ----------------------------------------------------------------------

def test_normalized_chain_from_radii_by_hand():
    c = code_chain(HERTZ)
    # literals: beads 2 (R = 1.0) and 3 (R = 2.0) in units of R~ = 1.5 are 2/3 and 4/3:
    # a_3 = sqrt(2 (2/3)(4/3) / 2) = sqrt(8/9), m'_3 = (4/3)^3 = 64/27, m'_4 = 1
    assert c.A[3] == pytest.approx(math.sqrt(8.0 / 9.0) / 6.0, rel=1e-14)
    assert c.delta[3] == pytest.approx((8.0 / 9.0) ** (-1.0 / 3.0), rel=1e-14)
    assert c.invdelta[3] == pytest.approx((8.0 / 9.0) ** (1.0 / 3.0), rel=1e-14)
    assert c.K[3] == pytest.approx((8.0 / 9.0) ** (1.0 / 3.0) / 4.0, rel=1e-14)
    assert 1.0 / c.invm[3] == pytest.approx(64.0 / 27.0, rel=1e-14)
    assert 1.0 / c.invm[4] == pytest.approx(1.0, rel=1e-14)
    assert c.invm[0] == 0.0 and c.invm[6] == 0.0  # walls do not move
    for model in MODELS:
        c, h = code_chain(model), Hand(RADII, ALPHA, model)
        for n in range(1, 7):  # every contact, the two wall contacts included
            assert c.A[n] == pytest.approx(h.A[n], rel=1e-14)
            assert c.K[n] == pytest.approx(h.K[n], rel=1e-14)
            assert c.delta[n] == pytest.approx(h.delta[n], rel=1e-14, abs=0.0)
            if model != HERTZ_F0:
                assert c.invdelta[n] == pytest.approx(1.0 / h.delta[n], rel=1e-14)
                # every contact carries the static force 1/6; K = (3/2) A delta^(1/2)
                assert h.A[n] * h.delta[n] ** 1.5 == pytest.approx(1.0 / 6.0, rel=1e-14)
        for n in range(1, 6):
            assert 1.0 / c.invm[n] == pytest.approx(h.m[n], rel=1e-14)


def test_default_excitation_site_is_half_of_N():
    expected = {1: 1, 2: 1, 5: 2, 6: 3, 7: 3, 9: 4, 200: 100, 301: 150}
    for N, n0 in expected.items():
        spec = spec_from_dict(small_spec(**{"chain.N": N}))
        assert spec.site == n0
    spec = spec_from_dict(small_spec(**{"chain.N": 7, "excitation.site": 5}))
    assert spec.site == 5


# -- observers on hand-computed states ---------------------------------------------------------

@pytest.mark.parametrize("model", MODELS)
def test_bead_energies_share_each_contact_half_half(model):
    c, h = code_chain(model), Hand(RADII, ALPHA, model)
    u, p = np.array(STATES[model]), np.array(P_STATE)
    E = energies(c, u, p)
    hand = h.E(STATES[model], P_STATE)
    assert E[0] == 0.0 and E[6] == 0.0
    for n in range(1, 6):
        assert E[n] == pytest.approx(hand[n], rel=REL)
    # the state is far from symmetric: each contact's potential matters to each bead
    V = [h.V(STATES[model], n) for n in range(1, 7)]
    assert min(abs(v) for v in V if v != 0.0) > 1e-3
    # H = sum of kinetic energies + every contact once; sum E_n lacks half of each wall contact
    H = total_energy(c, u, p)
    assert H == pytest.approx(h.H(STATES[model], P_STATE), rel=REL)
    assert sum(hand) == pytest.approx(H - 0.5 * (V[0] + V[5]), rel=REL)


def test_bead_energies_literal_harmonic_homogeneous():
    """alpha = 1, all radii 1: m' = 1, K' = 1/4.  u = (0, 0.2, -0.2, 0, 0, 0.4, 0),
    p = (0, 0, 0.6, 0, -0.2, 0, 0): x = -0.2, 0.4, -0.2, 0, -0.4, 0.4, V = x^2/8 =
    0.005, 0.02, 0.005, 0, 0.02, 0.02, E_n = p^2/2 + (V_n + V_{n+1})/2."""
    c = build_chain(np.ones(7), 1.0, HARMONIC)
    u = np.array([0.0, 0.2, -0.2, 0.0, 0.0, 0.4, 0.0])
    p = np.array([0.0, 0.0, 0.6, 0.0, -0.2, 0.0, 0.0])
    E = energies(c, u, p)
    expected = [0.0, 0.0125, 0.18 + 0.0125, 0.0025, 0.02 + 0.01, 0.02, 0.0]
    np.testing.assert_allclose(E, expected, rtol=1e-13, atol=1e-16)
    assert total_energy(c, u, p) == pytest.approx(0.2 + 0.07, rel=1e-13)
    # n0 = 3: sum E = 0.2575, m2 = (4 * 0.0125 + 0.1925 + 0 + 0.03 + 4 * 0.02) / 0.2575
    s, m2, P = energy_moments(E, 3, 1, 5)
    assert s == pytest.approx(0.2575, rel=1e-13)
    assert m2 == pytest.approx(0.3525 / 0.2575, rel=1e-13)
    assert P == pytest.approx(0.2575 ** 2 / (0.0125 ** 2 + 0.1925 ** 2 + 0.0025 ** 2
                                              + 0.03 ** 2 + 0.02 ** 2), rel=1e-13)


@pytest.mark.parametrize("model", MODELS)
@pytest.mark.parametrize("n0", [2, 3, 4])
def test_m2_participation_and_center_energy_about_n0(model, n0):
    c, h = code_chain(model), Hand(RADII, ALPHA, model)
    u, p = np.array(STATES[model]), np.array(P_STATE)
    E = energies(c, u, p)
    s, m2, P, hn = h.moments(h.E(STATES[model], P_STATE), n0)
    got = energy_moments(E, n0, 1, 5)
    assert got[0] == pytest.approx(s, rel=REL)
    assert got[1] == pytest.approx(m2, rel=REL)
    assert got[2] == pytest.approx(P, rel=REL)
    # the centre energy is h_{n0} = E_{n0} / sum E (ensemble reads it from E)
    assert E[n0] / got[0] == pytest.approx(hn[n0], rel=REL)
    # the chosen states tell n0 from n0 +- 1
    assert abs(h.moments(h.E(STATES[model], P_STATE), n0 + 1)[1] - m2) > 1e-3
    assert abs(hn[n0 + 1] - hn[n0]) > 1e-3 and abs(hn[n0 - 1] - hn[n0]) > 1e-3


def test_energy_moments_window_sums_only_lo_to_hi():
    E = np.array([5.0, 1.0, 2.0, 3.0, 4.0, 7.0])
    s, m2, P = energy_moments(E, 2, 1, 4)  # beads 1..4: h = (1, 2, 3, 4) / 10
    assert s == 10.0
    assert m2 == pytest.approx((1 * 1 + 0 * 2 + 1 * 3 + 4 * 4) / 10.0, rel=1e-15)
    assert P == pytest.approx(100.0 / 30.0, rel=1e-15)


def test_gap_open_uses_the_static_overlap():
    contacts = np.arange(1, 7)
    # F > 0: x = -0.31, 0.73, -1.57, 0.67, 0.75, -0.27 and delta' ~ 1: only contact 3 open
    h = Hand(RADII, ALPHA, HERTZ)
    assert h.delta[3] + (U_HERTZ[2] - U_HERTZ[3]) < 0 < h.delta[1] + (U_HERTZ[0] - U_HERTZ[1])
    got = gap_open(code_chain(HERTZ), np.array(U_HERTZ), contacts)
    assert got.dtype == np.uint8
    np.testing.assert_array_equal(got, [0, 0, 1, 0, 0, 0])
    # a compression just short of delta'_1 is closed, just beyond it open
    u = np.zeros(7)
    u[1] = h.delta[1] * (1 - 1e-9)
    assert list(gap_open(code_chain(HERTZ), u, contacts)) == [0] * 6
    u[1] = h.delta[1] * (1 + 1e-9)
    assert list(gap_open(code_chain(HERTZ), u, contacts)) == [1, 0, 0, 0, 0, 0]
    # F = 0: open where x < 0; touching (x = 0) and at rest is closed
    got = gap_open(code_chain(HERTZ_F0), np.array(U_F0), contacts)
    np.testing.assert_array_equal(got, [0, 1, 0, 0, 1, 0])
    assert list(gap_open(code_chain(HERTZ_F0), np.zeros(7), contacts)) == [0] * 6
    # a subset of contacts, in the order asked
    np.testing.assert_array_equal(gap_open(code_chain(HERTZ_F0), np.array(U_F0),
                                           np.array([5, 2, 3])), [1, 1, 0])


def test_velocities_are_p_over_m():
    c, h = code_chain(HERTZ), Hand(RADII, ALPHA, HERTZ)
    v = velocities(c, np.array(P_STATE))
    assert v[0] == 0.0 and v[6] == 0.0
    for n in range(1, 6):
        assert v[n] == pytest.approx(P_STATE[n] / h.m[n], rel=1e-14)
    # bead 3 (R = 2, m' = 64/27): 0.9 * 27 / 64
    assert v[3] == pytest.approx(0.9 * 27.0 / 64.0, rel=1e-14)


# -- the loop kernels the integrator runs ------------------------------------------------------

@pytest.mark.parametrize("model", MODELS)
def test_contact_force_and_stiffness_loops_by_hand(model):
    c, h = code_chain(model), Hand(RADII, ALPHA, model)
    u = np.array(STATES[model])
    cf, k, cf2 = np.zeros(7), np.zeros(7), np.zeros(7)
    _contact_forces(model, u, c.A, c.invdelta, c.K, c.K3, c.K4, cf)
    _contact_forces_stiffness(model, u, c.A, c.invdelta, c.K, c.K3, c.K4, cf2, k)
    for n in range(1, 7):
        assert cf[n] == pytest.approx(h.contact_force(STATES[model], n), rel=REL, abs=1e-15)
        assert cf2[n] == cf[n]
        assert k[n] == pytest.approx(h.stiffness(STATES[model], n), rel=REL, abs=1e-15)
    if model == HERTZ:  # contact 3 is a gap: no force (its static 1/6 lost), no stiffness
        assert cf[3] == pytest.approx(-1.0 / 6.0, rel=1e-15) and k[3] == 0.0
    if model == HERTZ_F0:  # open contacts 2 and 5, touching contact 4: nothing
        assert cf[2] == cf[4] == cf[5] == 0.0 and k[2] == k[4] == k[5] == 0.0


def test_contact_laws_literal_homogeneous():
    """alpha = 1: A' = 1/6, delta' = 1, K' = 1/4.  x = 0.44 (1 + x = 1.44 = 1.2^2) and
    x = -0.64 (1 + x = 0.36 = 0.6^2) give exact square roots."""
    u = np.array([0.0, -0.44, 0.2])  # x_1 = 0.44, x_2 = -0.64
    cf, k = np.zeros(3), np.zeros(3)
    ch = build_chain(np.ones(3), 1.0, HERTZ)
    _contact_forces_stiffness(HERTZ, u, ch.A, ch.invdelta, ch.K, ch.K3, ch.K4, cf, k)
    np.testing.assert_allclose(cf[1:], [(1.728 - 1) / 6, (0.216 - 1) / 6], rtol=1e-14)
    np.testing.assert_allclose(k[1:], [1.5 / 6 * 1.2, 1.5 / 6 * 0.6], rtol=1e-14)
    ch = build_chain(np.ones(3), 1.0, HERTZ_F0)
    u = np.array([0.0, -1.44, 0.2])  # x_1 = 1.44, x_2 = -1.64 (open)
    _contact_forces_stiffness(HERTZ_F0, u, ch.A, ch.invdelta, ch.K, ch.K3, ch.K4, cf, k)
    np.testing.assert_allclose(cf[1:], [1.728 / 6, 0.0], rtol=1e-14)
    np.testing.assert_allclose(k[1:], [1.5 / 6 * 1.2, 0.0], rtol=1e-14)
    ch = build_chain(np.ones(3), 1.0, HARMONIC)
    _contact_forces_stiffness(HARMONIC, u, ch.A, ch.invdelta, ch.K, ch.K3, ch.K4, cf, k)
    np.testing.assert_allclose(cf[1:], [0.25 * 1.44, -0.25 * 1.64], rtol=1e-14)
    np.testing.assert_allclose(k[1:], [0.25, 0.25], rtol=1e-14)


@pytest.mark.parametrize("model", MODELS)
def test_kick_adds_h_times_the_hand_force(model):
    c, h = code_chain(model), Hand(RADII, ALPHA, model)
    u, p = np.array(STATES[model]), np.array(P_STATE)
    scratch = Scratch(*(np.zeros(7) for _ in range(3)))
    kick(c.kernel, 0.3, u, p, scratch, 1, 5)
    for n in range(1, 6):
        assert p[n] == pytest.approx(P_STATE[n] + 0.3 * h.force(STATES[model], n), rel=REL)
    np.testing.assert_array_equal(u, STATES[model])  # no drift asked
    assert p[0] == 0.0 and p[6] == 0.0
    # the fused drift: u_n += hd p_n / m_n with the new p
    u, p = np.array(STATES[model]), np.array(P_STATE)
    kick(c.kernel, 0.3, u, p, scratch, 1, 5, -0.7)
    for n in range(1, 6):
        pn = P_STATE[n] + 0.3 * h.force(STATES[model], n)
        assert p[n] == pytest.approx(pn, rel=REL)
        assert u[n] == pytest.approx(STATES[model][n] - 0.7 * pn / h.m[n], rel=REL)
    assert u[0] == 0.0 and u[6] == 0.0


@pytest.mark.parametrize("model", MODELS)
def test_kick_and_drift_touch_only_the_window(model):
    c, h = code_chain(model), Hand(RADII, ALPHA, model)
    u, p = np.array(STATES[model]), np.array(P_STATE)
    kick(c.kernel, 1.0, u, p, Scratch(np.zeros(7), np.zeros(7), np.zeros(7)), 2, 4)
    for n in range(1, 6):
        expect = P_STATE[n] + (h.force(STATES[model], n) if 2 <= n <= 4 else 0.0)
        assert p[n] == pytest.approx(expect, rel=REL)
    u, p = np.array(STATES[model]), np.array(P_STATE)
    drift(0.25, u, p, c.invm, 3, 5)
    for n in range(1, 6):
        expect = STATES[model][n] + (0.25 * P_STATE[n] / h.m[n] if n >= 3 else 0.0)
        assert u[n] == pytest.approx(expect, rel=1e-14)
    np.testing.assert_array_equal(p, P_STATE)


@pytest.mark.parametrize("model", MODELS)
@pytest.mark.parametrize("hd", [0.0, 0.4])  # without and with the fused drift
def test_corrector_is_minus_h3_hessian_times_acceleration(model, hd):
    """p <- p - g H(u) M^-1 f(u), (H w)_n = k_n (w_n - w_{n-1}) + k_{n+1} (w_n - w_{n+1}),
    w = 0 at the walls (docs/MODEL.md §4), then the fused drift."""
    c, h = code_chain(model), Hand(RADII, ALPHA, model)
    U = STATES[model]
    u, p = np.array(U), np.array(P_STATE)
    corrector(c.kernel, 0.8, u, p, Scratch(*(np.zeros(7) for _ in range(3))), 1, 5, hd)
    w = [0.0] + [h.force(U, n) / h.m[n] for n in range(1, 6)] + [0.0]
    k = [0.0] + [h.stiffness(U, n) for n in range(1, 7)]
    big = 0
    for n in range(1, 6):
        Hw = k[n] * (w[n] - w[n - 1]) + k[n + 1] * (w[n] - w[n + 1])
        pn = P_STATE[n] - 0.8 * Hw
        big += abs(Hw) > 1e-3
        assert p[n] == pytest.approx(pn, rel=REL)
        assert u[n] == pytest.approx(U[n] + hd * pn / h.m[n], rel=REL)
    assert big >= 4  # the corrections matter (F = 0: bead 4 sits between two open contacts)


def test_corrector_literal_harmonic_homogeneous():
    """alpha = 1, harmonic: k = 1/4, m = 1.  u = (0, 1, 0, 0, 0): f = (-1/2, 1/4, 0) on beads
    1..3, H w = (1/4)(2 w_n - w_{n-1} - w_{n+1}) = (-5/16, 1/4, -1/16)."""
    c = build_chain(np.ones(5), 1.0, HARMONIC)
    u, p = np.array([0.0, 1.0, 0.0, 0.0, 0.0]), np.zeros(5)
    corrector(c.kernel, 1.0, u, p, Scratch(np.zeros(5), np.zeros(5), np.zeros(5)), 1, 3)
    np.testing.assert_allclose(p, [0.0, 5 / 16, -1 / 4, 1 / 16, 0.0], rtol=1e-14, atol=1e-17)


# -- run_realization at its first sample: one leapfrog step by hand ----------------------------

CASES = {
    "hertz_displacement": {"model": "hertz", "chain.precompression": True,
                           "excitation.kind": "displacement", "excitation.amplitude": 1.6},
    "f0_momentum": {"model": "hertz", "chain.precompression": False,
                    "excitation.kind": "momentum", "excitation.amplitude": 2.0},
    "f0_displacement": {"model": "hertz", "chain.precompression": False,
                        "excitation.kind": "displacement", "excitation.amplitude": 0.9},
    "harmonic_momentum": {"model": "harmonic", "chain.precompression": True,
                          "excitation.kind": "momentum", "excitation.amplitude": -1.3},
}


def _one_step_spec(case, N, site, tau=0.2):
    over = {"chain.N": N, "chain.alpha": 2.5, "ensemble.seed": 11, "ensemble.realizations": 2,
            "integration.method": "ABA2", "integration.dt": tau, "integration.t_max": tau,
            "observe": {"profiles": {"times": [tau]}, "gaps": {"half_width": N, "interval": tau},
                        "velocities": {"times": [tau], "realizations": [1]}}}
    over.update(CASES[case])
    if site is not None:
        over["excitation.site"] = site
    return spec_from_dict(small_spec(**over))


@pytest.mark.parametrize("case", list(CASES))
@pytest.mark.parametrize("N,site,n0", [(6, None, 3), (7, 5, 5), (5, 2, 2)])
def test_first_sample_of_a_realization_by_hand(case, N, site, n0):
    tau = 0.2
    spec = _one_step_spec(case, N, site, tau)
    res = run_realization(spec, 1)
    radii = [float(x) for x in res["radii"]]  # inputs: drawn from (seed, 1)
    assert len(radii) == N + 2 and 1.0 <= min(radii) and max(radii) <= 2.5
    model = {"hertz": HERTZ if spec.chain.precompression else HERTZ_F0,
             "harmonic": HARMONIC}[spec.model]
    h = Hand(radii, 2.5, model)
    amp = CASES[case]["excitation.amplitude"]
    u0, p0 = [0.0] * (N + 2), [0.0] * (N + 2)
    if CASES[case]["excitation.kind"] == "displacement":
        u0[n0] = amp
    else:
        p0[n0] = amp * h.m[n0]
    u, p = h.leapfrog(u0, p0, tau)
    E = h.E(u, p)
    s, m2, P, hn = h.moments(E, n0)
    assert res["m2"].shape == (1,)
    assert res["m2"][0] == pytest.approx(m2, rel=REL)
    assert res["participation"][0] == pytest.approx(P, rel=REL)
    assert res["center_energy"][0] == pytest.approx(hn[n0], rel=REL)
    H0, H1 = h.H(u0, p0), h.H(u, p)
    assert res["energy"][0] == pytest.approx(H1, rel=REL)
    assert res["energy_error"][0] == pytest.approx(abs(H1 - H0) / H0, rel=1e-6)
    np.testing.assert_allclose(res["energy_profile"][0], hn, rtol=REL, atol=1e-15)
    np.testing.assert_allclose(res["velocity"][0], [p[n] / h.m[n] if 1 <= n <= N else 0.0
                                                    for n in range(N + 2)], rtol=REL, atol=1e-15)
    contacts = list(range(max(1, n0 - N + 1), N + 2))
    gaps = [1 if h.delta[c] + u[c - 1] - u[c] < 0 else 0 for c in contacts]
    at0 = [1 if h.delta[c] + u0[c - 1] - u0[c] < 0 else 0 for c in contacts]
    assert res["gap_open"].shape[0] == 2  # t = 0 and t = tau
    np.testing.assert_array_equal(res["gap_open"][0], at0)
    np.testing.assert_array_equal(res["gap_open"][1], gaps)
    # ever open: checked at the one kick, at u0 + (tau/2) p0/m (ABA2's first drift)
    uk = [u0[n] + 0.5 * tau * p0[n] / h.m[n] if 1 <= n <= N else 0.0 for n in range(N + 2)]
    ever = [1 if h.delta[c] + uk[c - 1] - uk[c] < 0 else 0 for c in contacts]
    np.testing.assert_array_equal(res["gap_ever_open"], ever)
    np.testing.assert_array_equal(res["gap_first_open_time"],
                                  [0.0 if e else np.nan for e in ever])
    # the cases are chosen to tell the criterion and the centre apart
    if case != "harmonic_momentum":
        assert 1 in gaps
    if case == "hertz_displacement":  # contacts with x < 0 that are not open: delta matters
        assert any(u[c - 1] - u[c] < 0 and not g for c, g in zip(contacts, gaps))
    assert abs(hn[n0] - hn[n0 + 1]) > 1e-3
    assert abs(h.moments(E, n0 + 1)[1] - m2) > 1e-3


def test_the_wall_zone_is_five_beads_wide_by_behaviour():
    """docs: energy "within 5 beads of either wall". A state whose only energy is bead 5
    (kinetic, p_5 = 1, m'_5 = 1) has all of it in the wall zone; at bead 6 none, and bead N - 4
    is the right zone's edge: the Walls observable records 1, 0, 1 as the largest share, and
    the first sample time only where it passed 1e-8."""
    from granular_cli.observe.base import Observation
    from granular_cli.observe.walls import Walls

    spec = spec_from_dict(small_spec(**{"chain.N": 30, "model": "harmonic"}))
    chain = build_chain(np.ones(32), 1.0, HARMONIC)
    for bead, share in ((5, 1.0), (6, 0.0), (26, 1.0), (25, 0.0)):
        u, p = np.zeros(32), np.zeros(32)
        p[bead] = 1.0
        out = Walls().allocate(spec, None, chain)
        obs = Observation(spec, chain, u, p, 0.5, 0.0, 7.0, np.zeros(32))
        Walls().record(obs, out, 0)
        assert float(out["wall_energy_max"]) == share, bead
        assert (float(out["wall_time"]) == 7.0) == (share > 0), bead
