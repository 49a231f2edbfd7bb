#!/usr/bin/env python
"""Λ between models (docs/MODELS.md, "Chaos"): each FPUT chain and the harmonic chain against
Hertz with tangent dynamics, on the same chains (configs/models/chaos_MODEL.yaml), paired by
analysis.compare_paired: log10 Λ(t_max) and β(t_max), each difference with its 95% paired
bootstrap band.

    python scripts/models_chaos.py RESULTS [--analysis A] [--log RUN_LOG] > table.md

RESULTS holds the sweep folders chaos_MODEL/ of `granchain run configs/models/chaos_MODEL.yaml`
(run files: pairing needs every realization); with --analysis, each run is analyzed into
A/chaos_MODEL/ too.  The wall times are the run files' compute_wall_time_s; --log, for files
from before it: the file holding the runs' "POINT: R realizations in S s" lines under a
"== chaos_MODEL" line.  A point missing a model is left out.
"""

from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path

import numpy as np
import xarray as xr

from granular_cli import compare_files
from granular_cli.analysis import AnalysisError

MODELS = ("hertz", "fput4", "fput3", "harmonic")


def wall_times(log: Path | None) -> dict:
    """(model, point name) -> seconds, from the runs' progress lines (files from before the
    run file recorded compute_wall_time_s)."""
    out, model = {}, None
    if log is None or not log.exists():
        return out
    for line in log.read_text().splitlines():
        m = re.match(r"== chaos_(\w+)", line)
        if m:
            model = m.group(1)
        m = re.match(r"(\S+): \d+ realizations in ([0-9.]+) s", line)
        if m and model:
            out[(model, m.group(1))] = float(m.group(2))
    return out


def wall_time(ds: xr.Dataset, logged: dict, model: str, point: str):
    """The seconds the run of ``ds`` took: its attribute compute_wall_time_s, else the log's."""
    if "compute_wall_time_s" in ds.attrs:
        return float(ds.attrs["compute_wall_time_s"])
    return logged.get((model, point))


def amplitude(name: str) -> float:
    """u of a point file's name: amplitude=0.6_dt=0.1.nc, amplitude=0.6.nc -> 0.6."""
    return float(re.search(r"amplitude=([0-9.eE+-]+?)(?=_|\.nc$)", name).group(1))


def fmt_band(d: float, ci) -> str:
    return f"{d:+.3f} [{ci[0]:+.3f}, {ci[1]:+.3f}]"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("results", type=Path)
    ap.add_argument("--analysis", type=Path, default=None)
    ap.add_argument("--log", type=Path, default=None)
    args = ap.parse_args(argv)
    hertz = sorted((args.results / "chaos_hertz").glob("*.nc"), key=lambda p: amplitude(p.name))
    if not hertz:
        print(f"error: no run files under {args.results}/chaos_hertz", file=sys.stderr)
        return 2
    times = wall_times(args.log)
    if args.analysis is not None:
        from granular_cli import analyze_files

        for model in MODELS:
            runs = sorted((args.results / f"chaos_{model}").glob("*.nc"))
            if runs:
                analyze_files(runs, args.analysis / f"chaos_{model}")
    print("| u | model | realizations paired | ⟨log10 Λ(t_max)⟩ | Δ log10 Λ [95% paired band] | "
          "Δβ(t_max) [band] | wall time (s) |")
    print("|---|---|---|---|---|---|---|")
    for h in hertz:
        u = amplitude(h.name)
        ds_h = xr.open_dataset(h)
        lam_h = np.log10(ds_h["lyapunov"].values[:, -1])
        t_h = wall_time(ds_h, times, "hertz", h.stem)
        print(f"| {u:g} | hertz | {ds_h.sizes['realization']} | {lam_h.mean():.3f} | – | – | "
              f"{'–' if t_h is None else f'{t_h:.0f}'} |")
        for model in MODELS[1:]:
            f = args.results / f"chaos_{model}" / h.name
            if not f.exists():
                continue
            try:
                c = compare_files(f, h)  # what `granchain compare` prints, as numbers
            except AnalysisError as exc:
                print(f"| {u:g} | {model} | – | – | {exc} | – | – |")
                continue
            with xr.open_dataset(f) as ds_m:
                t_m = wall_time(ds_m, times, model, h.stem)
            lyap = (fmt_band(c["log10_lyapunov_diff"], c["log10_lyapunov_diff_ci"])
                    if "log10_lyapunov_diff" in c else "–")
            lam = f"{c['log10_lyapunov_a']:.3f}" if "log10_lyapunov_a" in c else "–"
            print(f"| {u:g} | {model} | {c['realizations']} | {lam} | {lyap} | "
                  f"{fmt_band(c['diff_last'], c['diff_last_ci'])} | "
                  f"{'–' if t_m is None else f'{t_m:.0f}'} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
