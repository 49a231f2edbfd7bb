"""granchain plot: print size and resolution, what each line and band of a figure is, data drawn
at their stored values, axes cut to the data, and the one value formatter of point names and
legends.  The analysis Datasets here are written by hand: every number a test checks is in it."""

import struct
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
import yaml
from click.testing import CliRunner

from granular_cli.cli import main
from granular_cli.plots import KINDS, MIN_FONT_PT, PlotError, parse_size, plot

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    import matplotlib.pyplot as plt

    plt.close("all")


def png_pixels(path) -> tuple[int, int]:
    """(width, height) from a PNG's IHDR chunk."""
    head = Path(path).read_bytes()[:24]
    assert head[:8] == b"\x89PNG\r\n\x1a\n" and head[12:16] == b"IHDR"
    return struct.unpack(">II", head[16:24])


def beta_analysis(confidence=0.95, label="Hertz α=2 u=1"):
    t = 10.0 ** np.linspace(0, 2, 21)
    beta = np.linspace(2.0, 0.6, 21)
    return xr.Dataset(
        {"beta": ("beta_time", beta), "beta_ci_low": ("beta_time", beta - 0.1),
         "beta_ci_high": ("beta_time", beta + 0.1),
         "log10_m2_mean": ("time", np.linspace(0, 3, 5))},
        coords={"beta_time": t, "time": np.array([1.0, 3, 10, 30, 100])},
        attrs={"label": label, "beta_end_points": 3, "bootstrap_confidence": confidence})


def texts(fig):
    return [t.get_text() for leg in [*fig.legends, *(ax.get_legend() for ax in fig.axes)]
            if leg is not None for t in leg.get_texts()]


# -- 1. size and dpi ------------------------------------------------------------------------

def test_written_png_is_size_times_dpi_pixels(tmp_path):
    out = plot([beta_analysis()], "beta", tmp_path / "a.png", dpi=100, size="6.4x4.8")
    assert png_pixels(out) == (640, 480)
    out = plot([beta_analysis()], "beta", tmp_path / "b.png", size=(4, 2.5))  # default 300 dpi
    assert png_pixels(out) == (1200, 750)
    out = plot([beta_analysis()], "beta", tmp_path / "c.png", dpi=50)  # the kind's 6.4 x 4.8
    assert png_pixels(out) == (320, 240)


def test_text_is_at_least_nine_points_at_the_default_size():
    fig = KINDS["beta"]([beta_analysis()])
    fig.canvas.draw()
    sizes = [t.get_fontsize() for t in fig.findobj(lambda o: hasattr(o, "get_text")
                                                  and hasattr(o, "get_fontsize"))
             if t.get_text()]
    assert MIN_FONT_PT == 9 and sizes and min(sizes) >= 9


@pytest.mark.parametrize("bad", ["6.4", "6.4by4.8", "6.4x4.8x2", "ax3", "0x4", "6.4x0.5",
                                 "60x4", "-6x4", "nanx4", ""])
def test_a_bad_size_is_one_line_naming_what_is_allowed(tmp_path, bad):
    res = CliRunner().invoke(main, ["plot", str(tmp_path / "none.nc"), "-k", "beta", "-o",
                                    str(tmp_path / "f.png"), "--size", bad])
    assert res.exit_code == 2, res.output
    lines = res.output.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: size "), res.output
    assert "WIDTHxHEIGHT in inches" in lines[0] and "1 to 50" in lines[0], lines[0]


@pytest.mark.parametrize("bad", ["0", "10", "5000"])
def test_a_bad_dpi_is_one_line(tmp_path, bad):
    res = CliRunner().invoke(main, ["plot", str(tmp_path / "none.nc"), "-k", "beta", "-o",
                                    str(tmp_path / "f.png"), "--dpi", bad])
    assert res.exit_code == 2, res.output
    lines = res.output.strip().splitlines()
    assert len(lines) == 1 and "dpi" in lines[0] and "20 to 2400" in lines[0], res.output


def test_size_parses_width_by_height_in_inches():
    assert parse_size("6.4x4.8") == (6.4, 4.8)
    assert parse_size(" 3X2 ") == (3.0, 2.0)
    assert parse_size((5, 1)) == (5.0, 1.0)
    with pytest.raises(PlotError):
        parse_size((5,))


