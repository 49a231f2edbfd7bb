"""Sweeps, checkpoints and resume, locks, signals, and the Dask backend."""

import re
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
import xarray as xr
import yaml
from click.testing import CliRunner

from granular_cli.ensemble.store import PROVENANCE_ATTRS
from conftest import small_spec
from granular_cli import SpecError, load_plan, run, spec_from_dict, status
from granular_cli.checkpoint import OutputLock, parts_folder
from granular_cli.cli import main

GRANCHAIN = [sys.executable, "-m", "granular_cli.cli"]


def write(tmp_path, d, name="spec.yaml"):
    p = tmp_path / name
    p.write_text(yaml.safe_dump(d, sort_keys=False))  # keep the sweep order
    return p


def assert_same_data(a_path, b_path):
    with xr.open_dataset(a_path) as a, xr.open_dataset(b_path) as b:
        assert set(a.data_vars) == set(b.data_vars)
        for v in a.data_vars:
            np.testing.assert_array_equal(a[v].values, b[v].values, err_msg=v)
        for k in a.attrs:
            if k not in PROVENANCE_ATTRS:
                assert a.attrs[k] == b.attrs[k], k


# -- sweeps -------------------------------------------------------------------------------------

def test_sweep_product_expansion_naming_and_index(tmp_path, monkeypatch):
    d = small_spec(**{"ensemble.realizations": 2, "integration.t_max": 10.0})
    d["sweep"] = {"excitation.amplitude": [0.1, 1.0, 10.0], "chain.alpha": [1.5, 2]}
    plan = load_plan(write(tmp_path, d), tmp_path / "sw")
    assert len(plan.points) == 6 and plan.folder == tmp_path / "sw"
    names = [p.name for p in plan.points]
    assert names[0] == "amplitude=0.1_alpha=1.5" and names[-1] == "amplitude=10_alpha=2"
    assert {p.spec.excitation.amplitude for p in plan.points} == {0.1, 1.0, 10.0}
    assert all(p.path == tmp_path / "sw" / f"{p.name}.nc" for p in plan.points)
    res = CliRunner().invoke(main, ["run", str(tmp_path / "spec.yaml"), "-o",
                                    str(tmp_path / "sw"), "-q", "-j", "1"])
    assert res.exit_code == 0, res.output
    index = (tmp_path / "sw" / "index.csv").read_text().splitlines()
    assert index[0] == "point,excitation.amplitude,chain.alpha,file,status,done,total"
    assert len(index) == 7 and all(",complete,2,2" in row for row in index[1:])
    for p in plan.points:
        with xr.open_dataset(p.path) as ds:
            assert ds.attrs["amplitude"] == p.spec.excitation.amplitude
            assert ds.attrs["alpha"] == p.spec.chain.alpha
    res = CliRunner().invoke(main, ["analyze", str(tmp_path / "sw"), "-o", str(tmp_path / "an"),
                                    "--bootstrap", "0", "-q"])
    assert res.exit_code == 0, res.output
    assert sorted(p.name for p in (tmp_path / "an").iterdir()) == sorted(
        f"{p.name}_analysis.nc" for p in plan.points)
    # a cron rerun: nothing is integrated and no file is rewritten
    mtimes = {p.path: p.path.stat().st_mtime_ns for p in plan.points}

    def no_integration(*args, **kwargs):
        raise AssertionError("a complete point was integrated again")

    monkeypatch.setattr("granular_cli.realization.Attempt.jobs", no_integration)
    res = CliRunner().invoke(main, ["run", str(tmp_path / "spec.yaml"), "-o",
                                    str(tmp_path / "sw"), "-j", "1"])
    assert res.exit_code == 0 and res.output.count("already complete") == 6, res.output
    assert {p.path: p.path.stat().st_mtime_ns for p in plan.points} == mtimes


