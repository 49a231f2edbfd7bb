#!/usr/bin/env python
"""Markdown tables of the reproduction, read from the analysis files of scripts/reproduce_paper.sh.

    python scripts/paper_tables.py [ANALYSIS_DIR]      # default docs/paper/analysis

One table per config folder (fig2_harmonic_displacement, fig4_displacement, ...), one row per
analysis file, with what docs/REPRODUCTION.md compares against the paper (docs/REPRODUCTION.md):

  R          realizations used (of the total)
  beta       beta at t_max with its 95% bootstrap band (one-sided LOWESS and stencils at the
             end of the run: it trails a beta that still changes)
  beta_c     beta where the centred LOWESS window and stencil last apply, at t_c, with its band
  beta >= 1e2  the smallest beta for t >= 10^2 and where it is (Fig. 5's local minimum),
             and the largest (how flat beta is after 10^2: Fig. 4's saturation)
  <P> 1e2-1e3  <P> time-averaged over 10^2 <= t <= 10^3 (the plateau of Figs. 5 and 10), with
             its min-max over that range
  <P>*       <P> time-averaged over t_max/2 <= t <= t_max, with its standard error
  h_n0       <h_{N/2}> at t = 10, 10^3 and t_max
  eta        profile tail slopes at the profile times, fitted beyond the core
             (100 <= |n - n0| <= t/4, the analysis' eta); in brackets eta_inner, the same from
             10 <= |n - n0|, which includes the localized core
  gaps       realizations with contact n0 open at t = 0; with a contact |n - n0| <= 4 open at
             some kick (ever); with any observed contact ever open; then the largest gap
             probability of the snapshots and, in brackets, the largest mean over the last
             tenth of the run ("ever" only in runs from granchain 0.3 on: "–" before)
  gamma      front exponent (amplitude ~ n_f^gamma) of the first velocity realization, only
             where every snapshot's front is a pulse ("precursor": the front is a small linear
             precursor ahead of a localized core, gamma means nothing there)
  pulse      at the last velocity snapshot: front position n_f (the leading edge) and the full
             width at half maximum (beads) of the leading pulse (Fig. 8's "~100 beads")
  max err    the largest |dE/E| of any realization, and how many exceeded the tolerance 1e-4

Numbers only: the comparison with the paper is written in docs/REPRODUCTION.md.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import xarray as xr

from granular_cli.analysis import (centred_index, leading_pulse, pulse_width, time_average,
                                   value_at)


def _at(t, y, t0):
    """y at the sample nearest to t0 (nan when t0 lies outside the run by more than 1e-4:
    analysis.value_at)."""
    return value_at(t, y, t0)


def _g(x, fmt=".2g"):
    return "–" if not np.isfinite(x) else format(x, fmt)


def row(a: xr.Dataset) -> list[str]:
    t = a["time"].values
    tmax = float(t[-1])
    used, total = int(a.attrs["realizations_used"]), int(a.attrs["realizations_total"])
    R = f"{used}" if used == total else f"{used} of {total}"
    band = (f" [{a.attrs['beta_last_ci_low']:.2f}, {a.attrs['beta_last_ci_high']:.2f}]"
            if "beta_last_ci_low" in a.attrs else "")
    beta = f"{a.attrs['beta_last']:.2f}{band}"
    bt, b = a["beta_time"].values, a["beta"].values
    kc = centred_index(b.size, int(a.attrs.get("beta_end_points", 0)))
    band_c = (f" [{a['beta_ci_low'].values[kc]:.2f}, {a['beta_ci_high'].values[kc]:.2f}]"
              if "beta_ci_low" in a else "")
    beta_c = f"{b[kc]:.2f}{band_c} at {bt[kc]:.3g}"
    sel = bt >= 100
    if sel.any() and tmax >= 1000:
        i = np.argmin(np.where(sel, b, np.inf))
        bmin = f"{b[i]:.2f} at {bt[i]:.0f}; max {np.max(b[sel]):.2f}"
    else:
        bmin = "–"
    P = a["participation_mean"].values
    if tmax >= 1000:
        inside = (t >= 100) & (t <= 1000)
        plateau = (f"{float(time_average(t, P, 100.0, 1000.0)[0]):.1f} "
                   f"({P[inside].min():.1f}–{P[inside].max():.1f})")
    else:
        plateau = "–"
    ps = a["participation_star"]
    se = ps.attrs.get("standard_error", float("nan"))
    pstar = f"{float(ps):.1f} ± {se:.1f}" if np.isfinite(se) else f"{float(ps):.1f}"
    h = a["center_energy_mean"].values
    h_n0 = " / ".join(_g(_at(t, h, t0)) for t0 in (10.0, 1000.0, tmax))
    if "eta" in a:
        eta = ", ".join(f"{x:.2f}" for x in a["eta"].values)
        if "eta_inner" in a:
            eta += " (" + ", ".join(f"{x:.2f}" for x in a["eta_inner"].values) + ")"
    else:
        eta = "–"
    if "gap_probability" in a:
        g = a["gap_probability"]
        gt = a["gap_time"].values
        late = g.values[gt >= 0.9 * tmax].mean(axis=0).max() if (gt >= 0.9 * tmax).any() else 0
        count = (lambda k: f"{round(a.attrs[k] * used)}" if k in a.attrs else "–")
        gaps = (f"{count('gap_open_t0_n0')} / {count('gap_ever_near')} / "
                f"{count('gap_ever_any')}; {float(g.max()):.2f} ({late:.3f})")
    else:
        gaps = "–"
    gamma = "–"
    if "gamma" in a:
        g0 = float(a["gamma"][0])
        gamma = f"{g0:.2f}" if np.isfinite(g0) else "precursor"
    if "velocity_normalized" in a:
        v = a["velocity_normalized"].values[0, -1]
        n0 = int(np.flatnonzero(a["offset"].values == 0)[0])
        gamma += f"; n_f {leading_pulse(v, n0)[0]}, FWHM {pulse_width(v, n0)}"
    err = a["energy_error_max"].values
    over = int((err > 1e-4).sum())
    maxerr = f"{np.nanmax(err):.1e}" + (f" ({over} > 1e-4)" if over else "")
    return [a.attrs.get("label", "?"), f"{a.attrs['method']} {a.attrs['dt']:g}", R, beta,
            beta_c, bmin, plateau, pstar, h_n0, eta, gaps, gamma, maxerr]


HEAD = ["run", "method dt", "R", "β(t_max) [95%], one-sided", "β_c [95%] at t_c, centred",
        "β for t ≥ 10²: min at t; max", "⟨P⟩ 10²–10³ (range)",
        "⟨P⟩*", "⟨h_{N/2}⟩ 10 / 10³ / t_max", "η, r ≥ 100 (r ≥ 10)",
        "gaps: t = 0 / ever near / ever; max (late)", "γ; pulse", "max \\|ΔE/E\\|"]


def table(files: list[Path]) -> str:
    lines = ["| " + " | ".join(HEAD) + " |", "|" + "---|" * len(HEAD)]
    for f in files:
        with xr.open_dataset(f) as a:
            lines.append("| " + " | ".join(row(a)) + " |")
    return "\n".join(lines)


def _amplitude_key(f: Path):
    with xr.open_dataset(f) as a:
        return (a.attrs.get("model", ""), float(a.attrs.get("alpha", 0)),
                float(a.attrs.get("amplitude", 0)))


def main(argv: list[str]) -> int:
    root = Path(argv[1]) if len(argv) > 1 else Path("docs/paper/analysis")
    folders = sorted(p for p in root.iterdir() if p.is_dir()) if root.is_dir() else []
    if not folders:
        print(f"paper_tables: no analysis folders under {root} "
              "(run scripts/reproduce_paper.sh first)", file=sys.stderr)
        return 2
    for d in folders:
        files = sorted(d.glob("*_analysis.nc"), key=_amplitude_key)
        if files:
            print(f"### {d.name}\n\n{table(files)}\n")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
