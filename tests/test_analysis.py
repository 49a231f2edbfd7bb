"""docs/MODEL.md §6: beta, <P>*, profile slopes and fronts on synthetic data with known answers,
and the analyze -> plot round trip."""

import numpy as np
import pytest
import xarray as xr
from click.testing import CliRunner

from conftest import small_spec
from granular_cli import analyze, build_dataset, make_schedule, run, spec_from_dict
from granular_cli.analysis import (AnalysisParams, FD8, derivative_fd8,
                                   participation_star, profile_slope, velocity_front)
from granular_cli.cli import main
from granular_cli.plots import KINDS

LONG = {"integration.dt": 0.1, "integration.t_max": 1e4, "output.points_per_decade": 50,
        "chain.N": 50}


def synthetic_run(m2_of_t, R=8, noise=0.0, P_of_t=None, seed=0, **over):
    """A run Dataset in granchain's format whose m2 (and P) follow given functions of t."""
    spec = spec_from_dict(small_spec(**{**LONG, "ensemble.realizations": R, **over}))
    t = make_schedule(spec).samples * spec.integration.dt
    rng = np.random.default_rng(seed)
    res = {}
    for i in range(R):
        m2 = m2_of_t(t) * 10 ** (noise * rng.standard_normal())  # one offset per realization
        res[i] = {"m2": m2, "participation": (P_of_t or (lambda t: 10 + 0 * t))(t),
                  "center_energy": np.ones_like(t), "energy": np.ones_like(t),
                  "energy_error": np.zeros_like(t), "radii": np.ones(spec.chain.N + 2)}
    return build_dataset(spec, res)


@pytest.mark.parametrize("degree", range(0, 9))
def test_fd8_stencil_is_exact_on_polynomials_up_to_degree_8(degree):
    x = np.linspace(-1, 2, 41)
    h = x[1] - x[0]
    f = x ** degree
    d = derivative_fd8(f, h)
    exact = degree * x ** (degree - 1) if degree else 0 * x
    np.testing.assert_allclose(d[4:-4], exact[4:-4], rtol=1e-9, atol=1e-9)
    assert FD8.sum() == pytest.approx(0.0, abs=1e-15)


@pytest.mark.parametrize("b", [0.5, 1.5, 2.0])
def test_beta_of_a_power_law_is_its_exponent(b):
    a = analyze(synthetic_run(lambda t: 3.0 * t ** b, noise=0.1), AnalysisParams(n_bootstrap=0))
    beta = a["beta"].values
    k = int(a.attrs["beta_end_points"])
    assert np.max(np.abs(beta[k:-k] - b)) < 0.02
    assert a.attrs["beta_last"] == pytest.approx(b, abs=0.02)


def test_beta_is_also_reported_where_the_centred_stencil_last_applies():
    # samples from dt = 0.1 to t_max = 1e4 at 50 per decade: a log10 t grid of 5 * 50 + 1 = 251
    # points; half a 0.5-decade LOWESS window = ceil(0.25 * 50) = 13 points > the 4 of FD8, so
    # the last centred point is 250 - 13 = 237, at log10 t = -1 + 237 / 50 = 3.74
    m2 = lambda t: np.where(t < 100.0, t ** 2, 1e4 * (t / 100.0) ** 0.5)
    a = analyze(synthetic_run(m2), AnalysisParams(n_bootstrap=20))
    assert a.attrs["beta_end_points"] == 13
    assert a["beta"].size == 251
    assert a.attrs["beta_centered_time"] == pytest.approx(10 ** 3.74, rel=1e-9)
    assert a.attrs["beta_centered"] == a["beta"].values[237]
    assert a.attrs["beta_centered"] == pytest.approx(0.5, abs=0.01)  # two decades past the kink
    assert a.attrs["beta_centered_ci_low"] <= a.attrs["beta_centered"] <= \
        a.attrs["beta_centered_ci_high"]
    from granular_cli.analysis import format_summary, summary_row
    text = format_summary([summary_row(a)])
    assert "beta_c" in text and "one-sided" in text and " 0.50 " in text.splitlines()[2]


def test_beta_follows_a_piecewise_change_of_slope():
    tc = 100.0
    m2 = lambda t: np.where(t < tc, t ** 2, tc ** 2 * (t / tc) ** 0.5)
    p = AnalysisParams(n_bootstrap=0, smoothing_decades=0.4)
    a = analyze(synthetic_run(m2), p)
    x = np.log10(a["beta_time"].values)
    k = int(a.attrs["beta_end_points"])
    inner = np.zeros(x.size, bool)
    inner[k:-k] = True
    far = np.abs(x - 2.0) > p.smoothing_decades  # a window away from the kink
    assert np.max(np.abs(a["beta"].values[inner & far & (x < 2)] - 2.0)) < 0.02
    assert np.max(np.abs(a["beta"].values[inner & far & (x > 2)] - 0.5)) < 0.02
    mid = np.argmin(np.abs(x - 2.0))
    assert 0.5 < a["beta"].values[mid] < 2.0


