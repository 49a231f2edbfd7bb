"""The CLI and the run pipeline: bad input, output schema, determinism over n_jobs."""

import os

import numpy as np
import pytest
from pathlib import Path
import xarray as xr
import yaml
from click.testing import CliRunner

from conftest import small_spec
from granular_cli import __version__, run, run_realizations, spec_from_dict
from granular_cli.cli import main

BAD = [
    ("unknown key", {"chain.colour": "red"}, "unknown key 'chain.colour'"),
    ("unknown section", {"solver": {"x": 1}}, "unknown key 'solver'"),
    ("wrong type", {"chain.N": "many"}, "chain.N"),
    ("wrong type list", {"chain.alpha": [1, 2]}, "chain.alpha"),
    ("alpha < 1", {"chain.alpha": 0.5}, "chain.alpha"),
    ("N < 1", {"chain.N": 0}, "chain.N"),
    ("dt <= 0", {"integration.dt": 0.0}, "integration.dt"),
    ("dt < 0", {"integration.dt": -0.1}, "integration.dt"),
    ("t_max < dt", {"integration.t_max": 0.01}, "t_max must be >= dt"),
    ("realizations < 1", {"ensemble.realizations": 0}, "ensemble.realizations"),
    ("site 0", {"excitation.site": 0}, "excitation.site must be in 1..N"),
    ("site > N", {"excitation.site": 201}, "excitation.site must be in 1..N"),
    ("unknown method", {"integration.method": "RK4"}, "integration.method"),
    ("unknown model", {"model": "fpu"}, "model"),
    ("unknown excitation", {"excitation.kind": "shake"}, "excitation.kind"),
    ("zero amplitude", {"excitation.amplitude": 0.0}, "amplitude"),
    ("harmonic without precompression", {"model": "harmonic", "chain.precompression": False},
     "precompression"),
    ("observe time beyond t_max", {"observe": {"profiles": {"times": [1e6]}}}, "observe.profiles"),
    ("tangent with a corrector", {"observe": {"lyapunov": {}}}, "allowed: SABA2, ABA2, ABA864"),
    ("dvd without lyapunov", {"integration.method": "ABA864", "observe": {"dvd": {"times": [1.0]}}},
     "observe.dvd needs observe.lyapunov"),
    ("unknown initial vector", {"integration.method": "ABA864",
                                "observe": {"lyapunov": {"initial": "gauss"}}},
     "observe.lyapunov.initial"),
]


def write_spec(tmp_path, d, name="spec.yaml"):
    p = tmp_path / name
    p.write_text(yaml.safe_dump(d))
    return p


def assert_one_line_error(result, needle):
    assert result.exit_code == 2, result.output
    assert "Traceback" not in result.output
    lines = [ln for ln in result.output.strip().splitlines() if ln.strip()]
    assert len(lines) == 1, result.output
    assert needle in lines[0]


@pytest.mark.parametrize("label,over,needle", BAD, ids=[b[0] for b in BAD])
def test_bad_spec_exits_nonzero_with_one_line_and_writes_nothing(tmp_path, label, over, needle):
    out = tmp_path / "out.nc"
    spec = write_spec(tmp_path, small_spec(**over))
    res = CliRunner().invoke(main, ["run", str(spec), "-o", str(out), "-q"])
    assert_one_line_error(res, needle)
    assert not out.exists()
    assert os.listdir(tmp_path) == ["spec.yaml"]


def test_missing_unreadable_and_invalid_spec_files(tmp_path):
    r = CliRunner()
    assert_one_line_error(r.invoke(main, ["run", str(tmp_path / "nope.yaml")]), "does not exist")
    assert_one_line_error(r.invoke(main, ["run", str(tmp_path)]), "directory")
    bad = tmp_path / "bad.yaml"
    bad.write_text("chain: [1, 2\n")
    assert_one_line_error(r.invoke(main, ["run", str(bad)]), "not valid YAML")
    lst = tmp_path / "list.yaml"
    lst.write_text("- 1\n- 2\n")
    assert_one_line_error(r.invoke(main, ["run", str(lst)]), "mapping")


def test_unwritable_output_folder_and_bad_n_jobs(tmp_path):
    spec = write_spec(tmp_path, small_spec())
    blocker = tmp_path / "afile"
    blocker.write_text("x")
    r = CliRunner()
    assert_one_line_error(r.invoke(main, ["run", str(spec), "-o", str(blocker / "out.nc")]),
                          "a file of that name is in the way")
    assert_one_line_error(r.invoke(main, ["run", str(spec), "-o", str(tmp_path / "o.nc"),
                                          "--n-jobs", "0"]), "--n-jobs")
    assert not (tmp_path / "o.nc").exists()


