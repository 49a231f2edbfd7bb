#!/usr/bin/env python
"""The mode-space study as tables (docs/MODES.md), from the analysis files alone:

    python scripts/modes_tables.py ANALYSIS_FOLDER > tables.md

(a) each spectrum (SPECTRUM_alphaA_modes_analysis.nc): the band edge, the frequencies above
    which the mean mode is localized within LOCALIZED_LENGTH sites, the fraction of modes
    so localized, and <P_k>, <l_k> in bands of frequency;
(b) the single-bead excitations (sites/, sites_centre/): <P>, log10 <m2>, the energy left on
    n0, beta and log10 Lambda at a few times, with their bands;
(c), (d) the approach to equipartition (equipartition/, equipartition_size/,
    equal_energy_site/, equal_energy_mode/): <xi> at each decade with its band and the time of
    equipartition with its earliest and latest.
Sections whose files are missing are left out.
"""

from __future__ import annotations

import argparse
import math
import re
import sys
from pathlib import Path

import numpy as np
import xarray as xr

from granular_cli.analysis import value_at
from granular_cli.analysis.summary import run_label

#: a mode "is localized" when its mean localization length is below this (sites)
LOCALIZED_LENGTH = 10.0
#: bands of omega / omega_N (the mean top of the spectrum), for spectra of different alpha
FREQUENCY_BANDS = ((0.0, 0.1), (0.1, 0.3), (0.3, 0.5), (0.5, 0.7), (0.7, 0.9), (0.9, 1.01))


def number_of(name: str) -> float:
    """The first number after '=' in a sweep point's file name (inf if none)."""
    m = re.search(r"=([-+0-9.eE]+)", name)
    return float(m.group(1)) if m else math.inf


def numbers_of(name: str) -> tuple:
    """Every number after an '=' in a sweep point's file name, in order: the sort key of the
    points of a sweep over several keys."""
    return tuple(float(x.rstrip(".")) for x in re.findall(r"=([-+0-9.eE]+?)(?=_|\.nc|_analysis)",
                                                          name))


def fmt(x: float, digits: int = 3) -> str:
    if x is None or not np.isfinite(x):
        return "–"
    return f"{x:.{digits}g}"


def at(ds: xr.Dataset, var: str, t: float) -> float:
    """var (over one time coordinate) at the sample nearest t, NaN more than 1% beyond the
    run (analysis.value_at)."""
    return value_at(ds[ds[var].dims[0]].values, ds[var].values, t, above=0.01, below=None)


def spectra(folder: Path) -> list[str]:
    files = sorted(folder.glob("spectrum_alpha*_modes_analysis.nc"))
    if not files:
        return []
    out = ["## (a) The spectrum", "",
           f"A mode counts as localized when its mean localization length ⟨ℓ_k⟩ (over "
           f"realizations, at each index k) is below {LOCALIZED_LENGTH:g} sites.", "",
           "| α | N × realizations | ω_N (mean) | localized from ω ≈ | localized modes | "
           "⟨P_k⟩ of the top 10% | ⟨ℓ_k⟩ of the top 10% |",
           "|---|---|---|---|---|---|---|"]
    bands = []
    for f in files:
        a = xr.open_dataset(f)
        w, P = a["frequency_mean"].values, a["mode_participation_mean"].values
        ell = a["localization_length_mean"].values
        loc = ell < LOCALIZED_LENGTH
        # the lowest frequency from which every mean mode above is localized
        above = np.flatnonzero(~loc)
        start = w[above[-1] + 1] if above.size and above[-1] + 1 < w.size else (
            w[0] if not above.size else float("nan"))
        top = slice(int(0.9 * w.size), None)
        alpha = a.attrs["alpha"]
        out.append(f"| {alpha:g} | {a.attrs['N']} × {a.attrs['realizations_used']} | "
                   f"{fmt(w[-1], 4)} | {fmt(start, 3)} | {loc.mean():.1%} | "
                   f"{fmt(np.mean(P[top]))} | {fmt(np.mean(ell[top]))} |")
        row = [f"{alpha:g}"]
        for lo, hi in FREQUENCY_BANDS:
            m = (w >= lo * w[-1]) & (w < hi * w[-1])
            row.append(f"{m.mean():.0%}: {fmt(np.mean(P[m]))} / {fmt(np.mean(ell[m]))}"
                       if m.any() else "–")
        bands.append(row)
    out += ["", "By band of ω / ω_N (ω_N: the mean top of the spectrum): the share of the modes "
            "in it, then the mean ⟨P_k⟩ / ⟨ℓ_k⟩ of its modes.", "",
            "| α | " + " | ".join(f"{lo:g}–{min(hi, 1):g}" for lo, hi in FREQUENCY_BANDS)
            + " |",
            "|---|" + "---|" * len(FREQUENCY_BANDS)]
    out += ["| " + " | ".join(r) + " |" for r in bands]
    return out + [""]


