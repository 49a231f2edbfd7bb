"""Mode space (docs/MODES.md): the normal modes of the linearized chain against closed forms
and an independent dense eigen-solution, the projection and the spectral entropy on
hand-built states, the single-mode excitation, the modes command, and the walls a finite
chain is meant to reach."""

import math

import numpy as np
import pytest
import xarray as xr
from click.testing import CliRunner

from conftest import small_spec
from granular_cli import spec_from_dict
from granular_cli.chain import HARMONIC, HERTZ, build_chain
from granular_cli.cli import main
from granular_cli.initial import initial_state, make_chain, support
from granular_cli.modes import (ModeBasis, mode_fraction, mode_statistics, reduce_vectors,
                                spectral_entropy)
from granular_cli.spec import SpecError

XI_EQ = math.exp(0.5772156649015329 - 1.0)  # e^(gamma - 1), Euler's gamma written out


def homogeneous(N, model=HARMONIC):
    """alpha = 1: every K = 1/4, every m = 1 (docs/MODEL.md §2)."""
    return build_chain(np.ones(N + 2), 1.0, model)


def dense_D(chain):
    """D = M^-1/2 L M^-1/2 built here from K and the masses, L the walls-fixed stiffness."""
    N, K, m = chain.N, chain.K, 1.0 / chain.invm[1:-1]
    L = np.zeros((N, N))
    for n in range(1, N + 1):  # bead n sits at row n - 1; contacts n and n + 1
        L[n - 1, n - 1] = K[n] + K[n + 1]
        if n < N:
            L[n - 1, n] = L[n, n - 1] = -K[n + 1]
    s = 1.0 / np.sqrt(m)
    return s[:, None] * L * s[None, :]


# -- the spectrum ------------------------------------------------------------------------------

@pytest.mark.parametrize("model", [HARMONIC, HERTZ])
def test_homogeneous_chain_frequencies_and_participation_are_the_closed_forms(model):
    """omega_k = 2 sqrt(K) sin(k pi / (2 (N + 1))) = sin(k pi / (2 (N + 1))) with K = 1/4, and
    P_k = 2 (N + 1) / 3 for every k (N even: 2k = N + 1 never), computed in bands of 7."""
    N = 40
    st = mode_statistics(homogeneous(N, model), band_bytes=7 * 8 * N)
    k = np.arange(1, N + 1)
    np.testing.assert_allclose(st.frequency, np.sin(k * np.pi / (2 * (N + 1))), rtol=0,
                               atol=1e-13)
    np.testing.assert_allclose(st.participation, 2 * (N + 1) / 3, rtol=1e-11)
    np.testing.assert_allclose(st.centre, (N + 1) / 2, rtol=1e-11)  # sin^2 is symmetric


def test_disordered_chain_agrees_with_a_dense_eigen_solution():
    chain = make_chain(spec_from_dict(small_spec(**{"chain.N": 60, "chain.alpha": 3.0})), 0)
    lam, U = np.linalg.eigh(dense_D(chain))
    st = mode_statistics(chain, shapes=True, band_bytes=11 * 8 * 60)
    np.testing.assert_allclose(st.frequency, np.sqrt(lam), rtol=1e-11)
    sign = np.sign(np.sum(st.shapes[:, 1:-1] * U.T, axis=1))[:, None]  # each v_k up to +-1
    np.testing.assert_allclose(st.shapes[:, 1:-1], sign * U.T, atol=1e-9)
    assert np.all(st.shapes[:, [0, -1]] == 0)  # the walls
    np.testing.assert_allclose(st.participation, 1 / np.sum(U ** 4, axis=0), rtol=1e-9)
    n = np.arange(1, 61)[:, None]
    np.testing.assert_allclose(st.centre, np.sum(n * U ** 2, axis=0), rtol=1e-9)
    # mode space of the same chain: E_k by hand from the dense solution, for a random state
    g = np.random.default_rng(5)
    u, p = np.zeros(62), np.zeros(62)
    u[1:-1], p[1:-1] = g.standard_normal(60), g.standard_normal(60)
    m = 1 / chain.invm[1:-1]
    Q, Pi = U.T @ (np.sqrt(m) * u[1:-1]), U.T @ (p[1:-1] / np.sqrt(m))
    E = ModeBasis(chain).energies(u, p)
    np.testing.assert_allclose(E, 0.5 * (Pi ** 2 + lam * Q ** 2), rtol=1e-9, atol=1e-13)
    # and their sum is the harmonic energy: sum p^2 / 2m + sum_n K_n (u_{n-1} - u_n)^2 / 2
    H = np.sum(p[1:-1] ** 2 / (2 * m)) + 0.5 * np.sum(chain.K[1:] * np.diff(u) ** 2)
    assert E.sum() == pytest.approx(H, rel=1e-12)


