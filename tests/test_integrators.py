"""docs/MODEL.md §4: the splitting integrators against exact results."""

import math

import numpy as np
import pytest
from scipy.special import jv

from conftest import small_spec
from granular_cli import METHODS, Method, Stepper, make_chain, run_realization, spec_from_dict
from granular_cli.initial import initial_state
from granular_cli.integrators import CORRECTOR, DRIFT, KICK
from granular_cli.measures import total_energy


@pytest.mark.parametrize("name", list(METHODS))
def test_drift_and_kick_coefficients_each_sum_to_one(name):
    m = METHODS[name]
    assert sum(c for k, c in zip(m.kinds, m.coefs) if k == DRIFT) == pytest.approx(1.0, abs=1e-15)
    assert sum(c for k, c in zip(m.kinds, m.coefs) if k == KICK) == pytest.approx(1.0, abs=1e-15)
    assert list(m.kinds) == list(reversed(m.kinds))  # palindromic: time-symmetric
    assert list(m.coefs) == list(reversed(m.coefs))


def test_an_inconsistent_table_is_no_method():
    """Drifts or kicks that do not add up to one step are refused where the method is made."""
    with pytest.raises(ValueError, match="BAD: its kick coefficients sum to 0.9, not 1"):
        Method("BAD", 2, (DRIFT, KICK, DRIFT), (0.5, 0.9, 0.5), "")
    with pytest.raises(ValueError, match="its drift coefficients sum to 1.2"):
        Method("BAD", 2, (DRIFT, KICK, DRIFT), (0.6, 1.0, 0.6), "")


def test_the_tangent_methods_are_those_without_a_corrector():
    from granular_cli.numerics.methods import TANGENT_METHODS

    assert TANGENT_METHODS == tuple(n for n, m in METHODS.items() if CORRECTOR not in m.kinds)
    assert TANGENT_METHODS == ("SABA2", "ABA2", "ABA864", "YOSHIDA4")


# -- the SABA2C corrector on the harmonic oscillator q'' = -w^2 q (m = 1, p scaled by w) ----------
# With x = tau w a drift of coefficient c is [[1, c x], [0, 1]], a kick of coefficient d is
# [[1, 0], [-d x, 1]] and the corrector p -= g tau^3 H M^-1 f (H = w^2, f = -w^2 q) is the kick
# p += g tau^3 w^4 q: [[1, 0], [g x^3, 1]].  The exact flow is the rotation by x.

def _stage_polys(kind, c):
    from numpy.polynomial import Polynomial as Poly
    one, zero, x = Poly([1.0]), Poly([0.0]), Poly([0.0, 1.0])
    if kind == DRIFT:
        return [[one, c * x], [zero, one]]
    if kind == KICK:
        return [[one, zero], [-c * x, one]]
    return [[one, zero], [c * x ** 3, one]]


def _one_step(kinds, coefs):
    """The one-step matrix of a stage table, each entry a polynomial in x (the first stage
    acts first)."""
    from numpy.polynomial import Polynomial as Poly
    M = [[Poly([1.0]), Poly([0.0])], [Poly([0.0]), Poly([1.0])]]
    for kind, c in zip(kinds, coefs):
        S = _stage_polys(kind, c)
        M = [[S[i][0] * M[0][j] + S[i][1] * M[1][j] for j in range(2)] for i in range(2)]
    return M


def _taylor(poly, n):
    c = np.zeros(n + 1)
    c[:min(n + 1, poly.coef.size)] = poly.coef[:n + 1]
    return c


_ROTATION = [[[1, 0, -1 / 2, 0, 1 / 24], [0, 1, 0, -1 / 6, 0]],  # cos x, sin x
             [[0, -1, 0, 1 / 6, 0], [1, 0, -1 / 2, 0, 1 / 24]]]  # -sin x, cos x (to x^4)


