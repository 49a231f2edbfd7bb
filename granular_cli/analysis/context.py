"""What every reducer shares: the analysis parameters and the context of one run (the usable
realizations, its sample times, n0).  Imported by the reducers; imports nothing of the
package, so that no reducer needs the driver (reduce.py)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import xarray as xr


@dataclass(frozen=True)
class AnalysisParams:
    smoothing_decades: float = 0.5  # LOWESS window width in decades of t
    n_bootstrap: int = 200  # bootstrap resamples of the realizations (0: no band)
    confidence: float = 0.95  # of the bootstrap band
    seed: int = 0  # of the bootstrap
    min_realizations_bootstrap: int = 4
    eta_min: float = 100.0  # fit range of the profile slope eta, |n - n0| >= eta_min ...
    eta_max_fraction: float = 0.25  # ... and |n - n0| <= eta_max_fraction * t
    eta_inner_min: float = 10.0  # eta_inner: the same fit from here (it includes the core)


@dataclass
class Reduction:
    """What the analysis functions share: the usable realizations of one run and the params."""

    ds: xr.Dataset
    p: AnalysisParams
    name: str
    ppd: int  # points per decade of the run's log-spaced samples
    n0: int
    t: np.ndarray  # the sample times
    R: int
    T: str = "1"  # normalized time omega_c t; UDUNITS units, the words are in long_name
    IN_T: str = ", normalized time omega_c t (seconds: times time_unit_s)"
