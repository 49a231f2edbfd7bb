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
    r = RunResult(Path("r.nc"), "written", 20, 1.0, 1e-3, 0.1, exceeded=tuple(range(16)),
                  tolerance=1e-4, reached_wall=tuple(range(4, 20)), retried=tuple(range(16)))
    s = r.summary()
    assert s.count(", ... and 6 more]") == 3 and "12, 13, ... and 6 more]" in s, s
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
