"""Chaos: the Lyapunov exponent, its slope and the chaos criterion, and the deviation vector
distribution (DVD) (docs/CHAOS.md, "The analysis")."""

from __future__ import annotations

import numpy as np

from ..ensemble.schedule import FLOOR_SLACK
from .context import Reduction
from .numerics import (band_variables, beta_curve, bootstrap_band, bootstrap_beta,
                       centred_index, half_window_points, mean_over_realizations, var_attrs)

#: a realization is chaotic at t when d log10 Lambda / d log10 t over the decade before t
#: (OLS of its samples in [t/10, t]) exceeds this: regular motion gives -1 (a bounded w) or
#: -1 + 1/ln t (w growing linearly, Lambda ~ ln t / t: -0.86 at t = 1e3), chaos tends to 0
CHAOS_SLOPE = -0.5
#: the per-realization slope needs at least this many samples in its decade
CHAOS_MIN_SAMPLES = 5


def decade_judged(t: np.ndarray) -> np.ndarray:
    """The sample times whose decade [t / 10, t] lies within the samples and holds at least
    CHAOS_MIN_SAMPLES of them: where the chaos criterion can judge."""
    x = np.log10(t)
    return np.array([x[j] - 1.0 >= x[0] - FLOOR_SLACK and
                     np.sum((x >= x[j] - 1.0 - FLOOR_SLACK) & (x <= x[j])) >= CHAOS_MIN_SAMPLES
                     for j in range(t.size)], dtype=bool)


def decade_slopes(t: np.ndarray, log10_lyapunov: np.ndarray) -> np.ndarray:
    """OLS slope of log10 Lambda against log10 t over the samples in [t_j / 10, t_j], for every
    realization (rows) and sample time j; NaN where the decade is not judged (decade_judged) or
    holds a non-finite value (Lambda <= 0: ||w|| below ||w(0)||)."""
    x = np.log10(t)
    out = np.full(log10_lyapunov.shape, np.nan)
    judged = decade_judged(t)
    for j in range(t.size):
        if not judged[j]:
            continue
        sel = (x >= x[j] - 1.0 - FLOOR_SLACK) & (x <= x[j])
        xs = x[sel] - x[sel].mean()
        ys = log10_lyapunov[:, sel]
        ok = np.all(np.isfinite(ys), axis=1)
        out[ok, j] = (ys[ok] - ys[ok].mean(axis=1, keepdims=True)) @ xs / (xs @ xs)
    return out


def chaos_onset(t: np.ndarray, chaotic: np.ndarray, judged: np.ndarray) -> np.ndarray:
    """Per realization: the first judged sample time from which it is chaotic at every later
    judged time to the end; NaN if it is not chaotic at the last one."""
    onset = np.full(chaotic.shape[0], np.nan)
    cols = np.flatnonzero(judged)
    for r in range(chaotic.shape[0]):
        c = chaotic[r, cols]
        if c.size == 0 or not c[-1]:
            continue
        k = c.size - 1
        while k > 0 and c[k - 1]:
            k -= 1
        onset[r] = t[cols[k]]
    return onset



def _merge(*parts: tuple[dict, dict, dict]) -> tuple[dict, dict, dict]:
    """The (variables, coordinates, attributes) of several reductions, in order."""
    out, coords, attrs = {}, {}, {}
    for o, c, a in parts:
        out.update(o)
        coords.update(c)
        attrs.update(a)
    return out, coords, attrs


def reduce_lyapunov(ctx: Reduction) -> tuple[dict, dict, dict]:
    """<log10 Lambda> with its bootstrap band, the slope d<log10 Lambda>/d log10 t (LOWESS +
    FD8, as beta), the chaotic fraction and onset, and the DVD's moments and distance from
    the energy's centre."""
    ds, t, R = ctx.ds, ctx.t, ctx.R
    if "lyapunov" not in ds:
        return {}, {}, {}
    L = ds["lyapunov"].values
    with np.errstate(divide="ignore", invalid="ignore"):
        lL = np.where(L > 0, np.log10(np.where(L > 0, L, 1.0)), np.nan)
    # the mean, the slope and their bands from the first sample after which every realization
    # has Lambda > 0 (early on ||w|| can dip below ||w(0)||)
    bad = ~np.all(np.isfinite(lL), axis=0)
    k0 = int(np.flatnonzero(bad)[-1]) + 1 if bad.any() else 0
    mean = np.full(t.size, np.nan)
    std = np.full(t.size, np.nan)
    mean[k0:] = lL[:, k0:].mean(axis=0)
    std[k0:] = lL[:, k0:].std(axis=0, ddof=1) if R > 1 else 0.0
    out = {
        "log10_lyapunov_mean": (("time",), mean, var_attrs(
            "<log10 Lambda> over realizations (Lambda in units of omega_c), NaN before every "
            "realization has Lambda > 0")),
        "log10_lyapunov_std": (("time",), std, var_attrs(
            "standard deviation of log10 Lambda over realizations")),
    }
    return _merge((out, {}, {}), _lyapunov_slope(ctx, lL, k0, mean), _lyapunov_band(ctx, lL, k0),
                  _chaos_criterion(ctx, lL, k0, mean), _dvd_moments(ctx))