def _random_slope_run(R, seed=3):
    """Realization i grows as t^s_i, s_i ~ 1 + 0.2 N(0, 1): beta = mean slope."""
    slopes = 1.0 + 0.2 * np.random.default_rng(seed).standard_normal(R)
    spec = spec_from_dict(small_spec(**{**LONG, "ensemble.realizations": R}))
    t = make_schedule(spec).samples * 0.1
    res = {i: {"m2": t ** s, "participation": 10 + 0 * t, "center_energy": 1 + 0 * t,
               "energy": 1 + 0 * t, "energy_error": 0 * t, "radii": np.ones(52)}
           for i, s in enumerate(slopes)}
    return slopes, build_dataset(spec, res)


def test_bootstrap_band_narrows_with_more_realizations():
    widths = []
    for R in (8, 32, 128):
        _, ds = _random_slope_run(R)
        a = analyze(ds, AnalysisParams(n_bootstrap=100))
        w = (a["beta_ci_high"] - a["beta_ci_low"]).values
        assert np.all(w >= 0)
        widths.append(np.median(w))
    assert widths[0] > widths[1] > widths[2]
    assert widths[0] / widths[2] > 2.0  # ~ sqrt(128/8) = 4 expected


def test_bootstrap_band_covers_spread_of_slopes():
    slopes, ds = _random_slope_run(64)
    a = analyze(ds, AnalysisParams(n_bootstrap=200))
    # beta = mean slope; its 95% band ~ +-1.96 * std/sqrt(R)
    se = slopes.std(ddof=1) / np.sqrt(64)
    mid = a["beta"].size // 2
    assert a["beta"].values[mid] == pytest.approx(slopes.mean(), abs=0.01)
    width = a["beta_ci_high"].values[mid] - a["beta_ci_low"].values[mid]
    assert width == pytest.approx(2 * 1.96 * se, rel=0.35)


def test_participation_star_is_the_time_average_over_the_second_half_of_the_last_decade():
    t = np.logspace(-1, 4, 251)
    P = np.stack([5 + 0.001 * t, 7 + 0.001 * t])  # time average of 0.001 t on [5e3, 1e4] = 7.5
    ps, se, (t0, t1) = participation_star(t, P)
    assert (t0, t1) == (5e3, 1e4)
    assert ps == pytest.approx(6 + 7.5, rel=1e-9)
    assert se == pytest.approx(np.std([12.5, 14.5], ddof=1) / np.sqrt(2), rel=1e-9)


@pytest.mark.parametrize("eta", [1.5, 2.5])
def test_profile_slope_of_a_power_law_tail(eta):
    off = np.arange(-3000, 3001)
    h = np.where(off == 0, 1.0, np.abs(off).clip(1) ** -eta)
    h = h / h.sum()
    est, se, nb = profile_slope(off, h, 10, 1000)
    assert est == pytest.approx(eta, abs=1e-6)
    assert nb > 20


def test_velocity_front_and_its_exponent():
    from granular_cli.analysis import fit_power_law
    n0 = 500
    nf = np.array([50, 100, 200, 400])
    amps = 2.0 * nf ** -0.5
    found = []
    for f, amp in zip(nf, amps):
        v = np.zeros(1002)
        v[n0 + f] = amp
        v[n0 + f - 3] = 0.5 * amp
        found.append(velocity_front(v, n0))
    assert [f for f, _ in found] == list(nf)
    g, se, _ = fit_power_law(np.array([f for f, _ in found], float),
                             np.array([a for _, a in found]))
    assert g == pytest.approx(-0.5, abs=1e-12)


def test_bad_analysis_inputs_give_one_line_errors(tmp_path):
    r = CliRunner()
    notnc = tmp_path / "x.nc"
    notnc.write_text("hello")
    res = r.invoke(main, ["analyze", str(notnc)])
    assert res.exit_code == 2 and "not a netCDF" in res.output and "Traceback" not in res.output
    other = tmp_path / "other.nc"
    xr.Dataset({"a": ("x", [1.0, 2.0])}).to_netcdf(other)
    res = r.invoke(main, ["analyze", str(other)])
    assert res.exit_code == 2 and "not a granchain run" in res.output
    few = tmp_path / "few.nc"
    synthetic_run(lambda t: t, R=2).to_netcdf(few)
    res = r.invoke(main, ["analyze", str(few)])
    assert res.exit_code == 2 and "bootstrap" in res.output
    assert not (tmp_path / "few_analysis.nc").exists()
    res = r.invoke(main, ["analyze", str(few), "--bootstrap", "0", "-q"])
    assert res.exit_code == 0 and (tmp_path / "few_analysis.nc").exists()
    res = r.invoke(main, ["plot", str(few), "-k", "beta", "-o", str(tmp_path / "f.png")])
    assert res.exit_code == 2 and "not a granchain analysis" in res.output


