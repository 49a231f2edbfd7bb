"""Figures of the paper's kinds (docs/MODEL.md §6) from analysis Datasets; matplotlib, headless
(Agg).

One function per kind; each takes a list of analysis Datasets (several runs in one figure are
told apart by their parameters in the legend) and returns a matplotlib Figure.  Figures use
matplotlib's constrained layout, so that tick labels, axis labels (log axes included), titles,
colorbars and legends fit; ``plot`` writes them at print resolution (DEFAULT_DPI) with text of
at least MIN_FONT_PT points at each kind's own size.  Positions along the chain are measured
from the excited bead n0 (``n - n0``).
"""

from __future__ import annotations

from .errors import GranchainError
from .names import EXIT_BAD_INPUT
import functools
import math
from pathlib import Path
from typing import Callable, Optional, Sequence, Union

import numpy as np
import xarray as xr

from .names import PLOT_KINDS
from .sweep import format_value

#: dots per inch of a written figure unless told otherwise (print resolution; for a PDF it is
#: the resolution of the rasterized colour maps, the rest stays vector)
DEFAULT_DPI = 300
#: the dpi a figure may be written at
DPI_RANGE = (20.0, 2400.0)
#: the width and height a figure may have, inches
SIZE_RANGE = (1.0, 50.0)
#: the most pixels along either side of a raster figure (matplotlib's Agg limit is 2^16)
MAX_PIXELS = 2 ** 16 - 1
#: the smallest text (tick labels, legends, titles, labels) at a kind's own size, points
MIN_FONT_PT = 9.0
_STYLE = {"font.size": 10.0, "axes.titlesize": 10.0, "axes.labelsize": 10.0,
          "xtick.labelsize": MIN_FONT_PT, "ytick.labelsize": MIN_FONT_PT,
          "legend.fontsize": MIN_FONT_PT, "legend.title_fontsize": MIN_FONT_PT,
          "figure.titlesize": 10.0}


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


class PlotError(GranchainError, ValueError):
    """An analysis file lacks what a plot kind needs, or a bad size or dpi; one line."""

    exit_code = EXIT_BAD_INPUT


def parse_size(size) -> tuple[float, float]:
    """(width, height) in inches from "WIDTHxHEIGHT" (e.g. "6.4x4.8") or a pair of numbers;
    PlotError unless both are numbers within SIZE_RANGE."""
    lo, hi = SIZE_RANGE
    allowed = (f"give WIDTHxHEIGHT in inches, two numbers from {lo:g} to {hi:g}, "
               f"e.g. 6.4x4.8")
    try:
        if isinstance(size, str):
            parts = size.strip().lower().split("x")
            if len(parts) != 2:
                raise ValueError
            w, h = (float(x) for x in parts)
        else:
            w, h = (float(x) for x in size)
    except (TypeError, ValueError):
        raise PlotError(f"size {size!r} is not WIDTHxHEIGHT: {allowed}") from None
    if not (lo <= w <= hi and lo <= h <= hi):
        raise PlotError(f"size {size!r} is out of range: {allowed}")
    return w, h


def check_dpi(dpi) -> float:
    """The dpi to write at: DEFAULT_DPI for None; PlotError unless a number in DPI_RANGE."""
    if dpi is None:
        return float(DEFAULT_DPI)
    lo, hi = DPI_RANGE
    ok = isinstance(dpi, (int, float)) and not isinstance(dpi, bool) and lo <= dpi <= hi
    if not ok:
        raise PlotError(f"dpi {dpi!r}: give a number from {lo:g} to {hi:g} "
                        f"(default {DEFAULT_DPI})")
    return float(dpi)


def _label(a: xr.Dataset) -> str:
    return a.attrs.get("label", a.attrs.get("source_run", "run"))


def _need(analyses, var, kind, hint):
    have = [a for a in analyses if var in a]
    if not have:
        raise PlotError(f"plot kind '{kind}' needs '{var}' in the analysis file ({hint})")
    return have


def _band_patch(text, color="0.45"):
    from matplotlib.patches import Patch

    return Patch(facecolor=color, alpha=0.3, lw=0, label=text)


