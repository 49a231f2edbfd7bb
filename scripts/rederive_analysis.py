#!/usr/bin/env python
"""Bring committed analysis files up to the current definitions of the quantities that the
analysis derives from ensemble means alone, for runs whose raw files are gone.

    python scripts/rederive_analysis.py ANALYSIS.nc [...]      # rewrites each file in place

What it recomputes, with the same functions ``granchain analyze`` uses (granular_cli.analysis):
  eta, eta_se, eta_inner, eta_inner_se, eta_r_max   from energy_profile_mean (the mean profile
      is what analyze fits, so the numbers are those analyze would give from the run file)
  beta_centered, its time and band (attributes)   from beta and its band, for files written
      before the analysis kept them
  front_position, front_amplitude, front_is_pulse, gamma, gamma_se   from velocity_normalized,
      put back on its scale: each snapshot's max |v| is recovered from the file's own
      front_amplitude and front_position, read with the definition that wrote them (the
      largest |v| within max(10, 0.1 n_f) sites of the stored n_f)
Everything else in the file is kept as it is; the attribute ``rederived`` says what changed and
with which granchain version.  Gap quantities that need the run (t = 0, ever open) cannot be
derived this way: rerun the point for those.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import xarray as xr

from granular_cli import __version__
from granular_cli.analysis import (AnalysisParams, FRONT_WIDTH, beta_end_attrs, fronts,
                                   profile_fits)
from granular_cli.store import write_atomic


def _rescaled_velocities(a: xr.Dataset, n0: int) -> np.ndarray:
    """velocity_normalized times each snapshot's max |v|, from the stored front."""
    vn = a["velocity_normalized"].values
    nf_old, amp_old = a["front_position"].values, a["front_amplitude"].values
    r = np.abs(np.arange(vn.shape[2]) - n0)
    v = np.empty_like(vn)
    for i in range(vn.shape[0]):
        for j in range(vn.shape[1]):
            nf = int(nf_old[i, j])
            lead = r >= nf - max(10, int(FRONT_WIDTH * nf))
            peak = np.abs(vn[i, j][lead]).max()
            v[i, j] = vn[i, j] * (amp_old[i, j] / peak if peak > 0 else 1.0)
    return v


def rederive(path: Path) -> list[str]:
    with xr.open_dataset(path) as f:
        a = f.load()
    changed, p = [], AnalysisParams()
    if "beta" in a and "beta_centered" not in a.attrs:
        band = ((a["beta_ci_low"].values, a["beta_ci_high"].values) if "beta_ci_low" in a
                else (None, None))
        a.attrs.update(beta_end_attrs(a["beta_time"].values, a["beta"].values,
                                      int(a.attrs.get("beta_end_points", 0)), *band))
        changed.append("beta_centered")
    if "energy_profile_mean" in a:
        off = a["offset"].values
        prof = a["energy_profile_mean"].values
        fits = profile_fits(off[1:-1], prof[:, 1:-1], a["profile_time"].values, p)
        for name, (dims, data, attrs) in fits.items():
            a[name] = (dims, data, attrs)
        changed += list(fits)
    if "velocity_normalized" in a and "front_position" in a:
        n0 = int(np.flatnonzero(a["offset"].values == 0)[0])
        fr = fronts(_rescaled_velocities(a, n0), n0)
        for name, (dims, data, attrs) in fr.items():
            a[name] = (dims, data, attrs)
        changed += list(fr)
    if changed:
        a.attrs["rederived"] = (f"{', '.join(changed)} recomputed from the means in this file "
                                f"by scripts/rederive_analysis.py, granchain {__version__}")
        write_atomic(a, path)
    return changed


def main(argv: list[str]) -> int:
    if len(argv) < 2:
        print(__doc__.strip().splitlines()[2].strip(), file=sys.stderr)
        return 2
    for f in argv[1:]:
        changed = rederive(Path(f))
        print(f"{f}: {', '.join(changed) if changed else 'nothing to rederive'}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