def test_saba2c_corrector_coefficient_is_the_one_that_cancels_the_x3_error():
    """The one corrector coefficient g at both ends of SABA2 (Laskar & Robutel 2001:
    c1 = 1/2 - sqrt 3/6, c2 = sqrt 3/3, d = 1/2) that makes the one-step matrix agree with the
    rotation through x^4 (fourth order).  The x^3 term of its lower-left entry is m3 + 2 g (the
    two end kicks g x^3 add; their products with the rest are O(x^4) or beyond) and must be
    1/6, that of -sin x: g = (1/6 - m3) / 2, m3 that of SABA2 (by hand
    m3 = 1/6 - (2 - sqrt 3)/12, so g = (2 - sqrt 3)/24).  The code's table carries that g at
    both ends."""
    s3 = math.sqrt(3)
    c1, c2 = 0.5 - s3 / 6, s3 / 3
    saba2 = _one_step((DRIFT, KICK, DRIFT, KICK, DRIFT), (c1, 0.5, c2, 0.5, c1))
    m3 = _taylor(saba2[1][0], 4)[3]
    assert m3 == pytest.approx(1 / 6 - (2 - s3) / 12, abs=1e-15)  # SABA2 alone: off at x^3
    g = (_ROTATION[1][0][3] - m3) / 2
    assert g == pytest.approx((2 - s3) / 24, abs=1e-15)
    corrected = _one_step((CORRECTOR, DRIFT, KICK, DRIFT, KICK, DRIFT, CORRECTOR),
                          (g, c1, 0.5, c2, 0.5, c1, g))
    for i in range(2):
        for j in range(2):  # every entry: the rotation's Taylor series through x^4
            np.testing.assert_allclose(_taylor(corrected[i][j], 4), _ROTATION[i][j], atol=1e-15)
    m = METHODS["SABA2C"]
    assert m.kinds[0] == m.kinds[-1] == CORRECTOR
    assert [c for k, c in zip(m.kinds, m.coefs) if k == CORRECTOR] == pytest.approx([g, g],
                                                                                     abs=1e-16)


@pytest.mark.parametrize("name,order", [("SABA2C", 4), ("SABA2", 2)])
def test_local_error_of_the_code_tables_on_the_oscillator(name, order):
    """The one-step matrix built from the code's stage table (its kinds and coefficients)
    against the rotation: the local error falls as x^(order + 1)."""
    m = METHODS[name]
    M = _one_step(m.kinds, m.coefs)
    xs = np.array([0.2, 0.1, 0.05, 0.025])
    err = []
    for x in xs:
        R = np.array([[math.cos(x), math.sin(x)], [-math.sin(x), math.cos(x)]])
        err.append(np.abs(np.array([[M[i][j](x) for j in range(2)] for i in range(2)]) - R).max())
    slope = np.polyfit(np.log(xs), np.log(err), 1)[0]
    assert slope == pytest.approx(order + 1, abs=0.15)


@pytest.mark.parametrize("name,order", [("SABA2C", 4), ("SABA2", 2), ("ABA2", 2)])
def test_energy_error_order_on_one_harmonic_bead(name, order):
    """One bead between two walls (N = 1, harmonic): an oscillator of w^2 = (K1 + K2) / m.
    The kernels' energy error over three periods, largest of the samples (every 5 steps,
    so end stages merge in between), falls as (tau w)^order: SABA2C's corrector makes the
    order 4, without it (SABA2) it is 2."""
    spec = spec_from_dict(small_spec(**{"chain.N": 1, "model": "harmonic",
                                        "excitation.kind": "momentum",
                                        "excitation.amplitude": 1.0}))
    chain = make_chain(spec, 0)
    w = math.sqrt((chain.K[1] + chain.K[2]) * chain.invm[1])
    xs = np.array([0.4, 0.2, 0.1, 0.05])
    errs = []
    for x in xs:
        u, p = initial_state(spec, chain)
        e0 = total_energy(chain, u, p)
        st, err = Stepper(chain, name, x / w), 0.0
        for _ in range(int(3 * 2 * math.pi / x / 5) + 1):
            st.advance(u, p, 5)
            err = max(err, abs(total_energy(chain, u, p) / e0 - 1))
        errs.append(err)
    slope = np.polyfit(np.log(xs), np.log(errs), 1)[0]
    assert slope == pytest.approx(order, abs=0.15)


@pytest.mark.parametrize("name,dt,tol", [("SABA2C", 0.05, 1e-7), ("SABA2", 0.02, 5e-5),
                                         ("ABA2", 0.01, 5e-5), ("ABA864", 0.1, 1e-7),
                                         ("YOSHIDA4", 0.02, 1e-6)])
def test_homogeneous_harmonic_kick_matches_bessel_solution(name, dt, tol):
    """alpha = 1, K = 1/4, m = 1, kick u-dot at n0: du_n/dt = u-dot J_{2(n-n0)}(t) exactly."""
    times = [10.0, 40.0, 80.0]
    spec = spec_from_dict(small_spec(**{
        "model": "harmonic", "chain.alpha": 1.0, "chain.N": 301,
        "excitation.kind": "momentum", "excitation.amplitude": 0.7,
        "integration.method": name, "integration.dt": dt, "integration.t_max": 80.0,
        "ensemble.realizations": 1,
        "observe": {"velocities": {"times": times, "realizations": [0]}}}))
    r = run_realization(spec, 0)
    n = np.arange(spec.chain.N + 2)
    for j, t in enumerate(times):  # the front (speed 1/2) is 40 sites from n0 at t = 80 < walls
        exact = 0.7 * jv(2 * (n - spec.site), t)
        exact[[0, -1]] = 0.0
        assert np.max(np.abs(r["velocity"][j] - exact)) < tol * 0.7


