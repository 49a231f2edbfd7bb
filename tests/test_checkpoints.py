"""Runs past the paper's scale: verified checkpoint parts, realizations that stop and resume
mid-way, workers that die with their parent, faults as one-line errors, resource estimates,
bounded memory, strict specs."""

import errno
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
import yaml
from click.testing import CliRunner

from granular_cli.ensemble.store import PROVENANCE_ATTRS
from conftest import StopAt as _StopAt, small_spec
from granular_cli import api, run, spec_from_dict
from granular_cli.checkpoint import Checkpoint, parts_folder, save_verified
from granular_cli.cli import main
from granular_cli.realization import run_realization
from granular_cli.spec import SpecError, load_spec

GRANCHAIN = [sys.executable, "-m", "granular_cli.cli"]


def write(tmp_path, d, name="spec.yaml"):
    p = tmp_path / name
    p.write_text(yaml.safe_dump(d, sort_keys=False))
    return p


def same_data(a_path, b_path):
    """Every variable and coordinate bit for bit, every attribute but the creation time."""
    with xr.open_dataset(a_path) as a, xr.open_dataset(b_path) as b:
        assert set(a.variables) == set(b.variables)
        for v in a.variables:
            assert a[v].dtype == b[v].dtype, v
            np.testing.assert_array_equal(a[v].values, b[v].values, err_msg=v)
        for k in set(a.attrs) | set(b.attrs):
            if k not in PROVENANCE_ATTRS:  # when and how each was made
                assert str(a.attrs.get(k)) == str(b.attrs.get(k)), k


def one_error_line(output):
    """One error line (besides the up-front wall forecast of these long runs of short chains)."""
    lines = [ln for ln in output.strip().splitlines()
             if ln.strip() and not ln.startswith("warning: walls:")]
    assert "Traceback" not in output
    assert len(lines) == 1, output
    assert lines[0].startswith("error: "), output
    return lines[0]


# -- 7. strict specs ----------------------------------------------------------------------------

@pytest.mark.parametrize("text", ["", "# only a comment\n", "null\n", "---\n"])
def test_an_empty_spec_is_an_error_not_the_default_ensemble(tmp_path, text, monkeypatch):
    monkeypatch.chdir(tmp_path)
    p = tmp_path / "empty.yaml"
    p.write_text(text)
    for cmd in (["run", str(p)], ["status", str(p), "--no-calibrate"]):
        res = CliRunner().invoke(main, cmd)
        assert res.exit_code == 2
        assert "the spec is empty; start from configs/quickstart.yaml" in \
            one_error_line(res.output)
    assert list(tmp_path.iterdir()) == [p]  # no results/run.nc, no checkpoint: nothing ran


def test_a_key_given_twice_names_the_key_and_its_lines(tmp_path):
    p = tmp_path / "dup.yaml"
    p.write_text("model: hertz\nchain:\n  N: 200\n  N: 300\n")
    with pytest.raises(SpecError, match=r"key 'N' is given twice \(lines 3 and 4\)"):
        load_spec(p)
    res = CliRunner().invoke(main, ["run", str(p), "-o", str(tmp_path / "x.nc")])
    assert res.exit_code == 2 and "'N' is given twice" in one_error_line(res.output)
    p.write_text("chain: {N: 200, N: 300}\n")  # flow style too
    with pytest.raises(SpecError, match="given twice"):
        load_spec(p)


@pytest.mark.parametrize("key,value", [("chain.N", True), ("ensemble.realizations", False),
                                       ("integration.t_max", "1e4"), ("chain.alpha", "2"),
                                       ("chain.precompression", 1), ("chain.N", 200.5),
                                       ("excitation.amplitude", True)])
def test_booleans_are_not_integers_and_strings_are_not_numbers(key, value):
    with pytest.raises(SpecError, match=key.split(".")[-1]):
        spec_from_dict(small_spec(**{key: value}))