def test_existing_output_of_another_spec_is_not_overwritten(tmp_path):
    out = tmp_path / "out.nc"
    out.write_bytes(b"precious results")
    spec = write_spec(tmp_path, small_spec())
    res = CliRunner().invoke(main, ["run", str(spec), "-o", str(out), "-q"])
    assert_one_line_error(res, "--force")
    assert out.read_bytes() == b"precious results"


def test_version_and_help():
    r = CliRunner()
    assert __version__ in r.invoke(main, ["--version"]).output
    assert "run" in r.invoke(main, ["--help"]).output
    assert "CONFIG.yaml" in r.invoke(main, ["run", "--help"]).output
    for name, command in main.commands.items():  # every command has its --help
        res = r.invoke(main, [name, "--help"])
        assert res.exit_code == 0 and f" {name} [OPTIONS]" in res.output.splitlines()[0], name
    assert set(main.commands) >= {"run", "status", "merge", "analyze", "compare", "modes", "plot"}


def test_run_writes_self_describing_netcdf_and_skips_a_complete_rerun(tmp_path):
    d = small_spec(**{"observe": {"profiles": {"times": [10, 50]},
                                  "gaps": {"half_width": 5, "interval": 5.0},
                                  "spacetime": {"half_width": 20, "interval": 5.0,
                                                "realizations": [1]},
                                  "velocities": {"times": [25.0], "realizations": [0, 2]}},
                      "excitation.amplitude": 10.0})
    spec = write_spec(tmp_path, d)
    out = tmp_path / "res" / "run.nc"
    res = CliRunner().invoke(main, ["run", str(spec), "-o", str(out), "-j", "1"])
    assert res.exit_code == 0, res.output
    assert str(out) in res.output
    # no temp file or checkpoint left behind (the hidden lock file stays, by design)
    assert sorted(os.listdir(out.parent)) == [".run.nc.lock", "run.nc"]
    with xr.open_dataset(out) as ds:
        assert ds.sizes["realization"] == 3 and ds.sizes["bead"] == 202
        for name in ["m2", "participation", "center_energy", "energy", "energy_error", "radii",
                     "energy_profile", "gap_open", "spacetime_energy", "velocity"]:
            assert name in ds, name
        for v in list(ds.data_vars) + list(ds.coords):
            assert ds[v].attrs.get("units") and ds[v].attrs.get("long_name"), v
        for a in ["spec", "granchain_version", "method", "dt", "time_unit_s", "length_unit_m",
                  "energy_unit_J", "creation_time", "spec_hash"]:
            assert a in ds.attrs, a
        assert spec_from_dict(yaml.safe_load(ds.attrs["spec"])).physics_hash() == \
            ds.attrs["spec_hash"]
        assert ds["time"][-1] == pytest.approx(50.0)
        # sum h_n = 1 and the energy is conserved
        np.testing.assert_allclose(ds["energy_profile"].sum("bead"), 1.0, rtol=1e-12)
        assert float(ds["energy_error"].max()) < 1e-3
        assert ds["gap_open"].sizes["contact"] == 10
        assert int(ds["gap_open"].sum()) > 0  # u = 10 opens gaps near the centre
        assert list(ds["map_realization"].values) == [1]
        assert list(ds["velocity_realization"].values) == [0, 2]
        assert ds["radii"].min() >= 1.0 and ds["radii"].max() <= 2.0
    mtime = out.stat().st_mtime_ns
    res = CliRunner().invoke(main, ["run", str(spec), "-o", str(out), "-j", "1"])
    assert res.exit_code == 0 and "already complete" in res.output
    assert out.stat().st_mtime_ns == mtime


def test_n_jobs_1_and_2_write_identical_data(tmp_path):
    spec = spec_from_dict(small_spec(**{"ensemble.realizations": 4,
                                        "observe": {"profiles": {"times": [50.0]}}}))
    a = run(spec, output=tmp_path / "a.nc", n_jobs=1, progress=False)
    b = run(spec, output=tmp_path / "b.nc", n_jobs=2, progress=False)
    with xr.open_dataset(a.path) as da, xr.open_dataset(b.path) as db:
        xr.testing.assert_identical(da.drop_attrs(), db.drop_attrs())
        for v in da.data_vars:
            np.testing.assert_array_equal(da[v].values, db[v].values)


