"""Ensembles that grow and are shared: the realization count is not part of the identity of a
run's realizations (raising it computes only the new ones, lowering it loses none), files made
before that are still recognized, processes that --join one output share its work, and runs
made apart merge into the run of their union."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import netCDF4
import xarray as xr
import pytest
import yaml
from click.testing import CliRunner

from conftest import small_spec
from granular_cli import run, spec_from_dict
from granular_cli.checkpoint import Checkpoint, parts_folder
from granular_cli.cli import main
from granular_cli.pipeline import point_status, run_plan
from granular_cli.realization import run_realization
from granular_cli.spec import SpecError
from granular_cli.sweep import load_plan
from test_checkpoints import GRANCHAIN, one_error_line, same_data

BASE = {"integration.t_max": 20.0, "observe": {"profiles": {"times": [10.0, 20.0]},
                                              "spacetime": {"half_width": 20, "interval": 5.0,
                                                            "realizations": [1]}}}
#: physics_hash of small_spec() (R = 3) as granchain 0.4.0 computed it before
#: realization_hash existed: the spec_hash of every run file and checkpoint made then
LEGACY_HASH_R3 = "dedf18eda6aa03eceed90c9566c716d0f2ded4186fb9ccaee8ec3b6189c6719c"


def spec(R, **over):
    return spec_from_dict(small_spec(**{**BASE, "ensemble.realizations": R, **over}))


@pytest.fixture
def computed(monkeypatch):
    """The realizations computed in this process (-j 1), in order."""
    import granular_cli.realization as rz

    real, seen = rz.run_realization, []

    def counting(s, i, *a, **k):
        seen.append(i)
        return real(s, i, *a, **k)

    monkeypatch.setattr(rz, "run_realization", counting)
    return seen


@pytest.fixture(scope="module")
def fresh(tmp_path_factory):
    """One-process runs of R = 3 and R = 5, from scratch."""
    d = tmp_path_factory.mktemp("fresh")
    return {R: run(spec(R), output=d / f"r{R}.nc", n_jobs=1, progress=False).path
            for R in (3, 5)}


# -- the identity ---------------------------------------------------------------------------

def test_the_realization_hash_leaves_out_the_count_and_nothing_else():
    assert spec_from_dict(small_spec()).physics_hash() == LEGACY_HASH_R3  # unchanged meaning
    a, b = spec(3), spec(200)
    assert a.realization_hash() == b.realization_hash()
    assert a.physics_hash() != b.physics_hash()
    assert spec(5, **{"ensemble.subset": [2, 5]}).realization_hash() == a.realization_hash()
    for key, value in (("chain.N", 300), ("ensemble.seed", 8), ("integration.dt", 0.05)):
        assert spec(3, **{key: value}).realization_hash() != a.realization_hash(), key
    assert spec_from_dict(small_spec()).count_hashes([3, None]) == {LEGACY_HASH_R3}


@pytest.mark.parametrize("subset", [[3, 3], [0, 4], [-1, 2], [1]])
def test_a_subset_outside_the_ensemble_is_one_line(subset):
    with pytest.raises(SpecError, match=r"^ensemble.subset: must be \[START, STOP\] with "
                                        r"0 <= START < STOP <= realizations = 3 \(got "):
        spec(3, **{"ensemble.subset": subset})


# -- growing and shrinking ------------------------------------------------------------------

def test_raising_the_count_computes_only_the_new_realizations(tmp_path, fresh, computed):
    out = tmp_path / "run.nc"
    run(spec(3), output=out, n_jobs=1, progress=False)
    assert computed == [0, 1, 2]
    assert point_status(spec(5), out) == ("partial, 3 reused from the run file", 3, 5)
    r = run(spec(5), output=out, n_jobs=1, progress=False)
    assert computed == [0, 1, 2, 3, 4] and r.reused == 3 and r.resumed == 0
    assert "(3 reused from the run file)" in r.summary()
    same_data(out, fresh[5])  # every variable and attribute but the creation time
    assert not parts_folder(out).exists()


def test_lowering_the_count_writes_the_first_ones_and_keeps_the_rest(tmp_path, fresh,
                                                                     computed):
    out = tmp_path / "run.nc"
    run(spec(5), output=out, n_jobs=1, progress=False)
    run(spec(3), output=out, n_jobs=1, progress=False)
    assert computed == [0, 1, 2, 3, 4]  # nothing recomputed
    same_data(out, fresh[3])
    assert Checkpoint(out, "").present() == {3, 4}  # kept beside the file
    assert point_status(spec(3), out) == ("complete", 3, 3)
    run(spec(5), output=out, n_jobs=1, progress=False)
    assert computed == [0, 1, 2, 3, 4]
    same_data(out, fresh[5])


def test_status_shows_what_is_reused(tmp_path):
    out = tmp_path / "run.nc"
    run(spec(3), output=out, n_jobs=1, progress=False)
    p = tmp_path / "s.yaml"
    p.write_text(yaml.safe_dump(small_spec(**{**BASE, "ensemble.realizations": 5})))
    res = CliRunner().invoke(main, ["status", str(p), "-o", str(out), "--no-calibrate"])
    assert res.exit_code == 0, res.output
    assert "3/5" in res.output and "partial, 3 reused from the run file" in res.output


def test_a_sweep_grows_point_by_point(tmp_path, computed):
    d = small_spec(**{"integration.t_max": 20.0, "ensemble.realizations": 2})
    d["sweep"] = {"excitation.amplitude": [0.5, 1.0]}
    p = tmp_path / "sweep.yaml"
    p.write_text(yaml.safe_dump(d))
    run_plan(load_plan(p, tmp_path / "sw"), n_jobs=1, progress=False)
    assert computed == [0, 1, 0, 1]
    run_plan(load_plan(p, tmp_path / "sw", {"ensemble.realizations": 3}), n_jobs=1,
             progress=False)
    assert computed == [0, 1, 0, 1, 2, 2]


# -- files made before the realization hash ---------------------------------------------------

def _as_before(path):
    """Make a run file look as granchain 0.4.0 wrote it: its spec_hash the hash of its count,
    no realization_hash."""
    with netCDF4.Dataset(path, "a") as nc:
        nc.delncattr("realization_hash")
        nc.setncattr("spec_hash", LEGACY_HASH_R3)


def test_a_run_file_made_before_is_complete_and_grows(tmp_path, computed):
    base = spec_from_dict(small_spec())
    out = tmp_path / "old.nc"
    run(base, output=out, n_jobs=1, progress=False)
    _as_before(out)
    assert point_status(base, out) == ("complete", 3, 3)
    assert run(base, output=out, n_jobs=1, progress=False).status == "skipped"
    grown = spec_from_dict(small_spec(**{"ensemble.realizations": 5}))
    ref = run(grown, output=tmp_path / "ref.nc", n_jobs=1, progress=False).path
    del computed[:]
    run(grown, output=out, n_jobs=1, progress=False)
    assert computed == [3, 4]
    same_data(out, ref)


def test_a_checkpoint_made_before_resumes_and_grows(tmp_path, computed):
    base = spec_from_dict(small_spec())
    out = tmp_path / "old.nc"
    ck = Checkpoint(out, LEGACY_HASH_R3).open(spec_yaml=base.to_yaml())
    for i in (0, 1):
        ck.save(i, run_realization(base, i))
    assert point_status(base, out) == ("partial", 2, 3)
    grown = spec_from_dict(small_spec(**{"ensemble.realizations": 4}))
    assert point_status(grown, out) == ("partial", 2, 4)
    run(grown, output=out, n_jobs=1, progress=False)
    assert computed == [2, 3]


def test_the_committed_analyses_carry_the_hash_of_their_spec():
    """The analysis files under docs/ carry the spec_hash of the run files they were made
    from (granchain 0.4.0): it is still the physics_hash of their spec (fixed-dt runs)."""
    files = sorted((Path(__file__).parent.parent / "docs").rglob("*_analysis.nc"))
    if not files:
        pytest.skip("no docs/ here")
    checked = 0
    for f in files:
        with netCDF4.Dataset(f) as nc:
            if getattr(nc, "dt_auto", 0) or "spec" not in nc.ncattrs():
                continue
            s = spec_from_dict(yaml.safe_load(nc.getncattr("spec")))
            assert s.physics_hash() == nc.getncattr("spec_hash"), f
            checked += 1
    assert checked >= 5


# -- --join -----------------------------------------------------------------------------------

JOIN = {"chain.N": 1500, "integration.t_max": 3000.0, "ensemble.realizations": 9,
        "output.points_per_decade": 10, "checkpoint.interval": 0.2}


@pytest.fixture(scope="module")
def join_ref(tmp_path_factory):
    d = tmp_path_factory.mktemp("join")
    return run(spec_from_dict(small_spec(**JOIN)), output=d / "ref.nc", n_jobs=1,
               progress=False).path


def _joiners(spec_file, out, n):
    return [subprocess.Popen([*GRANCHAIN, "run", str(spec_file), "-o", str(out), "-j", "1",
                              "--join"], stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                             text=True) for _ in range(n)]


def _computed_by(output):
    import re

    m = re.search(r"(\d+) realizations? (?:of \d+ )?computed here", output)
    assert m, output
    return int(m.group(1))


def test_three_joined_processes_share_the_work(tmp_path, join_ref):
    spec_file = tmp_path / "s.yaml"
    spec_file.write_text(yaml.safe_dump(small_spec(**JOIN)))
    out = tmp_path / "run.nc"
    procs = _joiners(spec_file, out, 3)
    outs = [p.communicate(timeout=300)[0] for p in procs]
    assert [p.returncode for p in procs] == [0, 0, 0], outs
    counts = [_computed_by(o) for o in outs]
    assert sum(counts) == 9 and min(counts) >= 1, counts
    assert sum("wrote " in o for o in outs) == 1, outs  # one process wrote the file
    import re  # each says how long it computed its own realizations
    assert all(re.search(r"computed here in \d+\.\d s \(--join\)", o) for o in outs), outs
    same_data(out, join_ref)
    assert not parts_folder(out).exists()


def test_a_joined_summary_names_this_process_s_compute_time():
    from granular_cli.outcome import RunResult

    joined = RunResult(path=Path("r.nc"), status="joined", realizations=9, wall_s=30.0,
                       computed=2, computed_s=12.34)
    assert joined.summary() == ("r.nc: 2 realizations of 9 computed here in 12.3 s (--join); "
                                "the run file was written by another process")
    wrote = RunResult(path=Path("r.nc"), status="written", realizations=9, wall_s=30.0,
                      resumed=9, dt=0.1, max_energy_error=1e-9, computed=3, computed_s=20.0)
    assert wrote.summary().startswith("wrote r.nc: 9 realizations (9 from the checkpoint) in "
                                      "30.0 s")
    assert wrote.summary().endswith("; 3 realizations computed here in 20.0 s (--join)")


def test_a_killed_joined_process_is_replaced_by_the_others(tmp_path, join_ref):
    spec_file = tmp_path / "s.yaml"
    spec_file.write_text(yaml.safe_dump(small_spec(**JOIN)))
    out = tmp_path / "run.nc"
    procs = _joiners(spec_file, out, 3)
    folder = parts_folder(out)
    victim = None
    t0 = time.time()
    while time.time() - t0 < 120 and victim is None:  # a claim whose state was saved
        for c in folder.glob("c*.claim") if folder.exists() else ():
            try:
                pid, i = json.loads(c.read_text())["pid"], int(c.name[1:7])
            except (OSError, ValueError, KeyError):
                continue
            if (folder / f"s{i:06d}.npz").exists() and pid in [p.pid for p in procs]:
                victim = next(p for p in procs if p.pid == pid)
                break
        time.sleep(0.02)
    assert victim is not None, "no claimed realization saved its state"
    victim.send_signal(signal.SIGKILL)
    victim.communicate(timeout=30)
    others = [p for p in procs if p is not victim]
    outs = [p.communicate(timeout=300)[0] for p in others]
    assert [p.returncode for p in others] == [0, 0], outs
    assert sum("wrote " in o for o in outs) == 1, outs
    same_data(out, join_ref)


def test_a_run_without_join_exits_4_while_joined_processes_work(tmp_path):
    spec_file = tmp_path / "s.yaml"
    spec_file.write_text(yaml.safe_dump(small_spec(**JOIN)))
    out = tmp_path / "run.nc"
    [proc] = _joiners(spec_file, out, 1)
    t0 = time.time()
    while not list(parts_folder(out).glob("c*.claim")) if parts_folder(out).exists() else True:
        assert time.time() - t0 < 120 and proc.poll() is None, proc.communicate()
        time.sleep(0.02)
    res = CliRunner().invoke(main, ["run", str(spec_file), "-o", str(out), "-q"])
    assert res.exit_code == 4, res.output
    assert "--join" in one_error_line(res.output)
    proc.send_signal(signal.SIGTERM)
    output, _ = proc.communicate(timeout=60)
    assert proc.returncode == 5, output


# -- claims -----------------------------------------------------------------------------------

def test_a_claim_of_a_dead_process_is_taken_over_and_a_live_one_is_not(tmp_path):
    from granular_cli.claims import Claims, host_id, start_time

    a, b = Claims(tmp_path), Claims(tmp_path)
    assert a.claim(0) and not b.claim(0)  # alive: this process
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"],
                          capture_output=True, text=True).stdout.strip()
    a.path(1).write_text(json.dumps({"host": host_id(), "pid": int(dead), "token": "t1",
                                     "started": start_time(os.getpid())}))
    assert b.claimable(1) and b.claim(1)
    assert json.loads(a.path(1).read_text())["token"] == b.mine[1]
    assert not a.claim(1)  # b holds it now
    b.release(1)
    assert not a.path(1).exists() and a.claimable(1)


def test_a_claim_whose_pid_was_reused_is_taken_over(tmp_path):
    """A claim names its process by pid and start time: a live process of that pid that
    started at another time (the pid reused after the claimant died) does not hold it."""
    from granular_cli.claims import Claims, host_id, pid_alive, start_time

    me, born = os.getpid(), start_time(os.getpid())
    assert born is not None and pid_alive(me, born) and pid_alive(me, None)
    other_start = str(int(born) + 1)
    assert not pid_alive(me, other_start)
    c = Claims(tmp_path)
    c.path(3).write_text(json.dumps({"host": host_id(), "pid": me, "token": "old",
                                     "started": other_start}))
    assert c.claimable(3) and c.claim(3)
    c.path(4).write_text(json.dumps({"host": host_id(), "pid": me, "token": "mine",
                                     "started": born}))
    assert not c.claimable(4)


def test_a_claim_of_another_host_lives_for_its_lease(tmp_path):
    from granular_cli.claims import LEASE_S, RENEW_S, Claims

    assert LEASE_S == 10 * RENEW_S == 100.0
    c = Claims(tmp_path)
    c.path(2).write_text(json.dumps({"host": "elsewhere/boot/1", "pid": 1, "token": "x"}))
    now = c.now()
    os.utime(c.path(2), (now - 0.5 * LEASE_S, now - 0.5 * LEASE_S))
    assert not c.claimable(2) and not c.claim(2)
    os.utime(c.path(2), (now - 1.5 * LEASE_S, now - 1.5 * LEASE_S))
    assert c.claimable(2) and c.claim(2)
    assert (tmp_path / "c000002.claim.x.takeover").exists()


def _dead_claim(c, i, token):
    c.path(i).write_text(json.dumps({"host": "elsewhere/boot/1", "pid": 1, "token": token}))
    os.utime(c.path(i), (1.0, 1.0))  # long past its lease
    seen = c.holder(i)
    assert not c.alive(seen)
    return seen


def test_a_takeover_never_removes_a_claim_made_since_it_looked(tmp_path, monkeypatch):
    """The taker saw a dead claim; by the time it removes it, the realization has been claimed
    afresh (the dead claimant released, another claimed; here with the same mtime) or the
    claim renewed (the same file, a new mtime): that claim stays, the taker does not claim.
    A dead claim still there is removed and claimed afresh."""
    from granular_cli.claims import Claims

    taker, fresh_owner = Claims(tmp_path), Claims(tmp_path)
    seen = _dead_claim(taker, 3, "old")
    os.link(taker.path(3), tmp_path / "kept")  # (its inode not reused by the next file)
    taker.path(3).unlink()  # released by its owner after all ...
    assert fresh_owner.claim(3)  # ... and claimed afresh (this process: alive)
    os.utime(taker.path(3), (1.0, 1.0))
    seen4 = _dead_claim(taker, 4, "stalled")
    os.utime(taker.path(4), (2.0, 2.0))  # renewed by a claimant that was stalled
    looked = {3: seen, 4: seen4}
    monkeypatch.setattr(taker, "holder", lambda i: dict(looked[i]))  # what the taker saw
    assert not taker.claim(3) and not taker.claim(4)
    assert json.loads(taker.path(3).read_text())["token"] == fresh_owner.mine[3]
    assert json.loads(taker.path(4).read_text())["token"] == "stalled"
    assert not list(tmp_path.glob("*.dead")) and not list(tmp_path.glob("*.takeover"))
    monkeypatch.undo()
    os.utime(taker.path(4), (1.0, 1.0))  # ... and then dead for good: taken over after all
    assert taker.claim(4) and json.loads(taker.path(4).read_text())["token"] == taker.mine[4]
    _dead_claim(taker, 5, "t")
    assert taker.claim(5)  # a dead claim itself: removed, claimed afresh
    assert json.loads(taker.path(5).read_text())["token"] == taker.mine[5]
    assert not list(tmp_path.glob("*.dead"))


def test_a_retried_rename_is_judged_by_the_file_it_moved(tmp_path, monkeypatch):
    """An NFS rename retried after its first try went through answers ENOENT: the file moved
    aside is still compared (a claim made since is put back, a dead one removed)."""
    from granular_cli import claims as cl

    taker, fresh_owner = cl.Claims(tmp_path), cl.Claims(tmp_path)
    seen = _dead_claim(taker, 6, "old")
    os.link(taker.path(6), tmp_path / "kept")
    taker.path(6).unlink()
    assert fresh_owner.claim(6)
    real_rename = os.rename

    def retried(src, dst):
        real_rename(src, dst)
        raise FileNotFoundError(2, "No such file or directory", str(src))

    monkeypatch.setattr(taker, "holder", lambda i: dict(seen))
    monkeypatch.setattr(cl.os, "rename", retried)
    assert not taker.claim(6)
    monkeypatch.undo()
    assert json.loads(taker.path(6).read_text())["token"] == fresh_owner.mine[6]
    assert not list(tmp_path.glob("*.dead"))


# -- merge ------------------------------------------------------------------------------------

def _subset_run(tmp_path, name, subset, **over):
    return run(spec(5, **{"ensemble.subset": subset, **over}), output=tmp_path / name,
               n_jobs=1, progress=False).path


def test_runs_made_apart_merge_into_the_run_of_their_union(tmp_path, fresh):
    a = _subset_run(tmp_path, "a.nc", [0, 3])
    b = _subset_run(tmp_path, "b.nc", [2, 5])  # realization 2 in both
    res = CliRunner().invoke(main, ["merge", str(a), str(b), "-o", str(tmp_path / "m.nc")])
    assert res.exit_code == 0, res.output
    assert "5 realizations merged from 2 run(s)" in res.output
    same_data(tmp_path / "m.nc", fresh[5])


def test_a_checkpoint_merges_like_a_run_file(tmp_path, fresh):
    a = _subset_run(tmp_path, "a.nc", [0, 2])
    s = spec(5)
    ck = Checkpoint(tmp_path / "b.nc", s.realization_hash()).open(spec_yaml=s.to_yaml())
    for i in (2, 3, 4):
        ck.save(i, run_realization(s, i))
    res = CliRunner().invoke(main, ["merge", str(a), str(ck.folder), "-o",
                                    str(tmp_path / "m.nc")])
    assert res.exit_code == 0, res.output
    same_data(tmp_path / "m.nc", fresh[5])


def test_merging_other_physics_is_one_line_exit_2(tmp_path):
    a = _subset_run(tmp_path, "a.nc", [0, 2])
    b = _subset_run(tmp_path, "b.nc", [2, 5], **{"chain.alpha": 3.0})
    res = CliRunner().invoke(main, ["merge", str(a), str(b), "-o", str(tmp_path / "m.nc")])
    assert res.exit_code == 2
    line = one_error_line(res.output)
    assert "other physics" in line and "chain.alpha: 2.0 in the first, 3.0 in this one" in line
    assert not (tmp_path / "m.nc").exists() and not parts_folder(tmp_path / "m.nc").exists()


def test_an_overlap_that_differs_is_refused_naming_the_realization(tmp_path):
    a = _subset_run(tmp_path, "a.nc", [0, 3])
    b = _subset_run(tmp_path, "b.nc", [2, 5])
    with netCDF4.Dataset(b, "a") as nc:  # realization 2 is the first row of b
        nc.variables["m2"][0, 5] = nc.variables["m2"][0, 5] * (1 + 1e-15)
    res = CliRunner().invoke(main, ["merge", str(a), str(b), "-o", str(tmp_path / "m.nc")])
    assert res.exit_code == 2
    assert "realization 2 of" in one_error_line(res.output)
    assert not (tmp_path / "m.nc").exists()


def test_a_merge_with_a_gap_is_refused(tmp_path):
    a = _subset_run(tmp_path, "a.nc", [0, 2])
    b = _subset_run(tmp_path, "b.nc", [3, 5])
    res = CliRunner().invoke(main, ["merge", str(a), str(b), "-o", str(tmp_path / "m.nc")])
    assert res.exit_code == 2
    assert "but not 2" in one_error_line(res.output)


def test_the_checkpoint_of_a_dt_auto_run_merges_like_its_run_file(tmp_path, monkeypatch):
    """A run of dt: auto keeps beside its parts the spec it was run from and the attributes of
    the choice: the checkpoint of such a run that could not write its file (the disk full)
    merges into the file the run writes, attributes included."""
    import errno

    import granular_cli.pipeline as pl
    from granular_cli.outcome import StorageFailure

    s = spec(3, **{"integration.dt": "auto", "integration.energy_tolerance": 1e-6,
                   "excitation.amplitude": 0.1})
    ref = run(s, output=tmp_path / "ref.nc", n_jobs=1, progress=False).path
    with xr.open_dataset(ref) as ds:
        assert ds.attrs["dt_auto"] == 1 and ds.attrs["dt"] != "auto"

    def full(ds, path):
        raise OSError(errno.ENOSPC, "No space left on device", str(path))

    monkeypatch.setattr(pl, "write_atomic", full)
    with pytest.raises(StorageFailure):
        run(s, output=tmp_path / "b.nc", n_jobs=1, progress=False)
    folder = parts_folder(tmp_path / "b.nc")
    assert (folder / "source.json").exists() and len(list(folder.glob("r*.npz"))) == 3
    res = CliRunner().invoke(main, ["merge", str(folder), "-o", str(tmp_path / "m.nc")])
    assert res.exit_code == 0, res.output
    same_data(tmp_path / "m.nc", ref)


def test_a_merge_never_overwrites_an_output_written_meanwhile(tmp_path, monkeypatch):
    """The output is looked for again holding its lock: one written by another process
    while the inputs were read is left as it is (one line, exit 2, no checkpoint left)."""
    import granular_cli.merge as mg

    a = _subset_run(tmp_path, "a.nc", [0, 3])
    out, theirs = tmp_path / "m.nc", b"another process's output"
    real = mg.open_input

    def opened_then_written(path):
        got = real(path)
        out.write_bytes(theirs)
        return got

    monkeypatch.setattr(mg, "open_input", opened_then_written)
    res = CliRunner().invoke(main, ["merge", str(a), "-o", str(out)])
    assert res.exit_code == 2, res.output
    assert "exists" in one_error_line(res.output)
    assert out.read_bytes() == theirs and not parts_folder(out).exists()


def test_a_joiner_that_finds_the_output_complete_leaves_no_checkpoint(tmp_path, fresh,
                                                                     monkeypatch, computed):
    """The output completed by others between a joiner's checks and its start: it computes
    nothing, says so (skipped) and makes no checkpoint folder."""
    import shutil

    import granular_cli.pipeline as pl

    out = tmp_path / "r3.nc"
    shutil.copy(fresh[3], out)
    before = out.read_bytes()
    monkeypatch.setattr(pl, "prepare_output", lambda s, output=None, force=False,
                        create=True: (Path(output), False))  # as if not yet complete
    res = run(spec(3), output=out, n_jobs=1, progress=False, join=True)
    assert res.status == "skipped" and computed == []
    assert not parts_folder(out).exists() and out.read_bytes() == before


def test_the_joiner_that_writes_the_file_warns_once(tmp_path):
    """The warnings of the checks before work (here the walls) are given once, not again by
    the joiner that writes the run file."""
    warned = []
    s = spec(2, **{"integration.t_max": 300.0, "observe": {}})
    res = run(s, output=tmp_path / "j.nc", n_jobs=1, progress=False, join=True,
              warn=warned.append)
    assert res.status == "written" and res.computed == 2
    assert [w.split(":")[0] for w in warned] == ["walls"], warned


# -- the limits of a job: cgroup memory and CPU quota -------------------------------------------

GiB = 1024 ** 3


def _tree(root, files):
    for rel, text in files.items():
        p = root / rel
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(text)
    return root


def test_cgroup_v2_limits_over_the_hierarchy(tmp_path):
    from granular_cli.resources import available_cpus, available_memory, cgroup_limits

    root = _tree(tmp_path, {
        "job/memory.max": f"{3 * GiB}\n", "job/memory.current": f"{1 * GiB}\n",
        "job/step/memory.max": "max\n", "job/step/memory.current": f"{GiB // 2}\n",
        "job/step/memory.stat": f"anon 1\ninactive_file {GiB // 4}\n",
        "job/cpu.max": "150000 100000\n", "job/step/cpu.max": "max 100000\n"})
    me = "0::/job/step\n"
    lim = cgroup_limits(root, me)
    # job: 3 GiB - 1 GiB in use; step: no limit of its own
    assert lim.memory_available == 2 * GiB and lim.cpus == 1.5
    assert available_memory(root, me) == min(2 * GiB, available_memory(tmp_path / "none", me))
    assert available_cpus(root, me) == min(2, len(os.sched_getaffinity(0)))
    # the step's own limit, tighter, less its reclaimable file cache: 1 GiB - (1/2 - 1/4) GiB
    (root / "job/step/memory.max").write_text(f"{GiB}\n")
    assert cgroup_limits(root, me).memory_available == GiB - GiB // 4


def test_cgroup_v1_limits_and_no_limit(tmp_path):
    from granular_cli.resources import available_cpus, cgroup_limits

    root = _tree(tmp_path, {
        "memory/slurm/job7/memory.limit_in_bytes": f"{4 * GiB}\n",
        "memory/slurm/job7/memory.usage_in_bytes": f"{3 * GiB}\n",
        "memory/slurm/job7/memory.stat": f"total_inactive_file {GiB}\n",
        "memory/memory.limit_in_bytes": "9223372036854771712\n",  # v1's "no limit"
        "cpu,cpuacct/slurm/job7/cpu.cfs_quota_us": "100000\n",
        "cpu,cpuacct/slurm/job7/cpu.cfs_period_us": "100000\n",
        "cpu,cpuacct/cpu.cfs_quota_us": "-1\n", "cpu,cpuacct/cpu.cfs_period_us": "100000\n"})
    me = "5:memory:/slurm/job7\n3:cpu,cpuacct:/slurm/job7\n0::/\n"
    lim = cgroup_limits(root, me)
    assert lim.memory_available == 2 * GiB and lim.cpus == 1.0
    assert available_cpus(root, me) == 1
    assert cgroup_limits(root, "5:memory:/\n3:cpu,cpuacct:/\n") == type(lim)(None, None)


def test_a_job_limit_is_what_run_checks_and_what_minus_one_uses(tmp_path, monkeypatch):
    from granular_cli.backends import resolve_n_jobs

    root = _tree(tmp_path / "cg", {"memory.max": f"{100 * 1024 ** 2}\n",
                                   "memory.current": "0\n", "cpu.max": "100000 100000\n"})
    monkeypatch.setenv("GRANCHAIN_CGROUP_ROOT", str(root))
    # this process's own cgroup, whatever /proc/self/cgroup names, lies under the root
    assert resolve_n_jobs(-1, 10) == 1
    p = tmp_path / "s.yaml"
    p.write_text(yaml.safe_dump(small_spec()))
    res = CliRunner().invoke(main, ["run", str(p), "-o", str(tmp_path / "x.nc"), "-j", "1"])
    assert res.exit_code == 2
    assert "100 MiB is available" in one_error_line(res.output)


def test_an_unreadable_claim_is_judged_by_its_age_not_a_traceback(tmp_path, monkeypatch):
    """A claim file another user's umask (or a stale NFS handle) makes unreadable: judged by
    its file's age like an empty one (alive within the lease, taken over after it)."""
    import errno

    from granular_cli import claims as cl

    c = cl.Claims(tmp_path)
    c.path(4).write_text(json.dumps({"host": "elsewhere/boot/1", "pid": 1, "token": "y"}))
    real_open = os.open

    def denied(path, flags, *a):
        if str(path) == str(c.path(4)) and flags == os.O_RDONLY:
            raise PermissionError(errno.EACCES, "Permission denied", str(path))
        return real_open(path, flags, *a)

    monkeypatch.setattr(cl.os, "open", denied)
    assert set(c.holder(4)) == {"mtime", "ino"}
    assert not c.claimable(4) and not c.claim(4)  # fresh: alive
    old = c.now() - 2 * cl.LEASE_S
    os.utime(c.path(4), (old, old))
    assert c.claimable(4) and c.claim(4)  # past its lease: taken over


