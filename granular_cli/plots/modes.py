"""Mode-space figures (docs/MODES.md): the spectrum of a modes analysis (density of states,
<P_k> and the localization length against frequency), the approach to equipartition <xi>(t)
and the modal energy shares against frequency."""

from __future__ import annotations

import numpy as np

from .base import _label, _need, _panels, _plt, _timeseries


def plot_spectrum(analyses):
    """g(omega), <P_k> and <l_k> against omega (log y for the last two), with their bands;
    one curve per modes analysis."""
    plt = _plt()
    have = _need(analyses, "density_of_states_mean", "spectrum",
                 "the analysis of a modes file: granchain modes SPEC.yaml")
    fig, axes = plt.subplots(3, 1, figsize=(6, 7.5), layout="constrained", sharex=True)
    rows = (("density_of_states", r"$g(\omega)$", False),
            ("participation_of_frequency", r"$\langle P_k \rangle$ [sites]", True),
            ("localization_length_of_frequency", r"$\langle \ell_k \rangle$ [sites]", True))
    for a in have:
        x = a["frequency_bin"].values
        for ax, (name, label, logy) in zip(axes, rows):
            (line,) = ax.plot(x, a[f"{name}_mean"].values, label=_label(a))
            if f"{name}_ci_low" in a:
                ax.fill_between(x, a[f"{name}_ci_low"].values, a[f"{name}_ci_high"].values,
                                color=line.get_color(), alpha=0.25, lw=0)
            ax.set_ylabel(label)
            if logy:
                ax.set_yscale("log")
    axes[0].legend()
    axes[-1].set_xlabel(r"$\omega_k / \omega_c$")
    return fig


def plot_equipartition(analyses):
    """<xi>(t) against log10 t with its band; the reference lines labelled in the legend below:
    the equipartition value e^(gamma-1), the level the equipartition time is read at, and each
    run's equipartition time (where <xi> first reaches the level)."""
    have = _need(analyses, "mode_fraction_mean", "equipartition", "run with observe.modes")
    from ..physics.modes import XI_EQUIPARTITION as xi_eq
    level = float(have[0].attrs.get("equipartition_level", xi_eq))
    times = [float(a.attrs.get("equipartition_time", np.nan)) for a in have]
    fig, ax = _timeseries(
        have, "time", "mode_fraction_mean",
        lo=lambda a: a["mode_fraction_ci_low"].values if "mode_fraction_ci_low" in a else None,
        hi=lambda a: a["mode_fraction_ci_high"].values if "mode_fraction_ci_high" in a else None,
        ylabel=r"$\langle \xi \rangle = \langle e^S \rangle / N$", logy=True,
        refs=((xi_eq, "--", rf"$e^{{\gamma-1}} = {xi_eq:.3f}$ (equipartition)"),
              (level, ":", rf"equipartition level {level:.3f} (the time is read here)")),
        vrefs=[(np.log10(te), "-.", r"equipartition time: $\langle \xi \rangle$ first "
                "reaches the level") for te in times if np.isfinite(te) and te > 0],
        band="bootstrap band")
    return fig


#: N <eps_k> below this is the round-off of the modal energies (a mode holding 1e-10 / N of
#: the energy, where a double's sum of N terms is good to about N 1e-16): the mode_energy
#: plot's y axis starts no lower
MODE_SHARE_FLOOR = 1e-10


def plot_mode_energy(analyses):
    """N <eps_k> against <omega_k> (or, where the excited mode differs between realizations,
    against frequency bins: mode_energy_share_of_frequency), one curve per mode time (log y;
    1 is equipartition; shares below MODE_SHARE_FLOOR, round-off, clipped); one panel per run,
    its legend beside the axes."""
    fig, panels = _panels(analyses, "mode_energy_share_mean", "mode_energy",
                          "run with observe.modes", 3.6, width=7)
    for ax, a in panels:
        if "mode_energy_share_of_frequency" in a:
            w = a["mode_frequency_bin"].values
            share = a["mode_energy_share_of_frequency"].values
            how = "averaged in frequency bins (the excited mode differs between realizations)"
            xlabel = r"$\omega / \omega_c$ (bin centres)"
        else:
            w = a["mode_frequency_mean"].values
            share = a["mode_energy_share_mean"].values
            how = "averaged by mode index"
            xlabel = r"$\langle \omega_k \rangle / \omega_c$"
        low = np.inf
        for j, t in enumerate(a["mode_time"].values):
            y = np.where(share[j] > 0, share[j], np.nan)
            ax.plot(w, y, lw=0.9, label=f"t = {t:g}")
            seen = y[np.isfinite(y) & (y >= MODE_SHARE_FLOOR)]
            low = min(low, seen.min()) if seen.size else low
        ax.axhline(1.0, ls="--", lw=0.8, color="0.4", label="equipartition")
        ax.set_yscale("log")
        top = np.nanmax(np.where(share > 0, share, np.nan)) if np.any(share > 0) else 10.0
        bottom = max(MODE_SHARE_FLOOR, low / 2) if np.isfinite(low) else MODE_SHARE_FLOOR
        ax.set_ylim(min(bottom, 0.5), max(top * 2, 2.0))
        ax.set_title(f"{_label(a)}\n{how}")
        ax.set_ylabel(r"$N \langle E_k / \sum E \rangle$")
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0))
        ax.set_xlabel(xlabel)
    return fig