def _timeseries(analyses, x, y, lo=None, hi=None, ylabel="", logy=False, refs=(),
                band="", figsize=(6, 4.2)):
    """One line per analysis of y against log10 x, with an optional band lo..hi (``band``
    says what it is, in the legend) and reference lines ``refs``: (y, line style, meaning),
    listed in a legend below the axes."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=figsize, layout="constrained")
    labels = [_label(a) for a in analyses]
    if len(set(labels)) < len(labels):  # the same parameters: tell the runs apart
        labels = [f"{lab}, t≤{float(a['time'].values[-1]):g}, "
                  f"R={a.attrs.get('realizations_used', '?')}" for lab, a in zip(labels, analyses)]
    banded = []
    for a, lab in zip(analyses, labels):
        lx = np.log10(a[x].values)
        (line,) = ax.plot(lx, a[y].values, label=lab)
        if lo is not None and lo(a) is not None:
            ax.fill_between(lx, lo(a), hi(a), color=line.get_color(), alpha=0.25, lw=0)
            banded.append(line.get_color())
    handles = ax.get_legend_handles_labels()[0]
    if banded and band:
        handles.append(_band_patch(band, banded[0] if len(analyses) == 1 else "0.45"))
    ref_lines = [ax.axhline(r, ls=ls, lw=0.9, color="0.35", label=text) for r, ls, text in refs]
    if logy:
        ax.set_yscale("log")
    ax.set_xlabel(r"$\log_{10} t$")
    ax.set_ylabel(ylabel)
    ax.legend(handles=handles)
    if ref_lines:
        fig.legend(handles=ref_lines, loc="outside lower center", ncols=2)
    return fig, ax


def plot_m2(analyses):
    band = (lambda a, s: a["log10_m2_mean"].values + s * a["log10_m2_std"].values)
    return _timeseries(analyses, "time", "log10_m2_mean", lambda a: band(a, -1),
                       lambda a: band(a, 1), r"$\langle \log_{10} m_2 \rangle$",
                       band="± 1 standard deviation over realizations")[0]


#: the reference values of beta (m2 ~ t^beta) drawn on the beta plot: (beta, line style,
#: meaning); the linear chain's exponents after a single-bead excitation (docs/MODEL.md §6)
BETA_REFERENCES = ((0.5, ":", "β = 0.5: sub-diffusive (linear chain, displacement)"),
                   (1.5, "-.", "β = 1.5: super-diffusive (linear chain, momentum)"),
                   (1.0, "--", "β = 1: diffusive"),
                   (2.0, "-", "β = 2: ballistic"))  # the legend's two columns


def plot_beta(analyses):
    ci = (lambda a, v: a[v].values if v in a else None)
    levels = sorted({float(a.attrs.get("bootstrap_confidence", 0.95)) for a in analyses
                     if "beta_ci_low" in a})
    band = ("" if not levels else
            "/".join(f"{100 * c:g}%" for c in levels) + " bootstrap band over realizations")
    fig, ax = _timeseries(analyses, "beta_time", "beta", lambda a: ci(a, "beta_ci_low"),
                          lambda a: ci(a, "beta_ci_high"),
                          r"$\beta = d\langle\log_{10} m_2\rangle / d\log_{10} t$",
                          refs=BETA_REFERENCES, band=band, figsize=(6.4, 4.8))
    shaded = None
    for a in analyses:  # shade the end of the grid that LOWESS sees one-sided
        x = np.log10(a["beta_time"].values)
        k = int(a.attrs.get("beta_end_points", 0))
        if 0 < k < x.size:
            shaded = ax.axvspan(x[-k], x[-1], color="0.9", zorder=0,
                                label="one-sided smoothing (last half window)")
    if shaded is not None:
        leg = ax.get_legend()
        ax.legend(handles=[*leg.legend_handles, shaded])
    return fig


def plot_participation(analyses):
    band = (lambda a, s: a["participation_mean"].values + s * a["participation_sem"].values)
    return _timeseries(analyses, "time", "participation_mean", lambda a: band(a, -1),
                       lambda a: band(a, 1), r"$\langle P \rangle$", logy=True,
                       band="± 1 standard error over realizations")[0]


#: the paper's regime boundaries in the amplitude (displacement u; momentum u-dot ~ 10 for the
#: highly nonlinear one), drawn by plot_amplitude
REGIME_BOUNDARIES = ((0.1, ":", "near linear | weakly nonlinear (0.1)"),
                     (1.0, "--", "weakly | highly nonlinear (u ~ 1)"),
                     (10.0, "-.", "momentum: highly nonlinear (u̇ ~ 10)"))


def plot_amplitude(analyses):
    """beta(t_max) with its band, <P>* and (where the runs watched gaps) the fraction of
    realizations with a gap near n0, against the excitation amplitude: one line per kind of
    excitation (or other parameter that differs), the paper's regime boundaries marked."""
    from matplotlib.lines import Line2D

    plt = _plt()
    have = _need(analyses, "participation_star", "amplitude", "analysis files of runs")
    gaps = all("gap_ever_near" in a.attrs for a in have)
    fig, axes = plt.subplots(3 if gaps else 2, 1, figsize=(6, 9 if gaps else 6.8),
                             sharex=True, layout="constrained")
    groups = pstar_groups(have, "excitation.amplitude", ignore=("integration.", "ensemble."))
    tmax = max(float(a["time"].values[-1]) for a in have)
    for label, group in groups:
        amp = np.array([float(a.attrs.get("amplitude", np.nan)) for a in group])
        o = np.argsort(amp)
        g = [group[i] for i in o]
        amp = amp[o]
        b = np.array([float(a.attrs.get("beta_last", np.nan)) for a in g])
        lo = np.array([float(a.attrs.get("beta_last_ci_low", np.nan)) for a in g])
        hi = np.array([float(a.attrs.get("beta_last_ci_high", np.nan)) for a in g])
        (line,) = axes[0].plot(amp, b, "o-", ms=4, label=label or rf"$\beta(t = {tmax:g})$")
        axes[0].fill_between(amp, lo, hi, color=line.get_color(), alpha=0.25, lw=0)
        ps = np.array([float(a["participation_star"]) for a in g])
        se = np.array([float(a["participation_star"].attrs.get("standard_error", np.nan))
                       for a in g])
        axes[1].errorbar(amp, ps, yerr=se, marker="o", ms=4, capsize=3, color=line.get_color())
        if gaps:
            axes[2].plot(amp, [float(a.attrs["gap_ever_near"]) for a in g], "o-", ms=4,
                         color=line.get_color())
    color = axes[0].lines[0].get_color() if len(groups) == 1 else "0.3"
    levels = sorted({float(a.attrs.get("bootstrap_confidence", 0.95)) for a in have})
    handles = axes[0].get_legend_handles_labels()[0]
    handles.append(_band_patch("/".join(f"{100 * c:g}%" for c in levels)
                               + " bootstrap band over realizations"))
    handles.append(Line2D([], [], color="0.8", lw=0.8, label="β = 0.5, 1, 1.5"))
    axes[0].legend(handles=handles)
    axes[1].legend(loc="best", handles=[Line2D([], [], color=color, marker="o", ms=4,
                                   label=r"$\langle P \rangle^*$, bars: ± 1 standard error "
                                         "over realizations")])
    if gaps:
        axes[2].legend(loc="best", handles=[Line2D([], [], color=color, marker="o", ms=4,
                                       label="fraction of realizations with a gap at "
                                             r"$|n - n_0| \leq 4$ (ever)")])
    bounds = []
    for ax in axes:
        ax.set_xscale("log")
        for x, ls, text in REGIME_BOUNDARIES:
            ln = ax.axvline(x, ls=ls, lw=0.8, color="0.5", label=text)
            if ax is axes[0]:
                bounds.append(ln)
    fig.legend(handles=bounds, loc="outside lower center", ncols=2,
               title="the paper's regime boundaries")
    axes[0].set_ylabel(rf"$\beta(t = {tmax:g})$")
    for y in (0.5, 1.0, 1.5):
        axes[0].axhline(y, lw=0.8, color="0.8")
    axes[1].set_yscale("log")
    axes[1].set_ylabel(r"$\langle P \rangle^*$")
    if gaps:
        axes[2].set_ylabel("realizations with a gap\nnear $n_0$ (ever)")
        axes[2].set_ylim(-0.03, 1.03)
    axes[-1].set_xlabel(r"amplitude $u$ or $\dot u$")
    return fig