def test_integral_floats_are_integers_and_integers_are_floats():
    s = spec_from_dict(small_spec(**{"chain.N": 2e2, "integration.t_max": 50,
                                     "ensemble.realizations": 3.0, "excitation.site": 7.0}))
    assert s.chain.N == 200 and isinstance(s.chain.N, int)
    assert s.excitation.site == 7 and isinstance(s.excitation.site, int)
    assert s.integration.t_max == 50.0 and s.ensemble.realizations == 3


def test_checkpoint_interval_is_not_part_of_the_spec_hash():
    a = spec_from_dict(small_spec())
    b = spec_from_dict(small_spec(**{"checkpoint.interval": 5.0}))
    assert a.physics_hash() == b.physics_hash()
    with pytest.raises(SpecError, match="checkpoint.interval"):
        spec_from_dict(small_spec(**{"checkpoint.interval": -1.0}))


# -- 4. verified parts --------------------------------------------------------------------------

SPEC4 = {"ensemble.realizations": 5, "integration.t_max": 20.0,
         "observe": {"profiles": {"times": [10.0, 20.0]}}}


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    d = tmp_path_factory.mktemp("ref")
    spec = spec_from_dict(small_spec(**SPEC4))
    return spec, run(spec, output=d / "ref.nc", n_jobs=1, progress=False).path


def _checkpoint_of(spec, out, indices=range(5)):
    ck = Checkpoint(out, spec.physics_hash()).open(spec_yaml=spec.to_yaml())
    for i in indices:
        ck.save(i, run_realization(spec, i))
    return ck


