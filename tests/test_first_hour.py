"""A new user's first hour: start-up imports, CF units, the figures' layout and
labels, sweep folders in analyze and plot, one-line messages for the common mistakes, and a
README and docs that match the commands and stand on their own."""

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
import yaml
from click.testing import CliRunner

from conftest import small_spec
from granular_cli.cli import main

ROOT = Path(__file__).resolve().parent.parent
HEAVY = ("numba", "xarray", "statsmodels", "matplotlib")


def one_line_error(res, needle, code=2):
    assert res.exit_code == code, res.output
    assert "Traceback" not in res.output
    lines = [ln for ln in res.output.strip().splitlines() if ln.strip()]
    assert len(lines) == 1, res.output
    assert lines[0].startswith("error: ") and needle in lines[0], lines[0]


# -- start-up ---------------------------------------------------------------------------------

@pytest.mark.parametrize("args", [["--help"], ["--version"], ["run", "--help"], [],
                                  ["status", "configs/quickstart.yaml", "--no-calibrate",
                                   "-o", "/nonexistent-dir/q.nc"]])
def test_cli_help_and_version_import_no_numba_xarray_statsmodels_matplotlib(args):
    code = ("import sys\nfrom granular_cli.cli import main\n"
            f"try:\n    main({args!r})\nexcept SystemExit:\n    pass\n"
            f"print('LOADED', [m for m in {HEAVY!r} if m in sys.modules])")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         cwd=ROOT, check=True).stdout
    assert "LOADED []" in out, out


def test_package_import_is_lazy_and_its_names_load_on_first_use():
    code = ("import sys, granular_cli as gc\n"
            f"print('BEFORE', [m for m in {HEAVY!r} if m in sys.modules])\n"
            "print('RUN', callable(gc.run), sorted(gc.METHODS)[0])\n"
            "try:\n    gc.no_such_name\nexcept AttributeError:\n    print('ATTRIBUTE ERROR')\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         cwd=ROOT, check=True).stdout
    assert "BEFORE []" in out and "RUN True ABA2" in out and "ATTRIBUTE ERROR" in out, out


def test_kernel_modules_imported_directly_still_cache_under_the_source_hash(tmp_path):
    """However a kernel module is imported, its numba cache is the hash folder of
    _numba_cache.py, and numba's own setting is left as it was."""
    code = ("import granular_cli.forces as f\n"
            "from granular_cli._numba_cache import cache_root, kernel_source_hash\n"
            "from numba.core import config\n"
            "print('UNDER', f.kick._cache._cache_path.startswith("
            "str(cache_root() / kernel_source_hash())))\n"
            "print('RESTORED', repr(config.CACHE_DIR))\n")
    env = dict(os.environ, GRANCHAIN_CACHE_DIR=str(tmp_path))
    env.pop("NUMBA_CACHE_DIR", None)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         cwd=ROOT, env=env, check=True).stdout
    assert "UNDER True" in out and "RESTORED ''" in out, out


def test_a_cache_without_compiled_kernels_is_cold(tmp_path):
    """A fresh cache folder is cold; once a kernel has been compiled into it, it is warm."""
    code = ("from granular_cli._numba_cache import cache_is_cold\n"
            "print('BEFORE', cache_is_cold())\n"
            "from granular_cli import forces\n"
            "import numpy as np\n"
            "u = np.zeros(5); out = np.zeros(5); z = np.ones(5)\n"
            "forces._contact_forces(0, u, z, z, z, z, z, out)\n"
            "print('AFTER', cache_is_cold())\n")
    env = dict(os.environ, GRANCHAIN_CACHE_DIR=str(tmp_path))
    env.pop("NUMBA_CACHE_DIR", None)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         cwd=ROOT, env=env, check=True).stdout
    assert "BEFORE True" in out and "AFTER False" in out, out


def test_first_run_with_a_cold_cache_says_it_compiles(tmp_path, monkeypatch):
    import granular_cli._numba_cache as nc
    import granular_cli.cli as cli

    spec = tmp_path / "s.yaml"
    spec.write_text(yaml.safe_dump(small_spec(**{"ensemble.realizations": 1})))
    monkeypatch.setattr(cli, "_stderr_is_terminal", lambda: True)
    monkeypatch.setattr(nc, "cache_is_cold", lambda: True)
    res = CliRunner().invoke(main, ["run", str(spec), "-o", str(tmp_path / "a.nc"), "-j", "1"])
    assert res.exit_code == 0, res.output
    assert "compiling kernels (once per install)" in res.output
    monkeypatch.setattr(nc, "cache_is_cold", lambda: False)
    res = CliRunner().invoke(main, ["run", str(spec), "-o", str(tmp_path / "b.nc"), "-j", "1"])
    assert res.exit_code == 0 and "compiling" not in res.output


