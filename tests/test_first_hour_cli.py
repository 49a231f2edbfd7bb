"""What a new user meets in the first hour of the command line: cut lists that say how many
are left out, warnings that -q does not hide, an up-front warning that the energy will reach the
walls, a compute estimate that includes start-up, compilation, observers and the run file, a
progress bar that names the sweep point, and one-line hints for mistyped options."""

from pathlib import Path

import numpy as np
import pytest
import xarray as xr
import yaml
from click.testing import CliRunner

from conftest import small_spec
from granular_cli.api import RunResult, shown
from granular_cli.cli import main

ROOT = Path(__file__).resolve().parent.parent


def write(tmp_path, d, name="s.yaml"):
    f = tmp_path / name
    f.write_text(yaml.safe_dump(d))
    return f


def warnings_of(res) -> list[str]:
    return [ln for ln in res.stderr.splitlines() if ln.startswith("warning: ")]


# -- 1. cut lists say how many more ------------------------------------------------------------

def test_shown_lists_ten_and_counts_the_rest():
    assert shown(range(3)) == "[0, 1, 2]"
    assert shown(range(10)) == "[0, 1, 2, 3, 4, 5, 6, 7, 8, 9]"
    assert shown(range(16)) == "[0, 1, 2, 3, 4, 5, 6, 7, 8, 9, ... and 6 more]"
    assert shown(range(11)) == "[0, 1, 2, 3, 4, 5, 6, 7, 8, 9, ... and 1 more]"
    assert shown([5, 7], limit=1) == "[5, ... and 1 more]"


def test_summary_of_16_realizations_says_6_more():
    r = RunResult(path=Path("r.nc"), status="written", realizations=20, wall_s=1.0,
                  max_energy_error=1e-3, dt=0.1, exceeded=tuple(range(16)),
                  tolerance=1e-4, reached_wall=tuple(range(4, 20)), retried=tuple(range(16)))
    s = r.summary()
    assert s.count(", ... and 6 more]") == 2, s
    walls = [w for w in r.warning_lines() if "reached a wall" in w]  # said once: the warning
    assert len(walls) == 1 and "12, 13, ... and 6 more]" in walls[0] and "wall" not in s
    assert "16 realization(s) over energy_tolerance" in s


# -- 2. -q hides the progress bar and the summary, never a warning -----------------------------

def test_quiet_still_warns_of_tolerance_excess_and_walls(tmp_path):
    """Amplitude 3 with tolerance 1e-7 exceeds it in some realizations (flagged, exit 0); a
    40-bead chain to t = 200 lets the energy reach the walls."""
    d = small_spec(**{"excitation.amplitude": 3.0, "integration.energy_tolerance": 1e-7,
                      "chain.N": 40, "integration.t_max": 200.0})
    out = tmp_path / "o.nc"
    res = CliRunner().invoke(main, ["run", str(write(tmp_path, d)), "-o", str(out), "-q",
                                    "-j", "1"])
    assert res.exit_code == 0, res.output
    assert res.stdout == ""  # no summary
    with xr.open_dataset(out) as ds:
        n_over = int(ds["energy_tolerance_exceeded"].values.sum())
        n_wall = int(np.isfinite(ds["wall_time"].values).sum())
    assert n_over >= 1 and n_wall == 3
    w = warnings_of(res)
    tol = [ln for ln in w if "exceeded energy_tolerance 1e-07" in ln]
    assert len(tol) == 1 and f"{n_over} of 3 realizations" in tol[0], w
    walls = [ln for ln in w if "energy reached a wall in 3 of 3 realizations" in ln]
    assert len(walls) == 1 and "[0, 1, 2]" in walls[0], w
    assert "output.walls: expected" in walls[0]  # what to write where it is meant to


def test_quiet_warns_of_retries_that_still_fail(tmp_path):
    d = small_spec(**{"excitation.amplitude": 3.0, "integration.energy_tolerance": 1e-12,
                      "integration.retries": 1})
    res = CliRunner().invoke(main, ["run", str(write(tmp_path, d)), "-o",
                                    str(tmp_path / "o.nc"), "-q", "-j", "1"])
    assert res.exit_code == 0, res.output
    w = [ln for ln in warnings_of(res) if "exceeded energy_tolerance" in ln]
    assert len(w) == 1, res.stderr
    assert "3 of 3 realizations" in w[0] and "3 of them also after rerunning" in w[0]