def _corrupt(ck, how):
    part = ck.folder / "r000003.npz"
    data = part.read_bytes()
    if how == "truncated":
        part.write_bytes(data[: len(data) // 2])
    elif how == "empty":
        part.write_bytes(b"")
    elif how == "flipped":  # one byte inside the m2 array's data
        with np.load(part) as z:
            assert "m2" in z.files
        k = data.find(b"m2.npy")
        k = data.find(b"\x93NUMPY", k) + 200  # past the .npy header of that member
        part.write_bytes(data[:k] + bytes([data[k] ^ 0x01]) + data[k + 1:])
    elif how == "swapped":  # a readable part of another realization
        shutil.copy(ck.folder / "r000000.npz", part)
    elif how == "unverified":  # a part of before the verification record
        with np.load(part) as z:
            arrays = {k: z[k] for k in z.files if k != "_meta"}
        with open(part, "wb") as f:
            np.savez(f, **arrays)
    elif how == "tampered":  # readable, right realization, wrong numbers, old checksum
        with np.load(part) as z:
            arrays = {k: z[k] for k in z.files}
        arrays["m2"] = arrays["m2"] * 2
        with open(part, "wb") as f:
            np.savez(f, **arrays)
    return part


@pytest.mark.parametrize("how", ["truncated", "empty", "flipped", "swapped", "unverified",
                                 "tampered"])
def test_a_bad_part_is_reported_set_aside_and_recomputed(tmp_path, reference, how):
    spec, ref = reference
    out = tmp_path / "run.nc"
    ck = _checkpoint_of(spec, out)
    _corrupt(ck, how)
    st = api.point_status(spec, out)
    assert st == ("partial, 1 bad", 4, 5)
    res = CliRunner().invoke(main, ["analyze", str(out), "-o", str(tmp_path / "a.nc"),
                                    "--bootstrap", "0", "-q"])  # partial: skips the bad part
    assert res.exit_code == 0, res.output
    with xr.open_dataset(tmp_path / "a.nc") as a:
        assert a.attrs["realizations_used"] == 4
    warnings = []
    r = run(spec, output=out, n_jobs=1, progress=False, warn=warnings.append)
    assert r.resumed == 4
    assert len(warnings) == 1 and "r000003.npz" in warnings[0] and "recomputing" in warnings[0]
    assert (parts_folder(out).parent / "run.nc").exists()
    same_data(out, ref)


def test_bad_parts_through_the_cli_are_one_warning_line_each(tmp_path, reference):
    spec, ref = reference
    out = tmp_path / "run.nc"
    ck = _checkpoint_of(spec, out)
    _corrupt(ck, "truncated")
    spec_file = write(tmp_path, small_spec(**SPEC4))
    res = CliRunner().invoke(main, ["status", str(spec_file), "-o", str(out), "--no-calibrate"])
    assert res.exit_code == 0 and "4/5" in res.output and "1 bad" in res.output
    res = CliRunner().invoke(main, ["run", str(spec_file), "-o", str(out), "-j", "1", "-q"])
    assert res.exit_code == 0, res.output
    lines = res.output.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("warning: ") and "r000003.npz" in lines[0]
    assert "Traceback" not in res.output
    same_data(out, ref)


def test_parts_have_the_permissions_of_every_other_output(tmp_path, reference):
    spec, _ = reference
    out = tmp_path / "run.nc"
    ck = _checkpoint_of(spec, out, [0])
    umask = os.umask(0)
    os.umask(umask)
    assert (ck.folder / "r000000.npz").stat().st_mode & 0o777 == 0o666 & ~umask
    run(spec, output=out, n_jobs=1, progress=False)
    assert out.stat().st_mode & 0o777 == 0o666 & ~umask


def test_a_checkpoint_of_another_version_is_refused_unless_force(tmp_path, reference):
    spec, ref = reference
    out = tmp_path / "run.nc"
    ck = _checkpoint_of(spec, out, range(4))
    part = ck.folder / "r000002.npz"
    with np.load(part) as z:
        arrays = {k: z[k] for k in z.files if k != "_meta"}
    import granular_cli.files as cp
    real = cp.__version__
    cp.__version__ = "0.0.9"
    try:
        save_verified(part, "part", 2, spec.physics_hash(), arrays)
    finally:
        cp.__version__ = real
    spec_file = write(tmp_path, small_spec(**SPEC4))
    res = CliRunner().invoke(main, ["run", str(spec_file), "-o", str(out), "-j", "1", "-q"])
    assert res.exit_code == 2
    line = one_error_line(res.output)
    assert "0.0.9" in line and real in line and "--force" in line
    assert part.exists() and not out.exists()  # nothing discarded without --force
    res = CliRunner().invoke(main, ["run", str(spec_file), "-o", str(out), "-j", "1", "-q",
                                    "--force"])
    assert res.exit_code == 0, res.output
    same_data(out, ref)
    with xr.open_dataset(out) as ds:
        assert ds.attrs["granchain_version"] == real


# -- 1. bounded memory --------------------------------------------------------------------------

def test_assembly_streams_from_the_parts_one_realization_at_a_time(tmp_path, reference,
                                                                   monkeypatch):
    spec, ref = reference
    out = tmp_path / "run.nc"
    ck = _checkpoint_of(spec, out)
    from granular_cli.store import PartsSource, build_dataset
    ds = build_dataset(spec, PartsSource(ck, range(5)))
    prof = ds["energy_profile"].data
    assert hasattr(prof, "dask")  # not loaded
    assert prof.chunks[0] == (1, 1, 1, 1, 1)  # a chunk = one realization
    loads = []
    real_member = Checkpoint.member

    def counting(self, i, name):
        loads.append((i, name))
        return real_member(self, i, name)

    monkeypatch.setattr(Checkpoint, "member", counting)
    r = run(spec, output=out, n_jobs=1, progress=False)
    assert r.resumed == 5
    # every big array was read once per realization, alone (never a whole part at once)
    assert sorted(i for i, n in loads if n == "energy_profile") == [0, 1, 2, 3, 4]
    same_data(out, ref)


def test_the_mean_over_realizations_reads_in_blocks_and_equals_numpy(monkeypatch):
    from granular_cli import analysis
    v = xr.DataArray(np.array([[[1.0, 2.0]], [[3.0, 5.0]], [[8.0, 14.0]]]),
                     dims=("realization", "t", "n"))
    monkeypatch.setattr(analysis.numerics, "REDUCE_BLOCK_BYTES", 16)  # one realization per block
    np.testing.assert_array_equal(analysis.mean_over_realizations(v), [[4.0, 7.0]])
    rng = np.random.default_rng(1)
    w = xr.DataArray(rng.random((9, 3, 7)), dims=("realization", "t", "n"))
    monkeypatch.setattr(analysis.numerics, "REDUCE_BLOCK_BYTES", 3 * 7 * 8 * 2)
    assert np.array_equal(analysis.mean_over_realizations(w), w.values.mean(axis=0))


# -- 2. resource estimate -----------------------------------------------------------------------

# one of each observe section (velocities and spacetime: realization 0 only); lyapunov and dvd
# need a method with a tangent map
_SECTIONS = {
    "profiles": {"profiles": {"times": [2.0, 5.0, 10.0]}},
    "gaps": {"gaps": {"half_width": 50, "interval": 1.0}},
    "spacetime": {"spacetime": {"half_width": 100, "interval": 1.0, "realizations": [0]}},
    "velocities": {"velocities": {"times": [5.0, 10.0], "realizations": [0]}},
    "lyapunov": {"lyapunov": {}},
    "dvd": {"lyapunov": {}, "dvd": {"times": [5.0, 10.0]}},
}
def _resource_spec(N, section, R=2):
    obs = _SECTIONS.get(section, {})
    return spec_from_dict(small_spec(**{
        "chain.N": N, "integration.t_max": 10.0, "integration.dt": 0.1,
        "integration.method": "SABA2" if "lyapunov" in obs else "SABA2C",
        "ensemble.realizations": R, "output.points_per_decade": 20, "observe": obs}))


def _array_bytes(result):
    return sum(np.asarray(v).nbytes for v in result.values())


def _parts(N, section):
    """(estimate, bytes of the arrays of every realization's observables)."""
    from granular_cli.resources import estimate

    spec = _resource_spec(N, section)
    return estimate(spec), sum(_array_bytes(run_realization(spec, i)) for i in range(2))


@pytest.mark.parametrize("section", [
    None, "profiles", "gaps", "spacetime", "velocities",
    "lyapunov", "dvd"])
@pytest.mark.parametrize("N", [400, 4000])
def test_the_parts_estimate_bounds_the_arrays_of_the_realizations(N, section):
    """Two realizations run in-process, the arrays they return measured (what their parts
    hold): parts_bytes covers them and stays within 25 % of them (the estimate counts array
    sizes: one spare log series and a few scalars are its only slack); so does
    realization_bytes for one realization where all are alike."""
    e, m = _parts(N, section)
    assert m <= e.parts_bytes <= 1.25 * m
    if section not in ("spacetime", "velocities"):  # those two: realization 0 only
        one = _array_bytes(run_realization(_resource_spec(N, section), 1))
        assert one <= e.realization_bytes <= 1.25 * one


@pytest.mark.parametrize("section,base", [
    ("profiles", None), ("gaps", None), ("spacetime", None), ("velocities", None),
    ("lyapunov", None), ("dvd", "lyapunov")])
@pytest.mark.parametrize("N", [400, 4000])
def test_the_parts_estimate_of_each_observable_is_its_arrays(N, section, base):
    """The bytes a section adds to parts_bytes cover the bytes it adds to the realizations'
    arrays and stay within 25 % of them: a section forgotten (0), counted twice (2x) or sized
    by the wrong dimension (N against a window of 201 beads or 101 contacts, at two N) falls
    outside.  dvd against lyapunov, which it needs."""
    e0, m0 = _parts(N, base)
    e, m = _parts(N, section)
    assert m - m0 > 0
    assert m - m0 <= e.parts_bytes - e0.parts_bytes <= 1.25 * (m - m0)


def _worker_peak(N, section):
    """Peak of the numpy allocations (tracemalloc) while realization 0 runs in this process,
    and the bytes of the observables it returns."""
    import tracemalloc

    spec = _resource_spec(N, section)
    run_realization(spec, 1)  # compiled, caches warm
    tracemalloc.start()
    try:
        r = run_realization(spec, 0)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    return peak, _array_bytes(r)


@pytest.mark.parametrize("section", [None, "profiles", "velocities", "dvd"])
def test_the_worker_estimate_bounds_the_peak_memory_of_a_realization(section):
    """From N = 2000 to 20000 (the fixed allowance per process cancels in the difference) the
    worker estimate grows at least as much as the measured peak of a realization run
    in-process, and at most 1.5 x as much as that peak plus two more copies of its
    observables: a worker holds the chain arrays once and its observables up to three times
    (recorded, pickled, saved as a state), the in-process run the chain and one copy."""
    from granular_cli.resources import estimate

    (p1, o1), (p2, o2) = _worker_peak(2000, section), _worker_peak(20000, section)
    w1, w2 = (estimate(_resource_spec(N, section)).worker_bytes for N in (2000, 20000))
    measured = p2 - p1
    assert measured > 8 * 8 * 18000  # u, p and the chain arrays at least: tracemalloc sees them
    assert measured <= w2 - w1 <= 1.5 * (measured + 2 * (o2 - o1))


def test_run_refuses_what_does_not_fit_memory_or_disk(tmp_path, monkeypatch):
    from granular_cli import resources
    spec_file = write(tmp_path, small_spec())
    out = tmp_path / "x.nc"
    monkeypatch.setattr(resources, "available_memory", lambda: 100 * 1024 ** 2)
    res = CliRunner().invoke(main, ["run", str(spec_file), "-o", str(out), "-j", "2"])
    assert res.exit_code == 2
    line = one_error_line(res.output)
    assert "of memory" in line and "100 MiB is available" in line and "chain.N" in line
    monkeypatch.setattr(resources, "available_memory", lambda: None)
    monkeypatch.setattr(resources, "free_disk", lambda p: 1000)
    res = CliRunner().invoke(main, ["run", str(spec_file), "-o", str(out)])
    assert res.exit_code == 2
    line = one_error_line(res.output)
    assert "1000 B is free" in line and "-o PATH" in line
    assert not out.exists() and not parts_folder(out).exists()


def test_status_prints_the_estimate_and_a_calibrated_compute_time(tmp_path):
    spec_file = write(tmp_path, small_spec())
    res = CliRunner().invoke(main, ["status", str(spec_file), "-o", str(tmp_path / "x.nc")])
    assert res.exit_code == 0, res.output
    assert "memory:" in res.output and "per worker" in res.output
    assert "disk:" in res.output and "checkpoint parts" in res.output
    assert "compute: about" in res.output and "bead-steps" in res.output


# -- 3. stop and resume mid-way; 5. orphans ------------------------------------------------------

LONG = {"chain.N": 400, "integration.t_max": 40000.0, "ensemble.realizations": 1,
        "output.points_per_decade": 10, "checkpoint.interval": 0.2,
        "observe": {"profiles": {"times": [1000.0, 40000.0]}}}


@pytest.fixture(scope="module")
def long_reference(tmp_path_factory):
    d = tmp_path_factory.mktemp("long")
    spec = spec_from_dict(small_spec(**{**LONG, "ensemble.realizations": 2}))
    return run(spec, output=d / "ref.nc", n_jobs=1, progress=False).path


def _start(spec_file, out, jobs):
    return subprocess.Popen([*GRANCHAIN, "run", str(spec_file), "-o", str(out), "-j",
                             str(jobs), "-q"], stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            text=True)


def _wait_for_states(out, n, proc, timeout=60):
    t0 = time.time()
    while time.time() - t0 < timeout:
        if len(list(parts_folder(out).glob("s*.npz"))) >= n:
            return
        if proc.poll() is not None:
            pytest.fail(f"the run ended before saving a state: {proc.communicate()}")
        time.sleep(0.02)
    pytest.fail("no state was saved")


@pytest.mark.parametrize("jobs,sig", [(1, signal.SIGTERM), (2, signal.SIGINT)])
def test_a_long_realization_stops_on_a_signal_and_resumes_bit_identical(tmp_path, jobs, sig,
                                                                         long_reference):
    spec_file = write(tmp_path, small_spec(**{**LONG, "ensemble.realizations": 2}))
    out = tmp_path / "run.nc"
    proc = _start(spec_file, out, jobs)
    _wait_for_states(out, jobs, proc)
    t_sig = time.time()
    proc.send_signal(sig)
    output, _ = proc.communicate(timeout=30)
    assert time.time() - t_sig < 20  # within seconds, not at the end of the realization
    assert proc.returncode == 5, output
    assert "saved mid-way" in one_error_line(output)
    states = sorted(parts_folder(out).glob("s*.npz"))
    assert len(states) >= jobs and not out.exists()
    assert not (parts_folder(out) / "STOP").exists()
    step = {}
    for s in states:
        with np.load(s) as z:
            step[s.name] = int(z["_step"])
            assert 0 < step[s.name] < 400000  # stopped mid-way
    res = CliRunner().invoke(main, ["run", str(spec_file), "-o", str(out), "-j", "1", "-q"])
    assert res.exit_code == 0, res.output
    same_data(out, long_reference)


def test_kill_9_mid_realization_resumes_from_the_last_saved_state(tmp_path, long_reference):
    spec_file = write(tmp_path, small_spec(**{**LONG, "ensemble.realizations": 2}))
    out = tmp_path / "run.nc"
    proc = _start(spec_file, out, 1)
    _wait_for_states(out, 1, proc)
    time.sleep(0.5)
    proc.kill()
    proc.communicate(timeout=30)
    assert list(parts_folder(out).glob("s*.npz"))
    res = CliRunner().invoke(main, ["run", str(spec_file), "-o", str(out), "-j", "1", "-q"])
    assert res.exit_code == 0, res.output
    same_data(out, long_reference)


def test_workers_die_with_their_parent(tmp_path):
    psutil = pytest.importorskip("psutil", reason="psutil lists the worker processes")
    spec_file = write(tmp_path, small_spec(**{**LONG, "ensemble.realizations": 2}))
    out = tmp_path / "run.nc"
    proc = _start(spec_file, out, 2)
    _wait_for_states(out, 2, proc)
    workers = [c for c in psutil.Process(proc.pid).children(recursive=True)
               if c.status() != psutil.STATUS_ZOMBIE]
    busy = [w for w in workers if w.cpu_percent(interval=0.3) > 20]
    assert busy, "no worker is computing"
    proc.kill()
    proc.communicate(timeout=30)
    t0 = time.time()
    while time.time() - t0 < 5 and any(w.is_running() and w.status() != psutil.STATUS_ZOMBIE
                                       for w in busy):
        time.sleep(0.1)
    alive = [w.pid for w in busy if w.is_running() and w.status() != psutil.STATUS_ZOMBIE]
    assert not alive, f"workers {alive} still computing 5 s after kill -9 of their parent"


# -- 6. faults ----------------------------------------------------------------------------------

def test_a_killed_write_leaves_a_temp_file_that_the_next_run_removes(tmp_path, reference):
    spec, ref = reference
    out = tmp_path / "run.nc"
    stale = tmp_path / ".run.nc.abc12_89.tmp"  # as mkstemp names them
    other = tmp_path / ".run.nc.x.nc.abcdefgh.tmp"  # another output's (run.nc.x.nc): kept
    other.write_bytes(b"another run's write")
    stale.write_bytes(b"half a netCDF file")
    _checkpoint_of(spec, out)
    (parts_folder(out) / ".r000001.npz.x.tmp").write_bytes(b"half a part")
    run(spec, output=out, n_jobs=1, progress=False)
    assert not stale.exists()
    assert [p.name for p in tmp_path.iterdir() if p.name.endswith(".tmp")] == [other.name]
    same_data(out, ref)


def test_disk_full_while_saving_parts_is_one_line_exit_6_and_a_rerun_resumes(
        tmp_path, reference, monkeypatch):
    spec, ref = reference
    out = tmp_path / "run.nc"
    spec_file = write(tmp_path, small_spec(**SPEC4))
    import granular_cli.checkpoint as cp
    real = cp.save_verified
    calls = []

    def full(path, kind, i, h, arrays):
        calls.append(i)
        if len(calls) > 2:
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(path))
        return real(path, kind, i, h, arrays)

    monkeypatch.setattr(cp, "save_verified", full)
    res = CliRunner().invoke(main, ["run", str(spec_file), "-o", str(out), "-j", "1", "-q"])
    assert res.exit_code == 6
    line = one_error_line(res.output)
    assert "no space left on device" in line and ".run.nc.parts" in line
    assert len(list(parts_folder(out).glob("r*.npz"))) == 2  # kept
    monkeypatch.setattr(cp, "save_verified", real)
    res = CliRunner().invoke(main, ["run", str(spec_file), "-o", str(out), "-j", "1"])
    assert res.exit_code == 0 and "(2 from the checkpoint)" in res.output
    same_data(out, ref)


def test_a_permission_error_names_the_path_and_exits_6(tmp_path, reference, monkeypatch):
    spec_file = write(tmp_path, small_spec(**SPEC4))

    def denied(ds, path):
        raise PermissionError(errno.EACCES, os.strerror(errno.EACCES), str(path))

    monkeypatch.setattr("granular_cli.pipeline.write_atomic", denied)
    res = CliRunner().invoke(main, ["run", str(spec_file), "-o", str(tmp_path / "r.nc"), "-q",
                                    "-j", "1"])
    assert res.exit_code == 6
    line = one_error_line(res.output)
    assert "Permission denied" in line and "r.nc" in line
    assert len(list(parts_folder(tmp_path / "r.nc").glob("r*.npz"))) == 5  # kept


@pytest.fixture
def small_tmpfs(tmp_path):
    mnt = tmp_path / "mnt"
    mnt.mkdir()
    r = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=900k", "tmpfs", str(mnt)],
                       capture_output=True, text=True)
    if r.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here ({r.stderr.strip() or r.returncode}): the "
                    f"disk-full path is covered by the monkeypatched tests")
    yield mnt
    subprocess.run(["umount", "-l", str(mnt)], capture_output=True)