def test_a_figure_beyond_the_raster_limit_is_refused_before_writing(tmp_path):
    with pytest.raises(PlotError, match="65535"):
        plot([beta_analysis()], "beta", tmp_path / "big.png", dpi=2400, size="30x4")
    assert not (tmp_path / "big.png").exists()


# -- 2. beta: what its lines and band are ----------------------------------------------------

def test_beta_reference_lines_and_band_say_what_they_are():
    fig = KINDS["beta"]([beta_analysis(confidence=0.9)])
    ax = fig.axes[0]
    refs = {float(ln.get_ydata()[0]): ln.get_label() for ln in ax.lines
            if len(set(ln.get_ydata())) == 1}
    meaning = {y: lab.split(": ")[1].split(" (")[0] for y, lab in refs.items()}
    assert meaning == {0.5: "sub-diffusive", 1.0: "diffusive", 1.5: "super-diffusive",
                       2.0: "ballistic"}
    assert "linear chain, displacement" in refs[0.5] and "linear chain, momentum" in refs[1.5]
    legend = texts(fig)
    for lab in refs.values():
        assert legend.count(lab) == 1
    assert "90% bootstrap band over realizations" in legend
    assert any("one-sided" in t for t in legend)


# -- 3. velocity: fronts at their stored values ----------------------------------------------

def velocity_analysis():
    """Three snapshots of 61 beads: the core (bead n0) at 0.5, 0.4, 0.3, a bead at -5 at -0.01,
    the leading pulse one bead at n_f = 12, 18, 27 with |u-dot| = 0.060, 0.047, 0.028."""
    off = np.arange(-30, 31)
    vmax, nf, amp = [0.5, 0.4, 0.3], [12, 18, 27], [0.060, 0.047, 0.028]
    v = np.zeros((1, 3, off.size))
    for j in range(3):
        v[0, j, off == 0] = vmax[j]
        v[0, j, off == -5] = -0.01
        v[0, j, off == nf[j]] = amp[j]
    a = xr.Dataset(
        {"velocity_normalized": (("velocity_realization", "velocity_time", "offset"),
                                 v / np.array(vmax)[None, :, None]),
         "front_position": (("velocity_realization", "velocity_time"), np.array([nf], float)),
         "front_amplitude": (("velocity_realization", "velocity_time"), np.array([amp])),
         "gamma": ("velocity_realization", [np.nan])},
        coords={"velocity_realization": [0], "velocity_time": [10.0, 20.0, 40.0],
                "offset": off},
        attrs={"label": "Hertz α=2 u=0.01"})
    return a, v[0]


def test_velocity_fronts_are_drawn_at_their_stored_values_on_the_curves_axis():
    from granular_cli.analysis import fronts

    a, v = velocity_analysis()
    stored = fronts(v[None], 30)  # the analysis finds the hand-placed fronts
    np.testing.assert_array_equal(stored["front_position"][1], [[12, 18, 27]])
    np.testing.assert_array_equal(stored["front_amplitude"][1], [[0.060, 0.047, 0.028]])
    ax = KINDS["velocity"]([a]).axes[0]
    by = {ln.get_label(): ln for ln in ax.lines}
    front = next(ln for lab, ln in by.items() if lab.startswith("fronts"))
    assert list(front.get_xdata()) == [12, 18, 27]
    assert list(front.get_ydata()) == [0.060, 0.047, 0.028]
    for j, t in enumerate(["10", "20", "40"]):  # the curves in the same units: u-dot itself
        np.testing.assert_allclose(by[f"t={t}"].get_ydata(), v[j], rtol=1e-12, atol=1e-15)
    guide = next(ln for lab, ln in by.items() if "n_f^{-1/2}" in lab)
    gx, gy = guide.get_xdata(), guide.get_ydata()
    assert gx.min() == 12 and gx.max() == 27  # the fronts' range, no further
    assert gy[0] == pytest.approx(0.060) and gy[-1] == pytest.approx(0.040)  # (12/27)^1/2


# -- 4. maps: time axes cut to the data ------------------------------------------------------