def sites(folder: Path, times=(100.0, 1000.0, 10000.0)) -> list[str]:
    groups = []
    for sub, label in (("sites", None), ("sites_centre", "n0 as drawn")):
        for f in sorted((folder / sub).glob("*_analysis.nc"), key=lambda p: p.name):
            groups.append((f, label))
    if not groups:
        return []
    out = ["## (b) Single-bead excitations chosen by their modes", "",
           "Per group: the bead (`most`: the largest share of its linear energy in the top 10% "
           "of the spectrum; `least`: the smallest; `n0 as drawn`: the central bead, whatever "
           "its modes), then at each time ⟨P⟩ (± its standard error), log10 ⟨m2⟩, the mean "
           "energy fraction left on n0, log10 Λ (mean over the chains, with its band), and β "
           "at t_max with its band.", "",
           "| u | bead | t | ⟨P⟩ | log10 ⟨m2⟩ | E(n0)/E | log10 Λ [band] |",
           "|---|---|---|---|---|---|---|"]
    betas = []
    for f, label in groups:
        a = xr.open_dataset(f)
        name = f.name
        u = a.attrs.get("amplitude", number_of(name))
        bead = label or a.attrs.get("overlap", "?")
        for t in times:
            P, sem = at(a, "participation_mean", t), at(a, "participation_sem", t)
            lyap = "–"
            if "log10_lyapunov_mean" in a:
                lyap = (f"{fmt(at(a, 'log10_lyapunov_mean', t))} "
                        f"[{fmt(at(a, 'log10_lyapunov_ci_low', t))}, "
                        f"{fmt(at(a, 'log10_lyapunov_ci_high', t))}]")
            out.append(f"| {u:g} | {bead} | {t:g} | {fmt(P)} ± {fmt(sem, 2)} | "
                       f"{fmt(at(a, 'log10_m2_mean', t))} | "
                       f"{fmt(at(a, 'center_energy_mean', t), 2)} | {lyap} |")
        slope = (f"{fmt(a.attrs.get('lyapunov_slope_centered'))} "
                 f"[{fmt(a.attrs.get('lyapunov_slope_centered_ci_low'))}, "
                 f"{fmt(a.attrs.get('lyapunov_slope_centered_ci_high'))}]"
                 if "lyapunov_slope_centered" in a.attrs else "–")
        chaotic = (f"{float(a['chaotic_fraction'].values[-1]):.2f}"
                   if "chaotic_fraction" in a else "–")
        betas.append(f"| {u:g} | {bead} | {fmt(a.attrs.get('beta_last'))} "
                     f"[{fmt(a.attrs.get('beta_last_ci_low'))}, "
                     f"{fmt(a.attrs.get('beta_last_ci_high'))}] | "
                     f"{fmt(float(a['participation_star']))} | {slope} | {chaotic} |")
    out += ["", "β at t_max, ⟨P⟩* (P averaged over the second half of the run), the slope "
            "d⟨log10 Λ⟩/d log10 t where the centred fit last applies (−1: regular; → 0: "
            "chaotic) and the fraction of chains whose Λ decade slope is above −0.5 at t_max "
            "(docs/CHAOS.md).", "",
            "| u | bead | β(t_max) [band] | ⟨P⟩* | slope of Λ [band] | chaotic |",
            "|---|---|---|---|---|---|"] + betas
    return out + [""]


def equipartition(folder: Path, subs, title: str, decades) -> list[str]:
    files = [f for s in subs for f in sorted((folder / s).glob("*_analysis.nc"),
                                             key=lambda p: (numbers_of(p.name), p.name))]
    if not files:
        return []
    out = [f"## {title}", "",
           "⟨ξ⟩ = ⟨e^S⟩ / N at each decade (its bootstrap band), and the time of "
           "equipartition: the first sample at which ⟨ξ⟩ reaches the level e^(γ−1)(1 − 0.05) "
           "= 0.622 (earliest and latest: the band's edges reaching it; – where never).", "",
           "| run | N | " + " | ".join(f"t = {t:g}" for t in decades)
           + " | t_eq [earliest, latest] |",
           "|---|---|" + "---|" * len(decades) + "---|"]
    for f in files:
        a = xr.open_dataset(f)
        cells = []
        for t in decades:
            m = at(a, "mode_fraction_mean", t)
            cells.append("–" if not np.isfinite(m) else
                         f"{m:.3f} [{at(a, 'mode_fraction_ci_low', t):.3f}, "
                         f"{at(a, 'mode_fraction_ci_high', t):.3f}]")
        te = [a.attrs.get(k, float("nan")) for k in
              ("equipartition_time", "equipartition_time_earliest", "equipartition_time_latest")]
        out.append(f"| {run_label(a.attrs)} | {a.attrs.get('N')} | "
                   + " | ".join(cells) + f" | {fmt(te[0], 2)} [{fmt(te[1], 2)}, "
                   f"{fmt(te[2], 2)}] |")
    return out + [""]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("folder", type=Path, help="the study's analysis folder")
    args = ap.parse_args(argv)
    if not args.folder.is_dir():
        print(f"error: {args.folder} is not a folder", file=sys.stderr)
        return 2
    lines = ["# The mode-space study: tables", "",
             f"Made by `python scripts/modes_tables.py {args.folder}` from the analysis files "
             f"there (docs/MODES.md).", ""]
    lines += spectra(args.folder)
    lines += sites(args.folder)
    lines += equipartition(args.folder, ("equipartition", "equipartition_size",
                                         "equipartition_sites"),
                           "(c) Equipartition in short chains",
                           (10, 100, 1e3, 1e4, 1e5, 1e6))
    lines += equipartition(args.folder, ("equal_energy_site", "equal_energy_mode"),
                           "(d) One mode against one bead, at equal energy",
                           (10, 100, 1e3, 1e4, 1e5))
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