def test_disk_full_on_a_real_small_file_system(tmp_path, small_tmpfs):
    # the quick-start's 8 parts (~70 KiB each) fit in 900 KiB, the run file beside them not
    spec_file = Path(__file__).parent.parent / "configs" / "quickstart.yaml"
    out = small_tmpfs / "q.nc"
    r = subprocess.run([*GRANCHAIN, "run", str(spec_file), "-o", str(out), "-q"],
                       capture_output=True, text=True, timeout=300)
    if r.returncode == -signal.SIGSEGV:  # seen with netCDF4 1.7.1 (the floor), not 1.7.5
        import netCDF4
        pytest.xfail(f"netCDF4 {netCDF4.__version__}: HDF5 crashes at interpreter exit after a "
                     f"disk-full write, after the one-line error (docs/USER_GUIDE.md, "
                     f"development notes)")
    assert r.returncode == 6, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 2, r.stderr
    warning, error = lines  # warned up front, then the failure
    assert warning.startswith("warning: resources: the run file") and "may not fit" in warning
    line = one_error_line(error)
    assert "no space left on device" in line and str(out) in line
    assert len(list(parts_folder(out).glob("r*.npz"))) == 8
    assert not [p for p in small_tmpfs.iterdir() if p.name.endswith(".tmp")]
    # move the parts to a roomier disk and run again: nothing is recomputed
    roomy = tmp_path / "roomy" / "q.nc"
    roomy.parent.mkdir()
    shutil.copytree(parts_folder(out), parts_folder(roomy))
    res = CliRunner().invoke(main, ["run", str(spec_file), "-o", str(roomy)])
    assert res.exit_code == 0 and "(8 from the checkpoint)" in res.output, res.output