def test_dvd_time_axis_ends_at_the_first_and_last_dvd_time():
    t = np.array([10.0, 100.0, 1000.0])
    a = xr.Dataset(
        {"log10_dvd_map": (("dvd_time", "dvd_map_offset"),
                           -np.abs(np.arange(-5, 6))[None, :] * np.ones((3, 1))),
         "dvd_map_energy_front": (("dvd_time", "side"), [[-1, 1], [-2, 2], [-4, 4]])},
        coords={"dvd_time": t, "dvd_map_offset": np.arange(-5, 6), "side": [-1, 1]},
        attrs={"label": "run"})
    ax = KINDS["dvd"]([a]).axes[0]
    assert ax.get_ylim() == (1.0, 3.0)


def gap_analysis(ever=True):
    contact = np.arange(98, 103)  # n0 = 100
    a = xr.Dataset(
        {"gap_probability": (("gap_time", "contact"), np.zeros((4, 5)))},
        coords={"gap_time": [0.0, 10.0, 20.0, 30.0], "contact": contact,
                "contact_offset": ("contact", contact - 100 - 0.5)},
        attrs={"label": "Hertz α=2 u=1"})
    if ever:
        a["gap_ever_probability"] = ("contact", [0.0, 0.25, 0.8, 0.5, 0.0])
        a.attrs["gap_ever_near"] = 0.8
    return a


def test_gap_map_time_axis_ends_at_zero_and_the_last_gap_time():
    fig = KINDS["gaps"]([gap_analysis(ever=False)])
    assert fig.axes[0].get_ylim() == (0.0, 30.0)


# -- 5. amplitude: what its data lines mean ----------------------------------------------------

def amplitude_analyses():
    out = []
    for u, b, p, g in ((0.1, 0.9, 8.0, 0.0), (1.0, 1.2, 9.0, 0.5), (10.0, 1.8, 20.0, 1.0)):
        a = xr.Dataset({"participation_star": ((), p, {"standard_error": 0.5})},
                       coords={"time": [1.0, 50.0]},
                       attrs={"amplitude": u, "beta_last": b, "beta_last_ci_low": b - 0.1,
                              "beta_last_ci_high": b + 0.1, "gap_ever_near": g,
                              "bootstrap_confidence": 0.95,
                              "spec": yaml.safe_dump({"excitation": {"amplitude": u}})})
        out.append(a)
    return out


def test_amplitude_legends_say_what_the_data_lines_are():
    fig = KINDS["amplitude"](amplitude_analyses())
    top, mid, bottom = fig.axes
    top_texts = [t.get_text() for t in top.get_legend().get_texts()]
    (data,) = [ln for ln in top.lines if ln.get_marker() == "o"]
    assert data.get_label() in top_texts and "beta" in data.get_label()  # β(t = 50)
    assert list(data.get_ydata()) == [0.9, 1.2, 1.8]
    assert "95% bootstrap band over realizations" in top_texts
    assert "standard error" in mid.get_legend().get_texts()[0].get_text()
    assert "with a gap at" in bottom.get_legend().get_texts()[0].get_text()
    assert any("regime" in (leg.get_title().get_text()) for leg in fig.legends)


# -- 6. pstar: ticks at the alphas -----------------------------------------------------------

def pstar_analysis(alpha, p=10.0):
    return xr.Dataset({"participation_star": ((), p, {"standard_error": 1.0})},
                      attrs={"alpha": alpha})


def test_pstar_of_one_alpha_has_one_tick_at_it():
    fig = KINDS["pstar"]([pstar_analysis(1.9)])
    fig.canvas.draw()
    ax = fig.axes[0]
    assert [t.get_text() for t in ax.get_xticklabels()] == ["1.9"]
    assert list(ax.get_xticks(minor=True)) == []
    assert ax.get_xlim() == (1.4, 2.4)


def test_pstar_ticks_are_the_alphas_of_the_runs():
    fig = KINDS["pstar"]([pstar_analysis(2.0), pstar_analysis(1.5), pstar_analysis(3.0)])
    fig.canvas.draw()
    assert [t.get_text() for t in fig.axes[0].get_xticklabels()] == ["1.5", "2", "3"]


