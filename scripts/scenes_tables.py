#!/usr/bin/env python
"""Markdown tables of the scenes (docs/SCENES.md), read from the analysis files of
scripts/reproduce_scenes.sh.

    python scripts/scenes_tables.py [ANALYSIS_DIR [WALL_TIMES]]   # default docs/scenes/analysis

(a) The disorder split: for each excitation and amplitude, beta(t_max) with its 95% bootstrap
band and <P>* with its standard error, side by side for chain.beads.kind radii (the paper's:
masses and contacts), masses (its masses, mean contacts) and contacts (its contacts, mean
masses); "R" the realizations used, "max err" the largest energy error.  The heading gives the
wall time of each config's `granchain run` (WALL_TIMES lines "config: N s", summed).
(b) The driven dimer: for each drive frequency, the right and left walls' RMS forces (units of
F) at the small and the large amplitude, and whether the frequency lies in a band, in the gap
or above the spectrum of the dimer's modes analysis (dimer_modes_analysis.nc).
(c) Dashpots: for each g (and none), beta(t_max) with its band, <P>*, and the share of the
initial energy left at t_max.
"""

from __future__ import annotations

import sys
from collections import defaultdict
from pathlib import Path

import xarray as xr

SPLIT = ("split_radii", "split_masses", "split_contacts")


def _point(a: xr.Dataset) -> dict:
    ps = a["participation_star"]
    return {"R": int(a.attrs["realizations_used"]), "beta": float(a.attrs["beta_last"]),
            "lo": float(a.attrs.get("beta_last_ci_low", float("nan"))),
            "hi": float(a.attrs.get("beta_last_ci_high", float("nan"))),
            "t_max": float(a.attrs["beta_last_time"]), "P": float(ps),
            "P_se": float(ps.attrs.get("standard_error", float("nan"))),
            "err": float(a.attrs.get("energy_error_max", float("nan")))}


def walls(path: Path) -> dict:
    out: dict = defaultdict(float)
    if path.exists():
        for line in path.read_text().splitlines():
            name, _, rest = line.partition(":")
            if rest.strip().endswith("s"):
                out[name.strip()] += float(rest.split()[0])
    return out


def split_table(root: Path, wall: dict) -> list[str]:
    rows: dict = defaultdict(dict)
    for config in SPLIT:
        for f in sorted((root / config).glob("*_analysis.nc")):
            with xr.open_dataset(f) as a:
                kind, amp = a.attrs["excitation"], float(a.attrs["amplitude"])
                rows[(kind, amp)][config] = _point(a)
    if not rows:
        return ["(a): no analysis files yet"]
    spent = ", ".join(f"{c.split('_')[1]} {wall[c]:.0f} s" for c in SPLIT if c in wall)
    out = [f"### (a) The disorder split ({spent or 'wall times not recorded'})", "",
           "| excitation | amplitude | kind | R | β(t_max) [95% band] | ⟨P⟩* ± se | max err |",
           "|---|---|---|---|---|---|---|"]
    for (kind, amp) in sorted(rows, key=lambda k: (k[0], k[1])):
        for config in SPLIT:
            p = rows[(kind, amp)].get(config)
            if p is None:
                continue
            out.append(f"| {kind} | {amp:g} | {config.split('_')[1]} | {p['R']} | "
                       f"{p['beta']:.3f} [{p['lo']:.3f}, {p['hi']:.3f}] | "
                       f"{p['P']:.2f} ± {p['P_se']:.2f} | {p['err']:.1e} |")
    out.append("")
    out.append(f"β at t = {max(p['t_max'] for r in rows.values() for p in r.values()):g} "
               f"(the last sample); ⟨P⟩* the mean of ⟨P⟩ over t_max/2 .. t_max.")
    return out


def dimer_table(root: Path, wall: dict) -> list[str]:
    gaps, top = [], float("inf")
    modes = root / "dimer_modes_analysis.nc"
    if modes.exists():
        with xr.open_dataset(modes) as m:
            gaps = list(zip(m["gap_low_mean"].values.tolist(), m["gap_high_mean"].values.tolist()))
            top = float(m["frequency_mean"].max())  # the top of the spectrum
    rows: dict = defaultdict(dict)
    for amp in ("small", "large"):
        for f in sorted((root / f"dimer_drive_{amp}").glob("*_analysis.nc")):
            with xr.open_dataset(f) as a:
                w = float(a.attrs["excitation_frequency"])
                rows[w][amp] = (float(a.attrs["amplitude"]), float(a.attrs["force_rms_right_mean"]),
                                float(a.attrs["force_rms_left_mean"]))
    if not rows:
        return ["(b): no analysis files yet"]
    spent = ", ".join(f"{c} {wall[c]:.0f} s" for c in ("dimer_drive_small", "dimer_drive_large")
                      if c in wall)
    edges = ", ".join(f"[{lo:.4f}, {hi:.4f}]" for lo, hi in gaps) or "no modes analysis"
    edges += f", top {top:.4f}" if gaps else ""
    amps = {k: v[0] for r in rows.values() for k, v in r.items()}
    out = [f"### (b) The driven dimer ({spent or 'wall times not recorded'}; gap {edges})", "",
           f"| w | where | right RMS, a = {amps.get('small', float('nan')):g} | left RMS | "
           f"right / left | right RMS, a = {amps.get('large', float('nan')):g} | left RMS | "
           f"right / left |", "|---|---|---|---|---|---|---|---|"]
    for w in sorted(rows):
        where = ("above" if w > top else "gap" if any(lo < w < hi for lo, hi in gaps)
                 else "band" if gaps else "?")
        cells = []
        for amp in ("small", "large"):
            v = rows[w].get(amp)
            cells += ([f"{v[1]:.3g}", f"{v[2]:.3g}", f"{v[1] / v[2]:.3g}"] if v else ["–"] * 3)
        out.append(f"| {w:g} | {where} | " + " | ".join(cells) + " |")
    return out + [""]


def dashpot_table(root: Path, wall: dict) -> list[str]:
    files = sorted((root / "dashpot").glob("*_analysis.nc"))
    none = root / "dashpot_none_analysis.nc"
    if not files and not none.exists():
        return ["(c): no analysis files yet"]
    spent = ", ".join(f"{c} {wall[c]:.0f} s" for c in ("dashpot", "dashpot_none") if c in wall)
    out = [f"### (c) Dashpots against spreading ({spent or 'wall times not recorded'})", "",
           "| g | R | β(t_max) [95% band] | ⟨P⟩* ± se | H(t_max) / H(0) | max err |",
           "|---|---|---|---|---|---|"]
    entries = []
    for f in ([none] if none.exists() else []) + files:
        with xr.open_dataset(f) as a:
            import yaml

            spec = yaml.safe_load(a.attrs["spec"])
            g = (spec.get("dissipation") or {}).get("gamma", 0.0)
            entries.append((g, _point(a), float(a.attrs.get("energy_left_last", 1.0))))
    for g, p, left in sorted(entries, key=lambda e: e[0]):
        out.append(f"| {g:g} | {p['R']} | {p['beta']:.3f} [{p['lo']:.3f}, {p['hi']:.3f}] | "
                   f"{p['P']:.2f} ± {p['P_se']:.2f} | {left:.3g} | {p['err']:.1e} |")
    return out + [""]


def main(argv: list[str]) -> int:
    root = Path(argv[1]) if len(argv) > 1 else Path("docs/scenes/analysis")
    wall = walls(Path(argv[2])) if len(argv) > 2 else {}
    print("\n".join(split_table(root, wall) + [""] + dimer_table(root, wall)
                    + dashpot_table(root, wall)))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