def test_localization_length_of_an_exponential_mode_is_its_decay_length():
    """|v_n| ~ e^(-|n - c| / lam): sum x^2 q^|x| / sum q^|x| = 2q / (1 - q)^2 with
    q = e^(-2/lam), so l = sqrt(2 . 2q) / (1 - q) = 1 / sinh(1 / lam) (-> lam for large lam)."""
    n = np.arange(1, 2002)  # +-1000 sites: the tails left out are below e^-100
    for lam in (2.0, 5.0, 20.0):
        v = np.exp(-np.abs(n - 1001) / lam)
        v /= np.linalg.norm(v)
        P, c, ell = reduce_vectors(v[:, None])
        assert c[0] == pytest.approx(1001, abs=1e-9)
        assert ell[0] == pytest.approx(1 / math.sinh(1 / lam), rel=1e-9)
        q = math.exp(-2 / lam)  # P = (sum q^|x|)^2 / sum q^2|x|
        assert P[0] == pytest.approx(((1 + q) / (1 - q)) ** 2 / ((1 + q * q) / (1 - q * q)),
                                     rel=1e-9)


def test_f0_has_no_spectrum():
    from granular_cli.chain import HERTZ_F0
    from granular_cli.modes import frequencies

    with pytest.raises(ValueError, match="no linear spectrum"):
        frequencies(build_chain(np.ones(12), 1.0, HERTZ_F0))


# -- the spectral entropy ----------------------------------------------------------------------

def test_spectral_entropy_of_hand_built_energies():
    N = 50
    two = np.zeros(N)
    two[[3, 17]] = 0.7
    assert spectral_entropy(two) == pytest.approx(math.log(2), abs=1e-15)
    assert mode_fraction(two) == pytest.approx(2 / N, rel=1e-14)
    one = np.zeros(N)
    one[9] = 3.0
    assert spectral_entropy(one) == 0.0 and mode_fraction(one) == pytest.approx(1 / N)
    assert spectral_entropy(np.full(N, 2.0)) == pytest.approx(math.log(N), rel=1e-14)
    assert mode_fraction(np.full(N, 2.0)) == pytest.approx(1.0, rel=1e-14)
    # shares 1/2, 1/4, 1/4: S = ln 2 / 2 + 2 ln 4 / 4 = 1.5 ln 2
    assert spectral_entropy(np.array([2.0, 1.0, 1.0])) == pytest.approx(1.5 * math.log(2))


def test_xi_of_exponential_energies_is_e_to_the_gamma_minus_one():
    E = np.random.default_rng(2).exponential(1.0, 2_000_000)
    assert mode_fraction(E) == pytest.approx(XI_EQ, abs=2e-3)
    assert XI_EQ == pytest.approx(0.6552, abs=1e-4)


# -- the single-mode excitation ----------------------------------------------------------------

def test_mode_excitation_of_a_homogeneous_chain_of_three_by_hand():
    """N = 3, K = 1/4, m = 1: v_k ~ sin(n k pi / 4), omega_k = sin(k pi / 8).  Mode 1 is
    (1/sqrt2, 1, 1/sqrt2); mode 3 is (1/sqrt2, -1, 1/sqrt2), its largest entry made +a."""
    spec = spec_from_dict(small_spec(**{"model": "harmonic", "chain.N": 3, "chain.alpha": 1.0,
                                        "excitation": {"kind": "mode", "mode": 1,
                                                       "amplitude": 0.5}}))
    chain = make_chain(spec, 0)
    r = 1 / math.sqrt(2)
    u, p = initial_state(spec, chain)
    np.testing.assert_allclose(u, 0.5 * np.array([0, r, 1, r, 0]), atol=1e-15)
    assert np.all(p == 0)
    spec.excitation.mode = 3
    u, _ = initial_state(spec, chain)
    np.testing.assert_allclose(u, 0.5 * np.array([0, -r, 1, -r, 0]), atol=1e-15)
    from granular_cli.initial import excited_mode

    spec.excitation.mode, spec.excitation.frequency = None, 0.8  # 0.707 is nearer than 0.924
    assert excited_mode(spec, chain) == (2, pytest.approx(math.sin(math.pi / 4)))
    spec.excitation.frequency = 0.85
    assert excited_mode(spec, chain)[0] == 3
    for w in (0.3, 0.95):  # below sin(pi / 8) = 0.383, above sin(3 pi / 8) = 0.924
        spec.excitation.frequency = w
        with pytest.raises(SpecError, match="outside the spectrum"):
            initial_state(spec, chain)