# -- 7. gaps: the probability that each contact was ever open ----------------------------------

def test_gap_plot_draws_the_ever_open_probability_of_each_contact():
    fig = KINDS["gaps"]([gap_analysis()])
    top = fig.axes[0]
    bars = top.patches
    assert [b.get_height() for b in bars] == [0.0, 0.25, 0.8, 0.5, 0.0]
    assert [b.get_x() + b.get_width() / 2 for b in bars] == pytest.approx(
        [-2.5, -1.5, -0.5, 0.5, 1.5])
    assert "80% of realizations" in top.get_title()
    assert fig.axes[1].get_ylim() == (0.0, 30.0)  # the snapshot map below


# -- 9. one formatter for sweep point names and legends ---------------------------------------

@pytest.mark.parametrize("config, names", [
    ("configs/sweep_example.yaml",
     ["amplitude=0.01_alpha=1.5", "amplitude=0.01_alpha=2", "amplitude=0.1_alpha=1.5",
      "amplitude=0.1_alpha=2", "amplitude=1_alpha=1.5", "amplitude=1_alpha=2",
      "amplitude=10_alpha=1.5", "amplitude=10_alpha=2"]),
    ("configs/chaos/chaos_displacement.yaml",
     ["amplitude=0.01_dt=0.15", "amplitude=0.1_dt=0.15", "amplitude=0.6_dt=0.1",
      "amplitude=1_dt=0.05", "amplitude=10_dt=0.025", "amplitude=100_dt=0.02"]),
])
def test_sweep_point_names_are_unchanged(config, names):
    from granular_cli.sweep import load_plan

    assert [p.name for p in load_plan(ROOT / config).points] == names


def test_format_value_writes_point_names_and_legends_alike():
    from granular_cli.plots import pstar_groups
    from granular_cli.sweep import format_value

    assert [format_value(v) for v in (1.0, 0.01, 1e-5, 2, True, False, "a b/c")] == [
        "1", "0.01", "1e-05", "2", "true", "false", "ab-c"]
    runs = [pstar_analysis(2.0) for _ in range(2)]
    for a, f in zip(runs, (True, False)):
        a.attrs["spec"] = yaml.safe_dump({"chain": {"precompression": f, "alpha": 2.0}})
    assert [g[0] for g in pstar_groups(runs)] == ["precompression=true",
                                                  "precompression=false"]


# -- figures that cannot mislead ---------------------------------------------------------------

def _tick_texts(fig, axis="y"):
    fig.canvas.draw()
    ax = fig.axes[0]
    ticks = (ax.yaxis if axis == "y" else ax.xaxis)
    lo, hi = sorted(ax.get_ylim() if axis == "y" else ax.get_xlim())
    shown = [(t.get_loc(), t.label1.get_text()) for t in
             [*ticks.get_major_ticks(), *ticks.get_minor_ticks()]]
    return [s for loc, s in shown if s and lo <= loc <= hi]


def participation_analysis(p0, p1, label="Hertz α=2 u=1"):
    t = 10.0 ** np.linspace(0, 3, 31)
    p = np.geomspace(p0, p1, 31)
    return xr.Dataset({"participation_mean": ("time", p),
                       "participation_sem": ("time", 0.01 * p)},
                      coords={"time": t}, attrs={"label": label})


def test_log_axes_within_a_decade_label_plain_numbers():
    # <P> from 2.5 to 8: within a decade matplotlib labels 3, 4, 6 ... as "6×10⁰"; here "6"
    fig = KINDS["participation"]([participation_analysis(2.5, 8.0)])
    labels = _tick_texts(fig)
    assert labels and all("times" not in s and "^" not in s for s in labels), labels
    assert {"3", "4", "6"} <= set(labels), labels


def test_log_axes_over_many_decades_keep_powers_of_ten():
    fig = KINDS["participation"]([participation_analysis(1e-6, 1e3)])
    labels = _tick_texts(fig)
    assert "$\\mathdefault{10^{-6}}$" in labels and "times" not in "".join(labels), labels


def test_log_axes_within_the_plain_range_write_decades_plainly():
    fig = KINDS["participation"]([participation_analysis(0.5, 300.0)])
    labels = _tick_texts(fig)
    assert {"1", "10", "100"} <= set(labels), labels