def test_homogeneous_chain_spreads_ballistically_end_to_end(tmp_path):
    """alpha = 1: no disorder, m2 ~ t^2 (beta -> 2), before the front reaches the walls."""
    spec = spec_from_dict(small_spec(**{
        "chain.alpha": 1.0, "chain.N": 1200, "excitation.amplitude": 0.05,
        "ensemble.realizations": 4, "integration.dt": 0.2, "integration.t_max": 1000.0,
        "output.points_per_decade": 30}))
    res = run(spec, output=tmp_path / "hom.nc", n_jobs=1, progress=False)
    a = analyze(xr.load_dataset(res.path), AnalysisParams(n_bootstrap=20))
    beta, t = a["beta"].values, a["beta_time"].values
    late = (t > 100) & (t < 700)
    assert np.all(np.abs(beta[late] - 2.0) < 0.1)


def test_analyze_then_plot_every_kind(tmp_path):
    d = small_spec(**{"excitation.amplitude": 10.0, "ensemble.realizations": 4,
                      "chain.N": 400, "integration.t_max": 100.0,
                      "integration.method": "ABA864", "integration.dt": 0.05,
                      "observe": {"profiles": {"times": [50, 100]},
                                  "gaps": {"half_width": 10, "interval": 5.0},
                                  "spacetime": {"half_width": 60, "interval": 5.0,
                                                "realizations": [0]},
                                  "velocities": {"times": [20, 40, 60, 80],
                                                 "realizations": [0]},
                                  "lyapunov": {"initial": "random"},
                                  "dvd": {"times": [10, 30, 100]},
                                  "gali": {"orders": [2, 3]},
                                  "modes": {"times": [50, 100]}}})
    import yaml
    spec_file = tmp_path / "s.yaml"
    spec_file.write_text(yaml.safe_dump(d))
    r = CliRunner()
    run_nc = tmp_path / "run.nc"
    res = r.invoke(main, ["run", str(spec_file), "-o", str(run_nc), "-q", "-j", "1"])
    assert res.exit_code == 0
    res = r.invoke(main, ["analyze", str(run_nc), "--bootstrap", "20"])
    assert res.exit_code == 0, res.output
    assert "beta" in res.output and "<P>*" in res.output
    # eta_inner at t = 50 from 10 to 12.5 sites (narrow), at t = 100 from 10 to 25; no eta fit
    warnings = [ln for ln in res.output.splitlines() if ln.startswith("warning")]
    assert len(warnings) == 1 and "eta_inner at t = 50 fitted" in warnings[0], res.output
    an = tmp_path / "run_analysis.nc"
    with xr.open_dataset(an) as a:
        for v in a.data_vars:
            assert a[v].attrs.get("units") and a[v].attrs.get("long_name"), v
        assert "spec" in a.attrs and a.attrs["realizations_used"] == 4
        # t/4 = 12.5, 25 < 100: no tail beyond the core yet, eta is NaN; eta_inner from 10
        assert np.all(np.isnan(a["eta"])) and np.all(np.isfinite(a["eta_inner"]))
        assert a["gap_probability"].max() > 0
    # spectrum: of a modes file (test_modes); transmission: of driven runs (test_drive)
    for kind in (k for k in KINDS if k not in ("spectrum", "transmission")):
        out = tmp_path / f"{kind}.png"
        res = r.invoke(main, ["plot", str(an), "-k", kind, "-o", str(out)])
        assert res.exit_code == 0, (kind, res.output)
        assert out.stat().st_size > 5000


def test_pulse_width_is_the_full_width_at_half_maximum_of_the_leading_pulse():
    from granular_cli.analysis import leading_pulse, pulse_width

    n0, x = 500, np.arange(1001)
    core = np.exp(-0.5 * ((x - n0) / 3.0) ** 2)  # a narrow core, twice as high
    lead = 0.5 * (np.abs(x - 800) <= 20)  # a flat-topped leading pulse of 41 beads
    v = 2 * core + lead
    assert leading_pulse(v, n0) == (320, 788)  # first bead of its top within n_f - 32
    assert pulse_width(v, n0) == 41
    assert pulse_width(-v, n0) == 41  # sign does not matter