def test_mode_excitation_of_two_unequal_beads_by_hand():
    """N = 2 of unequal masses: D = [[a, b], [b, c]] by hand; phi = M^-1/2 v, scaled to +a."""
    spec = spec_from_dict(small_spec(**{"model": "harmonic", "chain.N": 2, "chain.alpha": 3.0,
                                        "excitation": {"kind": "mode", "mode": 1,
                                                       "amplitude": 2.0}}))
    chain = make_chain(spec, 0)
    K, m = chain.K, 1 / chain.invm[1:3]
    a, c = (K[1] + K[2]) / m[0], (K[2] + K[3]) / m[1]
    b = -K[2] / math.sqrt(m[0] * m[1])
    for k, sign in ((1, -1), (2, 1)):
        lam = (a + c) / 2 + sign * math.sqrt(((a - c) / 2) ** 2 + b * b)
        v = np.array([b, lam - a])  # (D - lam) v = 0, first row
        phi = v / np.sqrt(m)
        phi /= phi[np.argmax(np.abs(phi))]
        spec.excitation.mode = k
        u, _ = initial_state(spec, chain)
        np.testing.assert_allclose(u[1:3], 2.0 * phi, rtol=1e-12)
        assert u[0] == u[3] == 0.0


def _mode_spec(**over):
    base = {"model": "harmonic", "chain.N": 200, "integration.method": "ABA2",
            "excitation": {"kind": "mode", "mode": 50, "amplitude": 1.0},
            "integration.t_max": 1000.0, "observe": {"modes": {"times": [10.0, 1000.0]}},
            "output.walls": "expected"}
    return spec_from_dict(small_spec(**{**base, **over}))


def test_a_single_mode_of_the_harmonic_chain_keeps_its_energy():
    """Mode 50 of N = 200 (alpha = 2) to t = 1000: the splitting of a linear chain acts on each
    mode alone, so its share stays >= 0.999 (to rounding, 1)."""
    from granular_cli import run_realization

    r = run_realization(_mode_spec(), 0)
    E = r["mode_energy"]
    share = E[:, 49] / E.sum(axis=1)
    assert np.all(share >= 0.999), share
    assert r["excited_mode"] == 50
    assert r["excited_frequency"] == pytest.approx(r["mode_frequency"][49], rel=1e-12)
    assert np.all(r["mode_fraction"] < 1.001 / 200)  # e^S / N with S ~ 0


@pytest.mark.parametrize("method", ["ABA2", "SABA2C"])
def test_mode_excitation_is_bit_identical_with_the_window_on_and_off(method):
    from granular_cli import run_realization

    obs = {"modes": {"times": [5.0, 40.0]}, "profiles": {"times": [20.0]},
           "gaps": {"half_width": 5, "interval": 5.0}}
    if method == "ABA2":
        obs["lyapunov"] = {"initial": "random"}  # tangent dynamics
    over = {"model": "hertz", "integration.method": method, "integration.t_max": 40.0,
            "excitation": {"kind": "mode", "frequency": 1.2, "amplitude": 3.0},
            "observe": obs}
    on = run_realization(_mode_spec(**over, **{"integration.window": True}), 1)
    off = run_realization(_mode_spec(**over, **{"integration.window": False}), 1)
    assert set(on) == set(off)
    for key in on:
        np.testing.assert_array_equal(on[key], off[key], err_msg=key)


def test_the_window_starts_on_the_support_of_the_initial_state():
    from granular_cli import Stepper

    u, p = np.zeros(12), np.zeros(12)
    u[3], p[7] = 1.0, -2.0
    assert support(u, p) == (3, 7)
    chain = homogeneous(10)
    assert list(Stepper(chain, "ABA2", 0.1, window=True, start=(3, 7)).window) == [3, 7]
    for bad in ((0, 4), (3, 11), (7, 3)):
        with pytest.raises(ValueError, match="start"):
            Stepper(chain, "ABA2", 0.1, window=True, start=bad)


