"""The numerics of the analysis (docs/MODEL.md §6, docs/ANALYSIS.md): the 8th-order derivative
and its end stencils, the log10 t grid, LOWESS, the beta curve and its bootstrap band, the OLS
power-law fit, time averages and the bounded-memory mean over realizations.  Pure numpy
(statsmodels for LOWESS and OLS); nothing here knows a run file.

beta(t) = d<log10 m2>/d log10 t is computed as in the paper (§III): <log10 m2> (the mean over
realizations of log10 m2) is interpolated linearly onto a grid uniform in log10 t (spacing
1/points_per_decade of the run), smoothed there by LOWESS (locally linear, tricube weights,
statsmodels, no robustness iterations), and differentiated with the 8th-order central
difference.  The smoothing window is ``smoothing_decades`` wide (frac = window / span of the
grid).  Ends of the grid: the 4 points at either end cannot take the 8-point stencil and use the
central stencil of the highest order that fits (6, 4, 2) and, at the last point, the 2nd-order
one-sided difference; LOWESS there is a one-sided local-linear fit (exact for a power law,
biased where the slope changes within half a window of the end).  ``half_window_points`` is
that half window in grid points; ``centred_index`` the last point where window and stencil are
both centred.
"""

from __future__ import annotations

import math

import numpy as np
import xarray as xr

from ..interface.errors import AnalysisError

#: 8th-order central first-derivative stencil (offsets -4..4), docs/MODEL.md §6
FD8 = np.array([1 / 280, -4 / 105, 1 / 5, -4 / 5, 0.0, 4 / 5, -1 / 5, 4 / 105, -1 / 280])
_CENTRAL = {  # lower-order central stencils for the grid ends: half-width -> weights
    4: FD8,
    3: np.array([-1 / 60, 3 / 20, -3 / 4, 0.0, 3 / 4, -3 / 20, 1 / 60]),
    2: np.array([1 / 12, -2 / 3, 0.0, 2 / 3, -1 / 12]),
    1: np.array([-0.5, 0.0, 0.5]),
}


#: bytes of a variable read at once when reducing over realizations (bounded memory)
REDUCE_BLOCK_BYTES = 8 * 1024 ** 2


def var_attrs(long_name: str, units: str = "1", **extra) -> dict:
    """The attributes of an analysis variable: ``units`` (UDUNITS; "1" for a pure number or a
    count of sites), ``long_name``, then any ``extra`` ones, in that order."""
    return {"units": units, "long_name": long_name, **extra}


# -- derivatives and the beta grid ---------------------------------------------------------------

def derivative_fd8(f: np.ndarray, h: float) -> np.ndarray:
    """df/dx on a uniform grid of spacing h: 8th-order central difference in the interior,
    lower-order central stencils near the ends, 2nd-order one-sided at the two end points."""
    f = np.asarray(f, dtype=np.float64)
    n = f.size
    if n < 3:
        raise AnalysisError(f"need at least 3 grid points for a derivative (got {n})")
    d = np.empty(n)
    for i in range(n):
        r = min(4, i, n - 1 - i)
        if r == 0:
            d[i] = ((-3 * f[0] + 4 * f[1] - f[2]) if i == 0
                    else (3 * f[-1] - 4 * f[-2] + f[-3])) / (2 * h)
        else:
            d[i] = np.dot(_CENTRAL[r], f[i - r:i + r + 1]) / h
    return d


def log_grid(t: np.ndarray, points_per_decade: int) -> np.ndarray:
    """Grid uniform in log10 t from the first to the last sample, ~points_per_decade/decade."""
    x0, x1 = math.log10(t[0]), math.log10(t[-1])
    n = max(3, int(round((x1 - x0) * points_per_decade)) + 1)
    return np.linspace(x0, x1, n)


def smooth_lowess(x: np.ndarray, y: np.ndarray, window: float) -> np.ndarray:
    """LOWESS (locally linear, tricube) of y(x) on a uniform grid x, window of width ``window``."""
    from statsmodels.nonparametric.smoothers_lowess import lowess

    span = x[-1] - x[0]
    frac = min(1.0, max(window / span, 3.0 / x.size)) if span > 0 else 1.0
    return lowess(y, x, frac=frac, it=0, delta=0.0, is_sorted=True, return_sorted=False)


def half_window_points(x: np.ndarray, smoothing_decades: float) -> int:
    """Half a LOWESS window of ``smoothing_decades``, in points of the uniform log10 t grid x."""
    return int(math.ceil(0.5 * smoothing_decades * (x.size - 1) / (x[-1] - x[0]))) \
        if x[-1] > x[0] else 0


def centred_index(n: int, end_points: int) -> int:
    """The last point of a beta grid of n points where both the LOWESS window (``end_points``
    = half a window, in points) and the 8th-order stencil (4 points) are centred: beyond it,
    beta comes from one-sided fits and stencils and trails a beta that still changes."""
    return max(0, n - 1 - max(4, int(end_points)))