def _paired_runs(R=64, seed=3, curve=0.0, spread=0.05, **over_b):
    """Runs A and B of the same R chains: realization i of A grows as t^s_i (s_i spread 0.2),
    of B as 3 t^(s_i - d_i) 10^(-curve (log10 t)^2), d_i = 0.1 + spread N(0, 1).  With
    curve = 0, beta_A - beta_B over any set of realizations is exactly the mean of their d_i
    (beta is linear in <log10 m2> and exact on a straight line).  Returns A, B, d."""
    from granular_cli.initial import make_chain

    g = np.random.default_rng(seed)
    slopes = 1.0 + 0.2 * g.standard_normal(R)
    d = 0.1 + spread * g.standard_normal(R)
    runs = []
    for b, over in ((False, {}), (True, over_b)):
        spec = spec_from_dict(small_spec(**{**LONG, "ensemble.realizations": R, **over}))
        t = make_schedule(spec).samples * spec.integration.dt
        chains = [make_chain(spec, i) for i in range(R)]  # the chains the runs would draw
        res = {i: {"m2": 3.0 * t ** (s - d[i]) * 10 ** (-curve * np.log10(t) ** 2) if b
                   else t ** s, "participation": 10 + 0 * t,
                   "center_energy": 1 + 0 * t, "energy": 1 + 0 * t, "energy_error": 0 * t,
                   "radii": chains[i].radii, "chain_hash": np.array(chains[i].hash)}
               for i, s in enumerate(slopes)}
        runs.append(build_dataset(spec, res))
    return runs[0], runs[1], d


# paired_beta_difference on arrays: 2 decades of t at 5 points per decade (fast), rows = chains
T_SHORT = np.logspace(0, 2, 11)
PPD_SHORT = 5


def _lines(slopes):
    """log10 m2 of chains growing as t^slope_i: rows of straight lines in log10 t."""
    return np.outer(slopes, np.log10(T_SHORT))


def _z(confidence):
    from scipy.stats import norm
    return norm.ppf(0.5 + confidence / 2)


def test_paired_difference_is_the_mean_per_chain_difference_inside_its_band():
    """The point value is the mean of d_i exactly; its band contains it, at both times; a
    band at 90% lies inside the 95% one; swapping the runs negates value and band."""
    from granular_cli.analysis import compare_paired

    a, b, d = _paired_runs()
    p = AnalysisParams(n_bootstrap=100)
    c = compare_paired(a, b, p)
    assert c["realizations"] == 64
    for key in ("last", "centered"):
        lo, hi = c[f"diff_{key}_ci"]
        assert c[f"diff_{key}"] == pytest.approx(d.mean(), abs=1e-9)
        assert lo < d.mean() < hi
        assert hi - lo > 0.2 * 0.05 / np.sqrt(64)  # not a degenerate band
    c90 = compare_paired(a, b, AnalysisParams(n_bootstrap=100, confidence=0.9))
    for key in ("last", "centered"):
        lo, hi = c[f"diff_{key}_ci"]
        lo9, hi9 = c90[f"diff_{key}_ci"]
        assert lo <= lo9 < hi9 <= hi and (lo, hi) != (lo9, hi9)
    s = compare_paired(b, a, p)
    assert s["diff_last"] == pytest.approx(-d.mean(), abs=1e-9)
    lo, hi = c["diff_last_ci"]
    assert s["diff_last_ci"] == pytest.approx((-hi, -lo), abs=1e-12)


def test_paired_band_of_a_constant_difference_has_zero_width():
    """d_i = 0.1 for every chain: every resample's difference is 0.1, so is the band, however
    much the chains themselves differ (slopes spread 0.2)."""
    from granular_cli.analysis import compare_paired

    a, b, _ = _paired_runs(R=16, spread=0.0)
    c = compare_paired(a, b, AnalysisParams(n_bootstrap=50))
    for key in ("last", "centered"):
        assert c[f"diff_{key}"] == pytest.approx(0.1, abs=1e-12)
        assert c[f"diff_{key}_ci"] == pytest.approx((0.1, 0.1), abs=1e-12)
    own = analyze(a, AnalysisParams(n_bootstrap=50)).attrs
    assert own["beta_last_ci_high"] - own["beta_last_ci_low"] > 0.05