def test_analyze_on_a_full_disk_is_one_line_exit_6_and_keeps_the_run(tmp_path, reference,
                                                                     monkeypatch):
    _, ref = reference
    run_file = tmp_path / "run.nc"
    shutil.copy(ref, run_file)

    def full(ds, path):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(path))

    monkeypatch.setattr(api, "write_atomic", full)
    res = CliRunner().invoke(main, ["analyze", str(run_file), "--bootstrap", "0", "-q"])
    assert res.exit_code == 6
    line = one_error_line(res.output)
    assert "no space left on device" in line and "run_analysis.nc" in line
    same_data(run_file, ref)


# -- review fixes -------------------------------------------------------------------------------

def test_a_state_saved_with_the_window_resumes_without_it(tmp_path):
    from granular_cli.realization import StopRequested
    base = {"chain.N": 400, "integration.t_max": 2000.0, "ensemble.realizations": 1}
    with_window = spec_from_dict(small_spec(**base))
    without = spec_from_dict(small_spec(**{**base, "integration.window": False}))
    ref = run_realization(without, 0)
    stop = _StopAt(k=8)
    with pytest.raises(StopRequested):
        run_realization(with_window, 0, resumable=stop)
    w = stop.state["_window"]
    assert 1 < w[0] and w[1] < 400  # saved mid-way with a window narrower than the chain
    for spec in (without, with_window):  # window off or on after the resume: the same numbers
        out = run_realization(spec, 0, resumable=_StopAt(state=stop.state))
        for k in ("m2", "participation", "energy", "wall_time", "wall_energy_max"):
            np.testing.assert_array_equal(out[k], ref[k], err_msg=k)