def test_quiet_warns_of_blow_ups(tmp_path):
    d = small_spec(**{"excitation.kind": "momentum", "excitation.amplitude": 1000.0,
                      "integration.method": "ABA2", "integration.dt": 1.0,
                      "integration.t_max": 200.0})
    res = CliRunner().invoke(main, ["run", str(write(tmp_path, d)), "-o",
                                    str(tmp_path / "o.nc"), "-q", "-j", "1"])
    assert res.exit_code == 3
    w = [ln for ln in warnings_of(res) if "blew up" in ln]
    assert len(w) == 1 and "of 3 realizations blew up" in w[0], res.stderr
    assert "error: realization" in res.stderr


# -- 6. one-line hints ---------------------------------------------------------------------------

@pytest.mark.parametrize("cmd", ["run", "status"])
def test_set_key_space_value_hints_key_equals_value(tmp_path, cmd):
    f = write(tmp_path, small_spec())
    res = CliRunner().invoke(main, [cmd, str(f), "--set", "chain.N", "2000", "-o",
                                    str(tmp_path / "o.nc")])
    assert res.exit_code == 2
    lines = res.output.strip().splitlines()
    assert len(lines) == 1, res.output
    assert lines[0] == ("error: --set takes KEY=VALUE as one word (got '--set chain.N 2000'); "
                        "use --set chain.N=2000")
    assert not (tmp_path / "o.nc").exists()


def test_other_extra_arguments_keep_clicks_message(tmp_path):
    f = write(tmp_path, small_spec())
    res = CliRunner().invoke(main, ["status", str(f), "extra", "--set", "chain.N=20"])
    assert res.exit_code == 2 and "unexpected extra argument (extra)" in res.output
    assert "KEY=VALUE" not in res.output


@pytest.mark.parametrize("content,words", [
    (b"", "is an empty file, not a netCDF file"),
    (b"hello, not a netCDF file", "does not begin with a netCDF or HDF5 signature"),
    (b"\x89HDF\r\n\x1a\n" + b"\0" * 40, "truncated or damaged"),
    (b"CDF\x01" + b"\0" * 3, "truncated or damaged"),
])
def test_unreadable_run_file_says_what_is_wrong_in_words(tmp_path, content, words):
    f = tmp_path / "bad.nc"
    f.write_bytes(content)
    res = CliRunner().invoke(main, ["analyze", str(f)])
    assert res.exit_code == 2
    lines = res.output.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"error: '{f}' ") and words in lines[0]
    assert "Error)" not in lines[0] and "Traceback" not in res.output


# -- 3. the walls, forecast before the run -----------------------------------------------------

def paper_point(**over):
    d = yaml.safe_load((ROOT / "configs" / "paper_point.yaml").read_text())
    d["observe"] = {}
    from granular_cli.sweep import set_dotted
    for k, v in over.items():
        set_dotted(d, k, v)
    return d


def test_round_up_gives_two_significant_digits():
    from granular_cli.forecast import round_up
    assert [round_up(x) for x in (3.2, 95, 100, 101, 4345, 8727, 20000, 20001)] == \
        [4, 95, 100, 110, 4400, 8800, 20000, 21000]


def test_forecast_uses_front_speed_of_1_4_sound_speeds_and_the_nearer_wall():
    """Harmonic chain of equal beads (alpha = 1: all radii 1): K = 1/4, m = 1, so the sound
    speed is 1/2 site per unit time and the front 0.7; n0 = 30 of N = 100: nearer wall 30 sites
    away, at t = 30 / 0.7; t_max = 40 reaches 0.7 * 40 * 1.1 = 30.8 sites."""
    from granular_cli import spec_from_dict
    from granular_cli.forecast import wall_forecast
    s = spec_from_dict(small_spec(**{"model": "harmonic", "chain.alpha": 1.0, "chain.N": 100,
                                     "excitation.site": 30, "integration.t_max": 40.0}))
    f = wall_forecast(s)
    assert f.speed == pytest.approx(0.7) and f.distance == 30 and f.site == 30
    assert f.t_wall == pytest.approx(30 / 0.7) and f.reach == pytest.approx(30.8)
    assert f.reaches and f.suggested_N is None and "excitation.site must be above 31" in f.line()
    s.integration.t_max = 38.0  # reach 29.26 < 30; right wall: N + 1 - 30 > 29.26 from N = 59
    f = wall_forecast(s)
    assert not f.reaches and f.suggested_N == 59
    s.excitation.site = None  # n0 = 50, both walls beyond 29.26 from N = 2 * 29 + 2 = 60
    assert wall_forecast(s).suggested_N == 60 and wall_forecast(s).distance == 50


