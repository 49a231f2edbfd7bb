"""Numerical stability at the extremes (docs/STABILITY.md): every corner works to a stated
accuracy or is refused / flagged with a clear message."""

import math

import numpy as np
import pytest
import xarray as xr
import yaml
from click.testing import CliRunner

from conftest import small_spec
from granular_cli import METHODS, Stepper, make_chain, run, run_realization, spec_from_dict
from granular_cli.chain import HARMONIC, build_chain
from granular_cli.cli import main
from granular_cli.initial import initial_state
from granular_cli.measures import energies, energy_moments
from granular_cli.stability import omega_max_bounds, stability_limit, step_matrix


def write(tmp_path, d):
    p = tmp_path / "s.yaml"
    p.write_text(yaml.safe_dump(d))
    return p


# -- time steps ---------------------------------------------------------------------------------

def test_linear_stability_limits_of_the_methods():
    assert stability_limit("ABA2") == pytest.approx(2.0, abs=1e-9)  # leapfrog: dt w < 2
    assert stability_limit("YOSHIDA4") == pytest.approx(1.5734, abs=1e-3)  # Forest-Ruth
    for name in METHODS:
        x = stability_limit(name)
        assert abs(np.trace(step_matrix(METHODS[name], 0.999 * x))) <= 2
        assert abs(np.trace(step_matrix(METHODS[name], 1.01 * x))) > 2
        assert np.linalg.det(step_matrix(METHODS[name], x)) == pytest.approx(1.0)  # symplectic


def test_frequency_bounds_bracket_the_homogeneous_cutoff():
    c = build_chain(np.ones(402), 1.0, HARMONIC)
    lo, hi = omega_max_bounds(c, np.zeros(402))
    assert lo <= 1.0 + 1e-12 and hi == pytest.approx(1.0)  # omega_c = 1 (docs/MODEL.md §2)
    assert lo > 0.99


@pytest.mark.parametrize("method", list(METHODS))
def test_time_step_beyond_the_linear_limit_is_refused_before_the_run(tmp_path, method):
    """alpha = 10: w_max ~ 7.4, so even dt = 0.6 is beyond every method's limit."""
    d = small_spec(**{"chain.alpha": 10.0, "integration.method": method, "integration.dt": 0.6})
    out = tmp_path / "new" / "o.nc"
    res = CliRunner().invoke(main, ["run", str(write(tmp_path, d)), "-o", str(out), "-q"])
    assert res.exit_code == 2 and "stability limit" in res.output and "use dt <" in res.output
    assert len(res.output.strip().splitlines()) == 1 and not out.parent.exists()


def test_blow_up_stops_the_realization_names_it_and_keeps_the_others(tmp_path):
    """A momentum kick of 1000 with dt = 1: linearly stable at rest, violently unstable once
    the contacts are compressed."""
    d = small_spec(**{"excitation.kind": "momentum", "excitation.amplitude": 1000.0,
                      "integration.method": "ABA2", "integration.dt": 1.0,
                      "integration.t_max": 200.0, "ensemble.realizations": 3})
    out = tmp_path / "o.nc"
    res = CliRunner().invoke(main, ["run", str(write(tmp_path, d)), "-o", str(out), "-q",
                                    "-j", "1"])
    assert res.exit_code == 3, res.output
    assert "blew up at t =" in res.output and "try integration.dt:" in res.output
    assert "barrier" not in res.output  # the Hertz chain has none: dt is the cause
    assert "Traceback" not in res.output
    with xr.open_dataset(out) as ds:
        assert ds.sizes["realization"] == 3
        bt = ds["blow_up_time"].values
        assert np.isfinite(bt).any()
        for k in np.flatnonzero(np.isfinite(bt)):  # NaN only after the flagged time
            t = ds["time"].values
            assert np.all(np.isfinite(ds["m2"].values[k, t < bt[k]]))
            assert np.all(np.isnan(ds["m2"].values[k, t > bt[k]]))
        for k in np.flatnonzero(~np.isfinite(bt)):
            assert np.all(np.isfinite(ds["m2"].values[k]))


# -- walls, tiny chains -------------------------------------------------------------------------

def test_energy_reaching_a_wall_is_flagged(tmp_path):
    d = small_spec(**{"chain.N": 40, "integration.t_max": 200.0})
    out = tmp_path / "o.nc"
    res = CliRunner().invoke(main, ["run", str(write(tmp_path, d)), "-o", str(out), "-j", "1"])
    assert res.exit_code == 0
    assert "energy reached a wall" in res.output
    with xr.open_dataset(out) as ds:
        assert np.all(np.isfinite(ds["wall_time"].values))
        assert np.all(ds["wall_time"].values < 200) and np.all(ds["wall_energy_max"] > 1e-8)
    res = CliRunner().invoke(main, ["run", str(write(tmp_path, small_spec(
        **{"chain.N": 400, "integration.t_max": 50.0}))), "-o", str(tmp_path / "p.nc")])
    # the front (speed ~0.5) is 25 sites out, far from the walls
    assert "reached a wall" not in res.output


