"""The figures along the chain: energy profiles, gap maps, space-time maps, velocity fronts."""

from __future__ import annotations


import numpy as np

from .base import (_label, _map_panel, _need, _panels, _plt)


#: the profile plot's y axis reaches this many decades below its highest <h_n> at most
PROFILE_DECADES = 14
#: ... and otherwise starts a factor 3 below this quantile of each curve's values within those
#: decades (the last sites of a front fall by hundreds of decades: they do not set the axis)
PROFILE_FLOOR_QUANTILE = 0.02


def _shade(color, j: int, n: int):
    """The run's colour for the j-th of its n profile times: lighter for the earlier ones."""
    from matplotlib.colors import to_rgb

    f = 0.55 * (n - 1 - j) / max(n - 1, 1)  # the last time: the colour itself
    return tuple(c + (1 - c) * f for c in to_rgb(color))


def plot_profile(analyses):
    """<h_n> against |n - n0| (log-log; the two sides averaged), one colour per run, lighter
    for earlier times, each curve labelled with its eta; an eta fitted over sites spanning
    less than ETA_NARROW_FACTOR in |n - n0| (analyze warns of it) is marked † and said so in
    the legend.  Slope guides -5/2 and -3/2 from |n - n0| = 10; the y axis clipped near the
    data (PROFILE_FLOOR_QUANTILE, at most PROFILE_DECADES below the top)."""
    from matplotlib.lines import Line2D

    from ..analysis import ETA_NARROW_FACTOR, symmetrized_profile

    plt = _plt()
    have = _need(analyses, "energy_profile_mean", "profile", "run with observe.profiles")
    curves = sum(a.sizes["profile_time"] for a in have)
    fig, ax = plt.subplots(figsize=(6.4, 4.0 + 0.2 * ((curves + 3) // 2)),
                           layout="constrained")
    top, floor, anchor, rmax, marked = 0.0, np.inf, None, 10.0, False
    for i, a in enumerate(have):
        off = a["offset"].values
        times = a["profile_time"].values
        narrow = (a["eta_narrow"].values.astype(bool) if "eta_narrow" in a
                  else np.zeros(times.size, bool))
        for j, t in enumerate(times):
            r, h = symmetrized_profile(off, a["energy_profile_mean"].values[j])
            ok = h > 0
            eta = float(a["eta"].values[j])
            mark = "†" if narrow[j] else ""
            marked |= bool(narrow[j])
            ax.loglog(r[ok], h[ok], lw=1, color=_shade(f"C{i % 10}", j, times.size),
                      label=f"{_label(a)}, t={t:g} (η={eta:.2f}{mark})")
            if ok.any():
                top = max(top, h[ok].max())
                body = h[h >= h.max() * 10.0 ** -PROFILE_DECADES]
                floor = min(floor, np.quantile(body, PROFILE_FLOOR_QUANTILE) / 3)
            rmax = max(rmax, float(a["eta_r_max"].values[j]))
            if anchor is None and (r == 10).any():
                anchor = float(h[r == 10][0])
    r = np.logspace(1, np.log10(rmax), 10)
    for slope, ls in ((2.5, "--"), (1.5, ":")):
        ax.loglog(r, (anchor or top * 1e-2) * (r / 10) ** -slope, ls, color="k", lw=0.8,
                  label=f"slope −{slope}")
    handles = ax.get_legend_handles_labels()[0]
    if marked:
        handles.append(Line2D([], [], lw=0, label=f"† η fitted over less than a factor "
                                                  f"{ETA_NARROW_FACTOR:g} in |n − n0|: "
                                                  f"not to be trusted"))
    if top > 0:
        ax.set_ylim(max(floor, top * 10.0 ** -PROFILE_DECADES), top * 3)
    ax.set_xlabel(r"$|n - n_0|$")
    ax.set_ylabel(r"$\langle h_n \rangle$")
    fig.legend(handles=handles, loc="outside lower center", ncols=2)
    return fig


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
    from ..analysis import leading_pulse

    peak = abs(float(vn[leading_pulse(vn, n0)[1]]))
    return amp / peak if peak > 0 else 1.0


def plot_velocity(analyses):
    """u-dot_n of the first velocity realization at each snapshot time, in normalized velocity
    units (its normalized snapshots times each snapshot's max |u-dot|), the fronts
    (n_f, front amplitude) at their stored values and the n_f^-1/2 guide through the first,
    over the fronts' range."""
    fig, panels = _panels(analyses, "velocity_normalized", "velocity",
                          "run with observe.velocities", 3.4)
    for ax, a in panels:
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
    panels[-1][0].set_xlabel(r"$n - n_0$")
    return fig