def test_no_forecast_without_linear_sound():
    from granular_cli import spec_from_dict
    from granular_cli.forecast import wall_forecast
    assert wall_forecast(spec_from_dict(small_spec(**{"chain.precompression": False}))) is None


def test_status_and_run_warn_of_walls_at_n_3000_t_6000_and_not_at_the_paper_point(tmp_path):
    """A measured run of N = 3000 to t = 6000 (paper point otherwise) reached a wall at
    t = 3162 in every realization; N = 2e4 to t = 1e4 (the paper's point) reaches none."""
    short = write(tmp_path, paper_point(**{"chain.N": 3000, "integration.t_max": 6000}), "a.yaml")
    res = CliRunner().invoke(main, ["status", str(short), "--no-calibrate",
                                    "-o", str(tmp_path / "a.nc")])
    assert res.exit_code == 0, res.output
    w = warnings_of(res)
    assert len(w) == 1 and "reaches the nearer wall, 1500 sites from n0 = 1500" in w[0], w
    assert "chain.N: 8800 would keep both walls" in w[0]  # 2 * 1.4 * 0.472 * 6000 * 1.1
    paper = write(tmp_path, paper_point(), "p.yaml")
    res = CliRunner().invoke(main, ["status", str(paper), "--no-calibrate",
                                    "-o", str(tmp_path / "p.nc")])
    assert res.exit_code == 0 and warnings_of(res) == [] and "walls" not in res.output


@pytest.mark.parametrize("t_max,walls", [(300.0, True), (80.0, False)])
def test_the_forecast_matches_wall_time_of_a_real_run(tmp_path, t_max, walls):
    """N = 200, n0 = 100, front ~0.66 sites per unit time: forecast at the walls near
    t = 150, so by t_max = 300 but not by 80 (80 * 0.66 * 1.1 = 58 sites)."""
    d = small_spec(**{"integration.t_max": t_max})
    out = tmp_path / "o.nc"
    res = CliRunner().invoke(main, ["run", str(write(tmp_path, d)), "-o", str(out), "-q",
                                    "-j", "1"])
    assert res.exit_code == 0, res.output
    forecast = [ln for ln in warnings_of(res) if "reaches the nearer wall" in ln]
    assert len(forecast) == int(walls), res.stderr
    with xr.open_dataset(out) as ds:
        assert np.isfinite(ds["wall_time"].values).all() == walls
        assert np.isnan(ds["wall_time"].values).all() != walls


# -- 5. the progress: the sweep point, realizations, the assembly, and logs ----------------------

def test_progress_in_a_log_is_one_line_per_point_naming_it_and_the_assembly(tmp_path):
    """CliRunner's stderr is not a terminal: no bar (no carriage return), one line a point."""
    d = small_spec(**{"ensemble.realizations": 2})
    d["sweep"] = {"excitation.amplitude": [0.5, 1.0]}
    res = CliRunner().invoke(main, ["run", str(write(tmp_path, d)), "-o", str(tmp_path / "s"),
                                    "-j", "1"])
    assert res.exit_code == 0, res.output
    assert "\r" not in res.stderr and "%|" not in res.stderr
    lines = [ln for ln in res.stderr.splitlines() if "realizations in" in ln]
    assert len(lines) == 2, res.stderr
    for ln, a in zip(lines, ("0.5", "1")):
        assert ln.startswith(f"amplitude={a}: 2 realizations in ")
        assert ln.endswith(" s; assembling the run file...")
    quiet = CliRunner().invoke(main, ["run", str(write(tmp_path, d)), "-o",
                                      str(tmp_path / "q"), "-j", "1", "-q"])
    assert quiet.exit_code == 0 and "realizations in" not in quiet.stderr


