"""The analysis driver: the reducers of the observables, the provenance of an analysis file, the attribute
helper, and the flag of an eta fitted over too narrow a range (docs/ANALYSIS.md)."""

import re

import numpy as np
import pytest

from conftest import small_spec
from granular_cli import __version__, analyze, build_dataset, make_schedule, spec_from_dict
from granular_cli import analysis, observe
from granular_cli.analysis import (AnalysisParams, format_summary, profile_fits, summary_row,
                                   var_attrs)


def test_var_attrs_is_units_then_long_name_then_the_extras_in_order():
    assert list(var_attrs("n - n0").items()) == [("units", "1"), ("long_name", "n - n0")]
    a = var_attrs("<P>*", "s", standard_error=0.5, t_start=1.0)
    assert list(a.items()) == [("units", "s"), ("long_name", "<P>*"), ("standard_error", 0.5),
                               ("t_start", 1.0)]


def test_the_observables_reduce_with_the_package_functions_in_the_file_order():
    given = [fn for row in observe.ROWS for fn in row.reducers]
    names = [fn.__name__ for fn in given]
    assert names == ["reduce_beta", "reduce_participation", "reduce_center_energy",
                     "reduce_energy_error", "reduce_profiles", "reduce_gaps", "reduce_spacetime",
                     "reduce_velocities", "reduce_lyapunov", "reduce_dvd", "reduce_gali",
                     "reduce_mode_energy", "reduce_mode_fraction", "reduce_transmission",
                     "reduce_dissipated"]
    assert all(getattr(analysis, n) is fn for n, fn in zip(names, given))


ISO = r"\d{4}-\d\d-\d\dT\d\d:\d\d:\d\d\+00:00"


def _profile_run(times, N=6000, eta=2.5, R=2):
    """A run Dataset whose every energy profile is h_n ~ |n - n0|^-eta (h_n0 as at |n-n0| = 1)."""
    spec = spec_from_dict(small_spec(**{
        "integration.dt": 0.1, "integration.t_max": 1e4, "output.points_per_decade": 10,
        "chain.N": N, "ensemble.realizations": R, "observe": {"profiles": {"times": times}}}))
    t = make_schedule(spec).samples * spec.integration.dt
    off = np.arange(spec.chain.N + 2) - spec.site
    h = np.abs(off).clip(1).astype(float) ** -eta
    h /= h.sum()
    one = np.ones_like(t)
    res = {i: {"m2": 1 + t, "participation": 10 * one, "center_energy": one, "energy": one,
               "energy_error": 0 * one, "radii": np.ones(spec.chain.N + 2),
               "energy_profile": np.stack([h] * len(times))} for i in range(R)}
    return build_dataset(spec, res)


def test_an_analysis_has_its_own_creation_time_and_a_history_line_after_the_runs():
    ds = _profile_run([10000], N=300)
    ds.attrs["creation_time"] = "2000-01-01T00:00:00+00:00"
    ds.attrs["history"] = "2000-01-01T00:00:00+00:00 granchain run"
    a = analyze(ds, AnalysisParams(n_bootstrap=0), name="runs/x.nc")
    assert re.fullmatch(ISO, a.attrs["creation_time"])
    assert a.attrs["creation_time"] != "2000-01-01T00:00:00+00:00"
    first, second = a.attrs["history"].split("\n")
    assert first == "2000-01-01T00:00:00+00:00 granchain run"
    assert second == f"{a.attrs['creation_time']} granchain {__version__} analyze runs/x.nc"
    del ds.attrs["history"]  # a run without history: the analysis line alone
    a = analyze(ds, AnalysisParams(n_bootstrap=0), name="y.nc")
    assert re.fullmatch(ISO + re.escape(f" granchain {__version__} analyze y.nc"),
                        a.attrs["history"])


