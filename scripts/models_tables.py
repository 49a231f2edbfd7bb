#!/usr/bin/env python
"""The trade between models, as tables (docs/MODELS.md): every model against Hertz on the same
chains, point by point, with analysis.compare_paired.

    python scripts/models_tables.py RESULTS_FOLDER [--log RUN_LOG] [--bootstrap B]

RESULTS_FOLDER holds the sweep folders of configs/models/ (KIND_MODEL/POINT.nc, run files:
pairing needs every realization).  For each kind of excitation and amplitude: beta(t_max) of
Hertz and the difference beta_model - beta_hertz with its 95% paired bootstrap band; <P>* of
Hertz and the relative difference <P>*_model / <P>*_hertz - 1 with its band; where both runs
carry tangent dynamics, log10 Lambda too.  A model *agrees* with Hertz at a point when both
bands contain 0.  With --log (the per-point lines "POINT: R realizations in S s" of `granchain
run` under a "== KIND_MODEL" line), the wall time of each point and the speed-up
t_hertz / t_model.  Last, the decision table: for each kind and amplitude, the cheapest model
that agrees (harmonic, then fput3, fput4, hertz: the order of their cost), and the amplitude
from which each model departs (the first of the grid at which it does not agree, with every
larger one also not).
"""

from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path

import xarray as xr

from granular_cli.analysis import AnalysisError, AnalysisParams, compare_paired

KINDS = ("displacement", "momentum")
MODELS = ("fput4", "fput3", "harmonic")  # compared with hertz
CHEAPEST_FIRST = ("harmonic", "fput3", "fput4", "hertz")


def amplitude_of(name: str) -> float:
    return float(re.match(r"amplitude=([0-9.e+-]+)", name).group(1))


def wall_times(log: Path | None) -> dict:
    """{(config, point): seconds} from the run log (the last line of each point counts)."""
    out, config = {}, None
    if log is None or not log.exists():
        return out
    for line in log.read_text().splitlines():
        m = re.match(r"== (\S+)$", line.strip())
        if m:
            config = m.group(1)
            continue
        m = re.match(r"(amplitude=\S+): (\d+) realizations?.* in ([0-9.]+) s", line)
        if m and config:
            out[(config, m.group(1))] = float(m.group(3))
    return out


def agrees(lo: float, hi: float) -> bool:
    return lo <= 0.0 <= hi


_compared: dict = {}


def compare(res: Path, kind: str, model: str, point: str, p: AnalysisParams) -> dict | None:
    """compare_paired of the model's point against Hertz's (once per point)."""
    key = (kind, model, point)
    if key not in _compared:
        _compared[key] = _compare(res, kind, model, point, p)
    return _compared[key]


def _compare(res: Path, kind: str, model: str, point: str, p: AnalysisParams) -> dict | None:
    fa, fb = res / f"{kind}_{model}" / f"{point}.nc", res / f"{kind}_hertz" / f"{point}.nc"
    if not (fa.exists() and fb.exists()):
        return None
    with xr.open_dataset(fa) as a, xr.open_dataset(fb) as b:
        c = compare_paired(a, b, p, names=(str(fa), str(fb)))
    lo, hi = c["diff_last_ci"]
    c["beta_agrees"] = agrees(lo, hi)
    plo, phi = c["pstar_diff_ci"]
    c["pstar_rel"] = c["pstar_diff"] / c["pstar_b"]
    c["pstar_rel_ci"] = (plo / c["pstar_b"], phi / c["pstar_b"])
    c["pstar_agrees"] = agrees(plo, phi)
    c["agrees"] = c["beta_agrees"] and c["pstar_agrees"]
    return c