def test_a_signal_to_the_whole_process_group_with_an_idle_worker_saves_the_running_one(
        tmp_path):
    spec = {**LONG, "ensemble.realizations": 3}
    spec_file = write(tmp_path, small_spec(**spec))
    out = tmp_path / "run.nc"
    proc = subprocess.Popen([*GRANCHAIN, "run", str(spec_file), "-o", str(out), "-j", "2", "-q"],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                            start_new_session=True)
    t0 = time.time()
    folder = parts_folder(out)
    while time.time() - t0 < 120:  # two realizations done, the third running, a worker idle
        if len(list(folder.glob("r*.npz"))) >= 2 and (folder / "s000002.npz").exists():
            break
        if proc.poll() is not None:
            pytest.fail(f"the run ended early: {proc.communicate()}")
        time.sleep(0.02)
    else:
        pytest.fail("never reached two parts and a saved third realization")
    os.killpg(proc.pid, signal.SIGTERM)  # as a batch scheduler does
    output, _ = proc.communicate(timeout=30)
    assert proc.returncode == 5, output
    assert "1 unfinished one(s) saved mid-way" in one_error_line(output)
    with np.load(folder / "s000002.npz") as z:
        assert int(z["_step"]) > 0
    res = CliRunner().invoke(main, ["run", str(spec_file), "-o", str(out), "-j", "1", "-q"])
    assert res.exit_code == 0, res.output
    ref = run(spec_from_dict(small_spec(**spec)), output=tmp_path / "ref.nc", n_jobs=1,
              progress=False).path
    same_data(out, ref)


