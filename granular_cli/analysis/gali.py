"""The alignment indices and the Lyapunov spectrum's top (docs/CHAOS.md, "GALI and SALI"):
<log10 GALI_m> and <log10 SALI> with their bands, the time each realization's GALI_m first
falls below GALI_THRESHOLD, the chaotic fraction by GALI (beside the one by Lambda), and the
mean spectrum."""

from __future__ import annotations

import numpy as np

from .context import Reduction
from .numerics import bootstrap_band, var_attrs

#: a realization counts as chaotic by GALI_m from the first sample where GALI_m < this (the
#: customary threshold of SALI and GALI_2: regular orbits keep GALI_m, m <= N, of order 1)
GALI_THRESHOLD = 1e-8
#: log10 GALI below this counts as this (a GALI under the smallest double is stored as 0)
LOG10_GALI_FLOOR = -300.0


def log10_clamped(x: np.ndarray) -> np.ndarray:
    """log10 x with x <= 10^LOG10_GALI_FLOOR (0 included) at the floor; NaN stays NaN."""
    with np.errstate(divide="ignore", invalid="ignore"):
        y = np.log10(np.where(x > 0, x, 10.0 ** LOG10_GALI_FLOOR))
    return np.where(np.isnan(x), np.nan, np.maximum(y, LOG10_GALI_FLOOR))


def first_below(t: np.ndarray, x: np.ndarray, threshold: float) -> np.ndarray:
    """Per row of x (realization, time): the first t where x < threshold; NaN if never."""
    with np.errstate(invalid="ignore"):
        below = x < threshold
    out = np.full(x.shape[0], np.nan)
    hit = below.any(axis=1)
    out[hit] = t[np.argmax(below[hit], axis=1)]
    return out


def median_time(times: np.ndarray) -> float:
    """The median over every realization of a first time, one that never came (NaN) counting
    as later than all: NaN when that is the median."""
    m = float(np.median(np.where(np.isnan(times), np.inf, times)))
    return m if np.isfinite(m) else float("nan")


def _mean_and_band(ctx: Reduction, y: np.ndarray, name: str, what: str,
                   dims: tuple) -> dict:
    """<y> over realizations (the first axis), its standard deviation and bootstrap band."""
    R, p = ctx.R, ctx.p
    out = {f"{name}_mean": (dims, y.mean(axis=0), var_attrs(f"<{what}> over realizations")),
           f"{name}_std": (dims, y.std(axis=0, ddof=1) if R > 1 else np.zeros(y.shape[1:]),
                           var_attrs(f"standard deviation of {what} over realizations"))}
    if p.n_bootstrap > 0:
        lo, hi = bootstrap_band(R, p, lambda idx: y[idx].mean(axis=0))
        band = f"{100 * p.confidence:g}% bootstrap band over realizations"
        for edge, v in (("low", lo), ("high", hi)):
            out[f"{name}_ci_{edge}"] = (dims, v, var_attrs(f"<{what}>, {band}, {edge}"))
    return out


def reduce_gali(ctx: Reduction) -> tuple[dict, dict, dict]:
    """<log10 GALI_m>, <log10 SALI> and the mean spectrum with their bands; per realization
    and order the time GALI_m first falls below GALI_THRESHOLD (``gali_chaos_time``), and the
    fraction of realizations below it by t (``gali_chaotic_fraction``)."""
    ds, t, T, IN_T = ctx.ds, ctx.t, ctx.T, ctx.IN_T
    if "gali" not in ds:
        return {}, {}, {}
    orders = ds["gali_order"].values
    G = ds["gali"].values  # (realization, time, gali_order)
    lG = log10_clamped(G)
    out = _mean_and_band(ctx, lG, "log10_gali", f"log10 GALI_m (below 1e{LOG10_GALI_FLOOR:g}: "
                         f"at the floor)", ("time", "gali_order"))
    out.update(_mean_and_band(ctx, log10_clamped(ds["sali"].values), "log10_sali",
                              "log10 SALI", ("time",)))
    spectrum = ds["lyapunov_spectrum"].values  # (realization, time, index); NaN at t = 0
    out["lyapunov_spectrum_mean"] = (("time", "index"), spectrum.mean(axis=0), var_attrs(
        "<sigma_i> over realizations (units of omega_c)"))
    times = np.stack([first_below(t, G[:, :, i], GALI_THRESHOLD)
                      for i in range(orders.size)], axis=1)  # (realization, gali_order)
    frac = np.stack([(times[:, i][:, None] <= t[None, :]).mean(axis=0)
                     for i in range(orders.size)], axis=1)  # (time, gali_order)
    out["gali_chaos_time"] = (("realization", "gali_order"), times, var_attrs(
        f"first time GALI_m < {GALI_THRESHOLD:g}, NaN if not by t_max" + IN_T, T))
    out["gali_chaotic_fraction"] = (("time", "gali_order"), frac, var_attrs(
        f"fraction of realizations whose GALI_m fell below {GALI_THRESHOLD:g} by t"))
    coords = {"gali_order": ("gali_order", orders, var_attrs("order m of GALI_m")),
              "index": ("index", ds["index"].values, var_attrs("i of sigma_i, largest first"))}
    low = int(np.argmin(orders))  # the smallest order asked (GALI_2 by default)
    attrs = {
        "gali_threshold": GALI_THRESHOLD,
        "gali_criterion_order": int(orders[low]),
        "gali_chaotic_fraction_last": float(frac[-1, low]),
        "gali_chaos_time_median": median_time(times[:, low]),
        "log10_gali_last": float(out["log10_gali_mean"][1][-1, low]),
        "lyapunov_spectrum_last": [float(x) for x in spectrum[:, -1].mean(axis=0)],
    }
    return out, coords, attrs