def test_paired_band_is_linear_in_the_data_and_blind_to_what_the_chains_share():
    """beta is linear in log10 m2: scaling both runs by lam scales value and band by lam (a
    negative lam swaps the band's ends); adding any per-chain curve to both runs changes
    neither (the pairing cancels it), while each run's own band changes."""
    from granular_cli.analysis import bootstrap_beta, paired_beta_difference

    g = np.random.default_rng(5)
    R = 20
    la = _lines(1 + 0.2 * g.standard_normal(R)) + 0.05 * g.standard_normal((R, T_SHORT.size))
    lb = _lines(0.8 + 0.2 * g.standard_normal(R)) + 0.05 * g.standard_normal((R, T_SHORT.size))
    p = AnalysisParams(n_bootstrap=60, smoothing_decades=1.0)
    x, d, lo, hi = paired_beta_difference(T_SHORT, la, lb, PPD_SHORT, p)
    assert np.all(lo <= d) and np.all(d <= hi) and np.all(hi - lo > 0.01)
    for lam in (3.0, -2.0):
        _, d2, lo2, hi2 = paired_beta_difference(T_SHORT, lam * la, lam * lb, PPD_SHORT, p)
        np.testing.assert_allclose(d2, lam * d, rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(lo2, lam * (lo if lam > 0 else hi), rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(hi2, lam * (hi if lam > 0 else lo), rtol=1e-9, atol=1e-12)
    shared = np.outer(g.standard_normal(R), np.log10(T_SHORT) ** 2) + g.standard_normal((R, 1))
    _, d3, lo3, hi3 = paired_beta_difference(T_SHORT, la + shared, lb + shared, PPD_SHORT, p)
    for u, v in ((d3, d), (lo3, lo), (hi3, hi)):
        np.testing.assert_allclose(u, v, rtol=1e-9, atol=1e-12)
    own, own_shared = (bootstrap_beta(T_SHORT, y, PPD_SHORT, p) for y in (la, la + shared))
    assert np.abs(own_shared[1] - own[1]).max() > 0.05


@pytest.mark.parametrize("correlated", [True, False])
def test_paired_band_width_is_that_of_the_mean_difference(correlated):
    """Chains whose slopes in A and B share a spread of 0.2 (correlated) differ by
    d_i ~ 0.1 + 0.05 N(0, 1): the 95% band is the normal one of a mean, 2 z sd(d) / sqrt R
    (percentile bootstrap of a mean, sd of the mean with divisor R; 10 %: 1000 resamples put
    a 3 % sd on the width, and a 90 % band would be 16 % narrower),
    and far narrower than the two runs' own bands combined as independent,
    sqrt(w_a^2 + w_b^2) ~ 2 z 0.2 sqrt 2 / sqrt R.  Independent chains (B's slopes drawn
    anew): the paired band is that combination."""
    from granular_cli.analysis import bootstrap_beta, paired_beta_difference

    g = np.random.default_rng(11)
    R = 64
    sa = 1 + 0.2 * g.standard_normal(R)
    sb = (sa if correlated else 1 + 0.2 * g.standard_normal(R)) - (
        0.1 + 0.05 * g.standard_normal(R))
    la, lb = _lines(sa), _lines(sb)
    p = AnalysisParams(n_bootstrap=1000, smoothing_decades=1.0)
    _, d, lo, hi = paired_beta_difference(T_SHORT, la, lb, PPD_SHORT, p)
    diff = sa - sb
    assert d[-1] == pytest.approx(diff.mean(), abs=1e-12)
    normal = 2 * _z(0.95) * diff.std() / np.sqrt(R)
    assert hi[-1] - lo[-1] == pytest.approx(normal, rel=0.1)
    wa, wb = (np.subtract(*bootstrap_beta(T_SHORT, y, PPD_SHORT, p)[::-1])[-1] for y in (la, lb))
    combined = np.hypot(wa, wb)
    if correlated:
        assert hi[-1] - lo[-1] < 0.4 * combined
    else:
        assert hi[-1] - lo[-1] == pytest.approx(combined, rel=0.2)


def test_paired_band_covers_the_true_mean_difference_at_its_confidence():
    """S = 150 synthetic ensembles of R = 30 chains, d_i ~ N(0.1, 0.05^2): the 95% band
    contains 0.1 in a fraction p of them.  The percentile bootstrap of a mean of normal data
    covers about as the plug-in interval mean +- z s_R / sqrt R (s_R with divisor R, i.e.
    |t_(R-1)| < z sqrt((R - 1) / R)): p0 = 0.936.  The count is binomial (sd
    sqrt(p0 (1 - p0) / S) = 0.020); the percentile band runs a little short of p0 at R = 30
    and 100 resamples narrow it a little more (over 400 other seeds: 0.92 with 4000
    resamples, 0.90 with 100), allowed for by 0.03 below: p0 - 3 sd - 0.03 < p < p0 + 3 sd."""
    from scipy.stats import t as student

    from granular_cli.analysis import paired_beta_difference

    S, R, mu = 150, 30, 0.1
    p = AnalysisParams(n_bootstrap=100, smoothing_decades=1.0)
    hits = 0
    for seed in range(S):
        g = np.random.default_rng(1000 + seed)
        sa = 1 + 0.2 * g.standard_normal(R)
        sb = sa - (mu + 0.05 * g.standard_normal(R))
        _, _, lo, hi = paired_beta_difference(T_SHORT, _lines(sa), _lines(sb), PPD_SHORT, p)
        hits += bool(lo[-1] <= mu <= hi[-1])
    p0 = 2 * student.cdf(_z(0.95) * np.sqrt((R - 1) / R), R - 1) - 1
    assert p0 == pytest.approx(0.936, abs=0.001)
    sd = np.sqrt(p0 * (1 - p0) / S)
    assert p0 - 3 * sd - 0.03 < hits / S < p0 + 3 * sd


def test_paired_difference_is_that_of_the_two_analyses_at_t_max_and_t_c():
    """With a difference that changes in time (B bends), the value at t_max and at t_c are
    those of beta_last and beta_centered of the two runs' own analyses."""
    from granular_cli.analysis import compare_paired

    a, b, _ = _paired_runs(R=16, curve=0.05)
    p = AnalysisParams(n_bootstrap=50)
    c = compare_paired(a, b, p)
    oa, ob = analyze(a, p).attrs, analyze(b, p).attrs
    assert c["t_last"] == pytest.approx(oa["beta_last_time"])
    assert c["t_centered"] == pytest.approx(oa["beta_centered_time"])
    assert c["diff_last"] == pytest.approx(oa["beta_last"] - ob["beta_last"], abs=1e-12)
    assert c["diff_centered"] == pytest.approx(oa["beta_centered"] - ob["beta_centered"],
                                               abs=1e-12)
    assert abs(c["diff_last"] - c["diff_centered"]) > 0.01  # so the two cannot be swapped
    for key in ("last", "centered"):
        lo, hi = c[f"diff_{key}_ci"]
        assert lo < c[f"diff_{key}"] < hi


def test_paired_difference_drops_a_blown_up_realization_from_both():
    from granular_cli.analysis import compare_paired

    a, b, d = _paired_runs(R=8)
    m2 = b["m2"].values.copy()
    m2[2, 5:] = np.nan
    b["m2"] = (b["m2"].dims, m2)
    for ds, i in ((a, 5), (b, 6)):  # blew up at t = 123, m2 left finite: one in each run
        bu = np.full(8, np.inf)
        bu[i] = 123.0
        ds["blow_up_time"] = (("realization",), bu)
    c = compare_paired(a, b, AnalysisParams(n_bootstrap=20))
    keep = np.array([i not in (2, 5, 6) for i in range(8)])
    assert c["realizations"] == 5 and c["diff_last"] == pytest.approx(d[keep].mean(), abs=1e-9)


OTHER_CHAINS = "not the same chains: realization 0 has another chain hash"


@pytest.mark.parametrize("over, what", [({"ensemble.seed": 8}, OTHER_CHAINS),
                                         ({"chain.alpha": 1.5}, OTHER_CHAINS),
                                         ({"chain.N": 60}, OTHER_CHAINS),
                                         ({"integration.t_max": 5e3}, "t_max 10000.0 against 5000.0")])
def test_paired_difference_refuses_runs_of_other_chains(over, what):
    from granular_cli.analysis import AnalysisError, compare_paired

    a, b, _ = _paired_runs(R=8, **over)
    with pytest.raises(AnalysisError, match=what):
        compare_paired(a, b, AnalysisParams(n_bootstrap=10))


def test_paired_difference_asks_the_chains_not_the_specs():
    """Equal seed, N and alpha but other chains (one realization's radii changed, as a turn by
    excitation.overlap changes them) are refused, naming the realization; the same chains run
    by another law pair (the hash is the beads', whatever the law); files without chain_hash
    are compared by their radii."""
    from granular_cli.analysis import AnalysisError, compare_paired

    a, b, _ = _paired_runs(R=8)
    h = b["chain_hash"].values.copy()
    h[3] += 1
    with pytest.raises(AnalysisError, match="realization 3 has another chain hash .1 of 8"):
        compare_paired(a, b.assign(chain_hash=("realization", h)), AnalysisParams(n_bootstrap=10))
    a2, b2, _ = _paired_runs(R=8, model="harmonic")
    assert np.array_equal(a2["chain_hash"].values, b2["chain_hash"].values)
    assert compare_paired(a2, b2, AnalysisParams(n_bootstrap=10))["realizations"] == 8
    old_a, old_b = a.drop_vars("chain_hash"), b.drop_vars("chain_hash")
    assert compare_paired(old_a, old_b, AnalysisParams(n_bootstrap=10))["realizations"] == 8
    r = old_b["radii"].values.copy()
    r[5, 7] *= 1.001
    with pytest.raises(AnalysisError, match="realization 5 has another radii"):
        compare_paired(old_a, old_b.assign(radii=(("realization", "bead"), r)),
                       AnalysisParams(n_bootstrap=10))


def test_paired_difference_refuses_other_realizations():
    from granular_cli.analysis import AnalysisError, compare_paired

    a, _, _ = _paired_runs(R=8)
    with pytest.raises(AnalysisError, match="8 against 6 realizations"):
        compare_paired(a, a.isel(realization=slice(0, 6)), AnalysisParams(n_bootstrap=10))
    b = a.assign_coords(realization=a["realization"].values + [0, 0, 0, 5, 5, 5, 5, 5])
    with pytest.raises(AnalysisError, match="realization 3 against 8 at position 3"):
        compare_paired(a, b, AnalysisParams(n_bootstrap=10))


def test_paired_kinds_script_prints_the_difference_and_refuses_bad_input(tmp_path, capsys):
    import importlib.util
    from pathlib import Path

    spec = importlib.util.spec_from_file_location(
        "paired_kinds", Path(__file__).parent.parent / "scripts" / "paired_kinds.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    a, b, d = _paired_runs(R=16)
    a.to_netcdf(tmp_path / "a.nc")
    b.to_netcdf(tmp_path / "b.nc")
    assert mod.main(["x", str(tmp_path / "a.nc"), str(tmp_path / "b.nc")]) == 0
    out = capsys.readouterr().out
    import re
    m = re.search(r"\| 16 \| ([+-]\d\.\d{3}) \[([+-]\d\.\d{3}), ([+-]\d\.\d{3})\] \|", out)
    assert m, out
    diff, lo, hi = map(float, m.groups())
    assert diff == pytest.approx(d.mean(), abs=5e-4)  # the mean of d_i, to the 3 digits shown
    assert lo < diff < hi
    # the 95% band of a mean of 16 values, about 2 z sd(d) / 4 (200 resamples, 3 digits)
    assert hi - lo == pytest.approx(2 * _z(0.95) * d.std() / 4, rel=0.3)
    assert mod.main(["x", str(tmp_path / "a.nc")]) == 2
    assert "in pairs" in capsys.readouterr().err
    (tmp_path / "junk.nc").write_text("not netcdf")
    assert mod.main(["x", str(tmp_path / "a.nc"), str(tmp_path / "junk.nc")]) == 2
    io = capsys.readouterr()
    assert io.out == "" and io.err.count("\n") == 1 and "cannot read" in io.err


def _pstar_runs(pa, pb, lyap=None, R=8):
    """Two run Datasets of the same 8 chains whose participation numbers are the functions
    pa(i, t), pb(i, t) of the chain i and the sample times t (m2 = t for both); ``lyap``:
    (lambda_a, lambda_b) per chain at every time, as tangent-dynamics runs."""
    runs = []
    for k, P in enumerate((pa, pb)):
        over = {"ensemble.realizations": R, "integration.method": "ABA864"}
        if lyap is not None:
            over["observe.lyapunov"] = {}
        spec = spec_from_dict(small_spec(**{**LONG, **over}))
        t = make_schedule(spec).samples * spec.integration.dt
        res = {}
        for i in range(R):
            res[i] = {"m2": t.copy(), "participation": P(i, t), "center_energy": 1 + 0 * t,
                      "energy": 1 + 0 * t, "energy_error": 0 * t,
                      "radii": np.ones(spec.chain.N + 2)}
            if lyap is not None:
                res[i].update({n: 0 * t for n in ("dvd_m2", "dvd_participation",
                                                  "dvd_centroid", "energy_centroid")})
                res[i]["lyapunov"] = lyap[k][i] + 0 * t
        runs.append(build_dataset(spec, res))
    return runs


def test_paired_pstar_is_the_mean_difference_of_each_chains_time_average():
    """P_a = (10 + i) t / t_max and P_b = (7 + i) t / t_max: averaged over [t_max/2, t_max]
    (exact for a line: 3/4 of the value at t_max) the chains' <P>* differ by 3 * 3/4 = 2.25 each,
    so the paired difference is 2.25 with a band of zero width; the means are (10 + 3.5) * 0.75
    and (7 + 3.5) * 0.75 (chains 0..7), as the runs' own analyses give them."""
    from granular_cli.analysis import compare_paired

    T = 1e4  # LONG's t_max
    a, b = _pstar_runs(lambda i, t: (10 + i) * t / T, lambda i, t: (7 + i) * t / T)
    c = compare_paired(a, b, AnalysisParams(n_bootstrap=50))
    assert c["pstar_diff"] == pytest.approx(2.25, abs=1e-9)
    assert c["pstar_diff_ci"] == pytest.approx((2.25, 2.25), abs=1e-9)
    assert c["pstar_a"] == pytest.approx(13.5 * 0.75, rel=1e-12)
    assert c["pstar_b"] == pytest.approx(10.5 * 0.75, rel=1e-12)
    own = analyze(a, AnalysisParams(n_bootstrap=0))["participation_star"]
    assert c["pstar_a"] == pytest.approx(float(own), rel=1e-12)
    assert "log10_lyapunov_diff" not in c  # no tangent dynamics: nothing said of Lambda


def test_paired_pstar_band_is_the_bootstrap_of_the_per_chain_differences():
    """Per-chain differences 0, 1, ..., 7 (constant in time): the value is their mean 3.5 and
    the band lies strictly inside [0, 7] around it; swapping the runs negates both."""
    from granular_cli.analysis import compare_paired

    a, b = _pstar_runs(lambda i, t: 20.0 + i + 0 * t, lambda i, t: 20.0 + 0 * t)
    p = AnalysisParams(n_bootstrap=200)
    c, s = compare_paired(a, b, p), compare_paired(b, a, p)
    lo, hi = c["pstar_diff_ci"]
    assert c["pstar_diff"] == pytest.approx(3.5, abs=1e-12) and 0 < lo < 3.5 < hi < 7
    assert s["pstar_diff"] == pytest.approx(-3.5, abs=1e-12)
    assert s["pstar_diff_ci"] == pytest.approx((-hi, -lo), abs=1e-12)


def test_paired_lyapunov_is_the_difference_of_log10_lambda_at_t_max():
    """Lambda_a = 2e-3 and Lambda_b = 1e-3 on every chain: <log10 Lambda_a> - <log10 Lambda_b>
    = log10 2 exactly, band of zero width; the means are log10 2e-3 and -3."""
    from granular_cli.analysis import compare_paired

    a, b = _pstar_runs(lambda i, t: 5 + 0 * t, lambda i, t: 5 + 0 * t,
                       lyap=([2e-3] * 8, [1e-3] * 8))
    c = compare_paired(a, b, AnalysisParams(n_bootstrap=50))
    assert c["log10_lyapunov_diff"] == pytest.approx(np.log10(2), abs=1e-12)
    assert c["log10_lyapunov_diff_ci"] == pytest.approx((np.log10(2),) * 2, abs=1e-12)
    assert c["log10_lyapunov_a"] == pytest.approx(np.log10(2e-3), abs=1e-12)
    assert c["log10_lyapunov_b"] == pytest.approx(-3.0, abs=1e-12)


def test_value_at_as_the_tables_quote_it():
    """analysis.value_at, the one "value at t" of the study tables: the last sample <= t0, or
    the sample nearest t0 in log t, NaN beyond the run by more than the stated ratio."""
    from granular_cli.analysis import value_at

    t = np.array([1.0, 10.0, 100.0, 1000.0])
    y = np.array([0.1, 0.2, 0.3, 0.4])
    assert value_at(t, y, 99.0, how="last") == 0.2 and value_at(t, y, 100.0, how="last") == 0.3
    assert np.isnan(value_at(t, y, 0.5, how="last")) and value_at(t, y, 5e3, how="last") == 0.4
    assert value_at(t, y, 40.0) == 0.3 and value_at(t, y, 30.0) == 0.2  # sqrt(1000) = 31.6
    assert value_at(t, y, 1000.05) == 0.4 and np.isnan(value_at(t, y, 1000.2))  # 1e-4 above
    assert np.isnan(value_at(t, y, 0.9)) and value_at(t, y, 0.9, below=None) == 0.1
    assert value_at(t, y, 1009.0, above=0.01) == 0.4 and np.isnan(value_at(t, y, 1011.0, above=0.01))
    with pytest.raises(ValueError, match="how must be 'last' or 'nearest'"):
        value_at(t, y, 10.0, how="first")


def test_granchain_compare_prints_the_paired_differences_and_refuses_other_chains(tmp_path):
    """granchain compare A B prints compare_paired's numbers (two laws on the same chains: the
    Hertz chain against its fput4 expansion), exits 2 in one line for runs of other chains
    (another seed) and for a missing file."""
    from click.testing import CliRunner

    import granular_cli as gc
    from granular_cli.cli import main

    paths = {}
    for name, over in (("a", {}), ("b", {"model": "fput4"}), ("c", {"ensemble.seed": 9})):
        spec = spec_from_dict(small_spec(**{"ensemble.realizations": 6, **over}))
        paths[name] = gc.run(spec, output=tmp_path / f"{name}.nc", n_jobs=1, progress=False).path
    with xr.open_dataset(paths["a"]) as a, xr.open_dataset(paths["b"]) as b:
        want = gc.compare_paired(a, b, AnalysisParams(n_bootstrap=50))
    got = gc.compare_files(paths["a"], paths["b"], AnalysisParams(n_bootstrap=50))
    assert got["diff_last"] == want["diff_last"] and got["pstar_diff_ci"] == want["pstar_diff_ci"]
    res = CliRunner().invoke(main, ["compare", str(paths["a"]), str(paths["b"]),
                                    "--bootstrap", "50"])
    assert res.exit_code == 0, res.output
    lines = res.output.splitlines()
    assert lines[0].startswith("a.nc - b.nc: 6 realization(s) paired")
    lo, hi = want["diff_last_ci"]
    assert f"{want['diff_last']:+.3f} [{lo:+.3f}, {hi:+.3f}]" in lines[1]
    pct = 100 * want["pstar_diff"] / want["pstar_b"]
    assert f"{pct:+.1f}% [" in lines[3] and f"{want['pstar_a']:.4g} (a.nc)" in lines[3]
    for args, what in (([paths["a"], paths["c"]], "not the same chains: realization 0"),
                       ([paths["a"], tmp_path / "nope.nc"], "does not exist")):
        res = CliRunner().invoke(main, ["compare", *map(str, args)])
        assert res.exit_code == 2 and res.output.count("\n") == 1 and what in res.output
