"""The spreading figures: m2, beta, P, <P>* against alpha, the amplitude map, h_n0."""

from __future__ import annotations

import math

import numpy as np
import xarray as xr

from ..ensemble.sweep import format_value
from .base import (_band_patch, _label, _need, _plt, _timeseries, run_legend)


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
        run_legend(ax, [*ax.get_legend().legend_handles, shaded])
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
_NOT_PARAMETERS = ("output.", "observe.", "checkpoint.", "ensemble.backend",
                   "ensemble.scheduler", "integration.window", "integration.retries")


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
#: the pstar plot sets its lines apart sideways by this fraction of the smallest alpha spacing
#: each (so that lines of equal <P>* stay visible), with a marker of their own
PSTAR_DODGE = 0.06
_MARKERS = ("o", "s", "^", "D", "v", "P", "X", "<", ">", "*")


def plot_pstar(analyses):
    """<P>* against alpha (Fig. 2d): one line per combination of the other parameters, each
    with its own marker and set apart sideways by PSTAR_DODGE of the alpha spacing (lines that
    overlap stay visible); the ticks are the alphas of the runs (a single alpha: one tick, the
    axis a half unit either side)."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(5, 4), layout="constrained")
    groups = pstar_groups(analyses)
    every = sorted({float(a.attrs.get("alpha", np.nan)) for _, g in groups for a in g
                    if math.isfinite(float(a.attrs.get("alpha", np.nan)))})
    spacing = float(np.diff(every).min()) if len(every) > 1 else 1.0
    alphas = set()
    for i, (label, group) in enumerate(groups):
        al = np.array([float(a.attrs.get("alpha", np.nan)) for a in group])
        ps = np.array([float(a["participation_star"]) for a in group])
        se = np.array([float(a["participation_star"].attrs.get("standard_error", np.nan))
                       for a in group])
        o = np.argsort(al)
        shift = (i - (len(groups) - 1) / 2) * PSTAR_DODGE * spacing
        ax.errorbar(al[o] + shift, ps[o], yerr=se[o], marker=_MARKERS[i % len(_MARKERS)],
                    ms=5, capsize=3, label=label or None)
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
        fig.legend(loc="outside lower center", title="lines set apart sideways to stay visible")
    return fig


def _chain_of(a) -> tuple:
    """What decides the bands of a file's chain: its beads (Chain.hash of its realization 0,
    rebuilt from the file's spec: the same radii, masses and contacts whatever the keys that
    do not enter them) and its precompression (no linear spectrum without).  Only a periodic
    chain has gaps (analysis.modes), and it draws nothing from its seed; a chain of another
    kind is told by its kind alone."""
    import yaml

    from ..interface.spec import SpecError, spec_from_dict
    from ..physics.initial import make_chain
    from .base import PlotError

    d = yaml.safe_load(a.attrs.get("spec", "{}")) or {}
    kind = ((d.get("chain") or {}).get("beads") or {}).get("kind", "radii")
    if kind != "periodic":
        return (kind,)
    try:
        spec = spec_from_dict(d)
    except SpecError as exc:
        raise PlotError(f"plot kind 'transmission': the spec of '{_label(a)}' is not one this "
                        f"granchain reads ({exc})") from None
    return (kind, make_chain(spec, 0).hash, spec.chain.precompression)


def plot_transmission(analyses):
    """The right wall's RMS force against the drive's frequency (a sweep of driven runs), one
    line per combination of the other parameters (e.g. the drive's amplitude), with its
    standard error over realizations; where a modes analysis of the same chain is among the
    files (granchain modes of a periodic chain), its gaps shaded: the linear chain's bands."""
    from .base import PlotError

    plt = _plt()
    runs = [a for a in analyses if "force_rms_right_mean" in a.attrs]
    if not runs:
        raise PlotError("plot kind 'transmission' needs the analysis of driven runs "
                        "(excitation.kind: drive), one per frequency")
    gaps = [a for a in analyses if "gap_low_mean" in a]
    for m in gaps[:1]:  # one chain's bands, of the runs' chain
        other = [a for a in runs if _chain_of(a) != _chain_of(m)]
        if other:
            raise PlotError(f"plot kind 'transmission': the modes analysis "
                            f"'{m.encoding.get('source', m.attrs.get('label'))}' is of another "
                            f"chain than the run '{_label(other[0])}' (their beads or "
                            f"precompression differ): give the modes analysis of the runs' "
                            f"chain")
    fig, ax = plt.subplots(figsize=(6.4, 4.4), layout="constrained")
    for i, (label, group) in enumerate(pstar_groups(runs, "excitation.frequency",
                                                    ignore=("integration.", "ensemble."))):
        w = np.array([float(a.attrs["excitation_frequency"]) for a in group])
        f = np.array([float(a.attrs["force_rms_right_mean"]) for a in group])
        se = np.array([float(a.attrs.get("force_rms_right_se", np.nan)) for a in group])
        o = np.argsort(w)
        ax.errorbar(w[o], f[o], yerr=np.nan_to_num(se[o]), marker=_MARKERS[i % len(_MARKERS)],
                    ms=4, capsize=3, label=label or "right wall")
    if gaps:  # one chain's bands
        edges = zip(gaps[0]["gap_low_mean"].values, gaps[0]["gap_high_mean"].values)
        for j, (lo, hi) in enumerate(edges):
            ax.axvspan(lo, hi, color="0.85", zorder=0,
                       label="gap of the linear chain (granchain modes)" if j == 0 else None)
    ax.set_yscale("log")
    ax.set_xlabel(r"drive frequency $w / \omega_c$")
    ax.set_ylabel(r"right wall's RMS force $/ F$")
    run_legend(ax, ax.get_legend_handles_labels()[0])
    return fig