def test_sweep_zip_mode_and_bad_sweeps(tmp_path):
    d = small_spec()
    d["sweep"] = {"mode": "zip", "excitation.kind": ["displacement", "momentum"],
                  "excitation.amplitude": [1.0, 2.0]}
    plan = load_plan(write(tmp_path, d), tmp_path / "z")
    assert [p.name for p in plan.points] == ["kind=displacement_amplitude=1",
                                            "kind=momentum_amplitude=2"]
    r = CliRunner()
    for sweep, needle in [({"mode": "zip", "chain.alpha": [1, 2], "chain.N": [10]}, "equal"),
                          ({"chain.alpha": 2.0}, "non-empty list"),
                          ({"chain.alpha": [0.5, 2.0]}, "chain.alpha"),
                          ({"chain.colour": [1]}, "unknown key"),
                          ({"mode": "grid", "chain.alpha": [2]}, "sweep.mode")]:
        d = small_spec()
        d["sweep"] = sweep
        res = r.invoke(main, ["run", str(write(tmp_path, d)), "-o", str(tmp_path / "bad")])
        assert res.exit_code == 2 and needle in res.output and "Traceback" not in res.output
        assert not (tmp_path / "bad").exists()


def test_point_selects_by_index_name_and_swept_value(tmp_path):
    d = small_spec()
    d["sweep"] = {"mode": "zip", "excitation.amplitude": [0.1, 1.0, 10.0],
                  "integration.dt": [0.1, 0.05, 0.05]}
    f = write(tmp_path, d)
    names = ["amplitude=0.1_dt=0.1", "amplitude=1_dt=0.05", "amplitude=10_dt=0.05"]
    assert [p.name for p in load_plan(f, tmp_path / "s").points] == names

    def picked(*sel):
        plan = load_plan(f, tmp_path / "s", points=sel)
        assert [p.name for p in plan.all_points] == names  # index.csv still lists them all
        return [p.name for p in plan.points]

    assert picked("1") == [names[1]]
    assert picked("amplitude=10_dt=0.05") == [names[2]]
    assert picked("amplitude=1") == [names[1]]  # 1 and 1.0 are the same value
    assert picked("excitation.amplitude=1e1") == [names[2]]
    assert picked("dt=0.05") == names[1:]
    assert picked("dt=0.05,amplitude=10") == [names[2]]
    assert picked("2", "0", "amplitude=10") == [names[0], names[2]]  # sweep order, once each
    for sel, needle in (("3", "the sweep has 3 points, 0 ... 2"),
                        ("amplitude=0.5", "no point of the sweep matches; give an index 0 ... 2"),
                        ("alpha=2", "'alpha' is not a swept key (swept: excitation.amplitude "
                                    "(amplitude), integration.dt (dt))"),
                        ("foo", "no point of the sweep matches")):
        with pytest.raises(SpecError, match=re.escape(needle)):
            picked(sel)
    with pytest.raises(SpecError, match="not a sweep"):
        load_plan(write(tmp_path, small_spec(), "one.yaml"), points=["0"])


def test_run_point_runs_that_point_and_indexes_every_point(tmp_path):
    d = small_spec(**{"ensemble.realizations": 2, "integration.t_max": 10.0})
    d["sweep"] = {"excitation.amplitude": [0.5, 1.0, 2.0]}
    f, out = write(tmp_path, d), tmp_path / "s"
    res = CliRunner().invoke(main, ["run", str(f), "-o", str(out), "-j", "1", "-q",
                                    "--point", "amplitude=1"])
    assert res.exit_code == 0, res.output
    assert sorted(p.name for p in out.glob("*.nc")) == ["amplitude=1.nc"]
    index = (out / "index.csv").read_text().splitlines()
    assert [ln.split(",")[-3:] for ln in index[1:]] == [["pending", "0", "2"],
                                                       ["complete", "2", "2"],
                                                       ["pending", "0", "2"]]
    res = CliRunner().invoke(main, ["status", str(f), "-o", str(out), "--no-calibrate",
                                    "--point", "1", "--point", "2"])
    assert res.exit_code == 0, res.output
    assert "2/2" in res.output and "0/2" in res.output and "1 of 2 point(s) complete" in res.output
    res = CliRunner().invoke(main, ["run", str(f), "-o", str(out), "--point", "7"])
    assert res.exit_code == 2 and res.output.strip() == (
        "error: --point 7: the sweep has 3 points, 0 ... 2")