def test_eta_fits_spanning_less_than_a_factor_two_in_n_minus_n0_are_flagged():
    off = np.arange(-3000, 3001)
    h = np.abs(off).clip(1).astype(float) ** -2.5
    # eta from 100 to t/4: 100..125, 100..199, 100..200, 100..2500; at t = 404, 100..101 holds
    # two sites: no fit (NaN), nothing to flag.  eta_inner from 10 spans at least 10..101
    times = np.array([500.0, 796.0, 800.0, 10000.0, 404.0])
    fits = profile_fits(off, h[None, :].repeat(times.size, 0), times, AnalysisParams())
    assert list(fits["eta_narrow"][1]) == [1, 1, 0, 0, 0]
    assert list(fits["eta_inner_narrow"][1]) == [0, 0, 0, 0, 0]
    np.testing.assert_allclose(fits["eta"][1][:4], 2.5, atol=1e-9)  # the flag changes no eta
    assert np.isnan(fits["eta"][1][4])
    assert fits["eta_narrow"][2]["narrow_factor"] == 2.0
    # the range is judged on the sites the fit uses: a chain of |n - n0| <= 150 cuts 100..2500
    short = np.arange(-150, 151)
    cut = profile_fits(short, (np.abs(short).clip(1) ** -2.5)[None, :], np.array([10000.0]),
                       AnalysisParams())
    assert list(cut["eta_narrow"][1]) == [1]


def test_the_summary_warns_once_for_a_narrow_eta_and_not_for_a_wide_one():
    narrow = analyze(_profile_run([500, 10000]), AnalysisParams(n_bootstrap=0), name="d/n.nc")
    assert list(narrow["eta_narrow"].values) == [1, 0]
    np.testing.assert_allclose(narrow["eta"].values, 2.5, atol=1e-9)
    wide = analyze(_profile_run([2000, 10000]), AnalysisParams(n_bootstrap=0), name="d/w.nc")
    assert list(wide["eta_narrow"].values) == [0, 0]  # 100..500 and 100..2500
    text = format_summary([summary_row(narrow), summary_row(wide)])
    warnings = [ln for ln in text.splitlines() if ln.startswith("warning")]
    assert warnings == [warnings[0]] and warnings[0].startswith("warning: n.nc: eta at t = 500 ")
    assert "factor 2" in warnings[0] and "10000" not in warnings[0]
    assert "warning" not in format_summary([summary_row(wide)])


def test_the_narrow_eta_warning_is_printed_with_q_too(tmp_path):
    """Warnings are never silenced by -q: a narrow eta fit is told on stderr."""
    from click.testing import CliRunner

    from granular_cli import run, spec_from_dict
    from granular_cli.cli import main
    from conftest import small_spec

    spec = spec_from_dict(small_spec(**{"chain.N": 400, "integration.t_max": 500.0,
                                        "ensemble.realizations": 2,
                                        "observe.profiles": {"times": [500.0]}}))
    out = run(spec, output=tmp_path / "r.nc", n_jobs=1, progress=False).path
    res = CliRunner().invoke(main, ["analyze", str(out), "--bootstrap", "0", "-q"])
    assert res.exit_code == 0, res.output
    warned = [line for line in res.output.splitlines() if line.startswith("warning:")]
    assert len(warned) == 1 and "too narrow a range" in warned[0], res.output


def test_an_analysis_or_modes_file_given_to_analyze_says_what_it_is():
    import xarray as xr

    from granular_cli.analysis.reduce import check_run
    from granular_cli.interface.errors import AnalysisError

    a = xr.Dataset({"log10_m2_mean": ("time", np.zeros(3))},
                   attrs={"title": "granchain analysis", "source_run": "runs/x.nc"})
    with pytest.raises(AnalysisError, match=r"^a.nc is an analysis file, not a run file: "
                                            r"analyze the run file it was made from, runs/x.nc$"):
        check_run(a, "a.nc")
    with pytest.raises(AnalysisError, match=r"^a.nc is an analysis file, not a run file: "
                                            r"compare the run file it was made from, runs/x.nc$"):
        check_run(a, "a.nc", verb="compare")
    m = xr.Dataset({"frequency": ("mode", np.zeros(3))}, attrs={"title": "granchain normal modes"})
    with pytest.raises(AnalysisError, match=r"^m_modes.nc is a normal modes file \(granchain "
                                            r"modes\), not a run file: its analysis, drawn by "
                                            r"granchain plot -k spectrum, is "
                                            r"m_modes_analysis.nc; analyze a run file of "
                                            r"granchain run$"):
        check_run(m, "m_modes.nc")
    ma = xr.Dataset({"density_of_states_mean": ("frequency", np.zeros(3))},
                    attrs={"title": "granchain modes analysis", "source_run": "m_modes.nc"})
    with pytest.raises(AnalysisError, match=r"^ma.nc is the analysis of the normal modes file "
                                            r"m_modes.nc \(granchain modes\), not a run file: "
                                            r"granchain plot -k spectrum draws it"):
        check_run(ma, "ma.nc")
    with pytest.raises(AnalysisError, match="is not a granchain run file"):
        check_run(xr.Dataset(), "other.nc")