@pytest.mark.parametrize("N", [1, 2, 3])
@pytest.mark.parametrize("model,precompression", [("hertz", True), ("hertz", False),
                                                  ("harmonic", True)])
def test_tiny_chains_conserve_energy(N, model, precompression):
    for site in sorted({1, N}):
        spec = spec_from_dict(small_spec(**{
            "chain.N": N, "model": model, "chain.precompression": precompression,
            "excitation.site": site, "excitation.kind": "momentum",
            "excitation.amplitude": 0.5, "integration.dt": 0.02, "integration.t_max": 500.0}))
        r = run_realization(spec, 0)
        assert np.isnan(r["blow_up_time"])
        assert np.max(r["energy_error"]) < 1e-5
        assert np.isfinite(r["wall_time"])  # every site of a tiny chain is near a wall


def test_one_bead_between_walls_oscillates_at_the_exact_frequency():
    """N = 1, harmonic: m u'' = -(K1 + K2) u, so du/dt = u-dot cos(w t), w^2 = (K1+K2)/m."""
    times = [3.0, 17.0, 40.0]
    spec = spec_from_dict(small_spec(**{
        "chain.N": 1, "model": "harmonic", "excitation.kind": "momentum",
        "excitation.amplitude": 1.0, "integration.dt": 0.01, "integration.t_max": 40.0,
        "observe": {"velocities": {"times": times, "realizations": [0]}}}))
    chain = make_chain(spec, 0)
    w = math.sqrt((chain.K[1] + chain.K[2]) * chain.invm[1])
    r = run_realization(spec, 0)
    np.testing.assert_allclose(r["velocity"][:, 1], np.cos(w * np.array(times)), atol=1e-7)


# -- amplitudes ---------------------------------------------------------------------------------

def _textbook_energies(chain, u, p):
    """E_n with the textbook Hertz potential (2/5)A(d+x)^5/2 - (2/5)A d^5/2 - A d^3/2 x."""
    x = u[:-1] - u[1:]
    A, d = chain.A[1:], chain.delta[1:]
    V = 0.4 * A * np.maximum(d + x, 0) ** 2.5 - 0.4 * A * d ** 2.5 - A * d ** 1.5 * x
    E = np.zeros(u.size)
    E[1:-1] = 0.5 * p[1:-1] ** 2 * chain.invm[1:-1] + 0.5 * (V[:-1] + V[1:])
    return E


def test_tiny_amplitude_hertz_chain_agrees_with_the_harmonic_chain():
    """u = 1e-8: m2 and P of the Hertz chain match the harmonic chain to 1e-6; the textbook
    energy formula, which cancels catastrophically, misses by orders of magnitude more."""
    spec = spec_from_dict(small_spec(**{"chain.N": 400, "excitation.amplitude": 1e-8}))
    hz = make_chain(spec, 0)
    hm = build_chain(hz.radii, spec.chain.alpha, HARMONIC)
    out = {}
    for name, chain in (("hertz", hz), ("harmonic", hm)):
        u, p = initial_state(spec, chain)
        Stepper(chain, "SABA2C", 0.1).advance(u, p, 1000)  # t = 100
        out[name] = (u, p, chain)
    n0 = spec.site

    def m2_P(E):
        _, m2, P = energy_moments(E, n0, 1, spec.chain.N)
        return m2, P

    ref = m2_P(energies(hm, *out["harmonic"][:2]))
    ours = m2_P(energies(hz, *out["hertz"][:2]))
    text = m2_P(_textbook_energies(hz, *out["hertz"][:2]))
    for a, b in zip(ours, ref):
        assert a == pytest.approx(b, rel=1e-6)
    assert any(abs(a / b - 1) > 1e-3 or not np.isfinite(a) for a, b in zip(text, ref))


@pytest.mark.parametrize("kind,amplitude,dt,tol", [
    ("displacement", 1e-10, 0.1, 1e-6), ("momentum", 1e-10, 0.1, 1e-6),
    ("displacement", 1e3, 0.005, 1e-4), ("momentum", 1e3, 0.005, 1e-4)])
def test_extreme_amplitudes_run_to_a_stated_energy_error(kind, amplitude, dt, tol):
    spec = spec_from_dict(small_spec(**{"excitation.kind": kind, "excitation.amplitude": amplitude,
                                        "integration.dt": dt, "integration.t_max": 20.0}))
    r = run_realization(spec, 0)
    assert np.isnan(r["blow_up_time"]) and np.max(r["energy_error"]) < tol


# -- sonic vacuum, disorder extremes -------------------------------------------------------------