def test_status_lists_done_over_total(tmp_path):
    d = small_spec(**{"ensemble.realizations": 3, "integration.t_max": 10.0})
    d["sweep"] = {"excitation.amplitude": [0.5, 1.0]}
    spec_file = write(tmp_path, d)
    plan = load_plan(spec_file, tmp_path / "s")
    run(plan.points[0].spec, output=plan.points[0].path, n_jobs=1, progress=False)
    from granular_cli.checkpoint import Checkpoint
    from granular_cli.realization import run_realization
    ck = Checkpoint(plan.points[1].path, plan.points[1].spec.physics_hash()).open()
    ck.save(2, run_realization(plan.points[1].spec, 2))
    rows = status(spec_file, tmp_path / "s")
    assert [(r[3], r[4], r[5]) for r in rows] == [("complete", 3, 3), ("partial", 1, 3)]
    res = CliRunner().invoke(main, ["status", str(spec_file), "-o", str(tmp_path / "s")])
    assert res.exit_code == 0 and "3/3" in res.output and "1/3" in res.output
    assert "1 of 2 point(s) complete" in res.output


# -- resume -------------------------------------------------------------------------------------

SLOW = {"chain.N": 3000, "integration.t_max": 3000.0, "ensemble.realizations": 6,
        "output.points_per_decade": 10}


def _wait_for_parts(out, n, proc, timeout=120):
    t0 = time.time()
    while time.time() - t0 < timeout:
        folder = parts_folder(out)
        if folder.exists() and len(list(folder.glob("r*.npz"))) >= n:
            return
        if proc.poll() is not None:
            pytest.fail(f"run ended early: {proc.communicate()}")
        time.sleep(0.05)
    pytest.fail("no checkpoint parts appeared")