# -- a small analyzed sweep shared by the tests below -------------------------------------------

SWEEP = dict(small_spec(**{"ensemble.realizations": 4, "integration.method": "ABA864",
                           "observe": {"profiles": {"times": [25.0, 50.0]},
                                       "gaps": {"half_width": 5, "interval": 10.0},
                                       "spacetime": {"half_width": 20, "interval": 10.0},
                                       "velocities": {"times": [20.0, 40.0]},
                                       "lyapunov": {"initial": "random"},
                                       "dvd": {"times": [10.0, 25.0, 50.0]}}}),
             sweep={"excitation.amplitude": [10, 1], "chain.alpha": [1.5, 2.0]})
POINTS = ["amplitude=1_alpha=1.5", "amplitude=1_alpha=2", "amplitude=10_alpha=1.5",
          "amplitude=10_alpha=2"]  # numeric order


@pytest.fixture(scope="module")
def sweep(tmp_path_factory):
    d = tmp_path_factory.mktemp("sweep")
    spec = d / "sweep.yaml"
    spec.write_text(yaml.safe_dump(SWEEP, sort_keys=False))
    folder = d / "out"
    r = CliRunner()
    res = r.invoke(main, ["run", str(spec), "-o", str(folder), "-q", "-j", "1"])
    assert res.exit_code == 0, res.output
    res = r.invoke(main, ["analyze", str(folder), "--bootstrap", "10"])
    assert res.exit_code == 0, res.output
    return spec, folder, res.output


def analyses(folder):
    return [xr.load_dataset(folder / f"{p}_analysis.nc") for p in POINTS]


def test_analyze_lists_sweep_points_in_numeric_order(sweep):
    _, folder, out = sweep
    wrote = re.findall(r"wrote \S*/(amplitude=[^/]*?)_analysis\.nc", out)
    assert wrote == POINTS


def test_natural_sort_compares_numbers_as_numbers():
    from granular_cli.sweep import natural_key

    names = ["amplitude=10_alpha=2.nc", "amplitude=1_alpha=2.nc", "amplitude=0.1_alpha=2.nc",
             "amplitude=1e-05_alpha=2.nc", "amplitude=1_alpha=1.5.nc", "amplitude=-1_alpha=2.nc"]
    assert sorted(names, key=natural_key) == [
        "amplitude=-1_alpha=2.nc", "amplitude=1e-05_alpha=2.nc", "amplitude=0.1_alpha=2.nc",
        "amplitude=1_alpha=1.5.nc", "amplitude=1_alpha=2.nc", "amplitude=10_alpha=2.nc"]


# -- CF units ---------------------------------------------------------------------------------

def test_every_units_attribute_of_run_and_analysis_files_is_a_udunits_string(sweep):
    cf_units = pytest.importorskip("cf_units", reason="cf-units (UDUNITS-2) is not installed")
    _, folder, _ = sweep
    for path in (folder / f"{POINTS[0]}.nc", folder / f"{POINTS[0]}_analysis.nc"):
        with xr.open_dataset(path) as ds:
            names = list(ds.data_vars) + list(ds.coords)
            assert len(names) > 10
            for v in names:
                u = ds[v].attrs.get("units")
                assert u, f"{path.name}: {v} has no units"
                cf_units.Unit(u)  # raises ValueError for a string UDUNITS cannot parse


def test_units_are_plain_and_the_words_are_in_long_name(sweep):
    _, folder, _ = sweep
    with xr.open_dataset(folder / f"{POINTS[0]}.nc") as ds:
        assert ds["m2"].attrs["units"] == "1" and "sites^2" in ds["m2"].attrs["long_name"]
        assert ds["time"].attrs["units"] == "1"
        assert "normalized time" in ds["time"].attrs["long_name"]
        assert ds["energy"].attrs["units"] == "1"
        assert "energy_unit_J" in ds["energy"].attrs["long_name"]
    with xr.open_dataset(folder / f"{POINTS[0]}_analysis.nc") as a:
        assert a["participation_star"].attrs["units"] == "1"
        assert "sites" in a["participation_star"].attrs["long_name"]
        for v in list(a.data_vars) + list(a.coords):
            assert "(" not in a[v].attrs["units"], v


# -- figures ----------------------------------------------------------------------------------

