"""integration.energy_tolerance, --strict and dt: auto."""

import numpy as np
import pytest
import xarray as xr
import yaml
from click.testing import CliRunner

from conftest import small_spec
from granular_cli import run, spec_from_dict
from granular_cli.cli import main
from granular_cli.realization import run_realization
from granular_cli.timestep import DT_CANDIDATES, PILOT_SAFETY, resolve_dt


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
    with_retries = spec.model_copy(deep=True)
    with_retries.integration.retries = 2  # retries must not rescue a pilot
    assert resolve_dt(with_retries)[1].tried == choice.tried


def test_dt_auto_needs_a_tolerance(tmp_path):
    """A SpecError (not any exception), one line naming the key and a value it takes; that
    value is then accepted.  The command line: that line, exit 2."""
    from granular_cli.spec import SpecError

    with pytest.raises(SpecError) as err:
        spec_from_dict(small_spec(**{"integration.dt": "auto"}))
    msg = str(err.value)
    assert "\n" not in msg.strip()
    assert "dt: auto needs integration.energy_tolerance (e.g. 1e-4)" in msg
    ok = spec_from_dict(small_spec(**{"integration.dt": "auto",
                                      "integration.energy_tolerance": 1e-4}))
    assert ok.integration.dt == "auto" and ok.integration.energy_tolerance == 1e-4
    f = tmp_path / "s.yaml"
    f.write_text(yaml.safe_dump(small_spec(**{"integration.dt": "auto"})))
    res = CliRunner().invoke(main, ["run", str(f), "-o", str(tmp_path / "r.nc"), "-q"])
    assert res.exit_code == 2 and "Traceback" not in res.output
    lines = res.output.strip().splitlines()
    assert len(lines) == 1 and "integration.energy_tolerance (e.g. 1e-4)" in lines[0]


def test_dt_auto_skips_unstable_candidates_and_blown_up_pilots():
    """alpha = 10: w_max ~ 7.4, every candidate above ~0.38 is beyond SABA2C's limit."""
    spec = spec_from_dict(small_spec(**{"chain.alpha": 10.0, "integration.dt": "auto",
                                        "integration.energy_tolerance": 1e-4,
                                        "integration.t_max": 100.0}))
    ran, choice = resolve_dt(spec)
    assert all(d <= 0.4 for d, _ in choice.tried)
    assert choice.dt <= 0.3 and choice.pilot_error <= 0.5e-4
    assert np.isnan(run_realization(ran, 0)["blow_up_time"])


# -- integration.retries -----------------------------------------------------------------------

def _errors(d, sched):
    s = spec_from_dict(d)
    return [float(np.nanmax(run_realization(s, i, sched)["energy_error"])) for i in range(3)]


def test_retries_rerun_exactly_the_realizations_over_tolerance_at_half_the_dt():
    """A retried realization is the run at dt/2 (same observation times) to the last bit, the
    others the run at dt."""
    from granular_cli.observe import make_schedule

    d = small_spec(**{"excitation.amplitude": 3.0})
    full = spec_from_dict(d)
    s1 = make_schedule(full)
    s2 = s1.halved()
    e1, e2 = _errors(d, s1), _errors(d, s2)
    assert max(e2) < max(e1) and min(e1) < max(e1)  # some, not all, need the smaller step
    tol = float(np.sqrt(max(e2) * max(e1)))
    over = [i for i in range(3) if e1[i] > tol]
    assert 0 < len(over) < 3
    spec = spec_from_dict({**d, "integration": {**d["integration"], "energy_tolerance": tol,
                                                "retries": 2}})
    for i in range(3):
        r = run_realization(spec, i)
        ref = run_realization(full, i, s2 if i in over else s1)
        assert float(r["dt_used"]) == (0.05 if i in over else 0.1)
        for key in ("m2", "participation", "energy", "energy_error"):
            np.testing.assert_array_equal(r[key], ref[key])
        assert np.nanmax(r["energy_error"]) <= tol


def test_retries_keep_the_observation_times():
    from granular_cli.observe import make_schedule

    s = make_schedule(spec_from_dict(small_spec(**{"observe.profiles.times": [10.0, 30.0]})))
    h = s.halved().halved()
    assert h.dt == s.dt / 4 and h.n_steps == 4 * s.n_steps
    for a, b in ((s.samples, h.samples), (s.profiles, h.profiles)):
        np.testing.assert_array_equal(a * s.dt, b * h.dt)


def test_retries_exhausted_are_flagged_and_strict_names_the_last_dt(tmp_path):
    d = small_spec(**{"excitation.amplitude": 3.0, "integration.energy_tolerance": 1e-12,
                      "integration.retries": 1})
    res = run(spec_from_dict(d), output=tmp_path / "r.nc", n_jobs=1, progress=False)
    with xr.open_dataset(res.path) as ds:
        np.testing.assert_array_equal(ds["dt_used"].values, 0.05)
        assert ds["dt_used"].attrs["units"]
        assert ds["energy_tolerance_exceeded"].values.all()
    assert len(res.retried) == 3 and "rerun with a smaller dt" in res.summary()
    f = tmp_path / "s.yaml"
    f.write_text(yaml.safe_dump(d))
    out = tmp_path / "strict.nc"
    cli = CliRunner().invoke(main, ["run", str(f), "-o", str(out), "-q", "--strict", "-j", "1"])
    assert cli.exit_code == 3 and "with dt = 0.05" in cli.output and not out.exists()


def test_retries_need_a_tolerance_and_leave_old_specs_their_hash(tmp_path):
    with pytest.raises(Exception, match="retries: 2 needs integration.energy_tolerance"):
        spec_from_dict(small_spec(**{"integration.retries": 2}))
    d = small_spec(**{"integration.energy_tolerance": 1e-4})
    h0 = spec_from_dict(d).physics_hash()
    assert spec_from_dict({**d, "integration": {**d["integration"], "retries": 0}}
                          ).physics_hash() == h0
    assert spec_from_dict({**d, "integration": {**d["integration"], "retries": 1}}
                          ).physics_hash() != h0
    f = tmp_path / "bad.yaml"
    f.write_text(yaml.safe_dump(small_spec(**{"integration.retries": -1})))
    cli = CliRunner().invoke(main, ["run", str(f), "-o", str(tmp_path / "x.nc"), "-q"])
    assert cli.exit_code == 2 and "retries" in cli.output and "Traceback" not in cli.output
    assert len(cli.output.strip().splitlines()) == 1
