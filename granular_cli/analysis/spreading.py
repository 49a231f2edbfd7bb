"""The spreading of the energy (docs/ANALYSIS.md, "beta" and "<P> and <P>*"): beta with its
bootstrap band, <P> and <P>*, the energy share <h_n0> of the excited bead, the energy error.

``beta_end_points`` (attribute) is half the LOWESS window in grid points; ``beta_last`` is beta
at the last grid point (t_max) and its band, as the paper reads beta at t = 1e4;
``beta_centered`` is beta where the centred window and stencil last apply.
"""

from __future__ import annotations

import math
from typing import Optional

import numpy as np

from ..interface.errors import AnalysisError
from .context import Reduction
from .numerics import (band_variables, beta_curve, bootstrap_beta, centred_index,
                       half_window_points, time_average, var_attrs)


def reduce_beta(ctx: Reduction) -> tuple[dict, dict, dict]:
    """<log10 m2> over realizations, beta on the log10-uniform grid and its bootstrap band."""
    ds, p, name, ppd, t, R = ctx.ds, ctx.p, ctx.name, ctx.ppd, ctx.t, ctx.R
    T, IN_T = ctx.T, ctx.IN_T
    m2 = ds["m2"].values
    if not np.all(np.isfinite(m2)) or np.any(m2 <= 0):
        raise AnalysisError(f"{name}: m2 has non-positive or non-finite values")
    lm2 = np.log10(m2)
    mean_lm2 = lm2.mean(axis=0)
    x, beta = beta_curve(t, mean_lm2, ppd, p.smoothing_decades)
    half = half_window_points(x, p.smoothing_decades)
    out = {
        "log10_m2_mean": (("time",), mean_lm2,
                          var_attrs("<log10 m2> over realizations (m2 in sites^2)")),
        "log10_m2_std": (("time",), lm2.std(axis=0, ddof=1) if R > 1 else np.zeros_like(t),
                         var_attrs("standard deviation of log10 m2 over realizations "
                                   "(m2 in sites^2)")),
        "beta": (("beta_time",), beta,
                 var_attrs("beta = d<log10 m2>/d log10 t (LOWESS + FD8)")),
    }
    coords = {
        "time": ("time", t, var_attrs("time" + IN_T, T)),
        "beta_time": ("beta_time", 10 ** x,
                      var_attrs("time of the log10-uniform beta grid" + IN_T, T)),
    }
    lo = hi = None
    if p.n_bootstrap > 0:
        lo, hi = bootstrap_beta(t, lm2, ppd, p)
        out.update(band_variables("beta", "beta", "beta_time", lo, hi, p.confidence))
    attrs = {
        "smoothing": "LOWESS (statsmodels, locally linear, it=0) on a log10 t grid",
        "smoothing_decades": p.smoothing_decades,
        "beta_grid_points_per_decade": ppd,
        "beta_derivative": "8th-order central difference; lower orders at the 4 end points",
        "beta_end_points": half,
        "n_bootstrap": p.n_bootstrap,
        "bootstrap_confidence": p.confidence,
        "bootstrap_seed": p.seed,
        "beta_last": float(beta[-1]),
        "beta_last_time": float(10 ** x[-1]),
        "beta_last_note": "beta at t_max from one-sided LOWESS and stencils: it trails a beta "
                          "that still changes; beta_centered is the last centred value",
    }
    attrs.update(beta_end_attrs(10 ** x, beta, half, lo, hi))
    return out, coords, attrs


def beta_end_attrs(beta_time: np.ndarray, beta: np.ndarray, half: int,
                   lo: Optional[np.ndarray] = None, hi: Optional[np.ndarray] = None) -> dict:
    """beta_centered (where the centred LOWESS window and stencil last apply) with its time,
    and the bands of it and of beta_last, as attributes."""
    kc = centred_index(beta.size, half)
    attrs = {"beta_centered": float(beta[kc]), "beta_centered_time": float(beta_time[kc])}
    if lo is not None:
        attrs["beta_last_ci_low"] = float(lo[-1])
        attrs["beta_last_ci_high"] = float(hi[-1])
        attrs["beta_centered_ci_low"] = float(lo[kc])
        attrs["beta_centered_ci_high"] = float(hi[kc])
    return attrs


def participation_star(t: np.ndarray, participation: np.ndarray) -> tuple[float, float, tuple]:
    """<P>*: <P> time-averaged over the second half of the run's last decade.

    The paper's 5e3 <= t <= 1e4 for t_max = 1e4, i.e. [t_max/2, t_max].  Returns (<P>*, its
    standard error over realizations, (t0, t1)).
    """
    t1 = float(t[-1])
    t0 = 0.5 * t1
    per_real = time_average(t, participation, t0, t1)
    R = per_real.size
    sem = float(per_real.std(ddof=1) / math.sqrt(R)) if R > 1 else float("nan")
    return float(per_real.mean()), sem, (t0, t1)


def reduce_participation(ctx: Reduction) -> tuple[dict, dict, dict]:
    """<P>, its standard error and <P>* (the time average over the run's last half-decade)."""
    ds, t, R = ctx.ds, ctx.t, ctx.R
    out = {}
    P = ds["participation"].values
    out["participation_mean"] = (("time",), P.mean(axis=0), var_attrs("<P>, in sites"))
    out["participation_sem"] = (("time",), P.std(axis=0, ddof=1) / math.sqrt(R) if R > 1
                                else np.full(t.size, np.nan),
                                var_attrs("standard error of <P>, in sites"))
    pstar, pstar_se, (ta, tb) = participation_star(t, P)
    out["participation_star"] = ((), pstar, var_attrs(
        f"<P>*: <P> time-averaged over {ta:g} <= t <= {tb:g}, in sites",
        standard_error=pstar_se, t_start=ta, t_end=tb))
    return out, {}, {}


def reduce_center_energy(ctx: Reduction) -> tuple[dict, dict, dict]:
    """<h_n0>: the mean energy share of the excited bead."""
    out = {}
    out["center_energy_mean"] = (("time",), ctx.ds["center_energy"].values.mean(axis=0),
                                 var_attrs("<h_n0>, energy share of bead n0"))
    return out, {}, {}


def _largest_error_name(ds) -> str:
    """energy_error_max's long name: of the energy balance where H changes by design (a
    drive's work_in, the dashpots' dissipated: the terms the run has), else of H."""
    driven, damped = "work_in" in ds, "dissipated" in ds
    if not (driven or damped):
        return "largest |H(t)-H(0)|/H(0) of each realization"
    from ..observe.drive import balance_terms

    return (f"largest relative error of the energy balance {balance_terms(driven, damped)} of "
            f"each realization")


def reduce_energy_error(ctx: Reduction) -> tuple[dict, dict, dict]:
    """The largest energy error of each realization and of the run."""
    ds, out, coords = ctx.ds, {}, {}
    out["energy_error_max"] = (("realization",), ds["energy_error"].values.max(axis=1),
                               var_attrs(_largest_error_name(ds)))
    coords["realization"] = ("realization", ds["realization"].values,
                             {"standard_name": "realization",
                              **var_attrs("disorder realization index")})
    if "dt_used" in ds:  # the step each realization kept: dt, or dt / 2^k after k retries
        out["dt_used"] = (("realization",), ds["dt_used"].values, dict(ds["dt_used"].attrs))
    return out, coords, {"energy_error_max": float(np.max(ds["energy_error"].values))}
