"""The summary table of analysis Datasets (``granchain analyze`` prints it) and the legend
label of a run."""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

import numpy as np
import xarray as xr

from ..physics.laws import LAWS
from .chaos import CHAOS_SLOPE
from .gali import GALI_THRESHOLD, median_time
from .profiles import ETA_NARROW_FACTOR


def run_label(attrs: dict) -> str:
    """Legend label of a run from its parameters: model, alpha, u or u-dot, F = 0."""
    model = attrs.get("model", "?")
    amp = attrs.get("amplitude", float("nan"))
    sym = "u" if attrs.get("excitation") == "displacement" else "u̇"
    law = LAWS.get(model)  # a law this code does not know: its name as written
    linear = law is not None and law.linear  # the amplitude scales out of a linear chain
    beads = attrs.get("beads")  # chain.beads: its kind (the spread kinds keep their alpha)
    spread = beads in (None, "radii", "masses", "contacts")
    parts = [law.label if law else model]
    parts += ([f"α={attrs.get('alpha', float('nan')):g}"] if spread else []) + \
        ([beads] if beads not in (None, "radii") else [])
    which = ""  # a mode excitation: the mode asked for, by index or frequency
    if "excitation_mode" in attrs:
        which = f" k={int(attrs['excitation_mode'])}"
    elif "excitation_frequency" in attrs:
        which = f" ω={float(attrs['excitation_frequency']):g}"
    if "energy" in attrs:  # excitation.energy: each realization's amplitude gives it
        kind = attrs.get("excitation")
        parts.append(f"{'mode' + which if kind == 'mode' else kind} "
                     f"E={float(attrs['energy']):g}")
    elif attrs.get("excitation") == "drive":  # the left wall: u_0 = a r(t) sin(w t)
        parts.append(f"drive w={float(attrs.get('excitation_frequency', float('nan'))):g} "
                     f"a={amp:g}")
    elif attrs.get("excitation") == "mode":  # one normal mode, largest displacement a
        parts.append(f"mode{which}" if linear else f"mode{which} a={amp:g}")
    elif not linear:
        parts.append(f"{sym}={amp:g}")
    else:
        parts.append("displacement" if sym == "u" else "momentum")
    if "overlap" in attrs:  # the excited bead chosen by its share in the top band of modes
        parts.append(f"{attrs['overlap']} band share")
    if not int(attrs.get("precompression", 1)):
        parts.append("F=0")
    scene = _scene(attrs)
    if scene:
        parts.append(scene)
    return " ".join(parts)


def _scene(attrs: dict) -> str:
    """What acts on the chain besides its contacts, from the run's spec: dashpots "g=0.01"
    (dissipation.gamma), Kuwabara-Kono's "g_KK=0.01"; "" where nothing does (or the spec is not
    there to tell)."""
    import yaml

    try:
        spec = yaml.safe_load(attrs.get("spec", "")) or {}
    except yaml.YAMLError:
        return ""
    d = (spec.get("dissipation") or {}) if isinstance(spec, dict) else {}
    g = d.get("gamma")
    name = "g_KK" if d.get("kind") == "kuwabara_kono" else "g"
    return f"{name}={g:g}" if g is not None else ""


def _narrow_eta_times(a: xr.Dataset) -> dict:
    """{"eta": [t, ...], "eta_inner": [...]}: the profile times whose fit is flagged narrow
    (variables eta_narrow, eta_inner_narrow; older analysis files have none)."""
    return {name: [float(t) for t, f in zip(a["profile_time"].values, a[f"{name}_narrow"].values)
                   if f]
            for name in ("eta", "eta_inner") if f"{name}_narrow" in a}


def _gali_orders(a: xr.Dataset) -> list[tuple[int, float, float, float]]:
    """(m, <log10 GALI_m>, the fraction below GALI_THRESHOLD, the median first time below it),
    at t_max, for each order m the run asked (none without observe.gali)."""
    if "gali_chaotic_fraction" not in a:
        return []
    frac = a["gali_chaotic_fraction"].values[-1]  # (time, gali_order): at t_max
    log10 = a["log10_gali_mean"].values[-1]
    times = a["gali_chaos_time"].values  # (realization, gali_order)
    return [(int(m), float(log10[i]), float(frac[i]), median_time(times[:, i]))
            for i, m in enumerate(a["gali_order"].values)]