@pytest.mark.parametrize("excitation,message", [
    ({"kind": "mode", "mode": 201}, "excitation.mode must be in 1..N = 1..200"),
    ({"kind": "mode"}, "exactly one of excitation.mode"),
    ({"kind": "mode", "mode": 3, "frequency": 0.5}, "got mode and frequency"),
    ({"kind": "displacement", "mode": 3}, "excitation.mode needs kind: mode"),
])
def test_mode_excitation_errors_are_one_line(excitation, message):
    with pytest.raises(SpecError, match=message) as e:
        spec_from_dict(small_spec(**{"excitation": excitation}))
    assert "\n" not in str(e.value)


def test_f0_mode_excitation_and_modes_observable_are_refused():
    for over in ({"excitation": {"kind": "mode", "mode": 3}},
                 {"observe": {"modes": {"times": [1.0]}}}):
        with pytest.raises(SpecError, match="no linear spectrum"):
            spec_from_dict(small_spec(**{"chain.precompression": False, **over}))


def test_a_frequency_outside_some_realizations_spectrum_is_refused_before_work(tmp_path):
    spec = tmp_path / "s.yaml"
    import yaml

    d = small_spec(**{"excitation": {"kind": "mode", "frequency": 50.0}})
    spec.write_text(yaml.safe_dump(d))
    res = CliRunner().invoke(main, ["run", str(spec), "-o", str(tmp_path / "r.nc"), "-q"])
    assert res.exit_code == 2
    assert "excitation.frequency 50 lies outside the spectrum" in res.output
    assert "realization 0" in res.output and not (tmp_path / "r.nc").exists()


def test_site_specs_keep_their_text_and_hash():
    """mode, frequency and output.walls are dumped only where given: a site spec's text is
    what it was, and output.walls does not change the numbers (not in the hash)."""
    s = spec_from_dict(small_spec())
    text = s.to_yaml()
    assert "mode:" not in text and "frequency" not in text and "walls" not in text
    e = spec_from_dict(small_spec(**{"output.walls": "expected"}))
    assert "walls: expected" in e.to_yaml() and e.physics_hash() == s.physics_hash()


# -- the observable on a hand-built state ------------------------------------------------------

def test_the_observable_records_ln2_for_two_equal_modes():
    """u = M^-1/2 (v_3 / omega_3 + v_8 / omega_8): Q_3 = 1/omega_3, Q_8 = 1/omega_8, so
    E_3 = E_8 = 1/2, every other 0: S = ln 2, xi = 2/N."""
    from granular_cli import make_schedule
    from granular_cli.observe import Observation
    from granular_cli.observe.modes import ModeEnergy, ModeEntropy

    spec = _mode_spec(**{"chain.N": 30, "excitation.mode": 5})
    chain = make_chain(spec, 0)
    lam, U = np.linalg.eigh(dense_D(chain))
    w = np.sqrt(lam)
    u, p = np.zeros(32), np.zeros(32)
    u[1:-1] = (U[:, 2] / w[2] + U[:, 7] / w[7]) * np.sqrt(chain.invm[1:-1])
    sched = make_schedule(spec)
    obs = Observation(spec, chain, u, p, 1.0, 0.0, 1.0, np.zeros(32))
    ent, en = ModeEntropy(), ModeEnergy()
    out = {**ent.allocate(spec, sched, chain), **en.allocate(spec, sched, chain)}
    ent.record(obs, out, 0)
    en.record(obs, out, 1)
    assert out["spectral_entropy"][0] == pytest.approx(math.log(2), abs=1e-12)
    assert out["mode_fraction"][0] == pytest.approx(2 / 30, rel=1e-12)
    expect = np.zeros(30)
    expect[[2, 7]] = 0.5
    np.testing.assert_allclose(out["mode_energy"][1], expect, atol=1e-12)
    assert np.all(np.isnan(out["mode_energy"][0]))  # not recorded yet
    np.testing.assert_allclose(out["mode_frequency"], w, rtol=1e-11)