def test_progress_on_a_terminal_is_a_labelled_bar_then_the_assembly(monkeypatch):
    import io

    from granular_cli.backends import Progress, progress_bar
    monkeypatch.setattr(Progress, "DELAY", 0.0)
    f = io.StringIO()
    with Progress(4, 1, True, "amplitude=0.1", "assembling the run file...", file=f,
                  terminal=True) as bar:
        bar.update(3)
    out = f.getvalue()
    assert "amplitude=0.1" in out and "4/4" in out and " realizations" in out
    assert out.splitlines()[-1] == "amplitude=0.1: assembling the run file..."
    f = io.StringIO()
    with Progress(4, 1, True, "granchain", file=f, terminal=False) as bar:
        bar.update(2)  # stopped at 3 of 4: the caller says why; the log line of 3/4 only
    assert f.getvalue().startswith("granchain: 3/4 realizations, ") and f.getvalue().count("\n") == 1
    f = io.StringIO()
    with Progress(3, 1, True, "x", file=f, terminal=False) as bar:
        bar.update(2)
    assert f.getvalue().startswith("x: 3 realizations (1 done before) in ")
    assert progress_bar(2, 0, False).close() is None


def test_progress_on_a_terminal_moves_within_the_running_realizations(monkeypatch):
    """With ``running`` (the fractions the running realizations have reached), the bar shows
    done + that sum, and never a whole realization more than is done."""
    import io
    import time

    from granular_cli.backends import Progress
    monkeypatch.setattr(Progress, "DELAY", 0.0)
    monkeypatch.setattr(Progress, "LOOK_EVERY", 0.01)
    f, reached = io.StringIO(), [0.0]
    with Progress(4, 1, True, "granchain", file=f, terminal=True,
                  running=lambda: reached[0]) as bar:
        reached[0] = 0.4  # two running, 0.2 each
        time.sleep(0.2)
        assert "1.4/4 realizations" in f.getvalue()
        reached[0] = 7.0  # more than is left: at most up to the last one
        time.sleep(0.2)
        assert bar._bar.n < 4
        reached[0] = 0.0
        bar.update(3)
    assert "4.0/4 realizations" in f.getvalue()


def test_a_worker_tells_how_far_its_realization_is(tmp_path, monkeypatch):
    """The progress file a realization's worker writes (the fraction of its steps, at most
    every PROGRESS_EVERY_S), and the sum the main process reads: fresh files only."""
    import os
    import time

    from granular_cli import spec_from_dict
    from granular_cli.checkpoint import PROGRESS_EVERY_S, PROGRESS_FRESH_S, StateStore
    from granular_cli.realization import run_realization

    assert (PROGRESS_EVERY_S, PROGRESS_FRESH_S) == (1.0, 30.0)
    store = StateStore(str(tmp_path), "h", 0.0, started=time.time())
    told = []
    state = store.realization(2)
    real = state.reached
    monkeypatch.setattr(state, "reached", lambda f: (told.append(f), real(f)))
    spec = spec_from_dict(small_spec(**{"integration.t_max": 50.0}))  # 500 steps
    run_realization(spec, 2, resumable=state)
    assert told[0] == 0.0 and told == sorted(told) and told[-1] < 1.0
    # the first look is written at once (0 of the steps); later ones within a second are not
    assert float(store.progress_path(2).read_text()) == 0.0
    store.progress_path(3).write_text("0.25")
    assert store.reached([2, 3]) == 0.25
    old = time.time() - PROGRESS_FRESH_S - 1
    os.utime(store.progress_path(3), (old, old))  # a stopped worker's
    assert store.reached([2, 3]) == 0.0 and store.reached([]) == 0.0


def test_progress_in_a_log_is_a_line_every_tenth_or_every_minute():
    """Off a terminal (a log, a batch job): no carriage return; a line at every tenth of the
    realizations (100 of them: at 10, 20, ...), and one a minute apart when they are slow,
    with done/total, the elapsed time and an estimate of what is left."""
    import io

    from granular_cli.backends import Progress

    f = io.StringIO()
    clock = [0.0]
    bar = Progress(100, 0, True, "p", file=f, terminal=False)
    bar._clock, bar._t0, bar._logged_t = (lambda: clock[0]), 0.0, 0.0
    for k in range(1, 26):
        clock[0] = 2.0 * k  # 2 s a realization
        bar.update(1)
    lines = f.getvalue().splitlines()
    assert "\r" not in f.getvalue()
    assert lines == ["p: 10/100 realizations, 20.0 s, about 3 min 0 s left",
                     "p: 20/100 realizations, 40.0 s, about 2 min 40 s left"]
    clock[0] = 50.0 + 61.0  # a minute with no realization, then one
    bar.update(1)
    assert f.getvalue().splitlines()[-1] == "p: 26/100 realizations, 1 min 51 s, about 5 min 15 s left"  # 111 / 26 x 74 s


