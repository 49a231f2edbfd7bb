"""Energy profiles <h_n> and their tail slope eta (docs/ANALYSIS.md, "Energy profiles and eta"),
and the space-time maps of log10 E_n.

eta is the OLS slope of <h> ~ |n - n0|^-eta in log-log, fitted on log-spaced bins of the
symmetrized profile over eta_min <= |n - n0| <= eta_max_fraction t.  A fit whose sites span
less than a factor ETA_NARROW_FACTOR in |n - n0| is flagged (``eta_narrow``): see
``narrow_fit``.
"""

from __future__ import annotations

import numpy as np

from .context import AnalysisParams, Reduction
from .numerics import fit_power_law, mean_over_realizations, var_attrs

#: a profile fit is too narrow to trust when its largest |n - n0| is less than this factor
#: times its smallest (less than 0.30 decade: 6 of the 20 bins per decade): see narrow_fit
ETA_NARROW_FACTOR = 2.0
_BINNING = "log-binned (20 bins/decade, geometric means), OLS in log-log"


def symmetrized_profile(offset: np.ndarray, h: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(r, <h>(r)) for r = |n - n0| = 1, 2, ...: the mean of the two sides where both exist."""
    r = np.abs(offset)
    rmax = int(r.max())
    s = np.bincount(r, weights=h, minlength=rmax + 1)
    c = np.bincount(r, minlength=rmax + 1)
    rr = np.arange(rmax + 1)
    keep = (rr >= 1) & (c > 0)
    return rr[keep], s[keep] / c[keep]


def _fitted_sites(offset: np.ndarray, h: np.ndarray, r_min: float,
                  r_max: float) -> tuple[np.ndarray, np.ndarray]:
    """(r, <h>(r)) of the symmetrized profile at the sites a fit on r_min <= r <= r_max uses:
    those in the range where <h> > 0."""
    r, hr = symmetrized_profile(offset, h)
    sel = (r >= r_min) & (r <= r_max) & (hr > 0)
    return r[sel], hr[sel]


def profile_slope(offset: np.ndarray, h: np.ndarray, r_min: float, r_max: float,
                  bins_per_decade: int = 20) -> tuple[float, float, int]:
    """Tail slope eta of <h> ~ |n - n0|^-eta fitted on r_min <= |n - n0| <= r_max.

    The symmetrized profile is averaged (geometric means) in log-spaced bins
    (bins_per_decade) so that every decade weighs the same, then fitted by OLS in log-log.
    Returns (eta, its standard error, number of bins used).
    """
    r, hr = _fitted_sites(offset, h, r_min, r_max)
    if r.size < 3:
        return float("nan"), float("nan"), 0
    lr = np.log10(r)
    edges = np.arange(lr.min(), lr.max() + 1.0 / bins_per_decade, 1.0 / bins_per_decade)
    which = np.digitize(lr, edges)
    lh = np.log10(hr)
    xb, yb = [], []
    for b in np.unique(which):  # geometric means in each bin: exact for a power law
        m = which == b
        xb.append(10 ** lr[m].mean())
        yb.append(10 ** lh[m].mean())
    slope, se, _ = fit_power_law(np.array(xb), np.array(yb))
    return -slope, se, len(xb)


def narrow_fit(offset: np.ndarray, h: np.ndarray, r_min: float, r_max: float) -> bool:
    """Is the profile fit on r_min <= |n - n0| <= r_max too narrow to trust: do the sites it
    uses (at least 3, else there is no fit to judge) span less than a factor
    ETA_NARROW_FACTOR = 2 in |n - n0|?

    Why 2: a log-log slope over a range of L decades moves by 2 d / L when the two ends of
    the profile are off by +-d in log10 h.  A ripple of 10% of <h> (d = 0.041: the core's edge,
    the precursor ahead of it, the scatter of a mean over realizations) moves eta by 0.27 over
    a factor 2 (L = 0.30), less than half the gap of 1 between the two values of the linear
    chain (5/2 after a displacement, 3/2 after a kick); over 100 - 125 sites (L = 0.097, the
    default range at t = 500) it moves eta by 0.85, and eta says nothing.  The factor is judged
    on the sites actually fitted, so a range cut short by the end of the chain counts too.
    """
    r, _ = _fitted_sites(offset, h, r_min, r_max)
    return bool(r.size >= 3 and r.max() < ETA_NARROW_FACTOR * r.min())


def profile_fits(offset: np.ndarray, prof: np.ndarray, times: np.ndarray,
                 p: AnalysisParams) -> dict:
    """The analysis variables eta, eta_se, eta_narrow, eta_inner, eta_inner_se,
    eta_inner_narrow and eta_r_max of the mean profiles prof (profile time, bead) at
    ``times``, against offset n - n0."""
    out = {}
    rmax = p.eta_max_fraction * np.asarray(times, dtype=np.float64)
    for name, r_min, long_name in (
            ("eta", p.eta_min, "tail slope eta of <h> ~ |n-n0|^-eta"),
            ("eta_inner", p.eta_inner_min,
             "eta fitted from closer in, over the localized core too")):
        fit = [profile_slope(offset, prof[j], r_min, r_hi)[:2] for j, r_hi in enumerate(rmax)]
        out[name] = (("profile_time",), np.array([f[0] for f in fit]), var_attrs(
            long_name, fit_range=f"{r_min:g} <= |n-n0| <= {p.eta_max_fraction:g} t, {_BINNING}"))
        out[f"{name}_se"] = (("profile_time",), np.array([f[1] for f in fit]),
                             var_attrs(f"standard error of {name} (OLS)"))
        narrow = [narrow_fit(offset, prof[j], r_min, r_hi) for j, r_hi in enumerate(rmax)]
        out[f"{name}_narrow"] = (("profile_time",), np.array(narrow, np.uint8), var_attrs(
            f"1 where {name} was fitted over sites spanning less than a factor "
            f"{ETA_NARROW_FACTOR:g} in |n-n0| (too narrow a range to trust), else 0",
            narrow_factor=ETA_NARROW_FACTOR))
    out["eta_r_max"] = (("profile_time",), np.array(rmax),
                        var_attrs("upper end of the eta fit range, in sites"))
    return out


def reduce_profiles(ctx: Reduction) -> tuple[dict, dict, dict]:
    """<h_n> over realizations and the tail slope eta of each profile."""
    ds, p, n0, T, IN_T = ctx.ds, ctx.p, ctx.n0, ctx.T, ctx.IN_T
    out, coords = {}, {}
    if "energy_profile" not in ds:
        return out, coords, {}
    prof = mean_over_realizations(ds["energy_profile"])  # (profile_time, bead)
    offset = ds["bead"].values - n0
    inner = (ds["bead"].values >= 1) & (ds["bead"].values <= ds.sizes["bead"] - 2)
    tp = ds["profile_time"].values
    coords["profile_time"] = ("profile_time", tp,
                              var_attrs("time of the energy profiles" + IN_T, T))
    coords["offset"] = ("offset", offset, var_attrs("n - n0"))
    out["energy_profile_mean"] = (("profile_time", "offset"), prof,
                                  var_attrs("<h_n> over realizations"))
    out.update(profile_fits(offset[inner], prof[:, inner], tp, p))
    return out, coords, {}


def reduce_spacetime(ctx: Reduction) -> tuple[dict, dict, dict]:
    """log10 E_n of the space-time maps."""
    ds, n0 = ctx.ds, ctx.n0
    out, coords = {}, {}
    if not ("spacetime_energy" in ds and ds.sizes.get("map_realization", 0) > 0):
        return out, coords, {}
    for c in ("map_realization", "map_time", "map_bead"):
        coords[c] = (c, ds[c].values, dict(ds[c].attrs))
    coords["map_offset"] = ("map_bead", ds["map_bead"].values - n0,
                            var_attrs("n - n0 of the space-time map"))
    with np.errstate(divide="ignore"):
        out["log10_spacetime_energy"] = (
            ("map_realization", "map_time", "map_bead"),
            np.log10(ds["spacetime_energy"].values),
            var_attrs("log10 E_n, E_n in normalized energy units (joules: times energy_unit_J)"))
    return out, coords, {}