def summary_row(a: xr.Dataset) -> dict:
    """One row of the summary table of an analysis Dataset."""
    return {
        "run": a.attrs.get("source_run", "?"),
        "label": a.attrs.get("label", ""),
        "R": int(a.attrs.get("realizations_used", 0)),
        "t": a.attrs.get("beta_last_time", float("nan")),
        "beta": a.attrs.get("beta_last", float("nan")),
        "ci": (a.attrs.get("beta_last_ci_low", float("nan")),
               a.attrs.get("beta_last_ci_high", float("nan"))),
        "beta_c": a.attrs.get("beta_centered", float("nan")),
        "t_c": a.attrs.get("beta_centered_time", float("nan")),
        "P*": float(a["participation_star"]),
        "P*_se": float(a["participation_star"].attrs.get("standard_error", float("nan"))),
        "max_err": a.attrs.get("energy_error_max", float("nan")),
        "lyapunov": a.attrs.get("lyapunov_last", float("nan")),
        "lyapunov_slope": a.attrs.get("lyapunov_slope_centered", float("nan")),
        "chaotic": a.attrs.get("chaotic_fraction_last", float("nan")),
        "P_dvd": a.attrs.get("dvd_participation_last", float("nan")),
        "dvd_distance": a.attrs.get("dvd_energy_distance_relative_last", float("nan")),
        "gali": _gali_orders(a),
        "sigma_1": (float(a.attrs["lyapunov_spectrum_last"][0])
                    if "lyapunov_spectrum_last" in a.attrs else float("nan")),
        "eta_narrow": _narrow_eta_times(a),
        **_mode_space(a),
        **_scene_numbers(a),
    }


def _scene_numbers(a: xr.Dataset) -> dict:
    """Of a driven run: the drive's frequency, each wall's RMS force with its standard error
    and their ratio (analysis/scene.py); of a damped run without a drive: the share of the
    energy kept at t_max; else nothing."""
    out = {}
    if "force_rms_right_mean" in a.attrs:
        out["drive"] = {k: float(a.attrs.get(k, float("nan"))) for k in (
            "excitation_frequency", "force_rms_left_mean", "force_rms_left_se",
            "force_rms_right_mean", "force_rms_right_se", "transmission")}
    if "energy_left_last" in a.attrs:
        out["energy_left"] = float(a.attrs["energy_left_last"])
    return out


def _scene_line(r: dict) -> str:
    """The summary's line of a driven or damped run ('' for others)."""
    name = Path(str(r["run"])).name
    if "drive" in r:
        d = r["drive"]
        return (f"{name}: drive w = {d['excitation_frequency']:g}: RMS wall force left "
                f"{d['force_rms_left_mean']:.3g} ± {d['force_rms_left_se']:.2g}, right "
                f"{d['force_rms_right_mean']:.3g} ± {d['force_rms_right_se']:.2g} (units of F, "
                f"second half of the run); transmission right/left {d['transmission']:.3g}")
    if "energy_left" in r:
        return f"{name}: dashpots: H(t_max) / H(0) = {r['energy_left']:.3g} (the energy kept)"
    return ""


def _mode_space(a: xr.Dataset) -> dict:
    """Of a run with observe.modes: <xi> at its last sample with the band, the equipartition
    level and time (NaN: not reached) with their band (analysis/modes.py); else nothing."""
    if "mode_fraction_mean" not in a:
        return {}
    xi = a["mode_fraction_mean"]
    last = lambda v: float(a[v].values[-1]) if v in a else float("nan")  # noqa: E731
    return {"xi": float(xi.values[-1]), "xi_t": float(a[xi.dims[0]].values[-1]),
            "xi_ci": (last("mode_fraction_ci_low"), last("mode_fraction_ci_high")),
            "xi_eq": a.attrs.get("equipartition_level", float("nan")),
            "t_eq": a.attrs.get("equipartition_time", float("nan")),
            "t_eq_ci": (a.attrs.get("equipartition_time_earliest", float("nan")),
                        a.attrs.get("equipartition_time_latest", float("nan")))}


