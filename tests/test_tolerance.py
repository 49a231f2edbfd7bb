"""integration.energy_tolerance, --strict and dt: auto."""

import numpy as np
import pytest
import xarray as xr
import yaml
from click.testing import CliRunner

from conftest import small_spec
from granular_cli import run, spec_from_dict
from granular_cli.cli import main
from granular_cli.ensemble import DT_CANDIDATES, PILOT_SAFETY, resolve_dt, run_realization


def test_realizations_over_tolerance_are_flagged(tmp_path):
    spec = spec_from_dict(small_spec(**{"excitation.amplitude": 3.0,
                                        "integration.energy_tolerance": 1e-7}))
    res = run(spec, output=tmp_path / "r.nc", n_jobs=1, progress=False)
    with xr.open_dataset(res.path) as ds:
        emax = ds["energy_error"].max("time").values
        np.testing.assert_array_equal(ds["energy_error_max"].values, emax)
        np.testing.assert_array_equal(ds["energy_tolerance_exceeded"].values, emax > 1e-7)
        assert ds["energy_tolerance_exceeded"].values.any()
    assert "over energy_tolerance" in res.summary()
    assert len(res.exceeded) == int((emax > 1e-7).sum())


def test_strict_fails_naming_realization_time_error_and_a_dt(tmp_path):
    d = small_spec(**{"excitation.amplitude": 3.0, "integration.energy_tolerance": 1e-9})
    f = tmp_path / "s.yaml"
    f.write_text(yaml.safe_dump(d))
    out = tmp_path / "r.nc"
    res = CliRunner().invoke(main, ["run", str(f), "-o", str(out), "-q", "--strict", "-j", "1"])
    assert res.exit_code == 3
    line = res.output.strip()
    assert len(line.splitlines()) == 1 and "Traceback" not in line
    assert "realization 0" in line and "at t =" in line and "try integration.dt:" in line
    assert not out.exists()
    # the suggested dt does what it says on that realization
    dt_try = float(line.rsplit(":", 1)[1])
    assert dt_try < 0.1
    again = spec_from_dict({**d, "integration": {**d["integration"], "dt": dt_try,
                                                 "energy_tolerance": 1e-9}})
    before = run_realization(spec_from_dict(d), 0)["energy_error"].max()
    assert run_realization(again, 0)["energy_error"].max() < before


def test_dt_auto_picks_the_largest_candidate_whose_pilot_passes(tmp_path):
    tol = 1e-6
    spec = spec_from_dict(small_spec(**{"excitation.amplitude": 0.1, "integration.dt": "auto",
                                        "integration.energy_tolerance": tol,
                                        "integration.t_max": 200.0}))
    ran, choice = resolve_dt(spec)
    assert ran.integration.dt == choice.dt in DT_CANDIDATES
    assert choice.pilot_error <= PILOT_SAFETY * tol
    assert all(e > PILOT_SAFETY * tol for d, e in choice.tried[:-1])  # larger ones failed
    assert choice.tried[-1][0] == choice.dt
    res = run(spec, output=tmp_path / "a.nc", n_jobs=1, progress=False)
    assert res.dt_auto and res.dt == choice.dt and res.max_energy_error < tol
    with xr.open_dataset(res.path) as ds:
        assert ds.attrs["dt"] == choice.dt and ds.attrs["dt_auto"] == 1
        assert "dt_pilot_tried" in ds.attrs
    again = run(spec, output=tmp_path / "a.nc", n_jobs=1, progress=False)
    assert again.status == "skipped"


def test_dt_auto_needs_a_tolerance():
    with pytest.raises(Exception, match="energy_tolerance"):
        spec_from_dict(small_spec(**{"integration.dt": "auto"}))


def test_dt_auto_skips_unstable_candidates_and_blown_up_pilots():
    """alpha = 10: w_max ~ 7.4, every candidate above ~0.38 is beyond SABA2C's limit."""
    spec = spec_from_dict(small_spec(**{"chain.alpha": 10.0, "integration.dt": "auto",
                                        "integration.energy_tolerance": 1e-4,
                                        "integration.t_max": 100.0}))
    ran, choice = resolve_dt(spec)
    assert all(d <= 0.4 for d, _ in choice.tried)
    assert choice.dt <= 0.3 and choice.pilot_error <= 0.5e-4
    assert np.isnan(run_realization(ran, 0)["blow_up_time"])