def beta_curve(t: np.ndarray, mean_log10_m2: np.ndarray, points_per_decade: int,
               smoothing_decades: float) -> tuple[np.ndarray, np.ndarray]:
    """(grid log10 t, beta on the grid) from <log10 m2>(t)."""
    x = log_grid(t, points_per_decade)
    y = np.interp(x, np.log10(t), mean_log10_m2)
    ys = smooth_lowess(x, y, smoothing_decades)
    return x, derivative_fd8(ys, x[1] - x[0])


# -- bootstrap bands -----------------------------------------------------------------------------

def bootstrap_band(R: int, params, curve) -> tuple[np.ndarray, np.ndarray]:
    """(low, high) of ``curve(idx)`` over ``params.n_bootstrap`` draws of R realization indices
    with replacement (rng seeded by ``params.seed``), at ``params.confidence``
    (``params``: an AnalysisParams)."""
    rng = np.random.default_rng(params.seed)
    b = np.array([curve(rng.integers(0, R, R)) for _ in range(params.n_bootstrap)])
    q = (1 - params.confidence) / 2
    return np.quantile(b, q, axis=0), np.quantile(b, 1 - q, axis=0)


def bootstrap_beta(t: np.ndarray, log10_m2: np.ndarray, points_per_decade: int,
                   params) -> tuple[np.ndarray, np.ndarray]:
    """Bootstrap band of beta: resample realizations (rows of log10_m2) with replacement."""
    return bootstrap_band(log10_m2.shape[0], params, lambda idx: beta_curve(
        t, log10_m2[idx].mean(axis=0), points_per_decade, params.smoothing_decades)[1])


def band_variables(name: str, what: str, dim: str, lo: np.ndarray, hi: np.ndarray,
                   confidence: float) -> dict:
    """The analysis variables ``{name}_ci_low`` and ``{name}_ci_high`` of a bootstrap band of
    ``what`` over dimension ``dim``."""
    band = f"{100 * confidence:g}% bootstrap band over realizations"
    return {f"{name}_ci_{edge}": ((dim,), v, var_attrs(f"{what}, {band}, {edge}"))
            for edge, v in (("low", lo), ("high", hi))}


# -- fits and averages ---------------------------------------------------------------------------

def fit_power_law(x: np.ndarray, y: np.ndarray) -> tuple[float, float, float]:
    """OLS fit of log10 y = c + s log10 x: (slope s, its standard error, intercept c)."""
    import statsmodels.api as sm

    ok = (x > 0) & (y > 0) & np.isfinite(y)
    if ok.sum() < 2:
        return float("nan"), float("nan"), float("nan")
    X = sm.add_constant(np.log10(x[ok]))
    res = sm.OLS(np.log10(y[ok]), X).fit()
    se = float(res.bse[1]) if ok.sum() > 2 else float("nan")
    return float(res.params[1]), se, float(res.params[0])


def time_average(t: np.ndarray, y: np.ndarray, t0: float, t1: float) -> np.ndarray:
    """Trapezoidal time average of y (last axis over t) on [t0, t1] (linear interpolation)."""
    inside = (t > t0) & (t < t1)
    tt = np.concatenate([[t0], t[inside], [t1]])
    y = np.atleast_2d(y)
    yy = np.stack([np.interp(tt, t, row) for row in y])
    return np.trapezoid(yy, tt, axis=-1) / (t1 - t0)


def value_at(t: np.ndarray, y: np.ndarray, t0: float, how: str = "nearest",
             above: float = 1e-4, below: float = 1e-4) -> float:
    """y at the time t0 of the increasing sample times t, as a table quotes it:

    - ``how="last"``: y at the last sample t_k <= t0 (1 + 1e-9), what the run had reached;
      NaN before the first sample;
    - ``how="nearest"``: y at the sample nearest t0 in log t; NaN where t0 lies beyond the run
      by more than the ratios ``above`` (t0 > t_last (1 + above)) or ``below``
      (t0 < t_first (1 - below); None: no lower bound)."""
    t = np.asarray(t, dtype=np.float64)
    if how == "last":
        k = int(np.searchsorted(t, t0 * (1 + 1e-9), side="right")) - 1
        return float(y[k]) if k >= 0 else float("nan")
    if how != "nearest":
        raise ValueError(f"how must be 'last' or 'nearest' (got {how!r})")
    if t0 > t[-1] * (1 + above) or (below is not None and t0 < t[0] * (1 - below)):
        return float("nan")
    return float(y[int(np.argmin(np.abs(np.log(t) - np.log(t0))))])


def mean_over_realizations(var: xr.DataArray) -> np.ndarray:
    """Mean over the leading ``realization`` axis of a (lazily read) variable, reading blocks
    of at most REDUCE_BLOCK_BYTES and adding realizations one after another: the same numbers
    as ``var.values.mean(axis=0)`` (numpy adds the rows of an outer axis in order), in bounded
    memory whatever the number of realizations."""
    R = var.sizes["realization"]
    row = max(1, int(np.prod(var.shape[1:])) * 8)
    block = max(1, REDUCE_BLOCK_BYTES // row)
    acc = None
    for k in range(0, R, block):
        part = np.asarray(var.isel(realization=slice(k, k + block)).values, dtype=np.float64)
        for r in part:
            if acc is None:
                acc = r.copy()
            else:
                acc += r
    return acc / R