def plot_center(analyses):
    return _timeseries(analyses, "time", "center_energy_mean",
                       ylabel=r"$\langle h_{n_0} \rangle$", logy=True)[0]


#: spec keys that never tell runs apart in a figure (where and how they ran, what they observe)
_NOT_PARAMETERS = ("output.", "observe.", "ensemble.backend", "ensemble.scheduler",
                   "integration.window")


def _flat(d, prefix=""):
    out = {}
    for k, v in (d or {}).items():
        if isinstance(v, dict):
            out.update(_flat(v, f"{prefix}{k}."))
        else:
            out[f"{prefix}{k}"] = v
    return out


def _run_parameters(a: xr.Dataset) -> dict:
    """The run's spec as dotted key -> value (from the 'spec' attribute the run file carries)."""
    import yaml

    try:
        spec = yaml.safe_load(a.attrs.get("spec", "")) or {}
    except yaml.YAMLError:
        spec = {}
    flat = _flat(spec) if isinstance(spec, dict) else {}
    return {k: v for k, v in flat.items() if not k.startswith(_NOT_PARAMETERS)}


def pstar_groups(analyses, across: str = "chain.alpha",
                 ignore: tuple = ()) -> list[tuple[str, list]]:
    """Group analyses into lines of <P>* against ``across``: one group per combination of the
    other parameters that differ between the runs (e.g. the amplitudes of a sweep), labelled
    ``leaf=value`` in sweep-file style (sweep.format_value); [("", all)] when nothing else
    differs.  Keys that start with one of ``ignore`` never split a line (e.g. the dt that goes
    with each amplitude of a sweep)."""
    params = [_run_parameters(a) for a in analyses]
    keys = sorted({k for p in params for k in p})
    varying = [k for k in keys if k != across and not k.startswith(ignore or ("\0",))
               and len({repr(p.get(k)) for p in params}) > 1]
    groups: dict = {}
    for a, p in zip(analyses, params):
        label = ", ".join(f"{k.split('.')[-1]}={format_value(p.get(k))}" for k in varying)
        groups.setdefault(tuple(repr(p.get(k)) for k in varying), (label, []))[1].append(a)
    return list(groups.values())


