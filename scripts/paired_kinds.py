#!/usr/bin/env python
"""beta of two runs of the same chains compared pairwise (docs/OPEN.md, question 4).

    python scripts/paired_kinds.py A.nc B.nc [A2.nc B2.nc ...]

Each pair is two run files (not analysis files: it needs every realization's m2) of the same
chains — equal seed, N, alpha, realization indices and sample times — run two ways, e.g. a
displacement and a momentum excitation of the same amplitude.  Every map point of
configs/open/q4_map_* uses seed 1 at N = 2e4, so the two kinds of one amplitude are the same
chains; they pair where their dt is the same too (9 of the 13 amplitudes: not 0.215, 0.464,
46.4, 100).

One markdown row per pair: beta_a - beta_b at t_max (one-sided) and at t_c (where the centred
fits last apply), each with its 95% paired bootstrap band (analysis.compare_paired: the
realizations resampled together in both, so the disorder they share cancels), and for
comparison the two runs' own bands at t_max (each resampled on its own: `analyze`, as in their
analysis files).  A paired band that excludes 0 says the two differ on these chains.
"""

from __future__ import annotations

import sys
from pathlib import Path

import xarray as xr

from granular_cli import compare_files
from granular_cli.analysis import AnalysisError, AnalysisParams, analyze


def label(ds: xr.Dataset) -> str:
    amp = ds.attrs.get("amplitude")
    return f"{ds.attrs.get('excitation', '?')} {amp:g}" if amp is not None else \
        str(ds.attrs.get("excitation", "?"))


def row(fa: Path, fb: Path, p: AnalysisParams) -> str:
    c = compare_files(fa, fb, p)  # what `granchain compare A B` prints (refuses other chains)
    with xr.open_dataset(fa) as a, xr.open_dataset(fb) as b:
        own = [analyze(ds, p, name).attrs for ds, name in ((a, fa.name), (b, fb.name))]
        la, lb = label(a), label(b)
    f = lambda x, ci: f"{x:+.3f} [{ci[0]:+.3f}, {ci[1]:+.3f}]"
    bands = " and ".join(f"[{o['beta_last_ci_low']:.3f}, {o['beta_last_ci_high']:.3f}]"
                         for o in own)
    return (f"| {la} − {lb} | {c['realizations']} | {f(c['diff_last'], c['diff_last_ci'])} "
            f"| {f(c['diff_centered'], c['diff_centered_ci'])} at {c['t_centered']:.3g} "
            f"| {bands} |")


def main(argv: list[str]) -> int:
    files = [Path(a) for a in argv[1:]]
    if not files or len(files) % 2:
        print("paired_kinds: give run files in pairs (A.nc B.nc [A2.nc B2.nc ...]); got "
              f"{len(files)}", file=sys.stderr)
        return 2
    missing = [str(f) for f in files if not f.is_file()]
    if missing:
        print(f"paired_kinds: no such run file: {', '.join(missing)}", file=sys.stderr)
        return 2
    p = AnalysisParams()
    try:
        rows = [row(fa, fb, p) for fa, fb in zip(files[::2], files[1::2])]
    except AnalysisError as e:
        print(f"paired_kinds: {e}", file=sys.stderr)
        return 2
    print("| a − b | R | β_a − β_b at t_max [95%, paired] | β_a − β_b at t_c [95%, paired] "
          "| own bands of β_a and β_b at t_max |\n|---|---|---|---|---|")
    print("\n".join(rows))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