def format_summary(rows: Sequence[dict]) -> str:
    """The summary table: beta at t_max (``beta*``: one-sided, it trails a beta that still
    changes) with its band, and beta where the centred stencil last applies (``beta_c`` at
    ``t_c``); then one warning line for each run with an eta fitted over too narrow a range."""
    pw = max([28] + [len(r["label"]) for r in rows])  # the parameters column: every label whole
    head = (f"{'run':28s} {'parameters':{pw}s} {'R':>4s} {'t':>8s} {'beta*':>6s} "
            f"{'beta* band':>15s} {'t_c':>8s} {'beta_c':>6s} {'<P>*':>12s} "
            f"{'max energy err':>14s}")
    lines = [head, "-" * len(head)]
    for r in rows:
        band = f"[{r['ci'][0]:.2f}, {r['ci'][1]:.2f}]" if np.isfinite(r["ci"][0]) else "-"
        pst = f"{r['P*']:.1f}±{r['P*_se']:.1f}" if np.isfinite(r["P*_se"]) else f"{r['P*']:.1f}"
        lines.append(f"{Path(str(r['run'])).name[-28:]:28s} {r['label']:{pw}s} {r['R']:4d} "
                     f"{r['t']:8.3g} {r['beta']:6.2f} {band:>15s} {r.get('t_c', np.nan):8.3g} "
                     f"{r.get('beta_c', np.nan):6.2f} {pst:>12s} {r['max_err']:14.2e}")
    # the runs with tangent dynamics (Lambda(t_max) is NaN where some realization still has
    # Lambda <= 0 at t_max; its chaotic fraction is still defined)
    chaos = [r for r in rows if np.isfinite(r.get("lyapunov", np.nan))
             or np.isfinite(r.get("chaotic", np.nan))]
    if chaos:  # the runs with tangent dynamics: Lambda(t_max), its slope and chaotic fraction
        lines.append("")
        h2 = (f"{'run':28s} {'parameters':{pw}s} {'Lambda(t_max)':>13s} {'slope_c':>8s} "
              f"{'chaotic':>8s} {'P_dvd':>8s} {'dvd-E/sqrt(m2)':>14s}")
        lines += [h2, "-" * len(h2)]
        for r in chaos:
            lines.append(f"{Path(str(r['run'])).name[-28:]:28s} {r['label']:{pw}s} "
                         f"{r['lyapunov']:13.3e} {r['lyapunov_slope']:8.2f} {r['chaotic']:8.2f} "
                         f"{r['P_dvd']:8.1f} {r['dvd_distance']:14.2f}")
    galis = [r for r in rows if r.get("gali")]
    if galis:  # the runs with observe.gali: the verdicts of each order asked
        lines.append("")
        h3 = (f"{'run':28s} {'parameters':{pw}s} {'m':>3s} {'log10 GALI_m':>12s} "
              f"{'GALI_m<thr':>10s} {'t(median)':>10s} {'sigma_1':>9s}")
        lines += [h3, "-" * len(h3)]
        for r in galis:
            lines += [f"{Path(str(r['run'])).name[-28:]:28s} {r['label']:{pw}s} "
                      f"{m:3d} {log10:12.2f} {frac:10.2f} {t:10.3g} {r['sigma_1']:9.2e}"
                      for m, log10, frac, t in r["gali"]]
    lines += [_mode_space_line(r) for r in rows if "xi" in r]
    lines += [line for line in map(_scene_line, rows) if line]
    lines.append("beta* at t_max comes from one-sided LOWESS and stencils and trails a beta that "
                 "still changes; beta_c is beta where the centred ones last apply (t_c)")
    if chaos:
        lines.append(f"Lambda(t_max) = 10^<log10 Lambda>; slope_c: d<log10 Lambda>/d log10 t where "
                     f"centred (-1 regular, -> 0 chaotic); chaotic: fraction with a decade slope "
                     f"> {CHAOS_SLOPE:g} at t_max; P_dvd: <P> of the deviation vector "
                     f"distribution; dvd-E: <|its centroid - the energy's|> / sqrt(m2), at t_max")
    if galis:
        lines.append(f"GALI_m: a line per order asked, at t_max (<log10>); GALI_m<thr: fraction "
                     f"of realizations whose GALI_m fell below {GALI_THRESHOLD:g}; t(median): "
                     f"the median first time it did (never: latest); sigma_1: <sigma_1(t_max)>")
    lines += [w for w in map(_narrow_eta_warning, rows) if w]
    return "\n".join(lines)


def _mode_space_line(r: dict) -> str:
    """One line of a run with modes: <xi> at its last time, the equipartition time."""
    lo, hi = r["xi_ci"]
    band = f" [{lo:.3f}, {hi:.3f}]" if np.isfinite(lo) else ""
    t_eq = (f"equipartition (xi = {r['xi_eq']:.3f}) at t = {r['t_eq']:.3g} "
            f"[{r['t_eq_ci'][0]:.3g}, {r['t_eq_ci'][1]:.3g}]" if np.isfinite(r["t_eq"]) else
            f"equipartition (xi = {r['xi_eq']:.3f}) not reached by t = {r['xi_t']:.3g}")
    return (f"{Path(str(r['run'])).name}: modes: <xi> = {r['xi']:.3f}{band} at t = "
            f"{r['xi_t']:.3g}; {t_eq}")


def narrow_eta_warnings(analyses) -> list[str]:
    """The summary's warning lines of the analyses whose eta fits are flagged narrow (the
    CLI prints them also where the summary is not: warnings are never silenced by -q)."""
    return [w for w in (_narrow_eta_warning(summary_row(a)) for a in analyses) if w]


def _narrow_eta_warning(r: dict) -> str:
    """The warning line of a summary row whose eta fits are flagged narrow, else ''."""
    flagged = [f"{name} at t = {', '.join(f'{t:g}' for t in times)}"
               for name, times in r.get("eta_narrow", {}).items() if times]
    if not flagged:
        return ""
    return (f"warning: {Path(str(r['run'])).name}: {'; '.join(flagged)} fitted over less than a "
            f"factor {ETA_NARROW_FACTOR:g} in |n - n0|, too narrow a range to trust (the "
            f"*_narrow flags; docs/ANALYSIS.md)")