# -- 4. the compute estimate of status: start-up, kernels, workers, observers, the run file -----

def test_effective_workers_are_the_free_cores(monkeypatch):
    import granular_cli.calibration as res
    monkeypatch.setattr(res.os, "cpu_count", lambda: 16)
    monkeypatch.setattr(res.os, "getloadavg", lambda: (1.0, 1.0, 1.0))  # only this process
    assert res.effective_workers(8) == 8 and res.effective_workers(32) == 16
    monkeypatch.setattr(res.os, "getloadavg", lambda: (7.5, 1.0, 1.0))  # 6.5 cores busy
    assert res.effective_workers(16) == 9.5
    monkeypatch.setattr(res.os, "cpu_count", lambda: 2)  # two cores, both busy elsewhere
    assert res.effective_workers(2) == 1.0


def test_calibration_adds_start_up_kernels_workers_observers_and_the_run_file(monkeypatch):
    import granular_cli.calibration as res
    from granular_cli import spec_from_dict
    monkeypatch.setattr(res, "_process_age", lambda: 100.0)
    monkeypatch.setattr(res, "effective_workers", lambda n: 1.0)
    spec = spec_from_dict(small_spec(**{"ensemble.realizations": 4}))
    c = res.calibrate(spec, 1, min_seconds=0.05)
    assert c.startup_s >= 100 and c.workers_s == 0
    two = res.calibrate(spec, 2, min_seconds=0.05)  # one effective core: two workers start
    assert two.workers_s >= 2 * 100  # one after the other, each an interpreter like this one
    assert "start-up" in c.line(1) and "run file" in c.line(1) and "observers" in c.line(1)


#: the compute estimate of status and the time the run then takes agree within this factor
ESTIMATE_FACTOR = 3.0


def test_the_compute_estimate_of_status_is_within_a_factor_3_of_the_run(tmp_path):
    """What status says a run will take against what it then takes, both as a user runs them
    (fresh processes, one worker, the kernels cached): the estimate is a model of start-up,
    kernels, steps, observers and the run file, not of its own sums."""
    import re
    import subprocess
    import time

    from test_checkpoints import GRANCHAIN

    spec = tmp_path / "s.yaml"
    spec.write_text(yaml.safe_dump(small_spec(**{
        "chain.N": 2000, "integration.t_max": 400.0, "ensemble.realizations": 4,
        "observe.profiles.times": [100.0, 400.0], "output.path": str(tmp_path / "r.nc")})))
    warm = subprocess.run([*GRANCHAIN, "run", str(spec), "-q", "-j", "1", "-o",
                           str(tmp_path / "warm.nc"), "--set", "ensemble.realizations=1"],
                          capture_output=True, text=True)  # the kernels in the cache
    assert warm.returncode == 0, warm.stderr
    status = subprocess.run([*GRANCHAIN, "status", str(spec), "-j", "1"], capture_output=True,
                            text=True)
    assert status.returncode == 0, status.stderr
    m = re.search(r"compute: about ([0-9.]+) (s|min)", status.stdout)
    assert m, status.stdout
    estimate = float(m.group(1)) * (60 if m.group(2) == "min" else 1)
    t0 = time.perf_counter()
    ran = subprocess.run([*GRANCHAIN, "run", str(spec), "-q", "-j", "1"], capture_output=True,
                         text=True)
    measured = time.perf_counter() - t0
    assert ran.returncode == 0, ran.stderr
    assert 1 / ESTIMATE_FACTOR <= estimate / measured <= ESTIMATE_FACTOR, (estimate, measured)


def test_observers_scale_with_the_samples_and_the_blow_up_checks(monkeypatch):
    """observers_s counts each sample and each check every BLOWUP_CHECK_STEPS steps: ten times
    the samples per decade cost more."""
    import granular_cli.calibration as res
    from granular_cli import spec_from_dict
    few = res.calibrate(spec_from_dict(small_spec(**{"output.points_per_decade": 2})), 1,
                        min_seconds=0.05)
    many = res.calibrate(spec_from_dict(small_spec(**{"output.points_per_decade": 200,
                                                      "observe.profiles.times": [10.0, 20.0]})),
                         1, min_seconds=0.05)
    assert many.observers_s > few.observers_s > 0


