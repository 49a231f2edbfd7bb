#!/usr/bin/env python
"""Markdown tables of the scenes (docs/SCENES.md), read from the analysis files of
scripts/reproduce_scenes.sh.

    python scripts/scenes_tables.py [ANALYSIS_DIR [WALL_TIMES]]   # default docs/scenes/analysis

(a) The disorder split: for each excitation and amplitude, beta(t_max) with its 95% bootstrap
band and <P>* with its standard error, side by side for chain.beads.kind radii (the paper's:
masses and contacts), masses (its masses, mean contacts) and contacts (its contacts, mean
masses); "R" the realizations used, "max err" the largest energy error.  The heading gives the
wall time of each config's `granchain run` (WALL_TIMES lines "config: N s", summed).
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


def main(argv: list[str]) -> int:
    root = Path(argv[1]) if len(argv) > 1 else Path("docs/scenes/analysis")
    wall = walls(Path(argv[2])) if len(argv) > 2 else {}
    print("\n".join(split_table(root, wall)))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