def _lyapunov_slope(ctx: Reduction, lL: np.ndarray, k0: int,
                    mean: np.ndarray) -> tuple[dict, dict, dict]:
    """d<log10 Lambda>/d log10 t from sample k0 on, its band and its centred value."""
    p, ppd, T, IN_T = ctx.p, ctx.ppd, ctx.T, ctx.IN_T
    out, coords, attrs = {}, {}, {}
    tt = ctx.t[k0:]
    if not (tt.size >= 9 and tt[-1] > tt[0]):
        return out, coords, attrs
    x, slope = beta_curve(tt, mean[k0:], ppd, p.smoothing_decades)
    coords["lyapunov_time"] = ("lyapunov_time", 10 ** x, var_attrs(
        "time of the log10-uniform Lambda-slope grid" + IN_T, T))
    out["lyapunov_slope"] = (("lyapunov_time",), slope, var_attrs(
        "d<log10 Lambda>/d log10 t (LOWESS + FD8, as beta): -1 for regular motion, towards 0 "
        "where chaos persists"))
    kc = centred_index(slope.size, half_window_points(x, p.smoothing_decades))
    attrs.update(lyapunov_slope_last=float(slope[-1]), lyapunov_slope_centered=float(slope[kc]),
                 lyapunov_slope_centered_time=float(10 ** x[kc]))
    if p.n_bootstrap > 0:
        lo, hi = bootstrap_beta(tt, lL[:, k0:], ppd, p)
        out.update(band_variables("lyapunov_slope", "Lambda slope", "lyapunov_time", lo, hi,
                                  p.confidence))
        attrs.update(lyapunov_slope_centered_ci_low=float(lo[kc]),
                     lyapunov_slope_centered_ci_high=float(hi[kc]))
    return out, coords, attrs


def _lyapunov_band(ctx: Reduction, lL: np.ndarray, k0: int) -> tuple[dict, dict, dict]:
    """The bootstrap band of <log10 Lambda> (NaN before sample k0)."""
    p, t = ctx.p, ctx.t
    if p.n_bootstrap <= 0:
        return {}, {}, {}
    band = []
    for edge in bootstrap_band(ctx.R, p, lambda idx: lL[idx, k0:].mean(axis=0)):
        v = np.full(t.size, np.nan)
        v[k0:] = edge
        band.append(v)
    return band_variables("log10_lyapunov", "<log10 Lambda>", "time", *band, p.confidence), {}, {}


def _chaos_criterion(ctx: Reduction, lL: np.ndarray, k0: int,
                     mean: np.ndarray) -> tuple[dict, dict, dict]:
    """The decade slopes, the chaotic fraction and onset, and Lambda at t_max."""
    t, T, IN_T = ctx.t, ctx.T, ctx.IN_T
    slopes = decade_slopes(t, lL)
    judged = decade_judged(t)
    # a realization with Lambda <= 0 somewhere in the decade (NaN slope) has not diverged from
    # its neighbours: not chaotic there
    with np.errstate(invalid="ignore"):
        chaotic = slopes > CHAOS_SLOPE
    frac = np.where(judged, chaotic.mean(axis=0), np.nan)
    onset = chaos_onset(t, chaotic, judged)
    out = {
        "lyapunov_decade_slope": (("realization", "time"), slopes, var_attrs(
            "OLS slope of log10 Lambda against log10 t over the samples in [t/10, t], per "
            "realization (NaN where Lambda <= 0 in that decade: not chaotic)")),
        "chaotic_fraction": (("time",), frac, var_attrs(
            f"fraction of realizations whose decade slope exceeds {CHAOS_SLOPE:g} (chaotic at t)")),
        "chaos_onset_time": (("realization",), onset, var_attrs(
            "first time from which the realization is chaotic at every later sample, NaN if not "
            "chaotic at t_max" + IN_T, T)),
    }
    attrs = {
        "lyapunov_mean_from": float(t[k0]) if k0 < t.size else float("nan"),
        "chaos_criterion": f"decade slope of log10 Lambda > {CHAOS_SLOPE:g}",
        "lyapunov_last": float(10 ** mean[-1]) if np.isfinite(mean[-1]) else float("nan"),
        "lyapunov_last_time": float(t[-1]),
        "chaotic_fraction_last": float(frac[-1]),
        "chaos_onset_median": (float(np.nanmedian(onset)) if np.isfinite(onset).any()
                               else float("nan")),
    }
    return out, {}, attrs