def test_cold_cache_says_the_kernels_were_compiled(monkeypatch):
    import granular_cli._numba_cache as nc
    import granular_cli.calibration as res
    from granular_cli import spec_from_dict
    monkeypatch.setattr(nc, "cache_is_cold", lambda: True)
    c = res.calibrate(spec_from_dict(small_spec()), 1, min_seconds=0.05)
    assert c.compiled and "compiling the kernels" in c.line(1)
    monkeypatch.setattr(nc, "cache_is_cold", lambda: False)
    c = res.calibrate(spec_from_dict(small_spec()), 1, min_seconds=0.05)
    assert not c.compiled and "loading the kernels" in c.line(1)


def test_process_age_is_the_time_since_this_process_started():
    import time

    from granular_cli.calibration import _process_age
    a = _process_age()
    time.sleep(0.2)
    assert 0 < a < 3600 and _process_age() - a == pytest.approx(0.2, abs=0.05)


def test_status_says_in_python_what_the_cli_prints(tmp_path):
    """granchain status only prints granular_cli.status_report's lines: the same text, the
    warnings on stderr."""
    import granular_cli as gc

    f = tmp_path / "s.yaml"
    f.write_text("model: harmonic\nchain: {N: 100}\nexcitation: {kind: momentum, amplitude: 0.01}\n"
                 "ensemble: {realizations: 2}\nintegration: {dt: 0.1, t_max: 400}\n"
                 f"output: {{path: {tmp_path / 'r.nc'}}}\n")
    lines = gc.status_report(gc.load_plan(str(f)), n_jobs=1, calibrate=False)
    res = CliRunner().invoke(main, ["status", str(f), "-j", "1", "--no-calibrate"])
    assert res.exit_code == 0
    assert res.stdout.splitlines() == [t for t, warn in lines if not warn]
    assert res.stderr.splitlines() == [t for t, warn in lines if warn]
    assert lines[0][0].endswith("0/2      pending") and any(w for _, w in lines)  # walls


def test_the_cost_model_by_hand():
    """calibration.predict, the model apart from the timing: one worker, the whole chain every
    step (window off), N = 200 beads x 500 steps x 3 realizations at 1e7 bead-steps/s = 0.03 s;
    start-up = age + imports + xarray + screening; the kernels' load; observers 0.01 s a
    realization; the assembly from its constants and the parts' bytes."""
    from granular_cli import spec_from_dict
    from granular_cli.estimates import calibration as cal
    from granular_cli.estimates.resources import estimate

    spec = spec_from_dict(small_spec(**{"integration.window": False}))  # N 200, t 50, dt 0.1
    t = cal.Timings(age_s=0.5, import_s=1.0, xarray_s=0.25, joblib_s=0.0, screening_s=0.125,
                    kernels_s=2.0, cold=False, rate=1e7, steps=100, beads=200,
                    observers_per_realization_s=0.01)
    c = cal.predict(spec, t, 1)
    assembly = cal.ASSEMBLY_BASE_S + estimate(spec, 1).parts_bytes / cal.ASSEMBLY_BYTES_PER_S
    assert c.bead_steps == 200 * 500 * 3 and not c.windowed
    assert c.startup_s == 0.5 + 1.0 + 0.25 + 0.125
    assert c.steps_s == pytest.approx(0.03) and c.observers_s == pytest.approx(0.03)
    assert c.seconds == pytest.approx(1.875 + 2.0 + 0.03 + 0.03 + assembly)
    import dataclasses

    cold = cal.predict(spec, dataclasses.replace(t, cold=True), 1)
    assert cold.seconds == pytest.approx(c.seconds - 2.0 + 1.0)  # the run loads from the cache