#: at most this many alpha values are each a tick of the pstar plot (more: matplotlib's ticks)
PSTAR_ALPHA_TICKS = 12


def plot_pstar(analyses):
    """<P>* against alpha (Fig. 2d): one line per combination of the other parameters; the
    ticks are the alphas of the runs (a single alpha: one tick, the axis a half unit either
    side)."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(5, 4), layout="constrained")
    groups = pstar_groups(analyses)
    alphas = set()
    for label, group in groups:
        al = np.array([float(a.attrs.get("alpha", np.nan)) for a in group])
        ps = np.array([float(a["participation_star"]) for a in group])
        se = np.array([float(a["participation_star"].attrs.get("standard_error", np.nan))
                       for a in group])
        o = np.argsort(al)
        ax.errorbar(al[o], ps[o], yerr=se[o], marker="o", capsize=3, label=label or None)
        alphas |= {x for x in al.tolist() if math.isfinite(x)}
    ax.set_yscale("log")
    ticks = sorted(alphas)
    if 0 < len(ticks) <= PSTAR_ALPHA_TICKS:
        ax.set_xticks(ticks, [format_value(x) for x in ticks])
        ax.set_xticks([], minor=True)
        if len(ticks) == 1:
            ax.set_xlim(ticks[0] - 0.5, ticks[0] + 0.5)
    ax.set_xlabel(r"$\alpha$")
    ax.set_ylabel(r"$\langle P \rangle^*$")
    if len(groups) > 1:
        ax.legend()
    return fig


def plot_profile(analyses):
    from .analysis import symmetrized_profile

    plt = _plt()
    have = _need(analyses, "energy_profile_mean", "profile", "run with observe.profiles")
    fig, ax = plt.subplots(figsize=(6, 4.2), layout="constrained")
    top, anchor, rmax = 0.0, None, 10.0
    for a in have:
        off = a["offset"].values
        for j, t in enumerate(a["profile_time"].values):
            r, h = symmetrized_profile(off, a["energy_profile_mean"].values[j])
            ok = h > 0
            eta = float(a["eta"].values[j])
            ax.loglog(r[ok], h[ok], lw=1, label=f"{_label(a)}, t={t:g} (η={eta:.2f})")
            top = max(top, h.max())
            rmax = max(rmax, float(a["eta_r_max"].values[j]))
            if anchor is None and (r == 10).any():
                anchor = float(h[r == 10][0])
    r = np.logspace(1, np.log10(rmax), 10)
    for slope, ls in ((2.5, "--"), (1.5, ":")):
        ax.loglog(r, (anchor or top * 1e-2) * (r / 10) ** -slope, ls, color="k", lw=0.8,
                  label=f"slope −{slope}")
    ax.set_ylim(top * 1e-14, top * 3)
    ax.set_xlabel(r"$|n - n_0|$")
    ax.set_ylabel(r"$\langle h_n \rangle$")
    ax.legend(loc="lower left")
    return fig


def _map_panel(fig, ax, x, y, z, title, cbar, cax=None, per_realization=False, ylabel="t"):
    """A colour map z(y, x) in ax, its colorbar (in cax, or beside ax), its y axis cut to the
    data's times (nearest shading would add half a cell beyond the first and last)."""
    finite = z[np.isfinite(z)]
    vmin = max(finite.min(), finite.max() - 12) if finite.size else None
    im = ax.pcolormesh(x, y, z, shading="nearest", cmap="viridis", rasterized=True,
                       vmin=vmin if per_realization else 0.0,
                       vmax=None if per_realization else 1.0)
    if cax is not None:
        fig.colorbar(im, cax=cax, label=cbar)
    else:
        fig.colorbar(im, ax=ax, label=cbar)
    if y.size > 1:
        ax.set_ylim(y.min(), y.max())
    ax.set_title(title)
    ax.set_ylabel(ylabel)
    return im


