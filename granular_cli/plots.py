"""Figures of the paper's kinds (docs/MODEL.md §6) from analysis Datasets; matplotlib, headless
(Agg).

One function per kind; each takes a list of analysis Datasets (several runs in one figure are
told apart by their parameters in the legend) and returns a matplotlib Figure.  Figures use
matplotlib's constrained layout, so that tick labels and axis labels (log axes included) fit.
Positions along the chain are measured from the excited bead n0 (``n - n0``).
"""

from __future__ import annotations

from pathlib import Path
from typing import Callable, Sequence

import numpy as np
import xarray as xr

from .names import PLOT_KINDS


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


class PlotError(ValueError):
    """An analysis file lacks what a plot kind needs; one line."""


def _label(a: xr.Dataset) -> str:
    return a.attrs.get("label", a.attrs.get("source_run", "run"))


def _need(analyses, var, kind, hint):
    have = [a for a in analyses if var in a]
    if not have:
        raise PlotError(f"plot kind '{kind}' needs '{var}' in the analysis file ({hint})")
    return have


def _timeseries(analyses, x, y, lo=None, hi=None, ylabel="", logy=False, refs=()):
    """One line per analysis of y against log10 x, with an optional band lo..hi."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6, 4.2), layout="constrained")
    labels = [_label(a) for a in analyses]
    if len(set(labels)) < len(labels):  # the same parameters: tell the runs apart
        labels = [f"{lab}, t≤{float(a['time'].values[-1]):g}, "
                  f"R={a.attrs.get('realizations_used', '?')}" for lab, a in zip(labels, analyses)]
    for a, lab in zip(analyses, labels):
        lx = np.log10(a[x].values)
        (line,) = ax.plot(lx, a[y].values, label=lab)
        if lo is not None and lo(a) is not None:
            ax.fill_between(lx, lo(a), hi(a), color=line.get_color(), alpha=0.25, lw=0)
    for r in refs:
        ax.axhline(r, ls="--", lw=0.8, color="0.4")
    if logy:
        ax.set_yscale("log")
    ax.set_xlabel(r"$\log_{10} t$")
    ax.set_ylabel(ylabel)
    ax.legend(fontsize=8)
    return fig, ax


def plot_m2(analyses):
    band = (lambda a, s: a["log10_m2_mean"].values + s * a["log10_m2_std"].values)
    return _timeseries(analyses, "time", "log10_m2_mean", lambda a: band(a, -1),
                       lambda a: band(a, 1), r"$\langle \log_{10} m_2 \rangle$")[0]


def plot_beta(analyses):
    ci = (lambda a, v: a[v].values if v in a else None)
    fig, ax = _timeseries(analyses, "beta_time", "beta", lambda a: ci(a, "beta_ci_low"),
                          lambda a: ci(a, "beta_ci_high"),
                          r"$\beta = d\langle\log_{10} m_2\rangle / d\log_{10} t$",
                          refs=(0.5, 1.0, 1.5, 2.0))
    for a in analyses:  # shade the end of the grid that LOWESS sees one-sided
        x = np.log10(a["beta_time"].values)
        k = int(a.attrs.get("beta_end_points", 0))
        if 0 < k < x.size:
            ax.axvspan(x[-k], x[-1], color="0.9", zorder=0)
    return fig


def plot_participation(analyses):
    band = (lambda a, s: a["participation_mean"].values + s * a["participation_sem"].values)
    return _timeseries(analyses, "time", "participation_mean", lambda a: band(a, -1),
                       lambda a: band(a, 1), r"$\langle P \rangle$", logy=True)[0]


#: the paper's regime boundaries in the amplitude (displacement u; momentum u-dot ~ 10 for the
#: highly nonlinear one), drawn by plot_amplitude
REGIME_BOUNDARIES = ((0.1, "--", "near linear | weakly nonlinear (0.1)"),
                     (1.0, "--", "weakly | highly nonlinear (u ~ 1)"),
                     (10.0, ":", "momentum: highly nonlinear (u̇ ~ 10)"))


def plot_amplitude(analyses):
    """beta(t_max) with its band, <P>* and (where the runs watched gaps) the fraction of
    realizations with a gap near n0, against the excitation amplitude: one line per kind of
    excitation (or other parameter that differs), the paper's regime boundaries marked."""
    plt = _plt()
    have = _need(analyses, "participation_star", "amplitude", "analysis files of runs")
    gaps = all("gap_ever_near" in a.attrs for a in have)
    fig, axes = plt.subplots(3 if gaps else 2, 1, figsize=(6, 8.5 if gaps else 6.2),
                             sharex=True, layout="constrained")
    for label, group in pstar_groups(have, "excitation.amplitude",
                                     ignore=("integration.", "ensemble.")):
        amp = np.array([float(a.attrs.get("amplitude", np.nan)) for a in group])
        o = np.argsort(amp)
        g = [group[i] for i in o]
        amp = amp[o]
        b = np.array([float(a.attrs.get("beta_last", np.nan)) for a in g])
        lo = np.array([float(a.attrs.get("beta_last_ci_low", np.nan)) for a in g])
        hi = np.array([float(a.attrs.get("beta_last_ci_high", np.nan)) for a in g])
        (line,) = axes[0].plot(amp, b, "o-", ms=4, label=label or None)
        axes[0].fill_between(amp, lo, hi, color=line.get_color(), alpha=0.25, lw=0)
        ps = np.array([float(a["participation_star"]) for a in g])
        se = np.array([float(a["participation_star"].attrs.get("standard_error", np.nan))
                       for a in g])
        axes[1].errorbar(amp, ps, yerr=se, marker="o", ms=4, capsize=3, color=line.get_color())
        if gaps:
            axes[2].plot(amp, [float(a.attrs["gap_ever_near"]) for a in g], "o-", ms=4,
                         color=line.get_color())
    for ax in axes:
        ax.set_xscale("log")
        for x, ls, text in REGIME_BOUNDARIES:
            ax.axvline(x, ls=ls, lw=0.8, color="0.5", label=text if ax is axes[0] else None)
    tmax = max(float(a["time"].values[-1]) for a in have)
    axes[0].set_ylabel(rf"$\beta(t = {tmax:g})$")
    for y in (0.5, 1.0, 1.5):
        axes[0].axhline(y, lw=0.5, color="0.8")
    axes[0].legend(fontsize=7)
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