def _dvd_moments(ctx: Reduction) -> tuple[dict, dict, dict]:
    """<log10 m2> and <P> of the DVD, and the distance of its centroid from the energy's."""
    ds = ctx.ds
    dist = np.abs(ds["dvd_centroid"].values - ds["energy_centroid"].values)
    width = np.sqrt(ds["m2"].values)
    out = {
        "log10_dvd_m2_mean": (("time",), np.log10(ds["dvd_m2"].values).mean(axis=0),
                              var_attrs("<log10 m2 of the DVD> (m2 in sites^2)")),
        "dvd_participation_mean": (("time",), ds["dvd_participation"].values.mean(axis=0),
                                   var_attrs("<P> of the DVD, in sites")),
        "dvd_energy_distance_mean": (("time",), dist.mean(axis=0), var_attrs(
            "<|DVD centroid - energy centroid|> over realizations, in sites")),
        "dvd_energy_distance_relative": (("time",), (dist / width).mean(axis=0), var_attrs(
            "<|DVD centroid - energy centroid| / sqrt(m2)>: the distance in units of the "
            "energy's width")),
    }
    attrs = {
        "dvd_energy_distance_last": float(dist[:, -1].mean()),
        "dvd_energy_distance_relative_last": float((dist / width)[:, -1].mean()),
        "dvd_participation_last": float(ds["dvd_participation"].values[:, -1].mean()),
        "participation_last": float(ds["participation"].values[:, -1].mean()),
    }
    return out, {}, attrs


#: the DVD map kept in the analysis file: beads within this margin of the energy's front
DVD_MAP_MARGIN = 50


def reduce_dvd(ctx: Reduction) -> tuple[dict, dict, dict]:
    """<xi_n> over realizations by n - n0, and log10 xi_n of the first realization with the
    energy's leading edges (the space-time map of the dvd plot), cut to the beads within
    DVD_MAP_MARGIN of the widest energy front."""
    ds, n0, T, IN_T = ctx.ds, ctx.n0, ctx.T, ctx.IN_T
    out, coords = {}, {}
    if "dvd" not in ds:
        return out, coords, {}
    offset = ds["bead"].values - n0
    coords["dvd_time"] = ("dvd_time", ds["dvd_time"].values,
                          var_attrs("time of the deviation vector distributions" + IN_T, T))
    coords["offset"] = ("offset", offset, var_attrs("n - n0"))
    out["dvd_mean"] = (("dvd_time", "offset"), mean_over_realizations(ds["dvd"]),
                       var_attrs("<xi_n> over realizations"))
    front = ds["dvd_energy_front"].values[0]  # (dvd_time, side)
    reach = int(np.abs(front).max()) + DVD_MAP_MARGIN
    keep = np.abs(offset) <= reach
    coords["dvd_map_offset"] = ("dvd_map_offset", offset[keep],
                                var_attrs("n - n0 of the DVD map"))
    xi = ds["dvd"].isel(realization=0).values[:, keep]
    first = int(ds["realization"].values[0])
    with np.errstate(divide="ignore"):
        out["log10_dvd_map"] = (("dvd_time", "dvd_map_offset"), np.log10(xi), var_attrs(
            f"log10 xi_n of realization {first}", realization=first))
    out["dvd_map_energy_front"] = (("dvd_time", "side"), front, var_attrs(
        "n - n0 of the energy's leading edges (left, right) in the DVD map's realization"))
    coords["side"] = ("side", np.array([-1, 1], np.int64), var_attrs("-1: left, 1: right"))
    return out, coords, {}