def plot_gaps(analyses):
    """Per run: above, the fraction of realizations in which each contact was ever open
    (gap_ever_probability, checked before every kick); below, the fraction in which it is
    open at each snapshot time (gap_probability)."""
    plt = _plt()
    have = _need(analyses, "gap_probability", "gaps", "run with observe.gaps")
    ratios = [r for a in have for r in ((1.0, 2.2) if "gap_ever_probability" in a else (2.2,))]
    fig = plt.figure(figsize=(6.5, 1.35 * sum(ratios)), layout="constrained")
    grid = fig.add_gridspec(len(ratios), 2, height_ratios=ratios, width_ratios=(30, 1))
    row, maps = 0, []
    for a in have:
        x = a["contact_offset"].values
        title = _label(a)
        if "gap_ever_probability" in a:
            top = fig.add_subplot(grid[row, 0])
            top.bar(x, a["gap_ever_probability"].values, width=0.8, color="C1")
            top.set_ylim(0, 1.05)
            top.set_ylabel("ever open\n(fraction)")
            near = a.attrs.get("gap_ever_near")
            if near is not None:
                title += (f": a contact with $|n - n_0| \\leq 4$ ever open in "
                          f"{100 * float(near):.0f}% of realizations")
            top.set_title(title)
            top.tick_params(labelbottom=False)
            title, row = "", row + 1
        ax = fig.add_subplot(grid[row, 0], sharex=top if "gap_ever_probability" in a else None)
        _map_panel(fig, ax, x, a["gap_time"].values, a["gap_probability"].values, title,
                   "open at time t\n(fraction)", cax=fig.add_subplot(grid[row, 1]))
        maps.append(ax)
        row += 1
    maps[-1].set_xlabel(r"contact position $n - 1/2 - n_0$")
    return fig


def plot_spacetime(analyses):
    plt = _plt()
    have = _need(analyses, "log10_spacetime_energy", "spacetime", "run with observe.spacetime")
    panels = [(a, a["log10_spacetime_energy"].values[k], f"{_label(a)}, realization {rr}")
              for a in have for k, rr in enumerate(a["map_realization"].values)]
    fig, axes = plt.subplots(len(panels), 1, figsize=(6.5, 2.9 * len(panels)), squeeze=False,
                             layout="constrained")
    for ax, (a, z, title) in zip(axes[:, 0], panels):
        _map_panel(fig, ax, a["map_offset"].values, a["map_time"].values, z, title,
                   r"$\log_{10} E_n$", per_realization=True)
    axes[-1, 0].set_xlabel(r"$n - n_0$")
    return fig


def _velocity_scale(vn: np.ndarray, amp: float, n0: int) -> float:
    """max_n |u-dot_n| of a snapshot from its normalized velocities vn = u-dot / max |u-dot|
    and its stored front amplitude (|u-dot| at the peak of the leading pulse, which
    analysis.leading_pulse finds in vn as in u-dot: its thresholds are relative)."""
    from .analysis import leading_pulse

    peak = abs(float(vn[leading_pulse(vn, n0)[1]]))
    return amp / peak if peak > 0 else 1.0