def hertz_beta(res: Path, kind: str, point: str) -> tuple[float, float]:
    """beta(t_max) and <P>* of the Hertz point, from its analysis file beside the runs (or
    computed here if there is none)."""
    from granular_cli.analysis import analyze

    f = res / f"{kind}_hertz" / f"{point}.nc"
    with xr.open_dataset(f) as ds:
        a = analyze(ds, AnalysisParams(n_bootstrap=0))
    return float(a.attrs["beta_last"]), float(a["participation_star"])


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("results", type=Path)
    ap.add_argument("--log", type=Path, default=None)
    ap.add_argument("--bootstrap", type=int, default=200)
    args = ap.parse_args(argv)
    p = AnalysisParams(n_bootstrap=args.bootstrap)
    times = wall_times(args.log)
    print("# Models against Hertz, paired on the same chains\n")
    print(f"From `python scripts/models_tables.py {args.results}` (95% paired bootstrap bands, "
          f"{args.bootstrap} resamples).  Δβ = β_model − β_hertz at t_max; Δ⟨P⟩* relative to "
          "Hertz's; ✓: both bands contain 0.  Speed-up: the Hertz point's wall time over the "
          "model's (same machine, one after another).\n")
    decision = {}
    for kind in KINDS:
        hdir = args.results / f"{kind}_hertz"
        points = sorted((f.stem for f in hdir.glob("amplitude=*.nc")), key=amplitude_of)
        if not points:
            continue
        print(f"## {kind}\n")
        head = "| u | β hertz | ⟨P⟩* hertz |" + "".join(
            f" {m}: Δβ | {m}: Δ⟨P⟩*/⟨P⟩* | {m} | {m} speed-up |" for m in MODELS)
        print(head)
        print("|" + "---|" * (3 + 4 * len(MODELS)))
        for pt in points:
            u = amplitude_of(pt)
            try:
                bh, ph = hertz_beta(args.results, kind, pt)
            except AnalysisError as exc:
                print(f"| {u:g} | ({exc}) |")
                continue
            cells = [f"{u:g}", f"{bh:.3f}", f"{ph:.1f}"]
            ok = {"hertz": True}
            for m in MODELS:
                try:
                    c = compare(args.results, kind, m, pt, p)
                except AnalysisError as exc:
                    c = None
                    print(f"<!-- {kind} {m} {pt}: {exc} -->", file=sys.stderr)
                if c is None:
                    cells += ["–", "–", "–", "–"]
                    continue
                lo, hi = c["diff_last_ci"]
                rlo, rhi = c["pstar_rel_ci"]
                th, tm = times.get((f"{kind}_hertz", pt)), times.get((f"{kind}_{m}", pt))
                speed = f"{th / tm:.2f}×" if th and tm else "–"
                cells += [f"{c['diff_last']:+.3f} [{lo:+.3f}, {hi:+.3f}]",
                          f"{c['pstar_rel']:+.3f} [{rlo:+.3f}, {rhi:+.3f}]",
                          "✓" if c["agrees"] else "✗", speed]
                ok[m] = c["agrees"]
            print("| " + " | ".join(cells) + " |")
            decision[(kind, u)] = next(m for m in CHEAPEST_FIRST if ok.get(m))
        print()
        gone = {m: departs(decision_rows(args.results, kind, m, points, p)) for m in MODELS}
        print(f"Departs from Hertz ({kind}): " + "; ".join(
            f"{m} from u = {u:g}" if u is not None else f"{m}: agrees at every amplitude"
            for m, u in gone.items()) + "\n")
    if decision:
        print("## The cheapest model that agrees with Hertz\n")
        print("| kind | " + " | ".join(f"u = {u:g}" for u in sorted({u for _, u in decision}))
              + " |")
        print("|---|" + "---|" * len({u for _, u in decision}))
        for kind in KINDS:
            us = sorted(u for k, u in decision if k == kind)
            if us:
                print(f"| {kind} | " + " | ".join(decision[(kind, u)] for u in us) + " |")
    return 0


def decision_rows(res, kind, model, points, p) -> list:
    """[(u, agrees)] of a model over the grid, where it was compared."""
    rows = []
    for pt in points:
        try:
            c = compare(res, kind, model, pt, p)
        except AnalysisError:
            c = None
        if c is not None:
            rows.append((amplitude_of(pt), c["agrees"]))
    return rows


def departs(rows: list):
    """The first amplitude from which the model never agrees again (None: it always agrees)."""
    for k, (u, _) in enumerate(rows):
        if all(not ok for _, ok in rows[k:]):
            return u
    return None


if __name__ == "__main__":
    sys.exit(main())