def test_a_run_file_of_another_version_is_not_grown_nor_merged(tmp_path):
    """Realizations of two granchain versions are never mixed: growing or merging a run file
    written by another version is refused in one line (exit 2), nothing overwritten."""
    out = tmp_path / "run.nc"
    run(spec(3), output=out, n_jobs=1, progress=False)
    with netCDF4.Dataset(out, "a") as nc:
        nc.setncattr("granchain_version", "0.0.9")
    grown, merged = _refused_to_grow_and_merge(tmp_path, out)
    assert "0.0.9" in grown and "not mixed" in grown and "0.0.9" in merged


def test_a_run_file_whose_spec_this_code_refuses_is_named_so_by_merge(tmp_path):
    """A run file whose recorded spec no longer validates (here an unknown key written into
    it) is named as a run file with such a spec, in one line (exit 2), not as 'not a granchain
    run file'; nothing is written."""
    out = tmp_path / "run.nc"
    run(spec(3), output=out, n_jobs=1, progress=False)
    with netCDF4.Dataset(out, "a") as nc:
        nc.setncattr("spec", nc.getncattr("spec").replace("chain:\n", "chain:\n  radus: 1\n", 1))
    other = run(spec(3), output=tmp_path / "b.nc", n_jobs=1, progress=False).path
    res = CliRunner().invoke(main, ["merge", str(out), str(other), "-o",
                                    str(tmp_path / "m.nc")])
    assert res.exit_code == 2 and not (tmp_path / "m.nc").exists()
    line = one_error_line(res.output)
    assert f"run file '{out}' holds a spec this granchain does not read (unknown key " \
        "'chain.radus'" in line, line