def plot_velocity(analyses):
    """u-dot_n of the first velocity realization at each snapshot time, in normalized velocity
    units (its normalized snapshots times each snapshot's max |u-dot|), the fronts
    (n_f, front amplitude) at their stored values and the n_f^-1/2 guide through the first,
    over the fronts' range."""
    plt = _plt()
    have = _need(analyses, "velocity_normalized", "velocity", "run with observe.velocities")
    fig, axes = plt.subplots(len(have), 1, figsize=(6.5, 3.4 * len(have)), squeeze=False,
                             layout="constrained")
    for ax, a in zip(axes[:, 0], have):
        off = a["offset"].values
        n0 = int(np.flatnonzero(off == 0)[0])
        v = a["velocity_normalized"].values[0]  # first velocity realization
        nf = a["front_position"].values[0]
        amp = a["front_amplitude"].values[0]
        for j, t in enumerate(a["velocity_time"].values):
            ax.plot(off, v[j] * _velocity_scale(v[j], float(amp[j]), n0), lw=0.8,
                    label=f"t={t:g}")
        ok = nf > 0
        if ok.any():  # the n_f^-1/2 guide through the first front, over the fronts' range
            ref, a0 = nf[ok][0], amp[ok][0]
            r = np.linspace(nf[ok].min(), nf[ok].max(), 200)
            env = a0 * (r / ref) ** -0.5
            ax.plot(r, env, "k--", lw=0.8, label=r"$\propto n_f^{-1/2}$")
            ax.plot(nf[ok], amp[ok], "ko", ms=3.5, label=r"fronts ($n_f$, front amplitude)")
            ax.set_xlim(-1.2 * nf.max(), 1.2 * nf.max())
        g = float(a["gamma"].values[0])
        what = f"fitted γ = {g:.2f}" if np.isfinite(g) else "front: a precursor, no γ"
        real = a["velocity_realization"].values[0] if "velocity_realization" in a.coords else 0
        ax.set_title(f"{_label(a)}, realization {real} ({what})")
        ax.set_ylabel(r"$\dot u_n$")
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0))
    axes[-1, 0].set_xlabel(r"$n - n_0$")
    return fig


def plot_lyapunov(analyses):
    """<log10 Lambda> against log10 t with its bootstrap band, one curve per run, and the
    t^-1 line of regular motion; below, the slope d<log10 Lambda>/d log10 t with its band."""
    plt = _plt()
    have = _need(analyses, "log10_lyapunov_mean", "lyapunov", "run with observe.lyapunov")
    fig, (ax, bx) = plt.subplots(2, 1, figsize=(6, 6.4), layout="constrained", sharex=True,
                                 height_ratios=(2, 1))
    starts = []
    for a in have:
        lx = np.log10(a["time"].values)
        y = a["log10_lyapunov_mean"].values
        (line,) = ax.plot(lx, y, label=_label(a))
        if "log10_lyapunov_ci_low" in a:
            ax.fill_between(lx, a["log10_lyapunov_ci_low"].values,
                            a["log10_lyapunov_ci_high"].values, color=line.get_color(),
                            alpha=0.25, lw=0)
        ok = np.isfinite(y)
        if ok.any():
            starts.append((lx[ok][0], y[ok][0]))
        if "lyapunov_slope" in a:
            sx = np.log10(a["lyapunov_time"].values)
            bx.plot(sx, a["lyapunov_slope"].values, color=line.get_color())
            if "lyapunov_slope_ci_low" in a:
                bx.fill_between(sx, a["lyapunov_slope_ci_low"].values,
                                a["lyapunov_slope_ci_high"].values, color=line.get_color(),
                                alpha=0.25, lw=0)
    if starts:  # the t^-1 of regular motion, through the highest first point
        x0, y0 = max(starts, key=lambda e: e[1])
        xs = np.array([x0, max(np.log10(a["time"].values[-1]) for a in have)])
        ax.plot(xs, y0 - (xs - x0), "k--", lw=0.8, label=r"$\propto t^{-1}$ (regular)")
    ax.set_ylabel(r"$\langle \log_{10} \Lambda \rangle$")
    ax.legend()
    for r in (-1.0, 0.0):
        bx.axhline(r, ls="--", lw=0.8, color="0.4")
    bx.set_ylabel(r"$d\langle\log_{10}\Lambda\rangle / d\log_{10} t$")
    bx.set_xlabel(r"$\log_{10} t$")
    return fig