def _fmt(v) -> str:
    return f"{v:g}" if isinstance(v, float) else str(v)


def pstar_groups(analyses, across: str = "chain.alpha",
                 ignore: tuple = ()) -> list[tuple[str, list]]:
    """Group analyses into lines of <P>* against ``across``: one group per combination of the
    other parameters that differ between the runs (e.g. the amplitudes of a sweep), labelled
    ``leaf=value`` in sweep-file style; [("", all)] when nothing else differs.  Keys that
    start with one of ``ignore`` never split a line (e.g. the dt that goes with each
    amplitude of a sweep)."""
    params = [_run_parameters(a) for a in analyses]
    keys = sorted({k for p in params for k in p})
    varying = [k for k in keys if k != across and not k.startswith(ignore or ("\0",))
               and len({repr(p.get(k)) for p in params}) > 1]
    groups: dict = {}
    for a, p in zip(analyses, params):
        label = ", ".join(f"{k.split('.')[-1]}={_fmt(p.get(k))}" for k in varying)
        groups.setdefault(tuple(repr(p.get(k)) for k in varying), (label, []))[1].append(a)
    return list(groups.values())


def plot_pstar(analyses):
    """<P>* against alpha (Fig. 2d): one line per combination of the other parameters."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(5, 4), layout="constrained")
    groups = pstar_groups(analyses)
    for label, group in groups:
        al = np.array([float(a.attrs.get("alpha", np.nan)) for a in group])
        ps = np.array([float(a["participation_star"]) for a in group])
        se = np.array([float(a["participation_star"].attrs.get("standard_error", np.nan))
                       for a in group])
        o = np.argsort(al)
        ax.errorbar(al[o], ps[o], yerr=se[o], marker="o", capsize=3, label=label or None)
    ax.set_yscale("log")
    ax.set_xlabel(r"$\alpha$")
    ax.set_ylabel(r"$\langle P \rangle^*$")
    if len(groups) > 1:
        ax.legend(fontsize=8)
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
    ax.legend(fontsize=7, loc="lower left")
    return fig


def _maps(analyses, var, kind, hint, xcoord, ycoord, cbar, per_realization=False):
    plt = _plt()
    have = _need(analyses, var, kind, hint)
    panels = []
    for a in have:
        if per_realization:
            for k, rr in enumerate(a["map_realization"].values):
                panels.append((a, a[var].values[k], f"{_label(a)}, realization {rr}"))
        else:
            panels.append((a, a[var].values, _label(a)))
    fig, axes = plt.subplots(len(panels), 1, figsize=(6.5, 2.8 * len(panels)), squeeze=False)
    for ax, (a, z, title) in zip(axes[:, 0], panels):
        x = a[xcoord].values
        y = a[ycoord].values
        finite = z[np.isfinite(z)]
        vmin = max(finite.min(), finite.max() - 12) if finite.size else None
        im = ax.pcolormesh(x, y, z, shading="auto", cmap="viridis",
                           vmin=vmin if per_realization else 0.0,
                           vmax=None if per_realization else 1.0)
        fig.colorbar(im, ax=ax, label=cbar)
        ax.set_title(title, fontsize=9)
        ax.set_ylabel("t")
    axes[-1, 0].set_xlabel(r"$n - n_0$")
    fig.tight_layout()
    return fig


def plot_gaps(analyses):
    return _maps(analyses, "gap_probability", "gaps", "run with observe.gaps",
                 "contact_offset", "gap_time", "gap probability")


def plot_spacetime(analyses):
    return _maps(analyses, "log10_spacetime_energy", "spacetime", "run with observe.spacetime",
                "map_offset", "map_time", r"$\log_{10} E_n$", per_realization=True)


def plot_velocity(analyses):
    plt = _plt()
    have = _need(analyses, "velocity_normalized", "velocity", "run with observe.velocities")
    fig, axes = plt.subplots(len(have), 1, figsize=(6.5, 3 * len(have)), squeeze=False)
    for ax, a in zip(axes[:, 0], have):
        off = a["offset"].values
        v = a["velocity_normalized"].values[0]  # first velocity realization
        nf = a["front_position"].values[0]
        amp = a["front_amplitude"].values[0]
        for j, t in enumerate(a["velocity_time"].values):
            ax.plot(off, v[j] * amp[j] / amp.max(), lw=0.8, label=f"t={t:g}")
        ok = nf > 0
        if ok.any():  # the n_f^-1/2 envelope through the first front
            ref = nf[ok][0]
            r = np.linspace(max(1, nf[ok].min() * 0.8), nf[ok].max() * 1.1, 200)
            env = (r / ref) ** -0.5 * amp[ok][0] / amp.max()
            ax.plot(r, env, "k--", lw=0.8, label=r"$\propto n_f^{-1/2}$")
            ax.plot(-r, env, "k--", lw=0.8)
            ax.plot(nf[ok], amp[ok] / amp.max(), "ko", ms=3, label="fronts")
            ax.set_xlim(-1.2 * nf.max(), 1.2 * nf.max())
        g = float(a["gamma"].values[0])
        what = f"fitted γ = {g:.2f}" if np.isfinite(g) else "front: a precursor, no γ"
        ax.set_title(f"{_label(a)}  ({what})", fontsize=9)
        ax.set_ylabel(r"$\dot u_n / \max \dot u$")
        ax.legend(fontsize=7, ncol=3)
    axes[-1, 0].set_xlabel(r"$n - n_0$")
    fig.tight_layout()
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
    ax.legend(fontsize=7)
    for r in (-1.0, 0.0):
        bx.axhline(r, ls="--", lw=0.8, color="0.4")
    bx.set_ylabel(r"$d\langle\log_{10}\Lambda\rangle / d\log_{10} t$")
    bx.set_xlabel(r"$\log_{10} t$")
    return fig


def plot_dvd(analyses):
    """log10 xi_n of one realization against n - n0 and log10 t, with the energy's leading
    edges drawn over it; one panel per run."""
    plt = _plt()
    have = _need(analyses, "log10_dvd_map", "dvd", "run with observe.lyapunov and observe.dvd")
    fig, axes = plt.subplots(len(have), 1, figsize=(6.5, 3.2 * len(have)), squeeze=False)
    for ax, a in zip(axes[:, 0], have):
        z = a["log10_dvd_map"].values
        x = a["dvd_map_offset"].values
        lt = np.log10(a["dvd_time"].values)
        finite = z[np.isfinite(z)]
        vmax = finite.max() if finite.size else 0.0
        im = ax.pcolormesh(x, lt, z, shading="nearest", cmap="magma", vmin=vmax - 12,
                           vmax=vmax)
        fig.colorbar(im, ax=ax, label=r"$\log_{10} \xi_n$")
        fr = a["dvd_map_energy_front"].values
        ax.plot(fr[:, 0], lt, "c-", lw=1.0, label="energy front")
        ax.plot(fr[:, 1], lt, "c-", lw=1.0)
        ax.set_title(f"{_label(a)}, realization "
                     f"{a['log10_dvd_map'].attrs.get('realization', 0)}", fontsize=9)
        ax.set_ylabel(r"$\log_{10} t$")
        ax.legend(fontsize=7, loc="upper left")
    axes[-1, 0].set_xlabel(r"$n - n_0$")
    fig.tight_layout()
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
KINDS: dict[str, Callable] = {k: _KINDS[k] for k in PLOT_KINDS}  # names.py: defined once


def plot(analyses: Sequence[xr.Dataset], kind: str, output: str | Path) -> Path:
    """Draw figure ``kind`` of the analyses into ``output`` (.png or .pdf)."""
    if kind not in KINDS:
        raise PlotError(f"unknown plot kind '{kind}' (allowed: {', '.join(KINDS)})")
    out = Path(output)
    if out.suffix.lower() not in (".png", ".pdf"):
        raise PlotError(f"output '{out}' must end in .png or .pdf")
    fig = KINDS[kind](list(analyses))
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=80 if kind in ("spacetime", "gaps", "dvd") else 110, bbox_inches="tight")
    _plt().close(fig)
    return out