def test_yaml_merge_keys_are_not_duplicates(tmp_path):
    p = tmp_path / "merge.yaml"
    p.write_text("chain:\n  <<: {N: 200, alpha: 3.0}\n  alpha: 1.5\n")
    s = load_spec(p)
    assert s.chain.N == 200 and s.chain.alpha == 1.5  # a local key overrides a merged one


def test_analyzing_a_checkpoint_that_moves_is_one_line(tmp_path, reference, monkeypatch):
    spec, _ = reference
    out = tmp_path / "run.nc"
    ck = _checkpoint_of(spec, out, range(4))
    from granular_cli import analysis
    real = analysis.analyze

    def finishing(ds, params=None, name="run"):
        ck.remove()  # the run finished (and removed its checkpoint) while we read it
        return real(ds, params, name)

    monkeypatch.setattr(analysis, "analyze", finishing)
    res = CliRunner().invoke(main, ["analyze", str(out), "--bootstrap", "0", "-q"])
    assert res.exit_code == 2
    assert "changed while it was read" in one_error_line(res.output)


def test_status_says_when_dt_auto_finds_no_dt(tmp_path):
    spec_file = write(tmp_path, small_spec(**{"integration.dt": "auto",
                                              "integration.energy_tolerance": 1e-14,
                                              "integration.t_max": 20.0}))
    res = CliRunner().invoke(main, ["status", str(spec_file), "-o", str(tmp_path / "x.nc")])
    assert res.exit_code == 0, res.output
    assert "compute: unknown (dt: auto found no dt" in res.output