def test_the_cost_model_of_the_window_by_hand():
    """predict with the window on: the beads integrated at step k are min(N, a k dt + b), the
    window's two fronts at WINDOW_SPEED_FACTOR = 1.4 times the sound speed and b = 200 beads at
    the start; summed here step by step, against the model's closed form."""
    import dataclasses

    from granular_cli import spec_from_dict
    from granular_cli.estimates import calibration as cal
    from granular_cli.estimates.forecast import WINDOW_SPEED_FACTOR, sound_speed

    assert WINDOW_SPEED_FACTOR == 1.4
    spec = spec_from_dict(small_spec(**{"chain.N": 2000, "integration.t_max": 5000.0}))
    t = cal.Timings(age_s=0.0, import_s=0.0, xarray_s=0.0, joblib_s=0.0, screening_s=0.0,
                    kernels_s=0.0, cold=False, rate=1e8, steps=100, beads=2000,
                    observers_per_realization_s=0.0)
    c = cal.predict(spec, t, 1)
    a, b, dt, N = 2 * 1.4 * sound_speed(spec), 200.0, 0.1, 2000
    k = np.arange(1, spec.integration.n_steps + 1)
    by_step = np.minimum(N, a * k * dt + b).sum()
    assert np.any(a * k * dt + b > N) and np.any(a * k * dt + b < N)  # both regimes
    assert c.windowed and c.bead_steps == pytest.approx(3 * by_step, rel=1e-9)
    off = cal.predict(spec_from_dict(small_spec(**{"chain.N": 2000, "integration.t_max": 5000.0,
                                                   "integration.window": False})), t, 1)
    assert off.bead_steps == 3 * N * spec.integration.n_steps


def test_status_estimates_the_first_pending_point_of_a_sweep_only(tmp_path):
    import granular_cli as gc

    f = tmp_path / "sweep.yaml"
    f.write_text(yaml.safe_dump({**small_spec(), "output": {"path": str(tmp_path / "sw")},
                                 "sweep": {"excitation.amplitude": [0.5, 1.0, 2.0]}}))
    lines = [t for t, _ in gc.status_report(gc.load_plan(str(f)), n_jobs=1, calibrate=False)]
    heads = [t for t in lines if t.startswith("estimate (")]
    assert len(heads) == 1 and "first pending point" in heads[0] and "0.5" in heads[0]
    assert sum(1 for t in lines if "0/3" in t) == 3


def test_status_of_a_sweep_gives_each_points_estimate_and_the_total(tmp_path, monkeypatch):
    """Each pending point in a line (memory, disk, compute from the cost model of one timed run
    per law and method: measured twice for a sweep over amplitudes and two laws) and the
    total of disk and compute, the points one after another."""
    import re

    import granular_cli as gc
    from granular_cli.estimates import calibration as cal

    measured = []
    t = cal.Timings(age_s=0.0, import_s=0.0, xarray_s=0.0, joblib_s=0.0, screening_s=0.0,
                    kernels_s=1.0, cold=False, rate=1e6, steps=100, beads=200,
                    observers_per_realization_s=0.0)

    def fake(spec, n_jobs=1, *a):
        measured.append((spec.model, spec.excitation.amplitude))
        return t, spec

    monkeypatch.setattr(cal, "measure", fake)
    f = tmp_path / "sweep.yaml"
    f.write_text(yaml.safe_dump({**small_spec(), "output": {"path": str(tmp_path / "sw")},
                                 "sweep": {"excitation.amplitude": [0.5, 2.0],
                                           "model": ["hertz", "harmonic"]}}))
    plan = gc.load_plan(str(f))
    lines = [x for x, _ in gc.status_report(plan, n_jobs=1, calibrate=True)]
    k = lines.index("estimate of each pending point (compute: the cost model of one timed run "
                    "per point but its amplitude):")
    points, total = lines[k + 1:k + 5], lines[k + 5]
    assert [p.split(":")[0].strip() for p in points] == [pt.name for pt in plan.points]
    assert sorted(m for m, _ in measured) == ["harmonic", "hertz"]  # one timed run per law
    want = sum(cal.predict(pt.spec, t, 1).seconds for pt in plan.points)
    assert total.startswith("  total (4 points, one after another): disk ")
    assert total.endswith(f"compute about {cal._fmt_time(want)}")
    assert all(re.search(r"memory .+, disk .+, compute about ", p) for p in points)
    measured.clear()  # chain.N changes the observers' cost: each N is timed
    f.write_text(yaml.safe_dump({**small_spec(), "output": {"path": str(tmp_path / "sn")},
                                 "sweep": {"chain.N": [100, 200]}}))
    gc.status_report(gc.load_plan(str(f)), n_jobs=1, calibrate=True)
    assert len(measured) == 2