def test_a_chain_whose_dense_basis_cannot_fit_is_refused_in_one_line(tmp_path):
    """N = 2e5: V alone is 8 N^2 = 320 GB per worker."""
    import yaml

    spec = tmp_path / "s.yaml"
    spec.write_text(yaml.safe_dump(small_spec(**{"chain.N": 200000, "integration.t_max": 1.0,
                                                 "observe": {"modes": {"times": [1.0]}}})))
    res = CliRunner().invoke(main, ["run", str(spec), "-o", str(tmp_path / "r.nc"), "-q",
                                    "-j", "1"])
    assert res.exit_code == 2 and res.output.startswith("error: resources:")
    assert res.output.count("\n") == 1 and "reduce chain.N" in res.output


def test_the_dense_basis_is_in_the_resource_estimate():
    from granular_cli.resources import estimate

    small = estimate(_mode_spec(**{"chain.N": 1000}))
    none = estimate(_mode_spec(**{"chain.N": 1000, "observe": {}}))
    assert small.worker_bytes - none.worker_bytes >= 8 * 1000 ** 2


# -- the analysis ------------------------------------------------------------------------------

def test_equipartition_time_is_the_first_sample_the_mean_reaches_the_level():
    from granular_cli.analysis import AnalysisParams
    from granular_cli.analysis.context import Reduction
    from granular_cli.analysis.modes import reduce_mode_fraction

    t = np.array([1.0, 10.0, 100.0, 1000.0])
    level = XI_EQ * 0.95  # 0.6224
    xi = np.array([[0.1, 0.5, 0.60, 0.66], [0.1, 0.6, 0.66, 0.66]])  # mean 0.1 0.55 0.63 0.66
    ds = xr.Dataset({"mode_fraction": (("realization", "time"), xi),
                     "spectral_entropy": (("realization", "time"), np.log(xi * 10))})
    ctx = Reduction(ds, AnalysisParams(n_bootstrap=50), "x", 10, 5, t, 2)
    out, _, attrs = reduce_mode_fraction(ctx)
    assert attrs["equipartition_level"] == pytest.approx(level)
    assert attrs["equipartition_time"] == 100.0
    np.testing.assert_allclose(out["mode_fraction_mean"][1], [0.1, 0.55, 0.63, 0.66])
    assert attrs["equipartition_time_earliest"] <= 100.0 <= attrs["equipartition_time_latest"]


def test_mode_energy_shares_by_hand():
    from granular_cli.analysis import AnalysisParams
    from granular_cli.analysis.context import Reduction
    from granular_cli.analysis.modes import reduce_mode_energy

    E = np.array([[[1.0, 1.0, 2.0]], [[3.0, 0.0, 1.0]]])  # 2 realizations, 1 time, 3 modes
    ds = xr.Dataset({"mode_energy": (("realization", "mode_time", "mode"), E),
                     "mode_frequency": (("realization", "mode"), [[1.0, 2.0, 3.0],
                                                                  [2.0, 3.0, 4.0]])},
                    coords={"mode_time": [5.0], "mode": [1, 2, 3]})
    out, _, _ = reduce_mode_energy(Reduction(ds, AnalysisParams(), "x", 10, 1,
                                             np.array([1.0]), 2))
    # shares (1/4, 1/4, 1/2) and (3/4, 0, 1/4): N x mean = 3 x (1/2, 1/8, 3/8)
    np.testing.assert_allclose(out["mode_energy_share_mean"][1], [[1.5, 0.375, 1.125]])
    np.testing.assert_allclose(out["mode_frequency_mean"][1], [1.5, 2.5, 3.5])