@pytest.mark.parametrize("sig,code", [(signal.SIGKILL, -9), (signal.SIGTERM, 5)])
def test_killed_run_resumes_to_the_same_file(tmp_path, sig, code):
    spec_file = write(tmp_path, small_spec(**SLOW))
    out = tmp_path / "run.nc"
    proc = subprocess.Popen([*GRANCHAIN, "run", str(spec_file), "-o", str(out), "-j", "1",
                             "-q"], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    _wait_for_parts(out, 2, proc)
    proc.send_signal(sig)
    output, _ = proc.communicate(timeout=60)
    assert proc.returncode == code, output
    if sig == signal.SIGTERM:
        assert "run the same command again to resume" in output
        # one line besides the up-front wall forecast (front at 1.4x the sound speed: t ~ 2300)
        assert len([ln for ln in output.strip().splitlines()
                    if not ln.startswith("warning: walls:")]) == 1
    assert not out.exists()
    kept = len(list(parts_folder(out).glob("r*.npz")))
    assert 2 <= kept < 6
    res = CliRunner().invoke(main, ["run", str(spec_file), "-o", str(out), "-j", "1"])
    assert res.exit_code == 0, res.output
    assert f"({kept} from the checkpoint)" in res.output
    assert not parts_folder(out).exists()
    ref = run(spec_from_dict(small_spec(**SLOW)), output=tmp_path / "ref.nc", n_jobs=2,
              progress=False)
    assert_same_data(out, ref.path)


def test_checkpoint_or_output_of_another_spec_is_refused_unless_force(tmp_path):
    spec = spec_from_dict(small_spec(**{"ensemble.realizations": 2}))
    other = spec_from_dict(small_spec(**{"ensemble.realizations": 2,
                                         "excitation.amplitude": 2.0}))
    from granular_cli.checkpoint import Checkpoint
    from granular_cli.realization import run_realization
    out = tmp_path / "r.nc"
    Checkpoint(out, other.physics_hash()).open().save(0, run_realization(other, 0))
    f = write(tmp_path, small_spec(**{"ensemble.realizations": 2}))
    r = CliRunner()
    res = r.invoke(main, ["run", str(f), "-o", str(out), "-q", "-j", "1"])
    assert res.exit_code == 2 and "different spec" in res.output and "--force" in res.output
    assert not out.exists()
    res = r.invoke(main, ["run", str(f), "-o", str(out), "-q", "-j", "1", "--force"])
    assert res.exit_code == 0
    ref = run(spec, output=tmp_path / "ref.nc", n_jobs=1, progress=False)
    assert_same_data(out, ref.path)
    g = write(tmp_path, small_spec(**{"ensemble.realizations": 2, "chain.alpha": 3.0}), "g.yaml")
    res = r.invoke(main, ["run", str(g), "-o", str(out), "-q"])
    assert res.exit_code == 2 and "different spec" in res.output


def test_second_invocation_on_the_same_output_exits_at_once_or_waits(tmp_path):
    f = write(tmp_path, small_spec(**{"ensemble.realizations": 1}))
    out = tmp_path / "r.nc"
    with OutputLock(out):  # held here: a run that waited for it would never return
        res = CliRunner().invoke(main, ["run", str(f), "-o", str(out), "-q"])
        assert res.exit_code == 4 and "--wait" in res.output
        assert not out.exists()
        proc = subprocess.Popen([*GRANCHAIN, "run", str(f), "-o", str(out), "-q", "--wait"],
                                stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        time.sleep(1.0)
        assert proc.poll() is None  # waiting for the lock
    output, _ = proc.communicate(timeout=120)
    assert proc.returncode == 0, output
    with xr.open_dataset(out) as ds:
        assert ds.sizes["realization"] == 1


# -- dask -------------------------------------------------------------------------------------

def test_dask_backend_on_a_local_cluster_equals_the_local_run(tmp_path):
    distributed = pytest.importorskip("distributed")
    spec = spec_from_dict(small_spec(**{"ensemble.realizations": 4,
                                        "observe": {"profiles": {"times": [20.0]}}}))
    local = run(spec, output=tmp_path / "local.nc", n_jobs=1, progress=False)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  host="127.0.0.1", dashboard_address=None) as cluster:
        f = write(tmp_path, spec.model_dump(mode="json"))
        res = CliRunner().invoke(main, ["run", "-q", "--backend", "dask", "--scheduler",
                                        cluster.scheduler_address, str(f),
                                        "-o", str(tmp_path / "dask.nc")])
        assert res.exit_code == 0, res.output
    assert_same_data(tmp_path / "dask.nc", local.path)


def test_dask_backend_needs_a_scheduler(tmp_path):
    f = write(tmp_path, small_spec())
    res = CliRunner().invoke(main, ["run", str(f), "--backend", "dask", "-o",
                                    str(tmp_path / "x.nc")])
    assert res.exit_code == 2 and "--scheduler" in res.output


def test_set_overrides_spec_keys(tmp_path):
    f = write(tmp_path, small_spec())
    plan = load_plan(f, None, {"chain.N": 77, "ensemble.realizations": 2})
    assert plan.points[0].spec.chain.N == 77 and plan.points[0].spec.ensemble.realizations == 2
    r = CliRunner()
    res = r.invoke(main, ["run", str(f), "-o", str(tmp_path / "o.nc"), "-q", "-j", "1",
                          "--set", "chain.N=50", "--set", "integration.t_max=1e1"])
    assert res.exit_code == 0, res.output
    with xr.open_dataset(tmp_path / "o.nc") as ds:
        assert ds.attrs["N"] == 50 and ds.attrs["t_max"] == 10.0
    res = r.invoke(main, ["run", str(f), "--set", "chain.N"])
    assert res.exit_code == 2 and "KEY=VALUE" in res.output
    res = r.invoke(main, ["run", str(f), "--set", "chain.N=0", "-o", str(tmp_path / "z.nc")])
    assert res.exit_code == 2 and "chain.N" in res.output


def test_a_partial_ensemble_is_analyzed_from_its_checkpoint(tmp_path):
    from granular_cli.checkpoint import Checkpoint
    from granular_cli.realization import run_realization
    spec = spec_from_dict(small_spec(**{"ensemble.realizations": 8}))
    out = tmp_path / "r.nc"
    ck = Checkpoint(out, spec.physics_hash()).open(spec_yaml=spec.to_yaml())
    for i in (0, 2, 3, 5, 7):
        ck.save(i, run_realization(spec, i))
    res = CliRunner().invoke(main, ["analyze", str(out), "--bootstrap", "20"])
    assert res.exit_code == 0, res.output
    assert "from 5 realizations of 8, a partial ensemble" in res.output
    with xr.open_dataset(tmp_path / "r_analysis.nc") as a:
        assert a.attrs["realizations_used"] == 5 and list(a["realization"].values) == [0, 2, 3,
                                                                                        5, 7]
    res = CliRunner().invoke(main, ["analyze", str(tmp_path / "none.nc")])
    assert res.exit_code == 2 and "nor a checkpoint" in res.output
