#!/usr/bin/env python
"""Small real runs of every figure kind of the paper (docs/MODEL.md §6), drawn into docs/figures/.

    python scripts/demo_figures.py [--out docs/figures] [--runs results/demo] [-j -1]

Each point: N = 4000, t_max = 2000, 32 realizations (paper: 2e4, 1e4, 200), so the numbers are
indicative only; the summary table is printed and written to OUT/summary.txt.  Runs that
already exist (same spec) are reused.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import granular_cli as gc
from granular_cli.sweep import set_dotted

BASE = {
    "model": "hertz",
    "chain": {"N": 4000, "alpha": 2.0, "precompression": True},
    "excitation": {"kind": "displacement", "amplitude": 1.0},
    "ensemble": {"realizations": 32, "seed": 1},
    "integration": {"method": "SABA2C", "dt": 0.1, "t_max": 2000},
    "output": {"points_per_decade": 40},
}


def point(name, **over):
    d = {k: (dict(v) if isinstance(v, dict) else v) for k, v in BASE.items()}
    for key, val in over.items():
        set_dotted(d, key, val)
    return name, d


POINTS = [
    *[point(f"harmonic_alpha{a:g}", model="harmonic", **{"chain.alpha": a})
      for a in (1.1, 1.5, 2.0, 3.0)],
    point("hertz_u0.01", **{"excitation.amplitude": 0.01,
                            "observe": {"profiles": {"times": [500, 1000, 2000]},
                                        "spacetime": {"half_width": 400, "interval": 10.0,
                                                      "realizations": [0]}}}),
    point("hertz_u1", **{"observe": {"profiles": {"times": [500, 1000, 2000]},
                                     "spacetime": {"half_width": 400, "interval": 10.0,
                                                   "realizations": [0]}}}),
    point("hertz_u10", **{"excitation.amplitude": 10.0, "integration.dt": 0.05,
                          "observe": {"profiles": {"times": [500, 1000, 2000]},
                                      "gaps": {"half_width": 100, "interval": 5.0},
                                      "spacetime": {"half_width": 400, "interval": 10.0,
                                                    "realizations": [0]},
                                      "velocities": {"times": [100, 200, 400, 800, 1600],
                                                     "realizations": [0]}}}),
    point("hertz_F0_u1", **{"chain.precompression": False,
                            "observe": {"velocities": {"times": [100, 200, 400, 800, 1600],
                                                       "realizations": [0]}}}),
]

FIGURES = [  # (file, kind, runs)
    ("harmonic_m2.png", "m2", [f"harmonic_alpha{a:g}" for a in (1.1, 1.5, 2.0, 3.0)]),
    ("harmonic_beta.png", "beta", [f"harmonic_alpha{a:g}" for a in (1.1, 1.5, 2.0, 3.0)]),
    ("harmonic_participation.png", "participation",
     [f"harmonic_alpha{a:g}" for a in (1.1, 1.5, 2.0, 3.0)]),
    ("harmonic_pstar.png", "pstar", [f"harmonic_alpha{a:g}" for a in (1.1, 1.5, 2.0, 3.0)]),
    ("hertz_center.png", "center", ["hertz_u0.01", "hertz_u1", "hertz_u10"]),
    ("hertz_profile.png", "profile", ["hertz_u0.01", "hertz_u10"]),
    ("hertz_gaps.png", "gaps", ["hertz_u10"]),
    ("hertz_spacetime.png", "spacetime", ["hertz_u0.01", "hertz_u1", "hertz_u10"]),
    ("hertz_velocity.png", "velocity", ["hertz_F0_u1", "hertz_u10"]),
]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="docs/figures")
    ap.add_argument("--runs", default="results/demo")
    ap.add_argument("-j", "--n-jobs", type=int, default=-1)
    a = ap.parse_args()
    runs, out = Path(a.runs), Path(a.out)
    analyses = {}
    for name, d in POINTS:
        spec = gc.spec_from_dict(d)
        res = gc.run(spec, output=runs / f"{name}.nc", n_jobs=a.n_jobs)
        print(res.summary())
        (path, an), = gc.analyze_files([res.path], runs / f"{name}_analysis.nc")
        analyses[name] = path
    for fname, kind, names in FIGURES:
        print("wrote", gc.plot_files([analyses[n] for n in names], kind, out / fname, dpi=120))
    import xarray as xr
    table = gc.summary_table([xr.load_dataset(p) for p in analyses.values()])
    print(table)
    (out / "summary.txt").write_text(table + "\n")


if __name__ == "__main__":
    main()
