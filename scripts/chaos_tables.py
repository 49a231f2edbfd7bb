#!/usr/bin/env python
"""The table of the chaos study (docs/CHAOS.md), from the analysis files of
scripts/reproduce_chaos.sh.

    python scripts/chaos_tables.py [ANALYSIS_DIR]     # default docs/chaos/analysis

One row per analysis file (a run, or a point of a sweep folder):
  R, dt          realizations used; the time step (and how many realizations kept dt/2)
  Lambda(t)      10^<log10 Lambda> at t = 10^2, 10^3 and t_max
  slope_c        d<log10 Lambda>/d log10 t where the centred LOWESS window last applies (at
                 t_c), with its 95% bootstrap band: -1 regular, towards 0 chaotic
  chaotic        fraction of realizations whose decade slope exceeds -0.5 at 10^2, 10^3, t_max
  onset          median time from which a realization chaotic at t_max stays chaotic
  P_dvd / P      the participation numbers of the DVD and of the energy at t_max
  distance       <|DVD centroid - energy centroid|> at t_max, in sites and in units of sqrt(m2)
  max err        the largest |dE/E|

Then, for the runs with observe.gali, a second table (docs/CHAOS.md, "GALI and SALI"):
  sigma          <sigma_i(t_max)> of the spectrum's top: i = 1, 2 and the last (k)
  log10 GALI_m   <log10 GALI_m(t_max)> for each order, with the 95% band of the first
  below 1e-8     fraction of realizations whose GALI_m fell below 1e-8 by t_max, each order
  t(GALI_m)      median first time GALI_m < 1e-8 for each order (a realization that never
                 fell counts as the latest; – where that is the median)
  decay          d<log10 GALI_m>/d log10 t over the last decade [t_max/10, t_max] (least
                 squares), each order: a power law of t keeps it constant (regular motion,
                 GALI_m ~ t^-c), an exponential makes it steepen with t (chaos)
  k's decay      the same slope of the largest order over the decades ending at 10^2, 300 and
                 10^3: when the shape tells chaos from order
  Lambda         the chaotic fraction at t_max by Lambda's decade slope, and the median onset,
                 of the same orbits (observe.lyapunov of the same run)
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import xarray as xr

from granular_cli.analysis import value_at


def at(a: xr.Dataset, var: str, t: float) -> float:
    """var (on the sample times) at the last sample <= t (analysis.value_at, "last")."""
    return value_at(a["time"].values, a[var].values, t, how="last")


def fmt(x: float, spec: str = ".2f") -> str:
    return format(x, spec) if np.isfinite(x) else "–"


def row(path: Path) -> str:
    with xr.open_dataset(path) as a:
        at_ = a.attrs
        if "log10_lyapunov_mean" not in a or "log10_gali_mean" in a:
            return ""
        tmax = float(a["time"].values[-1])
        lam = [10 ** at(a, "log10_lyapunov_mean", t) for t in (1e2, 1e3, tmax)]
        fr = [at(a, "chaotic_fraction", t) for t in (1e2, 1e3, tmax)]
        band = (f" [{fmt(at_.get('lyapunov_slope_centered_ci_low', np.nan))}, "
                f"{fmt(at_.get('lyapunov_slope_centered_ci_high', np.nan))}]")
        dt = a["dt_used"].values if "dt_used" in a else np.array([at_.get("dt", np.nan)])
        halved = int(np.sum(dt < dt.max())) if dt.size else 0
        dts = f"{dt.max():g}" + (f" ({halved} at dt/2)" if halved else "")
        return (f"| {at_.get('label', path.stem)} | {int(at_.get('realizations_used', 0))} | {dts} | "
                + " / ".join(fmt(x, ".2e") for x in lam) + " | "
                + f"{fmt(at_.get('lyapunov_slope_centered', np.nan))}{band} at "
                  f"{at_.get('lyapunov_slope_centered_time', np.nan):.3g} | "
                + " / ".join(fmt(x) for x in fr) + " | "
                + f"{fmt(at_.get('chaos_onset_median', np.nan), '.3g')} | "
                + f"{fmt(at_.get('dvd_participation_last', np.nan), '.1f')} / "
                  f"{fmt(at_.get('participation_last', np.nan), '.1f')} | "
                + f"{fmt(at_.get('dvd_energy_distance_last', np.nan), '.1f')} "
                  f"({fmt(at_.get('dvd_energy_distance_relative_last', np.nan))}) | "
                + f"{at_.get('energy_error_max', np.nan):.1e} |")


def gali_row(path: Path) -> str:
    with xr.open_dataset(path) as a:
        at_ = a.attrs
        if "log10_gali_mean" not in a:
            return ""
        orders = [int(m) for m in a["gali_order"].values]
        sig = a["lyapunov_spectrum_mean"].values[-1]
        lg = a["log10_gali_mean"].values[-1]
        band = ""
        if "log10_gali_ci_low" in a:
            band = (f" [{fmt(a['log10_gali_ci_low'].values[-1, 0], '.1f')}, "
                    f"{fmt(a['log10_gali_ci_high'].values[-1, 0], '.1f')}]")
        frac = a["gali_chaotic_fraction"].values[-1]
        times = a["gali_chaos_time"].values  # (realization, gali_order)
        med = [np.median(np.where(np.isnan(times[:, i]), np.inf, times[:, i]))
               for i in range(len(orders))]
        t = a["time"].values
        lg_mean = a["log10_gali_mean"].values

        def slope(end, i):
            sel = (t >= end / 10) & (t <= end)
            return np.polyfit(np.log10(t[sel]), lg_mean[sel, i], 1)[0]

        decay = [slope(t[-1], i) for i in range(len(orders))]
        early = [slope(end, len(orders) - 1) for end in (1e2, 300.0, 1e3)]
        return (f"| {at_.get('label', path.stem)} | {int(at_.get('realizations_used', 0))} | "
                + f"{fmt(sig[0], '.4f')} / {fmt(sig[1], '.4f')} / {fmt(sig[-1], '.4f')} | "
                + f"{fmt(lg[0], '.1f')}{band} / " + " / ".join(fmt(x, '.1f') for x in lg[1:])
                + " | " + " / ".join(fmt(x) for x in frac) + " | "
                + " / ".join(fmt(x, '.3g') for x in med) + " | "
                + " / ".join(fmt(x, '.1f') for x in decay) + " | "
                + " / ".join(fmt(x, '.1f') for x in early) + " | "
                + f"{fmt(at_.get('chaotic_fraction_last', np.nan))} / "
                  f"{fmt(at_.get('chaos_onset_median', np.nan), '.3g')} |")


def main(argv: list[str]) -> None:
    root = Path(argv[1] if len(argv) > 1 else "docs/chaos/analysis")
    files = sorted(root.rglob("*_analysis.nc"),  # sweep points in numeric order, runs last
                   key=lambda p: (p.parent == root, str(p.parent), _num(p.name)))
    print("| run | R | dt | Λ(10²) / Λ(10³) / Λ(t_max) | slope_c [95%] at t_c | chaotic at "
          "10² / 10³ / t_max | onset (median) | P_dvd / P at t_max | DVD–energy distance "
          "(/√m2) | max err |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for f in files:
        r = row(f)
        if r:
            print(r)
    rows = [r for r in (gali_row(f) for f in files) if r]
    if rows:
        print()
        print("| run | R | σ₁ / σ₂ / σ_k at t_max | ⟨log10 GALI_m⟩ at t_max [95%, m = 2] | "
              "GALI_m < 1e-8 by t_max (fraction) | t(GALI_m < 1e-8), median | d log10 GALI_m / "
              "d log10 t, last decade | the same of m = k, decades to 10² / 300 / 10³ | "
              "Λ: chaotic at t_max / onset (median) |")
        print("|---|---|---|---|---|---|---|---|---|")
        for r in rows:
            print(r)


def _num(name: str) -> float:
    import re

    m = re.search(r"amplitude=([0-9.e+-]+)", name)
    return float(m.group(1).rstrip("_")) if m else 0.0


if __name__ == "__main__":
    main(sys.argv)
