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
    assert m.coefficient_sum(DRIFT) == pytest.approx(1.0, abs=1e-15)
    assert m.coefficient_sum(KICK) == pytest.approx(1.0, abs=1e-15)
    assert list(m.kinds) == list(reversed(m.kinds))  # palindromic: time-symmetric
    assert list(m.coefs) == list(reversed(m.coefs))


def test_saba2c_corrector_coefficient():
    m = METHODS["SABA2C"]
    assert m.coefficient_sum(CORRECTOR) == pytest.approx(2 * (2 - math.sqrt(3)) / 24, rel=1e-15)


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