def test_any_subset_of_realizations_gives_the_same_numbers():
    spec = spec_from_dict(small_spec(**{"ensemble.realizations": 4}))
    full = run_realizations(spec, n_jobs=1, progress=False)
    part = run_realizations(spec, realizations=[3, 1], n_jobs=1, progress=False)
    for i in (1, 3):
        for k in full[i]:
            np.testing.assert_array_equal(full[i][k], part[i][k])


def test_a_write_that_dies_leaves_no_file_under_the_output_name(tmp_path, monkeypatch):
    spec = spec_from_dict(small_spec(**{"ensemble.realizations": 1}))
    out = tmp_path / "out.nc"

    def die(self, path, *a, **k):
        with open(path, "wb") as f:
            f.write(b"half a file")
        raise KeyboardInterrupt  # killed mid-write

    monkeypatch.setattr(xr.Dataset, "to_netcdf", die)
    with pytest.raises(KeyboardInterrupt):
        run(spec, output=out, n_jobs=1, progress=False)
    left = sorted(os.listdir(tmp_path))
    assert "out.nc" not in left and not any(f.endswith(".tmp") for f in left)
    assert left == [".out.nc.lock", ".out.nc.parts"]  # the finished realization is kept


def test_output_that_is_a_folder_is_refused(tmp_path):
    spec = write_spec(tmp_path, small_spec())
    res = CliRunner().invoke(main, ["run", str(spec), "-o", str(tmp_path), "-q"])
    assert_one_line_error(res, "is a folder")


@pytest.mark.parametrize("where", ["file", "proc"])
def test_an_output_folder_that_cannot_be_made_is_told_in_one_line(tmp_path, where):
    """run, modes and analyze into a folder that cannot be made (a file in the way, or under
    /proc) exit 2 naming the folder, before any work (not 'parts need ... but 0 B is free', nor
    exit 6 naming a hidden temporary file); nothing is written."""
    import os

    if where == "proc" and not os.path.isdir("/proc/self"):
        pytest.skip("no /proc")
    spec = write_spec(tmp_path, small_spec(**{"ensemble.realizations": 4}))
    r = CliRunner()
    run_file = tmp_path / "run.nc"
    assert r.invoke(main, ["run", str(spec), "-o", str(run_file), "-q"]).exit_code == 0
    (tmp_path / "afile").write_text("")
    folder = tmp_path / "afile" if where == "file" else Path("/proc/granchain-nope")
    for args in (["run", str(spec), "-o", str(folder / "x.nc"), "-q"],
                 ["modes", str(spec), "-o", str(folder / "m.nc"), "-q"],
                 ["analyze", str(run_file), "-o", str(folder / "a.nc")]):
        res = r.invoke(main, args)
        assert res.exit_code == 2, (args, res.output)
        assert res.output.count("\n") == 1 and f"output folder '{folder}' cannot be made" in \
            res.output, res.output
    assert (tmp_path / "afile").read_text() == ""


def test_a_run_grown_past_its_analysis_says_analyze_again(tmp_path):
    """run and status say that RUN_analysis.nc is of fewer realizations than the run file
    holds now (an ensemble that grew); once analyzed again they say nothing of it."""
    spec = write_spec(tmp_path, small_spec(**{"ensemble.realizations": 4}))
    out = tmp_path / "g.nc"
    r = CliRunner()
    assert r.invoke(main, ["run", str(spec), "-o", str(out), "-q"]).exit_code == 0
    assert r.invoke(main, ["analyze", str(out), "-q"]).exit_code == 0
    grown = r.invoke(main, ["run", str(spec), "-o", str(out), "--set",
                            "ensemble.realizations=6"])
    want = (f"stale: {tmp_path / 'g_analysis.nc'} is of 4 realization(s), {out} now holds 6: "
            f"analyze again")
    assert grown.exit_code == 0 and want in grown.output
    status = r.invoke(main, ["status", str(spec), "-o", str(out), "--set",
                             "ensemble.realizations=6", "--no-calibrate"])
    assert want in status.output
    assert r.invoke(main, ["analyze", str(out), "-q"]).exit_code == 0
    again = r.invoke(main, ["status", str(spec), "-o", str(out), "--set",
                            "ensemble.realizations=6", "--no-calibrate"])
    assert "stale" not in again.output
