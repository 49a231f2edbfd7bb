#!/usr/bin/env python
"""The trade between models, as tables (docs/MODELS.md): every model against Hertz on the same
chains, point by point, with analysis.compare_paired.

    python scripts/models_tables.py RESULTS_FOLDER [--log RUN_LOG] [--bootstrap B]

RESULTS_FOLDER holds the sweep folders of configs/models/ (KIND_MODEL/POINT.nc, run files:
pairing needs every realization).  For each kind of excitation and amplitude: beta(t_max) of
Hertz and the difference beta_model - beta_hertz with its 95% paired bootstrap band; <P>* of
Hertz and the relative difference <P>*_model / <P>*_hertz - 1 with its band; where both runs
carry tangent dynamics, log10 Lambda too.  A model *agrees* with Hertz at a point, at a
tolerance (tol_beta, tol_pstar), when both bands lie inside [-tol, +tol]: the difference is
smaller than the tolerance with 95% confidence (a band that merely contains 0 can be wide; a
tiny band that misses 0 is a real but negligible difference).  A model whose realizations
blew up (fewer than the bootstrap needs usable) does not agree.  With --log (the per-point lines "POINT: R realizations in S s" of `granchain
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

import numpy as np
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


#: the tolerances of the decision tables: (|beta_model - beta_hertz|, |<P>*_model/<P>*_hertz - 1|)
TOLERANCES = ((0.01, 0.02), (0.05, 0.10))


def within(lo: float, hi: float, tol: float) -> bool:
    return -tol <= lo and hi <= tol


def agrees(c: dict, tol: tuple) -> bool:
    """Both paired bands inside the tolerance (blown-up comparisons: c["blown"])."""
    if c.get("blown"):
        return False
    return within(*c["diff_last_ci"], tol[0]) and within(*c["pstar_rel_ci"], tol[1])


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
        blown = int(np.isfinite(a["blow_up_time"].values).sum())
        try:
            c = compare_paired(a, b, p, names=(str(fa), str(fb)))
        except AnalysisError:
            if not blown:
                raise
            return {"blown": blown, "R": a.sizes["realization"]}
    plo, phi = c["pstar_diff_ci"]
    c["pstar_rel"] = c["pstar_diff"] / c["pstar_b"]
    c["pstar_rel_ci"] = (plo / c["pstar_b"], phi / c["pstar_b"])
    c["blown"] = blown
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
          "Hertz's.  A mark per tolerance (|Δβ|, |Δ⟨P⟩*|/⟨P⟩*) = "
          + ", ".join(f"({b:g}, {q:.0%})" for b, q in TOLERANCES)
          + ": ✓ both bands inside it, ✗ not; 'blew up': too few realizations survived.  "
          "Speed-up: the Hertz point's wall time over the model's (one after another).\n")
    decision = {tol: {} for tol in TOLERANCES}
    for kind in KINDS:
        hdir = args.results / f"{kind}_hertz"
        points = sorted((f.stem for f in hdir.glob("amplitude=*.nc")), key=amplitude_of)
        if not points:
            continue
        print(f"## {kind}\n")
        print("| u | β hertz | ⟨P⟩* hertz |" + "".join(
            f" {m}: Δβ | {m}: Δ⟨P⟩*/⟨P⟩* | {m} | {m} speed-up |" for m in MODELS))
        print("|" + "---|" * (3 + 4 * len(MODELS)))
        for pt in points:
            u = amplitude_of(pt)
            try:
                bh, ph = hertz_beta(args.results, kind, pt)
            except AnalysisError as exc:
                print(f"| {u:g} | ({exc}) |")
                continue
            cells = [f"{u:g}", f"{bh:.3f}", f"{ph:.1f}"]
            ok = {tol: {"hertz": True} for tol in TOLERANCES}
            for m in MODELS:
                c = compare(args.results, kind, m, pt, p)
                if c is None:
                    cells += ["–", "–", "–", "–"]
                    continue
                th, tm = times.get((f"{kind}_hertz", pt)), times.get((f"{kind}_{m}", pt))
                speed = f"{th / tm:.2f}×" if th and tm else "–"
                for tol in TOLERANCES:
                    ok[tol][m] = agrees(c, tol)
                marks = " ".join("✓" if ok[tol][m] else "✗" for tol in TOLERANCES)
                if "diff_last" not in c:
                    cells += [f"blew up ({c['blown']} of {c['R']})", "–", marks, speed]
                    continue
                lo, hi = c["diff_last_ci"]
                rlo, rhi = c["pstar_rel_ci"]
                blown = f" ({c['blown']} blew up)" if c["blown"] else ""
                cells += [f"{c['diff_last']:+.3f} [{lo:+.3f}, {hi:+.3f}]{blown}",
                          f"{c['pstar_rel']:+.3f} [{rlo:+.3f}, {rhi:+.3f}]", marks, speed]
            print("| " + " | ".join(cells) + " |")
            for tol in TOLERANCES:
                decision[tol][(kind, u)] = next(m for m in CHEAPEST_FIRST if ok[tol].get(m))
        print()
        for tol in TOLERANCES:
            gone = {m: departs(decision_rows(args.results, kind, m, points, p, tol))
                    for m in MODELS}
            print(f"Departs from Hertz ({kind}, tolerance {tol[0]:g} / {tol[1]:.0%}): "
                  + "; ".join(f"{m} from u = {u:g}" if u is not None else
                              f"{m}: agrees at every amplitude" for m, u in gone.items())
                  + "  ")
        print()
    for tol in TOLERANCES:
        d = decision[tol]
        if not d:
            continue
        us = sorted({u for _, u in d})
        print(f"## The cheapest model that agrees with Hertz: |Δβ| ≤ {tol[0]:g}, "
              f"|Δ⟨P⟩*| ≤ {tol[1]:.0%}\n")
        print("| kind | " + " | ".join(f"u = {u:g}" for u in us) + " |")
        print("|---|" + "---|" * len(us))
        for kind in KINDS:
            if any(k == kind for k, _ in d):
                print(f"| {kind} | " + " | ".join(d.get((kind, u), "–") for u in us) + " |")
        print()
    return 0


def decision_rows(res, kind, model, points, p, tol) -> list:
    """[(u, agrees at tol)] of a model over the grid, where it was run."""
    rows = []
    for pt in points:
        c = compare(res, kind, model, pt, p)
        if c is not None:
            rows.append((amplitude_of(pt), agrees(c, tol)))
    return rows


def departs(rows: list):
    """The first amplitude from which the model never agrees again (None: it always agrees)."""
    for k, (u, _) in enumerate(rows):
        if all(not ok for _, ok in rows[k:]):
            return u
    return None


if __name__ == "__main__":
    sys.exit(main())