def _refused_to_grow_and_merge(tmp_path, out) -> tuple[str, str]:
    """Grow ``out`` (3 realizations) to 5 and merge it with a fresh run: both refused (exit 2,
    one line each, returned), ``out`` byte-identical and no merged file."""
    before = out.read_bytes()
    f = tmp_path / "spec5.yaml"
    f.write_text(yaml.safe_dump(small_spec(**{**BASE, "ensemble.realizations": 5})))
    res = CliRunner().invoke(main, ["run", str(f), "-o", str(out), "-j", "1", "-q"])
    assert res.exit_code == 2
    grown = one_error_line(res.output)
    other = run(spec(3), output=tmp_path / "b.nc", n_jobs=1, progress=False).path
    res = CliRunner().invoke(main, ["merge", str(out), str(other), "-o",
                                    str(tmp_path / "m.nc")])
    assert res.exit_code == 2
    assert out.read_bytes() == before and not (tmp_path / "m.nc").exists()
    return grown, one_error_line(res.output)


def test_a_run_file_of_other_chains_is_not_grown_nor_merged(tmp_path):
    """A realization whose recorded chain (chain_hash) is not the one this code draws for its
    spec is never mixed in: growing or merging the file is refused in one line naming the
    realization (exit 2), nothing overwritten; the recorded hashes are those of the chains."""
    from granular_cli.initial import make_chain

    out = tmp_path / "run.nc"
    run(spec(3), output=out, n_jobs=1, progress=False)
    with netCDF4.Dataset(out) as nc:
        recorded = [int(h) for h in nc.variables["chain_hash"][:]]
    assert recorded == [make_chain(spec(3), i).hash for i in range(3)]
    with netCDF4.Dataset(out, "a") as nc:
        nc.variables["chain_hash"][1] = recorded[1] + 1  # realization 1: another chain
    grown, merged = _refused_to_grow_and_merge(tmp_path, out)
    assert "realization 1 of" in grown and "another chain" in grown and "not mixed" in grown
    assert "another chain" in merged