def test_mode_energy_shares_by_frequency_where_the_excited_mode_differs():
    from granular_cli.analysis import AnalysisParams
    from granular_cli.analysis.context import Reduction
    from granular_cli.analysis.modes import FREQUENCY_BINS, reduce_mode_energy

    # two realizations, 4 modes; all energy in mode 2 (omega 0.51) in the first, in mode 3
    # (omega 0.51 too, its spectrum shifted) in the second: by index the excited energy is
    # split between k = 2 and 3, by frequency it is in one bin (no omega on a bin's edge)
    E = np.array([[[0.0, 2.0, 0.0, 0.0]], [[0.0, 0.0, 5.0, 0.0]]])
    w = np.array([[0.26, 0.51, 0.76, 1.0], [0.06, 0.31, 0.51, 1.0]])
    ds = xr.Dataset({"mode_energy": (("realization", "mode_time", "mode"), E),
                     "mode_frequency": (("realization", "mode"), w),
                     "excited_mode": (("realization",), [2.0, 3.0])},
                    coords={"mode_time": [0.0], "mode": [1, 2, 3, 4]})
    out, coords, _ = reduce_mode_energy(Reduction(ds, AnalysisParams(), "x", 10, 1,
                                                  np.array([0.0]), 2))
    np.testing.assert_allclose(out["mode_energy_share_mean"][1], [[0, 2, 2, 0]])  # N/2 each
    by_w = out["mode_energy_share_of_frequency"][1][0]
    centres = coords["mode_frequency_bin"][1]
    assert by_w.size == centres.size == FREQUENCY_BINS
    width = 1.0 / FREQUENCY_BINS  # bins of equal width from 0 to the largest omega, 1
    np.testing.assert_allclose(centres[[0, -1]], [width / 2, 1 - width / 2], rtol=1e-9)
    b = int(0.51 // width)  # the bin of omega = 0.51 (each realization's only mode in it)
    assert by_w[b] == pytest.approx(4.0)  # N x 1 in both realizations
    for omega in (0.26, 0.76, 0.06, 0.31, 1.0):  # bins holding a mode with no energy
        assert by_w[min(int(omega // width), FREQUENCY_BINS - 1)] == 0.0
    assert np.isnan(by_w[int(0.62 // width)])  # no mode there in either realization
    # the same excited mode in every realization: by index only
    same = ds.assign(excited_mode=(("realization",), [2.0, 2.0]))
    out, coords, _ = reduce_mode_energy(Reduction(same, AnalysisParams(), "x", 10, 1,
                                                  np.array([0.0]), 2))
    assert "mode_energy_share_of_frequency" not in out and "mode_frequency_bin" not in coords


# -- the modes command -------------------------------------------------------------------------

def _modes_yaml(tmp_path, **over):
    import yaml

    d = small_spec(**{"chain.N": 80, "ensemble.realizations": 5,
                      "output.path": str(tmp_path / "run.nc"), **over})
    path = tmp_path / "s.yaml"
    path.write_text(yaml.safe_dump(d))
    return path


def test_modes_command_writes_the_file_its_analysis_and_draws_the_spectrum(tmp_path):
    spec = _modes_yaml(tmp_path, **{"chain.alpha": 1.0})
    r = CliRunner()
    res = r.invoke(main, ["modes", str(spec), "-j", "1", "-q", "--shapes"])
    assert res.exit_code == 0, res.output
    out = tmp_path / "run_modes.nc"  # beside output.path
    with xr.open_dataset(out) as ds:
        for v in ("frequency", "mode_participation", "mode_centre", "localization_length",
                  "radii", "mode_shape"):
            assert ds[v].attrs["units"] and ds[v].attrs["long_name"], v
        assert ds["frequency"].dims == ("realization", "mode")
        assert ds["mode_shape"].dims == ("realization", "mode", "bead")
        assert ds.attrs["spec_hash"] == spec_from_dict(
            __import__("yaml").safe_load(ds.attrs["spec"])).physics_hash()
        k = np.arange(1, 81)
        np.testing.assert_allclose(ds["frequency"].values[3], np.sin(k * np.pi / 162),
                                   atol=1e-13)
    with xr.open_dataset(tmp_path / "run_modes_analysis.nc") as a:
        dos, width = a["density_of_states_mean"].values, a.attrs["frequency_bin_width"]
        assert np.sum(dos) * width == pytest.approx(1.0, rel=1e-12)
        P = a["participation_of_frequency_mean"].values
        np.testing.assert_allclose(P[np.isfinite(P)], 2 * 81 / 3, rtol=1e-10)
    fig = tmp_path / "spectrum.png"
    res = r.invoke(main, ["plot", str(tmp_path / "run_modes_analysis.nc"), "-k", "spectrum",
                          "-o", str(fig)])
    assert res.exit_code == 0, res.output and fig.stat().st_size > 5000
    res = r.invoke(main, ["modes", str(spec), "-j", "1", "--shapes"])  # complete: nothing to do
    assert res.exit_code == 0 and "already complete" in res.output


def test_modes_command_refuses_f0_in_one_line(tmp_path):
    spec = _modes_yaml(tmp_path, **{"chain.precompression": False})
    res = CliRunner().invoke(main, ["modes", str(spec), "-q"])
    assert res.exit_code == 2
    assert res.output.count("\n") == 1 and "no linear spectrum" in res.output


def test_a_killed_modes_computation_resumes_from_its_parts(tmp_path, monkeypatch):
    from granular_cli import modes_pipeline as mp
    from granular_cli.outcome import Interrupted

    spec = spec_from_dict(small_spec(**{"chain.N": 50, "ensemble.realizations": 4}))
    out = tmp_path / "m.nc"
    real = mp._task
    calls = []

    def dies_at_the_third(spec, i, shapes, *stop_file):
        calls.append(i)
        if len(calls) == 3:
            raise KeyboardInterrupt
        return real(spec, i, shapes, *stop_file)

    monkeypatch.setattr(mp, "_task", dies_at_the_third)
    with pytest.raises(Interrupted, match="2 of 4"):
        mp.modes_of(spec, out, n_jobs=1, progress=False, analyze=False)
    assert not out.exists()
    monkeypatch.setattr(mp, "_task", real)
    r = mp.modes_of(spec, out, n_jobs=1, progress=False, analyze=False)
    assert r.resumed == 2 and r.status == "written"
    with xr.open_dataset(out) as ds:
        for i in range(4):
            st = mode_statistics(make_chain(spec, i))
            np.testing.assert_array_equal(ds["frequency"].values[i], st.frequency)
            np.testing.assert_array_equal(ds["localization_length"].values[i],
                                          st.localization_length)


def test_a_modes_computation_stops_on_sigterm_as_a_run_does(tmp_path, monkeypatch):
    """granchain modes computes through the run's executor: a SIGTERM during realization 1
    lets it finish, the others see the stop file and return at once, the parts are kept
    (exit 5's Interrupted names the signal) and the next call resumes from them."""
    import os
    import signal

    from granular_cli import modes_pipeline as mp
    from granular_cli.outcome import Interrupted

    spec = spec_from_dict(small_spec(**{"chain.N": 50, "ensemble.realizations": 4}))
    out = tmp_path / "m.nc"
    real = mp.modes_of_realization
    calls = []

    def terminated_in_the_second(spec, i, shapes=False):
        calls.append(i)
        if len(calls) == 2:
            os.kill(os.getpid(), signal.SIGTERM)
        return real(spec, i, shapes)

    monkeypatch.setattr(mp, "modes_of_realization", terminated_in_the_second)
    with pytest.raises(Interrupted, match="stopped by SIGTERM after 2 of 4"):
        mp.modes_of(spec, out, n_jobs=1, progress=False, analyze=False)
    assert calls == [0, 1] and not out.exists()
    monkeypatch.setattr(mp, "modes_of_realization", real)
    r = mp.modes_of(spec, out, n_jobs=1, progress=False, analyze=False)
    assert r.resumed == 2 and r.status == "written"


def test_run_analysis_and_mode_space_figures(tmp_path):
    import yaml

    spec = tmp_path / "s.yaml"
    d = small_spec(**{"model": "harmonic", "chain.N": 60, "ensemble.realizations": 4,
                      "excitation.amplitude": 1.0, "integration.t_max": 200.0,
                      "observe": {"modes": {"times": [10.0, 200.0]}}, "output.walls": "expected"})
    spec.write_text(yaml.safe_dump(d))
    r = CliRunner()
    run_nc = tmp_path / "run.nc"
    res = r.invoke(main, ["run", str(spec), "-o", str(run_nc), "-q", "-j", "1"])
    assert res.exit_code == 0, res.output
    assert "wall" not in res.output  # expected: no wall warning, though energy reached them
    res = r.invoke(main, ["analyze", str(run_nc), "--bootstrap", "20", "-q"])
    assert res.exit_code == 0, res.output
    an = tmp_path / "run_analysis.nc"
    with xr.open_dataset(an) as a:
        assert "mode_fraction_ci_low" in a and "equipartition_time" in a.attrs
        share = a["mode_energy_share_mean"].values
        np.testing.assert_allclose(share.sum(axis=1), 60, rtol=1e-12)  # N x sum of shares
    for kind in ("equipartition", "mode_energy"):
        fig = tmp_path / f"{kind}.png"
        res = r.invoke(main, ["plot", str(an), "-k", kind, "-o", str(fig)])
        assert res.exit_code == 0, (kind, res.output)


# -- walls that a finite chain is meant to reach -----------------------------------------------

def test_walls_expected_silences_the_forecast_and_the_result_but_not_for_spreading_runs():
    from granular_cli.forecast import wall_forecast, wall_warnings
    from granular_cli.outcome import RunResult

    over = {"model": "harmonic", "chain.N": 100, "integration.t_max": 400.0}
    spreading = spec_from_dict(small_spec(**over))
    meant = spec_from_dict(small_spec(**over, **{"output.walls": "expected"}))
    assert len(wall_warnings(spreading)) == 1 and wall_forecast(spreading).warns
    f = wall_forecast(meant)
    assert f.reaches and not f.warns and wall_warnings(meant) == []
    hit = dict(path="r.nc", status="written", realizations=3, wall_s=1.0,
               max_energy_error=1e-9, dt=0.1, reached_wall=(0, 2))
    assert any("reached a wall" in x for x in RunResult(**hit).warning_lines())
    quiet = RunResult(**hit, walls_expected=True)
    assert quiet.warning_lines() == [] and "expected: output.walls" in quiet.summary()
    mode = spec_from_dict(small_spec(**{"excitation": {"kind": "mode", "mode": 2}}))
    assert "covers the whole chain" in wall_warnings(mode)[0]


def test_a_mode_run_is_labelled_by_its_mode_amplitude():
    from granular_cli.analysis.summary import run_label

    assert run_label({"model": "hertz", "alpha": 2.0, "excitation": "mode",
                      "amplitude": 3.0, "precompression": 1}) == "Hertz α=2 mode a=3"
    assert run_label({"model": "harmonic", "alpha": 1.5, "excitation": "mode",
                      "amplitude": 1.0}) == "harmonic α=1.5 mode"


def test_every_mode_of_a_disordered_chain_starts_with_its_largest_displacement_plus_a():
    """u(0) = a phi_k / max|phi_k| against the dense solution, signs included: the largest
    entry of phi_k = M^-1/2 v_k is +a (the bead of the largest |v| can differ where masses
    differ, alpha = 3: masses up to 27 x)."""
    spec = spec_from_dict(small_spec(**{"model": "harmonic", "chain.N": 40, "chain.alpha": 3.0,
                                        "excitation": {"kind": "mode", "mode": 1,
                                                       "amplitude": -0.5}}))
    chain = make_chain(spec, 2)
    _, U = np.linalg.eigh(dense_D(chain))
    phi = U * np.sqrt(chain.invm[1:-1])[:, None]
    for k in range(1, 41):
        spec.excitation.mode = k
        u, p = initial_state(spec, chain)
        f = phi[:, k - 1]
        big = np.argmax(np.abs(f))
        np.testing.assert_allclose(u[1:-1], -0.5 * f / f[big], rtol=1e-9, atol=1e-12)
        assert u[1 + big] == pytest.approx(-0.5) and not p.any()


def test_the_analyze_summary_says_xi_at_the_last_time_and_the_equipartition_time():
    """A run with modes: the summary adds <xi> at its last sample with its band, and the
    equipartition time with its band, or that it was not reached by then."""
    from granular_cli.analysis.summary import format_summary, summary_row

    t = np.array([1.0, 10.0, 100.0])
    a = xr.Dataset({"participation_star": ((), 5.0),
                    "mode_fraction_mean": (("mode_time",), [0.1, 0.4, 0.63]),
                    "mode_fraction_ci_low": (("mode_time",), [0.05, 0.3, 0.6]),
                    "mode_fraction_ci_high": (("mode_time",), [0.2, 0.5, 0.66])},
                   coords={"mode_time": t},
                   attrs={"source_run": "r/m.nc", "equipartition_level": 0.622,
                          "equipartition_time": 42.0, "equipartition_time_earliest": 30.0,
                          "equipartition_time_latest": 60.0})
    text = format_summary([summary_row(a)])
    assert ("m.nc: modes: <xi> = 0.630 [0.600, 0.660] at t = 100; equipartition (xi = 0.622) "
            "at t = 42 [30, 60]") in text
    a.attrs["equipartition_time"] = float("nan")
    assert "equipartition (xi = 0.622) not reached by t = 100" in format_summary([summary_row(a)])
    del a["mode_fraction_mean"]
    assert "modes:" not in format_summary([summary_row(a)])