@pytest.mark.parametrize("kind", ["displacement", "momentum"])
def test_sonic_vacuum_scaling_symmetry_is_exact(kind):
    """F = 0: u -> lam u, t -> lam^-1/4 t is an exact symmetry (docs/MODEL.md §4); with dt scaled
    the same, the discrete trajectories scale too, so m2(t) and P(t) coincide."""
    lam = 16.0
    vel = kind == "momentum"
    a1, a2 = 1.0, lam * (lam ** 0.25 if vel else 1.0)  # du/dt scales as lam^(5/4)
    runs = []
    for amp, dt in ((a1, 0.1), (a2, 0.1 / lam ** 0.25)):
        spec = spec_from_dict(small_spec(**{"chain.precompression": False, "excitation.kind": kind,
                                            "excitation.amplitude": amp, "integration.dt": dt,
                                            "integration.t_max": 200.0 * dt}))
        runs.append(run_realization(spec, 0))
    for key in ("m2", "participation", "center_energy", "energy_error"):
        np.testing.assert_allclose(runs[0][key], runs[1][key], rtol=1e-8, atol=1e-13)


def test_strong_disorder_alpha_10_runs_below_its_limit(tmp_path):
    spec = spec_from_dict(small_spec(**{"chain.alpha": 10.0, "integration.dt": 0.02,
                                        "integration.t_max": 100.0}))
    res = run(spec, output=tmp_path / "a10.nc", n_jobs=1, progress=False)
    assert res.max_energy_error < 1e-4 and not res.blown_up


@pytest.mark.parametrize("method", list(METHODS))
def test_tiny_time_steps_stay_at_rounding_level(method):
    """dt = 1e-3 for 2e4 steps: the truncation error is ~dt^2..dt^4, rounding does not build up."""
    spec = spec_from_dict(small_spec(**{"integration.method": method, "integration.dt": 1e-3,
                                        "integration.t_max": 20.0}))
    err = np.max(run_realization(spec, 0)["energy_error"])
    assert err < (1e-6 if METHODS[method].order == 2 else 1e-10)


@pytest.mark.parametrize("model,precompression", [("hertz", True), ("hertz", False),
                                                  ("harmonic", True)])
def test_stability_stiffnesses_are_the_law_and_the_derivative_of_the_force(model, precompression):
    """stability._stiffnesses against the law of MODEL.md §3, k = (3/2) A [delta + x]_+^(1/2)
    (= K' at rest, 0 in a gap; harmonic: K), and against a central difference of the contact
    forces (forces._contact_forces, the kick's loop) at a state with contacts compressed,
    stretched, in a gap and exactly at rest."""
    from granular_cli.forces import _contact_forces
    from granular_cli.stability import _stiffnesses

    spec = spec_from_dict(small_spec(**{"model": model, "chain.precompression": precompression}))
    chain = make_chain(spec, 0)
    u = np.random.default_rng(0).normal(0, 0.8, chain.N + 2)
    u[[0, -1]] = 0.0
    u[40:60] = u[40]  # contacts 41..59 exactly at rest
    k = _stiffnesses(chain, u)
    x = u[:-1] - u[1:]  # x[c - 1]: contact c = 1..N+1
    d = chain.delta[1:]
    if model == "harmonic":
        law = chain.K[1:]
    else:
        law = 1.5 * chain.A[1:] * np.sqrt(np.maximum(d + x, 0.0))
    at_rest = x == 0.0
    gap = (d + x < 0) if model == "hertz" else np.zeros(x.size, bool)  # harmonic: no gaps
    assert at_rest.sum() == 19 and gap.any() == (model == "hertz")
    np.testing.assert_allclose(k[1:], law, rtol=1e-12, atol=0)
    assert k[0] == 0.0
    if model == "hertz" and precompression:  # at rest: K' = (3/2) A' delta'^(1/2)
        np.testing.assert_allclose(k[1:][at_rest], chain.K[1:][at_rest], rtol=1e-12)
    # dF/dx by a central difference: u_n - h n moves every x_c by +h (walls included)
    h = 1e-7
    ramp = h * np.arange(chain.N + 2)
    fp, fm = np.zeros(chain.N + 2), np.zeros(chain.N + 2)
    _contact_forces(chain.model, u - ramp, chain.A, chain.invdelta, chain.K, chain.K3, chain.K4,
                    fp)
    _contact_forces(chain.model, u + ramp, chain.A, chain.invdelta, chain.K, chain.K3, chain.K4,
                    fm)
    fd = (fp - fm)[1:] / (2 * h)
    smooth = np.abs(d + x) > 1e-3 * np.maximum(d, 1.0)  # not at a gap's edge, where k ~ x^1/2
    if not precompression:
        smooth &= ~at_rest  # F = 0: at rest is a gap's edge
    assert smooth.sum() > 0.8 * smooth.size
    scale = np.abs(k[1:]).max()
    np.testing.assert_allclose(k[1:][smooth], fd[smooth], rtol=1e-6, atol=1e-7 * scale)
    if model == "hertz":
        assert np.all(fd[gap & smooth] == 0.0) and np.all(k[1:][gap] == 0.0)