def profile_analysis(narrow=(0, 1)):
    """Two profile times of <h> = |n - n0|^-2.5 on 2001 beads (n0 = 1000), the second with a
    front beyond r = 600 that falls by 300 decades."""
    off = np.arange(-1000, 1001)
    r = np.maximum(np.abs(off), 1).astype(float)
    h0 = r ** -2.5
    h1 = np.where(r <= 600, r ** -2.5, 1e-300)
    return xr.Dataset(
        {"energy_profile_mean": (("profile_time", "bead"), np.stack([h0, h1])),
         "eta": ("profile_time", [2.5, 38.0]), "eta_r_max": ("profile_time", [250.0, 500.0]),
         "eta_narrow": ("profile_time", np.array(narrow, np.uint8)),
         "offset": ("bead", off)},
        coords={"profile_time": [1000.0, 2000.0]}, attrs={"label": "Hertz α=2 u=1"})


def test_profile_marks_a_narrow_eta_and_clips_its_y_axis_near_the_data():
    from granular_cli.plots.maps import PROFILE_DECADES, PROFILE_FLOOR_QUANTILE

    assert (PROFILE_DECADES, PROFILE_FLOOR_QUANTILE) == (14, 0.02)
    fig = KINDS["profile"]([profile_analysis()])
    (legend,) = fig.legends
    labels = [t.get_text() for t in legend.get_texts()]
    assert "Hertz α=2 u=1, t=1000 (η=2.50)" in labels
    assert "Hertz α=2 u=1, t=2000 (η=38.00†)" in labels
    assert any(s.startswith("† η fitted over less than a factor 2 in |n − n0|") for s in labels)
    lo, hi = fig.axes[0].get_ylim()
    # the top: 3 x the largest <h> (1 at r = 1); the bottom: a third of the 2 % quantile of
    # the first curve's 1000 values r^-2.5, r = 1..1000 (the 1e-300 of the second's front
    # are more than 14 decades below its top and set nothing)
    q = np.quantile(np.arange(1, 1001, dtype=float) ** -2.5, 0.02)
    assert hi == pytest.approx(3.0) and lo == pytest.approx(q / 3, rel=1e-9)
    assert lo > 1e-14  # not the 14 decades of a fixed axis
    fig = KINDS["profile"]([profile_analysis(narrow=(0, 0))])
    assert not any("†" in t.get_text() for t in fig.legends[0].get_texts())


def test_profile_colours_a_run_and_lightens_its_earlier_times():
    from matplotlib.colors import to_rgb

    a, b = profile_analysis(), profile_analysis().assign_attrs(label="Hertz α=2 u=10")
    lines = KINDS["profile"]([a, b]).axes[0].get_lines()[:4]
    first, last = to_rgb(lines[0].get_color()), to_rgb(lines[1].get_color())
    assert last == to_rgb("C0") and to_rgb(lines[3].get_color()) == to_rgb("C1")
    assert all(f > l for f, l in zip(first, last) if l < 1)  # the earlier: lighter


def mode_energy_analysis(binned=False):
    share = np.array([[4.0, 1.0, 1e-13, 0.5], [1.2, 0.9, 1e-4, 1.0]])
    ds = xr.Dataset({"mode_energy_share_mean": (("mode_time", "mode"), share),
                     "mode_frequency_mean": ("mode", [0.2, 0.5, 0.8, 1.1])},
                    coords={"mode_time": [10.0, 1000.0], "mode": [1, 2, 3, 4]},
                    attrs={"label": "Hertz α=2 f=0.5"})
    if binned:
        ds["mode_energy_share_of_frequency"] = (("mode_time", "mode_frequency_bin"),
                                                [[2.0, 0.25], [1.0, 1.5]])
        ds = ds.assign_coords(mode_frequency_bin=[0.3, 0.9])
    return ds