def _draw(kind, items):
    from granular_cli.plots import KINDS

    fig = KINDS[kind](items)
    fig.canvas.draw()
    return fig


@pytest.mark.parametrize("kind", ["pstar", "participation", "center", "m2", "beta", "profile",
                                  "lyapunov", "amplitude", "gaps", "spacetime", "velocity",
                                  "dvd"])
def test_figures_keep_tick_labels_and_axis_labels_inside(sweep, kind):
    from matplotlib.layout_engine import ConstrainedLayoutEngine

    fig = _draw(kind, analyses(sweep[1]))
    assert isinstance(fig.get_layout_engine(), ConstrainedLayoutEngine), kind
    r = fig.canvas.get_renderer()
    W, H = fig.bbox.width, fig.bbox.height
    for leg in fig.legends:  # legends, titles and text of at least 9 pt inside too
        b = leg.get_window_extent(r)
        assert b.x0 >= -0.5 and b.x1 <= W + 0.5 and b.y0 >= -0.5 and b.y1 <= H + 0.5, kind
    sizes = [t.get_fontsize() for t in fig.findobj(lambda o: hasattr(o, "get_fontsize"))
             if t.get_visible() and t.get_text()]
    assert min(sizes) >= 9, (kind, min(sizes))
    for ax in fig.axes:
        texts = [ax.yaxis.label, ax.xaxis.label] + [ax.title] * bool(ax.get_title())
        if ax.get_legend() is not None:
            texts.append(ax.get_legend())
        to_axes = ax.transScale + ax.transLimits  # data -> axes fraction (log axes included)
        for axis, k in ((ax.xaxis, 0), (ax.yaxis, 1)):  # the tick labels inside the view
            texts += [t for t in axis.get_ticklabels(which="both")
                      if t.get_visible() and t.get_text() and -1e-6 <= to_axes.transform(
                          (t.get_position()[k],) * 2)[k] <= 1 + 1e-6]
        for t in texts:
            b = t.get_window_extent(r)
            assert b.x0 >= -0.5 and b.x1 <= W + 0.5 and b.y0 >= -0.5 and b.y1 <= H + 0.5, \
                (kind, getattr(t, "get_text", lambda: "a legend")(), b, W, H)
    import matplotlib.pyplot as plt

    plt.close(fig)


def test_pstar_draws_one_line_per_amplitude_with_a_legend(sweep):
    fig = _draw("pstar", analyses(sweep[1]))
    ax = fig.axes[0]
    (legend,) = fig.legends  # below the axes, off the data
    assert [t.get_text() for t in legend.get_texts()] == ["amplitude=1", "amplitude=10"]
    assert "set apart" in legend.get_title().get_text()
    lines = [c.lines[0] for c in ax.containers]  # the data line of each errorbar
    assert len(lines) == 2
    # set apart sideways by 6 % of the alpha spacing 0.5 each (0.03), centred on the alphas,
    # each with a marker of its own: two amplitudes of equal <P>* stay visible
    for ln, shift in zip(lines, (-0.015, 0.015)):
        np.testing.assert_allclose(ln.get_xdata(), [1.5 + shift, 2.0 + shift], rtol=1e-12)
    assert lines[0].get_marker() != lines[1].get_marker()
    assert [t.get_text() for t in ax.get_xticklabels()] == ["1.5", "2"]  # ticks stay put


def test_pstar_of_one_amplitude_is_one_line_without_a_legend(sweep):
    items = [a for a in analyses(sweep[1]) if float(a.attrs["amplitude"]) == 1.0]
    ax = _draw("pstar", items).axes[0]
    assert ax.get_legend() is None
    assert len(ax.containers) == 1


@pytest.mark.parametrize("kind", ["profile", "gaps", "spacetime", "velocity", "center", "dvd"])
def test_positions_are_labelled_from_the_excited_bead_n0(sweep, kind):
    fig = _draw(kind, analyses(sweep[1])[:1])
    labels = " ".join(ax.get_xlabel() + " " + ax.get_ylabel() for ax in fig.axes)
    assert "N/2" not in labels
    assert "n_0" in labels


def test_plot_takes_an_analyzed_sweep_folder(sweep, tmp_path):
    _, folder, _ = sweep
    out = tmp_path / "beta.png"
    res = CliRunner().invoke(main, ["plot", str(folder), "-k", "beta", "-o", str(out)])
    assert res.exit_code == 0, res.output
    assert out.stat().st_size > 0