def _max_energy_error(method, dt, amplitude=0.1, realization=0, **over):
    spec = spec_from_dict(small_spec(**{
        "chain.N": 400, "excitation.amplitude": amplitude, "integration.method": method,
        "integration.dt": dt, "integration.t_max": 200.0, "ensemble.realizations": 1 + realization,
        "output.points_per_decade": 100, **over}))
    return run_realization(spec, realization)["energy_error"].max()


@pytest.mark.parametrize("name,order", [("ABA2", 2), ("SABA2", 2), ("SABA2C", 4), ("ABA864", 4),
                                        ("YOSHIDA4", 4)])
def test_energy_error_convergence_order_on_gap_free_hertz_chain(name, order):
    """alpha = 2, u = 0.1: no gap opens, the force is smooth; fitted slope of log error."""
    dts = np.array([0.4, 0.2, 0.1, 0.05])
    errs = np.array([_max_energy_error(name, dt) for dt in dts])
    slope = np.polyfit(np.log(dts), np.log(errs), 1)[0]
    assert slope == pytest.approx(order, abs=0.25)


def test_saba2c_corrector_sign_reduces_the_error():
    """The opposite corrector sign is far worse (docs/MODEL.md §4): the sign of
    p -= g tau^3 H M^-1 f."""
    m = METHODS["SABA2C"]
    flipped = Method("SABA2C-flipped", 2, m.kinds,
                     tuple(-c if k == CORRECTOR else c for k, c in zip(m.kinds, m.coefs)), "")
    spec = spec_from_dict(small_spec(**{"chain.N": 400, "excitation.amplitude": 0.1}))
    chain = make_chain(spec, 0)

    def max_error(method):
        u, p = initial_state(spec, chain)
        e0 = total_energy(chain, u, p)
        st, err = Stepper(chain, method, 0.1), 0.0
        for _ in range(200):
            st.advance(u, p, 10)
            err = max(err, abs(total_energy(chain, u, p) - e0) / e0)
        return err

    assert max_error(flipped) > 30 * max_error(m)


@pytest.mark.parametrize("name", list(METHODS))
@pytest.mark.parametrize("model,precompression,amplitude", [
    ("hertz", True, 0.1), ("hertz", True, 10.0), ("hertz", False, 1.0), ("harmonic", True, 1.0)])
def test_time_reversibility_forward_flip_back(name, model, precompression, amplitude):
    """Symmetric splittings: evolve, flip p, evolve the same time: back to the start, -p."""
    spec = spec_from_dict(small_spec(**{"model": model, "chain.precompression": precompression,
                                        "excitation.kind": "momentum",
                                        "excitation.amplitude": amplitude}))
    chain = make_chain(spec, 0)
    u0, p0 = initial_state(spec, chain)
    u, p = u0.copy(), p0.copy()
    st = Stepper(chain, name, 0.1)
    st.advance(u, p, 200)
    assert np.abs(u).max() > 0.01 * amplitude  # it moved
    p *= -1
    st.advance(u, p, 200)
    scale_u, scale_p = np.abs(u0).max() + amplitude, np.abs(p0).max()
    assert np.max(np.abs(u - u0)) < 1e-9 * scale_u
    assert np.max(np.abs(p + p0)) < 1e-9 * scale_p


@pytest.mark.parametrize("name", list(METHODS))
@pytest.mark.parametrize("model,precompression", [("hertz", True), ("hertz", False),
                                                  ("harmonic", True)])
def test_unexcited_chain_stays_exactly_at_rest(name, model, precompression):
    spec = spec_from_dict(small_spec(**{"model": model, "chain.precompression": precompression}))
    chain = make_chain(spec, 0)
    u, p = np.zeros(chain.N + 2), np.zeros(chain.N + 2)
    Stepper(chain, name, 0.1).advance(u, p, 2000)
    assert not u.any() and not p.any()


# sites a stage can influence per step: a kick reaches one neighbour, a corrector two
_REACH = {"ABA2": 1, "SABA2": 2, "SABA2C": 4, "ABA864": 7, "YOSHIDA4": 3}


@pytest.mark.parametrize("name", list(METHODS))
@pytest.mark.parametrize("precompression", [True, False])
def test_sites_outside_the_numerical_light_cone_stay_exactly_zero(name, precompression):
    """The exact-rest force: far sites are exactly 0, not rounding noise, after many steps."""
    spec = spec_from_dict(small_spec(**{"chain.N": 1000, "chain.precompression": precompression,
                                        "excitation.amplitude": 1.0}))
    chain = make_chain(spec, 0)
    u, p = initial_state(spec, chain)
    steps = 50
    Stepper(chain, name, 0.1).advance(u, p, steps)
    far = np.abs(np.arange(chain.N + 2) - spec.site) > _REACH[name] * steps + 1
    assert not u[far].any() and not p[far].any()
    assert np.count_nonzero(u) > 20