def test_a_run_file_from_before_chain_hash_grows_merges_and_pairs(tmp_path):
    """A file that records no chain_hash (made before it was recorded) is checked by its
    radii: grown, its rows get their chains' hashes and equal a fresh run bit for bit; merged
    with a file that has them, the overlapping realizations agree; paired with a fresh run of
    the same chains it pairs, and a radius changed in one row is refused naming that row."""
    from granular_cli.analysis import AnalysisError, AnalysisParams, compare_paired

    old = tmp_path / "old.nc"
    run(spec(4), output=old, n_jobs=1, progress=False)
    with xr.open_dataset(old) as ds:
        ds.load().drop_vars("chain_hash").to_netcdf(tmp_path / "stripped.nc")
    stripped = tmp_path / "stripped.nc"
    grown = tmp_path / "grown.nc"
    import shutil

    shutil.copy(stripped, grown)
    run(spec(6), output=grown, n_jobs=1, progress=False)
    fresh = run(spec(6), output=tmp_path / "fresh.nc", n_jobs=1, progress=False).path
    same_data(grown, fresh)
    res = CliRunner().invoke(main, ["merge", str(stripped), str(fresh), "-o",
                                    str(tmp_path / "m.nc")])
    assert res.exit_code == 0, res.output
    same_data(tmp_path / "m.nc", fresh)
    with xr.open_dataset(stripped) as a, xr.open_dataset(old) as b:
        assert compare_paired(a, b, AnalysisParams(n_bootstrap=10))["realizations"] == 4
        r = a["radii"].values.copy()
        r[2, 5] *= 1.01
        with pytest.raises(AnalysisError, match="realization 2 has another radii"):
            compare_paired(a.assign(radii=(("realization", "bead"), r)), b,
                           AnalysisParams(n_bootstrap=10))


