"""The chaos figures: Lambda(t), the deviation vector distribution and the alignment indices."""

from __future__ import annotations


import numpy as np

from .base import _label, _need, _panels, _plt, run_legend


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
    fig, panels = _panels(analyses, "log10_dvd_map", "dvd",
                          "run with observe.lyapunov and observe.dvd", 3.3)
    for ax, a in panels:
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
    panels[-1][0].set_xlabel(r"$n - n_0$")
    return fig


def plot_gali(analyses):
    """<log10 GALI_m> against log10 t with its bootstrap band, one colour per run and one line
    style per order, and the threshold of the GALI criterion; below, the chaotic fraction by
    GALI_m (the same styles) and, where the run has tangent dynamics for Lambda too, the one
    by Lambda's decade slope (a thick light line)."""
    from matplotlib.lines import Line2D

    from ..analysis.gali import GALI_THRESHOLD

    plt = _plt()
    have = _need(analyses, "log10_gali_mean", "gali", "run with observe.gali")
    fig, (ax, bx) = plt.subplots(2, 1, figsize=(6, 6.4), layout="constrained", sharex=True,
                                 height_ratios=(2, 1))
    styles = ("-", "--", ":", "-.")
    runs, orders = [], {}
    for a in have:
        lx = np.log10(a["time"].values)
        color = None
        for i, m in enumerate(a["gali_order"].values):  # one style per order, across runs
            ls = orders.setdefault(int(m), styles[len(orders) % len(styles)])
            (line,) = ax.plot(lx, a["log10_gali_mean"].values[:, i], ls=ls, color=color)
            color = line.get_color()
            if "log10_gali_ci_low" in a:
                ax.fill_between(lx, a["log10_gali_ci_low"].values[:, i],
                                a["log10_gali_ci_high"].values[:, i], color=color, alpha=0.2,
                                lw=0)
            bx.plot(lx, a["gali_chaotic_fraction"].values[:, i], color=color, ls=ls)
        runs.append(Line2D([], [], color=color, label=_label(a)))
        if "chaotic_fraction" in a:
            bx.plot(lx, a["chaotic_fraction"].values, color=color, lw=3.5, alpha=0.35)
    ax.axhline(np.log10(GALI_THRESHOLD), color="0.4", lw=0.8, ls="--")
    ax.set_ylabel(r"$\langle \log_{10} \mathrm{GALI}_m \rangle$")
    keys = [Line2D([], [], color="0.3", ls=ls, label=f"m = {m}") for m, ls in orders.items()]
    keys.append(Line2D([], [], color="0.4", lw=0.8, ls="--",
                       label=f"threshold {GALI_THRESHOLD:g}"))
    run_legend(ax, runs + keys)
    bx.set_ylim(-0.05, 1.05)
    bx.set_ylabel("chaotic fraction")
    bx.legend(handles=[Line2D([], [], color="0.3", label=r"by GALI$_m$ < threshold"),
                       Line2D([], [], color="0.3", lw=3.5, alpha=0.35,
                              label=r"by $\Lambda$'s slope")], loc="upper left")
    bx.set_xlabel(r"$\log_{10} t$")
    return fig