def plot_dvd(analyses):
    """log10 xi_n of one realization against n - n0 and log10 t, with the energy's leading
    edges drawn over it; one panel per run, its time axis the DVD's times."""
    plt = _plt()
    have = _need(analyses, "log10_dvd_map", "dvd", "run with observe.lyapunov and observe.dvd")
    fig, axes = plt.subplots(len(have), 1, figsize=(6.5, 3.3 * len(have)), squeeze=False,
                             layout="constrained")
    for ax, a in zip(axes[:, 0], have):
        z = a["log10_dvd_map"].values
        x = a["dvd_map_offset"].values
        lt = np.log10(a["dvd_time"].values)
        finite = z[np.isfinite(z)]
        vmax = finite.max() if finite.size else 0.0
        im = ax.pcolormesh(x, lt, z, shading="nearest", cmap="magma", vmin=vmax - 12,
                           vmax=vmax, rasterized=True)
        fig.colorbar(im, ax=ax, label=r"$\log_{10} \xi_n$")
        fr = a["dvd_map_energy_front"].values
        ax.plot(fr[:, 0], lt, "c-", lw=1.0, label="energy front")
        ax.plot(fr[:, 1], lt, "c-", lw=1.0)
        if lt.size > 1:
            ax.set_ylim(lt.min(), lt.max())
        ax.set_title(f"{_label(a)}, realization "
                     f"{a['log10_dvd_map'].attrs.get('realization', 0)}")
        ax.set_ylabel(r"$\log_{10} t$")
        ax.legend(loc="upper left")
    axes[-1, 0].set_xlabel(r"$n - n_0$")
    return fig


_KINDS: dict[str, Callable] = {
    "m2": plot_m2,
    "beta": plot_beta,
    "participation": plot_participation,
    "pstar": plot_pstar,
    "amplitude": plot_amplitude,
    "center": plot_center,
    "profile": plot_profile,
    "gaps": plot_gaps,
    "spacetime": plot_spacetime,
    "velocity": plot_velocity,
    "lyapunov": plot_lyapunov,
    "dvd": plot_dvd,
}


def _styled(kind: Callable) -> Callable:
    """A kind drawn with the print style (_STYLE: text of at least MIN_FONT_PT points)."""
    @functools.wraps(kind)
    def draw(analyses):
        with _plt().rc_context(_STYLE):
            return kind(analyses)
    return draw


KINDS: dict[str, Callable] = {k: _styled(_KINDS[k]) for k in PLOT_KINDS}  # names.py: once


def plot(analyses: Sequence[xr.Dataset], kind: str, output: Union[str, Path], *,
         dpi: Optional[float] = None,
         size: Union[str, Sequence[float], None] = None) -> Path:
    """Draw figure ``kind`` of the analyses into ``output`` (.png or .pdf), ``size`` inches
    ("WIDTHxHEIGHT" or (width, height); default: the kind's own) at ``dpi`` dots per inch
    (default DEFAULT_DPI): a PNG of size x dpi pixels."""
    if kind not in KINDS:
        raise PlotError(f"unknown plot kind '{kind}' (allowed: {', '.join(KINDS)})")
    out = Path(output)
    if out.suffix.lower() not in (".png", ".pdf"):
        raise PlotError(f"output '{out}' must end in .png or .pdf")
    dpi = check_dpi(dpi)
    inches = parse_size(size) if size is not None else None
    plt = _plt()
    fig = KINDS[kind](list(analyses))
    try:
        if inches is not None:
            fig.set_size_inches(inches)
        w, h = fig.get_size_inches()
        if max(w, h) * dpi > MAX_PIXELS:
            raise PlotError(f"a {w:g}x{h:g} inch figure at {dpi:g} dpi is "
                            f"{round(w * dpi)}x{round(h * dpi)} pixels: at most {MAX_PIXELS} "
                            f"a side; give a smaller size or dpi")
        out.parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(out, dpi=dpi)
    finally:
        plt.close(fig)
    return out