def test_a_file_of_the_earlier_lyapunov_default_is_refused_saying_how_to_go_on(tmp_path):
    """observe.lyapunov.initial was site by default before it became random: a spec written
    `lyapunov: {}` is another spec than the one such a file was made from (another deviation
    vector, other numbers), and the refusal says so and how to continue the file."""
    from granular_cli.identity import DEFAULT_CHANGES
    from granular_cli.observe.lyapunov import DEFAULT_INITIAL

    assert DEFAULT_CHANGES["observe.lyapunov.initial"] == ("site", DEFAULT_INITIAL)
    out = tmp_path / "l.nc"
    base = {"model": "harmonic", "ensemble.realizations": 1, "integration.method": "SABA2",
            "integration.t_max": 5.0, "chain.N": 40}
    old = tmp_path / "old.yaml"
    old.write_text(yaml.safe_dump(small_spec(**base, **{"observe": {"lyapunov": {
        "initial": "site"}}})))
    new = tmp_path / "new.yaml"
    new.write_text(yaml.safe_dump(small_spec(**base, **{"observe": {"lyapunov": {}}})))
    r = CliRunner()
    assert r.invoke(main, ["run", str(old), "-o", str(out), "-q", "-j", "1"]).exit_code == 0
    before = out.read_bytes()
    res = r.invoke(main, ["run", str(new), "-o", str(out), "-q", "-j", "1"])
    assert res.exit_code == 2
    line = one_error_line(res.output)
    assert ("is a run of a different spec (observe.lyapunov.initial: site in the file, random "
            "here (random is the default now, site was before: where the spec does not say, "
            "write initial: site under observe.lyapunov to go on with it))") in line
    assert out.read_bytes() == before  # nothing overwritten
    res = r.invoke(main, ["run", str(new), "-o", str(out), "-j", "1",  # as the note says
                          "--set", "observe.lyapunov.initial=site"])
    assert res.exit_code == 0 and "already complete" in res.output, res.output
    assert out.read_bytes() == before