def test_mode_energy_clips_the_round_off_floor_and_keeps_its_legend_off_the_data():
    from granular_cli.plots.modes import MODE_SHARE_FLOOR

    assert MODE_SHARE_FLOOR == 1e-10
    fig = KINDS["mode_energy"]([mode_energy_analysis()])
    fig.canvas.draw()
    ax = fig.axes[0]
    lo, hi = ax.get_ylim()
    assert lo == pytest.approx(1e-4 / 2) and hi == pytest.approx(8.0)  # 1e-13 is round-off
    legend = ax.get_legend()
    box, frame = legend.get_window_extent(), ax.get_window_extent()
    assert box.x0 >= frame.x1  # beside the axes
    assert "by mode index" in ax.get_title()


def test_mode_energy_draws_the_frequency_bins_where_the_analysis_has_them():
    fig = KINDS["mode_energy"]([mode_energy_analysis(binned=True)])
    ax = fig.axes[0]
    line = ax.get_lines()[0]
    np.testing.assert_array_equal(line.get_xdata(), [0.3, 0.9])
    np.testing.assert_array_equal(line.get_ydata(), [2.0, 0.25])
    assert "frequency bins" in ax.get_title() and "bin" in ax.get_xlabel()


def test_equipartition_reference_lines_are_labelled():
    t = 10.0 ** np.linspace(0, 4, 41)
    xi = np.linspace(0.05, 0.66, 41)
    a = xr.Dataset({"mode_fraction_mean": ("time", xi)}, coords={"time": t},
                   attrs={"label": "Hertz α=2 u=1", "equipartition_level": 0.6224,
                          "equipartition_time": 1000.0})
    fig = KINDS["equipartition"]([a, a.assign_attrs(label="u=10", equipartition_time=100.0)])
    (below,) = fig.legends
    labels = [t.get_text() for t in below.get_texts()]
    assert labels[0].endswith("= 0.655$ (equipartition)")
    assert labels[1].startswith("equipartition level 0.622")
    assert sum(s.startswith("equipartition time") for s in labels) == 1  # said once
    verticals = [ln for ln in fig.axes[0].get_lines() if ln.get_xdata()[0] == ln.get_xdata()[1]
                 and ln.get_linestyle() == "-."]
    assert sorted(float(ln.get_xdata()[0]) for ln in verticals) == [2.0, 3.0]


def test_a_legend_of_more_than_three_entries_goes_beside_the_axes():
    from granular_cli.plots.base import RUN_LEGEND_INSIDE

    assert RUN_LEGEND_INSIDE == 3
    few = KINDS["m2"]([m2_of(f"u={k}") for k in range(2)])  # 3 entries with the band's
    many = KINDS["m2"]([m2_of(f"u={k}") for k in range(3)])
    for fig in (few, many):
        fig.canvas.draw()
    assert few.get_size_inches()[0] < many.get_size_inches()[0]  # widened for the legend
    ax = many.axes[0]
    assert ax.get_legend().get_window_extent().x0 >= ax.get_window_extent().x1
    ax = few.axes[0]
    assert ax.get_legend().get_window_extent().x1 <= ax.get_window_extent().x1


def m2_of(label):
    t = 10.0 ** np.linspace(0, 3, 31)
    y = np.linspace(0, 3, 31)
    return xr.Dataset({"log10_m2_mean": ("time", y), "log10_m2_std": ("time", 0.1 + 0 * y)},
                      coords={"time": t}, attrs={"label": label})


@pytest.mark.parametrize("kind", sorted(KINDS))
def test_every_kind_draws_or_says_in_one_line_what_it_needs(tmp_path, kind):
    """A modes analysis, a driven run's analysis, or both: each kind draws them or raises
    PlotError (the CLI's one line), never another exception; the kinds that draw every file's
    own series name the file that lacks it."""
    scenes = ROOT / "docs" / "scenes" / "analysis"
    modes = xr.open_dataset(scenes / "dimer_modes_analysis.nc")
    driven = xr.open_dataset(sorted((scenes / "dimer_drive_small").glob("*_analysis.nc"))[0])
    for analyses in ([modes], [driven], [driven, modes]):
        try:
            plot(analyses, kind, tmp_path / f"{kind}.png")
        except PlotError as e:
            assert "\n" not in str(e)
            if kind in ("m2", "beta", "participation", "pstar", "center") and \
                    len(analyses) == 2:
                assert "dimer_modes_analysis.nc" in str(e) and "modes analysis" in str(e)