def test_plot_of_a_folder_without_analyses_says_to_analyze_it(tmp_path):
    (tmp_path / "run.nc").write_bytes(b"x")
    res = CliRunner().invoke(main, ["plot", str(tmp_path), "-k", "beta", "-o",
                                    str(tmp_path / "b.png")])
    one_line_error(res, "granchain analyze")


# -- one-line messages for the common mistakes ------------------------------------------------

def test_status_of_a_run_file_says_status_wants_the_spec(sweep):
    _, folder, _ = sweep
    for cmd in ("status", "run"):
        res = CliRunner().invoke(main, [cmd, str(folder / f"{POINTS[0]}.nc")])
        one_line_error(res, "not a YAML spec")


def test_a_foreign_and_a_broken_file_in_a_sweep_folder_are_reported_and_the_rest_analyzed(
        sweep, tmp_path):
    _, folder, _ = sweep
    d = tmp_path / "mixed"
    d.mkdir()
    for p in POINTS[:2]:
        shutil.copy(folder / f"{p}.nc", d)
    (d / "broken.nc").write_bytes(b"not a netCDF file")
    xr.Dataset({"x": ("i", np.arange(3.0))}).to_netcdf(d / "foreign.nc")
    res = CliRunner().invoke(main, ["analyze", str(d), "--bootstrap", "0", "-q"])
    assert res.exit_code == 2, res.output
    assert "Traceback" not in res.output
    errors = [ln for ln in res.output.splitlines() if ln.startswith("error: ")]
    assert len(errors) == 2, res.output
    assert "broken.nc" in errors[0] and "foreign.nc" in errors[1]
    for p in POINTS[:2]:
        assert (d / f"{p}_analysis.nc").exists()
    assert not (d / "broken_analysis.nc").exists() and not (d / "foreign_analysis.nc").exists()


def test_a_broken_file_named_on_the_command_line_stops_before_anything_is_written(
        sweep, tmp_path):
    _, folder, _ = sweep
    good = tmp_path / "good.nc"
    shutil.copy(folder / f"{POINTS[0]}.nc", good)
    bad = tmp_path / "bad.nc"
    bad.write_bytes(b"junk")
    res = CliRunner().invoke(main, ["analyze", str(good), str(bad), "--bootstrap", "0"])
    one_line_error(res, "bad.nc")
    assert not (tmp_path / "good_analysis.nc").exists()


def test_one_realization_is_singular(tmp_path):
    spec = tmp_path / "s.yaml"
    spec.write_text(yaml.safe_dump(small_spec(**{"ensemble.realizations": 1})))
    out = tmp_path / "one.nc"
    r = CliRunner()
    res = r.invoke(main, ["run", str(spec), "-o", str(out), "-j", "1"])
    assert res.exit_code == 0, res.output
    assert ": 1 realization in " in res.output and "1 realizations" not in res.output
    res = r.invoke(main, ["analyze", str(out), "--bootstrap", "0"])
    assert res.exit_code == 0, res.output
    assert "(from 1 realization)" in res.output and "1 realizations" not in res.output


def test_bare_granchain_prints_usage_without_error():
    res = CliRunner().invoke(main, [])
    assert res.exit_code == 0, res.output
    assert "Usage:" in res.output and "error" not in res.output.lower()


def test_a_sweep_written_to_a_nc_file_names_where_the_file_name_came_from(tmp_path):
    spec = tmp_path / "sweep.yaml"
    spec.write_text(yaml.safe_dump(SWEEP, sort_keys=False))
    one_line_error(CliRunner().invoke(main, ["run", str(spec), "-o", str(tmp_path / "x.nc")]),
                   "-o: a sweep writes a folder")
    d = dict(SWEEP, output={"path": str(tmp_path / "y.nc")})
    spec.write_text(yaml.safe_dump(d, sort_keys=False))
    one_line_error(CliRunner().invoke(main, ["run", str(spec)]),
                   "output.path: a sweep writes a folder")


def test_force_reruns_and_overwrites_an_output_of_the_same_spec(tmp_path):
    spec = tmp_path / "s.yaml"
    spec.write_text(yaml.safe_dump(small_spec(**{"ensemble.realizations": 1})))
    out = tmp_path / "r.nc"
    r = CliRunner()
    assert r.invoke(main, ["run", str(spec), "-o", str(out), "-j", "1"]).exit_code == 0
    with xr.open_dataset(out) as ds:
        first = ds.attrs["creation_time"], out.stat().st_mtime_ns
    res = r.invoke(main, ["run", str(spec), "-o", str(out), "-j", "1"])
    assert "already complete" in res.output and out.stat().st_mtime_ns == first[1]
    res = r.invoke(main, ["run", str(spec), "-o", str(out), "-j", "1", "--force"])
    assert res.exit_code == 0 and f"wrote {out}" in res.output, res.output
    assert out.stat().st_mtime_ns != first[1]


def test_energy_tolerance_exceeded_is_written_only_with_a_tolerance(tmp_path):
    from granular_cli import run, spec_from_dict

    plain = run(spec_from_dict(small_spec(**{"ensemble.realizations": 1})),
                output=tmp_path / "a.nc", n_jobs=1, progress=False)
    tol = run(spec_from_dict(small_spec(**{"ensemble.realizations": 1,
                                           "integration.energy_tolerance": 0.5})),
              output=tmp_path / "b.nc", n_jobs=1, progress=False)
    with xr.open_dataset(plain.path) as a, xr.open_dataset(tol.path) as b:
        assert "energy_tolerance_exceeded" not in a
        assert "energy_tolerance_exceeded" in b


# -- the user guide and the docs --------------------------------------------------------------

GUIDE = (ROOT / "docs" / "USER_GUIDE.md").read_text()


def test_user_guide_output_table_lists_every_run_variable():
    from granular_cli.store import VARIABLES

    start = GUIDE.index("## Output")
    table = GUIDE[start:GUIDE.index("\n## ", start + 5)]
    listed = set(re.findall(r"^\| `(\w+)` \|", table, re.M))
    assert set(VARIABLES) <= listed, set(VARIABLES) - listed


def test_user_guide_mentions_every_option_of_every_command():
    import click

    for name, cmd in main.commands.items():
        for p in cmd.params:
            if isinstance(p, click.Option):
                longest = max(p.opts, key=len)
                assert longest in GUIDE or any(o in GUIDE for o in p.opts), (name, p.opts)
    for opt in ("--set", "--seed", "--eta-min", "--eta-max-fraction"):
        assert opt in GUIDE


def test_user_guide_describes_force_as_rerun_and_overwrite():
    s = " ".join(GUIDE.split())
    sentence = s[s.index("`--force`:"):].split(". ")[0]
    assert "again" in sentence and "overwrit" in sentence and "left alone" not in sentence


def _project_files():
    out = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True)
    if out.returncode != 0:
        pytest.skip("not a git checkout")
    return [ROOT / f for f in out.stdout.splitlines()
            if (ROOT / f).suffix in (".py", ".md", ".yaml", ".toml", ".sh", ".txt", ".csv")]


def test_nothing_refers_to_files_outside_the_project():
    spec, shared = "S" + "PEC", "shared" + "/"  # apart: grep finds no reference here
    bad = re.compile(rf"{spec} ?§|{spec}\.md|\.\./{shared}|{shared}paper")
    hits = [f"{f.relative_to(ROOT)}:{i + 1}" for f in _project_files()
            for i, line in enumerate(f.read_text(errors="replace").splitlines())
            if bad.search(line)]
    assert not hits, hits


def test_model_md_has_every_section_the_project_points_to():
    model = (ROOT / "docs" / "MODEL.md").read_text()
    sections = set(re.findall(r"^## (\d+)\.", model, re.M))
    refs = set()
    for f in _project_files():
        refs |= set(re.findall(r"MODEL\.md §(\d+)", f.read_text(errors="replace")))
    assert refs, "nothing points to docs/MODEL.md"
    assert refs <= sections, refs - sections
    assert "arXiv:1509.03551" in model


def test_amplitude_draws_one_line_per_other_parameter_not_per_dt(sweep):
    """The sweep (amplitude 1, 10 x alpha 1.5, 2): two lines of beta against the amplitude, at
    x = 1 and 10; a different integration.dt at one point (a zip sweep's dt per amplitude) or
    ensemble size does not split its line."""
    import yaml

    items = analyses(sweep[1])
    spec = yaml.safe_load(items[0].attrs["spec"])
    spec["integration"]["dt"] = spec["integration"]["dt"] / 2
    spec["ensemble"]["realizations"] = 3
    items[0].attrs["spec"] = yaml.safe_dump(spec)
    fig = _draw("amplitude", items)
    ax = fig.axes[0]
    lines = [ln for ln in ax.lines if ln.get_marker() == "o"]
    assert len(lines) == 2
    for ln in lines:
        assert list(ln.get_xdata()) == [1.0, 10.0]
    assert sorted(t.get_text() for t in ax.get_legend().get_texts()
                  if t.get_text().startswith("alpha")) == ["alpha=1.5", "alpha=2"]
    assert len(fig.axes) == 2 + all("gap_ever_near" in a.attrs for a in items)
