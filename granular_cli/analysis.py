"""Analysis of ensemble runs (docs/MODEL.md §6): beta, <P>, <P>*, energy profiles and their slopes,
gap probabilities, velocity fronts.  Pure functions over arrays and xarray Datasets; no files.

beta(t) = d<log10 m2>/d log10 t is computed as in the paper (§III): <log10 m2> (the mean over
realizations of log10 m2) is interpolated linearly onto a grid uniform in log10 t (spacing
1/points_per_decade of the run), smoothed there by LOWESS (locally linear, tricube weights,
statsmodels, no robustness iterations), and differentiated with the 8th-order central
difference.  The smoothing window is ``smoothing_decades`` wide (frac = window / span of the
grid).  Ends of the grid: the 4 points at either end cannot take the 8-point stencil and use the
central stencil of the highest order that fits (6, 4, 2) and, at the last point, the 2nd-order
one-sided difference; LOWESS there is a one-sided local-linear fit (exact for a power law,
biased where the slope changes within half a window of the end).  ``beta_end_points``
(attribute) is that half window in grid points; ``beta_last`` is beta at the last grid point
(t_max) and its band, as the paper reads beta at t = 1e4.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional, Sequence

import numpy as np
import xarray as xr

#: 8th-order central first-derivative stencil (offsets -4..4), docs/MODEL.md §6
FD8 = np.array([1 / 280, -4 / 105, 1 / 5, -4 / 5, 0.0, 4 / 5, -1 / 5, 4 / 105, -1 / 280])
_CENTRAL = {  # lower-order central stencils for the grid ends: half-width -> weights
    4: FD8,
    3: np.array([-1 / 60, 3 / 20, -3 / 4, 0.0, 3 / 4, -3 / 20, 1 / 60]),
    2: np.array([1 / 12, -2 / 3, 0.0, 2 / 3, -1 / 12]),
    1: np.array([-0.5, 0.0, 0.5]),
}

REQUIRED_RUN_VARIABLES = ("m2", "participation", "center_energy", "energy_error")
#: the contacts "near n0" of the gap summary: |n - n0| <= GAP_NEAR (n between beads n-1, n)
GAP_NEAR = 4


from .errors import AnalysisError  # noqa: E402,F401 (raised here, defined without xarray)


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


# -- derivatives --------------------------------------------------------------------------------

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


def bootstrap_beta(t: np.ndarray, log10_m2: np.ndarray, points_per_decade: int,
                   params: AnalysisParams) -> tuple[np.ndarray, np.ndarray]:
    """Bootstrap band of beta: resample realizations (rows of log10_m2) with replacement."""
    return bootstrap_band(log10_m2.shape[0], params, lambda idx: beta_curve(
        t, log10_m2[idx].mean(axis=0), points_per_decade, params.smoothing_decades)[1])


def bootstrap_band(R: int, params: AnalysisParams, curve) -> tuple[np.ndarray, np.ndarray]:
    """(low, high) of ``curve(idx)`` over ``params.n_bootstrap`` draws of R realization indices
    with replacement (rng seeded by ``params.seed``), at ``params.confidence``."""
    rng = np.random.default_rng(params.seed)
    b = np.array([curve(rng.integers(0, R, R)) for _ in range(params.n_bootstrap)])
    q = (1 - params.confidence) / 2
    return np.quantile(b, q, axis=0), np.quantile(b, 1 - q, axis=0)


def half_window_points(x: np.ndarray, smoothing_decades: float) -> int:
    """Half a LOWESS window of ``smoothing_decades``, in points of the uniform log10 t grid x."""
    return int(math.ceil(0.5 * smoothing_decades * (x.size - 1) / (x[-1] - x[0]))) \
        if x[-1] > x[0] else 0


def paired_beta_difference(t: np.ndarray, log10_m2_a: np.ndarray, log10_m2_b: np.ndarray,
                           points_per_decade: int, params: AnalysisParams
                           ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(log10 t grid, beta_a - beta_b, its band low, high) for two ensembles of the same chains.

    Row i of both arrays must be the same realization (the same radii: seed, N and alpha
    equal), run two ways (two kinds of excitation, two amplitudes), sampled at the same times
    t.  The bootstrap resamples the rows of both together (one index draw for both), so
    whatever the two runs share chain by chain cancels in the difference: where their
    chain-to-chain variations are positively correlated, its band is narrower than the two
    bands of ``bootstrap_beta`` taken as independent.
    """
    if log10_m2_a.shape != log10_m2_b.shape:
        raise AnalysisError(f"paired ensembles differ in shape: {log10_m2_a.shape} and "
                            f"{log10_m2_b.shape} (realizations, times); both need the same")
    sm = params.smoothing_decades
    x, beta_a = beta_curve(t, log10_m2_a.mean(axis=0), points_per_decade, sm)
    beta_b = beta_curve(t, log10_m2_b.mean(axis=0), points_per_decade, sm)[1]
    lo, hi = bootstrap_band(log10_m2_a.shape[0], params, lambda idx: (
        beta_curve(t, log10_m2_a[idx].mean(axis=0), points_per_decade, sm)[1]
        - beta_curve(t, log10_m2_b[idx].mean(axis=0), points_per_decade, sm)[1]))
    return x, beta_a - beta_b, lo, hi


def compare_paired(ds_a: xr.Dataset, ds_b: xr.Dataset, params: Optional[AnalysisParams] = None,
                   names: tuple[str, str] = ("a", "b")) -> dict:
    """beta_a - beta_b of two run Datasets of the same chains, with its paired bootstrap band,
    at t_max (one-sided, as ``beta_last``) and where the centred fits last apply (as
    ``beta_centered``).

    The runs must share seed, N and alpha (their specs), the realization indices and the
    sample times (so dt, t_max and output.points_per_decade too: of the amplitude map's
    points, the two kinds pair at 9 of the 13 grid amplitudes and at the two `_cross` ones; at
    0.215, 0.464, 46.4 and 100 their dt differ); a realization that blew up in either is left out of both.  Returns a dict:
    ``realizations`` (how many were paired), ``t_last``, ``diff_last``, ``diff_last_ci``,
    ``t_centered``, ``diff_centered``, ``diff_centered_ci``.
    """
    import yaml

    p = params or AnalysisParams()
    for ds, name in ((ds_a, names[0]), (ds_b, names[1])):
        check_run(ds, name)
    sa, sb = yaml.safe_load(ds_a.attrs["spec"]), yaml.safe_load(ds_b.attrs["spec"])
    for what, va, vb in (("seed", sa["ensemble"].get("seed"), sb["ensemble"].get("seed")),
                         ("N", sa["chain"]["N"], sb["chain"]["N"]),
                         ("alpha", sa["chain"].get("alpha"), sb["chain"].get("alpha"))):
        if va != vb:
            raise AnalysisError(f"{names[0]} and {names[1]} are not the same chains: {what} "
                                f"{va} against {vb} (pairing needs equal seed, N and alpha)")
    ra, rb = ds_a["realization"].values, ds_b["realization"].values
    if not np.array_equal(ra, rb):
        k = next((i for i in range(min(ra.size, rb.size)) if ra[i] != rb[i]), min(ra.size, rb.size))
        first = (f"realization {ra[k]} against {rb[k]} at position {k}"
                 if k < min(ra.size, rb.size) else f"{ra.size} against {rb.size} realizations")
        raise AnalysisError(f"{names[0]} and {names[1]} hold different realizations ({first}); "
                            f"pairing needs the same indices")
    t = ds_a["time"].values.astype(np.float64)
    if not np.array_equal(t, ds_b["time"].values):
        ia, ib = sa["integration"], sb["integration"]
        raise AnalysisError(f"{names[0]} and {names[1]} have different sample times (dt "
                            f"{ia.get('dt')} against {ib.get('dt')}, t_max {ia.get('t_max')} "
                            f"against {ib.get('t_max')}); pairing needs the same dt, t_max and "
                            f"points_per_decade")
    ok = _not_blown_up(ds_a) & _not_blown_up(ds_b)
    ok &= np.all(ds_a["m2"].values > 0, axis=1) & np.all(ds_b["m2"].values > 0, axis=1)
    need = max(2, p.min_realizations_bootstrap)
    if ok.sum() < need:
        raise AnalysisError(f"only {int(ok.sum())} realization(s) usable in both; a paired "
                            f"band needs at least {need}")
    ppd = int(sa.get("output", {}).get("points_per_decade", 50))
    x, d, lo, hi = paired_beta_difference(t, np.log10(ds_a["m2"].values[ok]),
                                          np.log10(ds_b["m2"].values[ok]), ppd, p)
    kc = centred_index(x.size, half_window_points(x, p.smoothing_decades))
    return {"realizations": int(ok.sum()),
            "t_last": float(10 ** x[-1]), "diff_last": float(d[-1]),
            "diff_last_ci": (float(lo[-1]), float(hi[-1])),
            "t_centered": float(10 ** x[kc]), "diff_centered": float(d[kc]),
            "diff_centered_ci": (float(lo[kc]), float(hi[kc]))}


# -- participation, profiles, fronts ------------------------------------------------------------

def time_average(t: np.ndarray, y: np.ndarray, t0: float, t1: float) -> np.ndarray:
    """Trapezoidal time average of y (last axis over t) on [t0, t1] (linear interpolation)."""
    inside = (t > t0) & (t < t1)
    tt = np.concatenate([[t0], t[inside], [t1]])
    y = np.atleast_2d(y)
    yy = np.stack([np.interp(tt, t, row) for row in y])
    return np.trapezoid(yy, tt, axis=-1) / (t1 - t0)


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


def symmetrized_profile(offset: np.ndarray, h: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(r, <h>(r)) for r = |n - n0| = 1, 2, ...: the mean of the two sides where both exist."""
    r = np.abs(offset)
    rmax = int(r.max())
    s = np.bincount(r, weights=h, minlength=rmax + 1)
    c = np.bincount(r, minlength=rmax + 1)
    rr = np.arange(rmax + 1)
    keep = (rr >= 1) & (c > 0)
    return rr[keep], s[keep] / c[keep]


def profile_slope(offset: np.ndarray, h: np.ndarray, r_min: float, r_max: float,
                  bins_per_decade: int = 20) -> tuple[float, float, int]:
    """Tail slope eta of <h> ~ |n - n0|^-eta fitted on r_min <= |n - n0| <= r_max.

    The symmetrized profile is averaged (geometric means) in log-spaced bins
    (bins_per_decade) so that every decade weighs the same, then fitted by OLS in log-log.
    Returns (eta, its standard error, number of bins used).
    """
    r, hr = symmetrized_profile(offset, h)
    sel = (r >= r_min) & (r <= r_max) & (hr > 0)
    if sel.sum() < 3:
        return float("nan"), float("nan"), 0
    lr = np.log10(r[sel])
    edges = np.arange(lr.min(), lr.max() + 1.0 / bins_per_decade, 1.0 / bins_per_decade)
    which = np.digitize(lr, edges)
    lh = np.log10(hr[sel])
    xb, yb = [], []
    for b in np.unique(which):  # geometric means in each bin: exact for a power law
        m = which == b
        xb.append(10 ** lr[m].mean())
        yb.append(10 ** lh[m].mean())
    slope, se, _ = fit_power_law(np.array(xb), np.array(yb))
    return -slope, se, len(xb)


#: the front: the outermost bead with |v| >= FRONT_THRESHOLD max |v| -- the leading edge.
#: Ahead of it the motion falls off faster than exponentially (the discrete light cone), so
#: the edge moves by a few sites between 1e-4 and 1e-9 (docs/ANALYSIS.md)
FRONT_THRESHOLD = 1e-6
FRONT_WIDTH = 0.1  # the leading pulse: within this fraction of n_f (>= 10 beads) of the edge
#: a pulse front: the leading pulse carries at least this fraction of max |v| (u >= 10 and
#: F = 0: 0.1-0.65; F > 0 with u <= 1: a linear precursor of 4e-4 - 1.2e-2 of it)
FRONT_PULSE_FRACTION = 0.05


def leading_pulse(v: np.ndarray, n0: int) -> tuple[int, int]:
    """(n_f, index of the peak) of the leading pulse of a velocity snapshot v over beads.

    n_f = |n - n0| of the outermost bead (either side) with |v_n| >= FRONT_THRESHOLD max|v|;
    the peak is the largest |v| among the beads with |n - n0| >= n_f - w,
    w = max(10, FRONT_WIDTH n_f): the leading pulse, not the core.
    """
    a = np.abs(v)
    r = np.abs(np.arange(v.size) - n0)
    nf = int(r[a >= FRONT_THRESHOLD * a.max()].max())
    lead = np.flatnonzero(r >= nf - max(10, int(FRONT_WIDTH * nf)))
    return nf, int(lead[np.argmax(a[lead])])


def is_pulse_front(v: np.ndarray, n0: int) -> bool:
    """Is the leading pulse of snapshot v a pulse carrying the motion (its peak >=
    FRONT_PULSE_FRACTION max |v|), rather than a small precursor ahead of a core?"""
    a = np.abs(v)
    return bool(a[leading_pulse(v, n0)[1]] >= FRONT_PULSE_FRACTION * a.max())


def velocity_front(v: np.ndarray, n0: int) -> tuple[int, float]:
    """(n_f, amplitude) of the leading pulse (see leading_pulse) of a velocity snapshot v."""
    nf, k = leading_pulse(v, n0)
    return nf, float(abs(v[k]))


def pulse_width(v: np.ndarray, n0: int) -> int:
    """Full width at half maximum (beads) of the leading pulse of a velocity snapshot v."""
    a = np.abs(v)
    k = leading_pulse(v, n0)[1]
    lo = hi = k
    while lo > 0 and a[lo - 1] >= 0.5 * a[k]:
        lo -= 1
    while hi < a.size - 1 and a[hi + 1] >= 0.5 * a[k]:
        hi += 1
    return hi - lo + 1


# -- the run-file analysis ----------------------------------------------------------------------

#: bytes of a variable read at once when reducing over realizations (bounded memory)
REDUCE_BLOCK_BYTES = 8 * 1024 ** 2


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


def check_run(ds: xr.Dataset, name: str = "run") -> None:
    missing = [v for v in REQUIRED_RUN_VARIABLES if v not in ds]
    if "spec" not in ds.attrs or missing:
        what = f"missing variables {', '.join(missing)}" if missing else "no 'spec' attribute"
        raise AnalysisError(f"{name} is not a granchain run file ({what})")
    if ds.sizes.get("realization", 0) < 1 or ds.sizes.get("time", 0) < 3:
        raise AnalysisError(f"{name} has no realizations or fewer than 3 sample times")


def run_label(attrs: dict) -> str:
    """Legend label of a run from its parameters: model, alpha, u or u-dot, F = 0."""
    model = attrs.get("model", "?")
    amp = attrs.get("amplitude", float("nan"))
    sym = "u" if attrs.get("excitation") == "displacement" else "u̇"
    parts = [model if model == "harmonic" else "Hertz", f"α={attrs.get('alpha', float('nan')):g}"]
    if model != "harmonic":
        parts.append(f"{sym}={amp:g}")
    else:
        parts.append("displacement" if sym == "u" else "momentum")
    if not int(attrs.get("precompression", 1)):
        parts.append("F=0")
    return " ".join(parts)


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


def _not_blown_up(ds: xr.Dataset) -> np.ndarray:
    """Mask of the realizations whose m2 is finite throughout and that did not blow up."""
    ok = np.all(np.isfinite(ds["m2"].values), axis=1)
    if "blow_up_time" in ds:
        ok &= ~np.isfinite(ds["blow_up_time"].values)
    return ok


def _usable(ds: xr.Dataset, p: AnalysisParams, name: str) -> tuple[xr.Dataset, list]:
    """The realizations that did not blow up (lazily selected), and those excluded."""
    ok = _not_blown_up(ds)
    excluded = [int(i) for i in ds["realization"].values[~ok]]
    if not ok.any():
        raise AnalysisError(f"{name}: every realization blew up; nothing to analyze")
    ds = ds.isel(realization=np.flatnonzero(ok))
    R = ds.sizes["realization"]
    if p.n_bootstrap > 0 and R < p.min_realizations_bootstrap:
        raise AnalysisError(f"{name} has {R} realization(s); a bootstrap band needs at least "
                            f"{p.min_realizations_bootstrap} (or use --bootstrap 0)")
    return ds, excluded


def analyze(ds: xr.Dataset, params: Optional[AnalysisParams] = None,
            name: str = "run") -> xr.Dataset:
    """Derive beta, <P>, <P>*, <h_n0>, profiles, gap maps and fronts from one run Dataset:
    the reducers that the observable rows name (observables.ROWS), one function each."""
    import yaml

    from .observables import ROWS

    p = params or AnalysisParams()
    check_run(ds, name)
    ds, excluded = _usable(ds, p, name)
    spec = yaml.safe_load(ds.attrs["spec"])
    ctx = Reduction(ds, p, name, int(spec.get("output", {}).get("points_per_decade", 50)),
                    int(ds.attrs.get("n0", spec["chain"]["N"] // 2)),
                    ds["time"].values.astype(np.float64), ds.sizes["realization"])
    out, coords, attrs = {}, {}, {}
    for row in ROWS:
        for fn in row.reducers:
            o, c, a = globals()[fn](ctx)
            out.update(o)
            coords.update(c)
            attrs.update(a)
    meta = {k: v for k, v in ds.attrs.items() if k not in ("history",)}
    meta.update({
        "title": "granchain analysis",
        "source_run": name,
        "label": run_label(ds.attrs),
        "realizations_used": ctx.R,
        "realizations_excluded": ", ".join(map(str, excluded)) or "none",
    })
    meta.update(attrs)
    return xr.Dataset(out, coords=coords, attrs=meta)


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
        "log10_m2_mean": (("time",), mean_lm2, {"units": "1",
                                                "long_name": "<log10 m2> over realizations "
                                                             "(m2 in sites^2)"}),
        "log10_m2_std": (("time",), lm2.std(axis=0, ddof=1) if R > 1 else np.zeros_like(t),
                         {"units": "1",
                          "long_name": "standard deviation of log10 m2 over realizations "
                                       "(m2 in sites^2)"}),
        "beta": (("beta_time",), beta, {"units": "1", "long_name":
                                        "beta = d<log10 m2>/d log10 t (LOWESS + FD8)"}),
    }
    coords = {
        "time": ("time", t, {"units": T, "long_name": "time" + IN_T}),
        "beta_time": ("beta_time", 10 ** x, {"units": T, "long_name":
                                             "time of the log10-uniform beta grid" + IN_T}),
    }
    if p.n_bootstrap > 0:
        lo, hi = bootstrap_beta(t, lm2, ppd, p)
        band = f"{100 * p.confidence:g}% bootstrap band over realizations"
        out["beta_ci_low"] = (("beta_time",), lo, {"units": "1", "long_name": f"beta, {band}, low"})
        out["beta_ci_high"] = (("beta_time",), hi, {"units": "1",
                                                    "long_name": f"beta, {band}, high"})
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
    attrs.update(beta_end_attrs(10 ** x, beta, half,
                                *((out["beta_ci_low"][1], out["beta_ci_high"][1])
                                  if p.n_bootstrap > 0 else (None, None))))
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


def reduce_participation(ctx: Reduction) -> tuple[dict, dict, dict]:
    """<P>, its standard error and <P>* (the time average over the run's last half-decade)."""
    ds, t, R = ctx.ds, ctx.t, ctx.R
    out = {}
    P = ds["participation"].values
    out["participation_mean"] = (("time",), P.mean(axis=0), {"units": "1",
                                                             "long_name": "<P>, in sites"})
    out["participation_sem"] = (("time",), P.std(axis=0, ddof=1) / math.sqrt(R) if R > 1
                                else np.full(t.size, np.nan),
                                {"units": "1", "long_name": "standard error of <P>, in sites"})
    pstar, pstar_se, (ta, tb) = participation_star(t, P)
    out["participation_star"] = ((), pstar, {
        "units": "1", "long_name": f"<P>*: <P> time-averaged over {ta:g} <= t <= {tb:g}, in sites",
        "standard_error": pstar_se, "t_start": ta, "t_end": tb})
    return out, {}, {}


def reduce_center_energy(ctx: Reduction) -> tuple[dict, dict, dict]:
    """<h_n0>: the mean energy share of the excited bead."""
    out = {}
    out["center_energy_mean"] = (("time",), ctx.ds["center_energy"].values.mean(axis=0),
                                 {"units": "1", "long_name": "<h_n0>, energy share of bead n0"})
    return out, {}, {}


def reduce_energy_error(ctx: Reduction) -> tuple[dict, dict, dict]:
    """The largest energy error of each realization and of the run."""
    ds, out, coords = ctx.ds, {}, {}
    out["energy_error_max"] = (("realization",), ds["energy_error"].values.max(axis=1),
                               {"units": "1", "long_name": "largest |H(t)-H(0)|/H(0) of each "
                                                           "realization"})
    coords["realization"] = ("realization", ds["realization"].values,
                             {"standard_name": "realization", "units": "1",
                              "long_name": "disorder realization index"})
    if "dt_used" in ds:  # the step each realization kept: dt, or dt / 2^k after k retries
        out["dt_used"] = (("realization",), ds["dt_used"].values, dict(ds["dt_used"].attrs))
    return out, coords, {"energy_error_max": float(np.max(ds["energy_error"].values))}


def reduce_profiles(ctx: Reduction) -> tuple[dict, dict, dict]:
    """<h_n> over realizations and the tail slope eta of each profile."""
    ds, p, n0, T, IN_T = ctx.ds, ctx.p, ctx.n0, ctx.T, ctx.IN_T
    out, coords = {}, {}
    if not ("energy_profile" in ds):
        return out, coords, {}
    prof = mean_over_realizations(ds["energy_profile"])  # (profile_time, bead)
    offset = ds["bead"].values - n0
    inner = (ds["bead"].values >= 1) & (ds["bead"].values <= ds.sizes["bead"] - 2)
    tp = ds["profile_time"].values
    coords["profile_time"] = ("profile_time", tp, {"units": T, "long_name":
                                                   "time of the energy profiles" + IN_T})
    coords["offset"] = ("offset", offset, {"units": "1", "long_name": "n - n0"})
    out["energy_profile_mean"] = (("profile_time", "offset"), prof,
                                  {"units": "1", "long_name": "<h_n> over realizations"})
    out.update(profile_fits(offset[inner], prof[:, inner], tp, p))
    return out, coords, {}


def profile_fits(offset: np.ndarray, prof: np.ndarray, times: np.ndarray,
                 p: AnalysisParams) -> dict:
    """The analysis variables eta, eta_se, eta_inner, eta_inner_se and eta_r_max of the mean
    profiles prof (profile time, bead) at ``times``, against offset n - n0."""
    out = {}
    rmax = p.eta_max_fraction * np.asarray(times, dtype=np.float64)
    binning = "log-binned (20 bins/decade, geometric means), OLS in log-log"
    for name, r_min, long_name in (
            ("eta", p.eta_min, "tail slope eta of <h> ~ |n-n0|^-eta"),
            ("eta_inner", p.eta_inner_min,
             "eta fitted from closer in, over the localized core too")):
        fit = [profile_slope(offset, prof[j], r_min, r_hi)[:2] for j, r_hi in enumerate(rmax)]
        out[name] = (("profile_time",), np.array([f[0] for f in fit]), {
            "units": "1", "long_name": long_name,
            "fit_range": f"{r_min:g} <= |n-n0| <= {p.eta_max_fraction:g} t, {binning}"})
        out[f"{name}_se"] = (("profile_time",), np.array([f[1] for f in fit]),
                             {"units": "1", "long_name": f"standard error of {name} (OLS)"})
    out["eta_r_max"] = (("profile_time",), np.array(rmax),
                        {"units": "1", "long_name": "upper end of the eta fit range, in sites"})
    return out


def reduce_gaps(ctx: Reduction) -> tuple[dict, dict, dict]:
    """The fraction of realizations whose contact n is open, at each gap time (from t = 0);
    the fraction in which it was ever open; of those with a gap near n0 by each time."""
    ds, n0, T, IN_T = ctx.ds, ctx.n0, ctx.T, ctx.IN_T
    out, coords = {}, {}
    if not ("gap_open" in ds):
        return out, coords, {}
    coords["gap_time"] = ("gap_time", ds["gap_time"].values, {"units": T,
                                                              "long_name": "time" + IN_T})
    coords["contact"] = ("contact", ds["contact"].values, {"units": "1",
                                                           "long_name": "contact n"})
    coords["contact_offset"] = ("contact", ds["contact"].values - n0 - 0.5,
                                {"units": "1", "long_name": "contact position n - 1/2 - n0"})
    prob = mean_over_realizations(ds["gap_open"])
    out["gap_probability"] = (("gap_time", "contact"), prob,
                              {"units": "1", "long_name":
                               "fraction of realizations whose contact n is open"})
    attrs = {"gap_near_contacts": f"|n - n0| <= {GAP_NEAR}"}
    tg = ds["gap_time"].values
    n0_col = np.flatnonzero(ds["contact"].values == n0)
    if tg.size and tg[0] == 0 and n0_col.size:
        attrs["gap_open_t0_n0"] = float(prob[0, n0_col[0]])
    if "gap_ever_open" not in ds:  # run files from before version 0.3
        return out, coords, attrs
    out["gap_ever_probability"] = (("contact",), mean_over_realizations(ds["gap_ever_open"]),
                                   {"units": "1", "long_name": "fraction of realizations in "
                                    "which contact n was ever open (checked before every kick)"})
    first = ds["gap_first_open_time"].values  # (realization, contact): R x 2 half_width
    near = np.abs(ds["contact"].values - n0) <= GAP_NEAR
    f = np.where(np.isnan(first), np.inf, first)  # never open: inf
    first_any, first_near = f.min(axis=1), f[:, near].min(axis=1)
    out["gap_opened_fraction"] = (("gap_time",), (first_near[None, :] <= tg[:, None]).mean(axis=1),
                                  {"units": "1", "long_name": "fraction of realizations in which "
                                   f"a contact with |n - n0| <= {GAP_NEAR} was open at some kick "
                                   "by time t"})
    attrs["gap_ever_near"] = float(np.isfinite(first_near).mean())
    attrs["gap_ever_any"] = float(np.isfinite(first_any).mean())
    attrs["gap_ever_any_contacts"] = (f"{int(ds['contact'].values[0])} .. "
                                      f"{int(ds['contact'].values[-1])} (every observed contact)")
    return out, coords, attrs


def reduce_spacetime(ctx: Reduction) -> tuple[dict, dict, dict]:
    """log10 E_n of the space-time maps."""
    ds, n0 = ctx.ds, ctx.n0
    out, coords = {}, {}
    if not ("spacetime_energy" in ds and ds.sizes.get("map_realization", 0) > 0):
        return out, coords, {}
    for c in ("map_realization", "map_time", "map_bead"):
        coords[c] = (c, ds[c].values, dict(ds[c].attrs))
    coords["map_offset"] = ("map_bead", ds["map_bead"].values - n0,
                            {"units": "1", "long_name": "n - n0 of the space-time map"})
    with np.errstate(divide="ignore"):
        out["log10_spacetime_energy"] = (
            ("map_realization", "map_time", "map_bead"),
            np.log10(ds["spacetime_energy"].values),
            {"units": "1", "long_name": "log10 E_n, E_n in normalized energy units "
                                              "(joules: times energy_unit_J)"})
    return out, coords, {}


def reduce_velocities(ctx: Reduction) -> tuple[dict, dict, dict]:
    """Normalized velocity snapshots, the leading pulse (front position, amplitude) and gamma."""
    ds, n0 = ctx.ds, ctx.n0
    out, coords = {}, {}
    if not ("velocity" in ds and ds.sizes.get("velocity_realization", 0) > 0):
        return out, coords, {}
    v = ds["velocity"].values  # (vr, vt, bead)
    for c in ("velocity_realization", "velocity_time"):
        coords[c] = (c, ds[c].values, dict(ds[c].attrs))
    coords["offset"] = ("offset", ds["bead"].values - n0,
                        {"units": "1", "long_name": "n - n0"})
    vmax = np.abs(v).max(axis=2, keepdims=True)
    vmax[vmax == 0] = 1.0
    out["velocity_normalized"] = (("velocity_realization", "velocity_time", "offset"),
                                  v / vmax, {"units": "1", "long_name":
                                             "du_n/dt / max_n |du_n/dt|"})
    out.update(fronts(v, n0))
    return out, coords, {}


def fronts(v: np.ndarray, n0: int) -> dict:
    """The analysis variables front_position, front_amplitude, front_is_pulse, gamma and
    gamma_se of velocity snapshots v (velocity realization, velocity time, bead)."""
    out = {}
    nf = np.zeros(v.shape[:2])
    amp = np.zeros(v.shape[:2])
    pulse = np.zeros(v.shape[:2], np.uint8)
    gam, gse = [], []
    for a in range(v.shape[0]):
        for b in range(v.shape[1]):
            nf[a, b], amp[a, b] = velocity_front(v[a, b], n0)
            pulse[a, b] = is_pulse_front(v[a, b], n0)
        g, s = np.nan, np.nan  # gamma only where every snapshot's front is a pulse
        if v.shape[1] >= 2 and pulse[a].all():
            g, s, _ = fit_power_law(nf[a], amp[a])
        gam.append(g)
        gse.append(s)
    out["front_position"] = (("velocity_realization", "velocity_time"), nf,
                             {"units": "1", "long_name":
                              "front position n_f = |n - n0| of the outermost bead with "
                              f"|du_n/dt| >= {FRONT_THRESHOLD:g} max |du_n/dt| (the leading "
                              "edge), in sites"})
    out["front_amplitude"] = (("velocity_realization", "velocity_time"), amp,
                              {"units": "1",
                               "long_name": "front amplitude: max |du_n/dt| within "
                                            f"max(10, {FRONT_WIDTH:g} n_f) sites of the edge "
                                            "(the leading pulse), normalized velocity "
                                            "delta~ omega_c"})
    out["front_is_pulse"] = (("velocity_realization", "velocity_time"), pulse,
                             {"units": "1", "long_name":
                              "1 where the leading pulse carries >= "
                              f"{FRONT_PULSE_FRACTION:g} of max |du_n/dt| (a pulse front), 0 "
                              "where it is a small precursor ahead of a localized core"})
    out["gamma"] = (("velocity_realization",), np.array(gam),
                    {"units": "1", "long_name": "exponent of amplitude ~ n_f^gamma (OLS), NaN "
                                                "unless every snapshot's front is a pulse"})
    out["gamma_se"] = (("velocity_realization",), np.array(gse),
                       {"units": "1", "long_name": "standard error of gamma"})
    return out


# -- chaos: the Lyapunov exponent and the deviation vector distribution (docs/CHAOS.md) --------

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
    return np.array([x[j] - 1.0 >= x[0] - 1e-9 and
                     np.sum((x >= x[j] - 1.0 - 1e-9) & (x <= x[j])) >= CHAOS_MIN_SAMPLES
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
        sel = (x >= x[j] - 1.0 - 1e-9) & (x <= x[j])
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


def reduce_lyapunov(ctx: Reduction) -> tuple[dict, dict, dict]:
    """<log10 Lambda> with its bootstrap band, the slope d<log10 Lambda>/d log10 t (LOWESS +
    FD8, as beta), the chaotic fraction and onset, and the DVD's moments and distance from
    the energy's centre."""
    ds, p, ppd, t, R, T, IN_T = ctx.ds, ctx.p, ctx.ppd, ctx.t, ctx.R, ctx.T, ctx.IN_T
    out, coords, attrs = {}, {}, {}
    if "lyapunov" not in ds:
        return out, coords, attrs
    L = ds["lyapunov"].values
    with np.errstate(divide="ignore", invalid="ignore"):
        lL = np.where(L > 0, np.log10(np.where(L > 0, L, 1.0)), np.nan)
    # the slope and its band from the first sample after which every realization has
    # Lambda > 0 (early on ||w|| can dip below ||w(0)||)
    bad = ~np.all(np.isfinite(lL), axis=0)
    k0 = int(np.flatnonzero(bad)[-1]) + 1 if bad.any() else 0
    mean = np.full(t.size, np.nan)
    std = np.full(t.size, np.nan)
    mean[k0:] = lL[:, k0:].mean(axis=0)
    std[k0:] = lL[:, k0:].std(axis=0, ddof=1) if R > 1 else 0.0
    out["log10_lyapunov_mean"] = (("time",), mean, {
        "units": "1", "long_name": "<log10 Lambda> over realizations (Lambda in units of "
                                   "omega_c), NaN before every realization has Lambda > 0"})
    out["log10_lyapunov_std"] = (("time",), std, {
        "units": "1", "long_name": "standard deviation of log10 Lambda over realizations"})
    tt = t[k0:]
    if tt.size >= 9 and tt[-1] > tt[0]:
        x, slope = beta_curve(tt, mean[k0:], ppd, p.smoothing_decades)
        coords["lyapunov_time"] = ("lyapunov_time", 10 ** x, {
            "units": T, "long_name": "time of the log10-uniform Lambda-slope grid" + IN_T})
        out["lyapunov_slope"] = (("lyapunov_time",), slope, {
            "units": "1", "long_name": "d<log10 Lambda>/d log10 t (LOWESS + FD8, as beta): "
                                       "-1 for regular motion, towards 0 where chaos persists"})
        half = int(math.ceil(0.5 * p.smoothing_decades * (x.size - 1) / (x[-1] - x[0])))
        kc = centred_index(slope.size, half)
        attrs.update(lyapunov_slope_last=float(slope[-1]), lyapunov_slope_centered=float(slope[kc]),
                     lyapunov_slope_centered_time=float(10 ** x[kc]))
        if p.n_bootstrap > 0:
            lo, hi = bootstrap_beta(tt, lL[:, k0:], ppd, p)
            band = f"{100 * p.confidence:g}% bootstrap band over realizations"
            out["lyapunov_slope_ci_low"] = (("lyapunov_time",), lo,
                                            {"units": "1", "long_name": f"Lambda slope, {band}, low"})
            out["lyapunov_slope_ci_high"] = (("lyapunov_time",), hi,
                                             {"units": "1", "long_name": f"Lambda slope, {band}, high"})
            attrs.update(lyapunov_slope_centered_ci_low=float(lo[kc]),
                         lyapunov_slope_centered_ci_high=float(hi[kc]))
    if p.n_bootstrap > 0:
        band = bootstrap_band(R, p, lambda idx: lL[idx, k0:].mean(axis=0))
        for name, edge in zip(("low", "high"), band):
            v = np.full(t.size, np.nan)
            v[k0:] = edge
            out[f"log10_lyapunov_ci_{name}"] = (("time",), v, {
                "units": "1", "long_name": f"<log10 Lambda>, {100 * p.confidence:g}% bootstrap "
                                           f"band over realizations, {name}"})
    slopes = decade_slopes(t, lL)
    judged = decade_judged(t)
    # a realization with Lambda <= 0 somewhere in the decade (NaN slope) has not diverged from
    # its neighbours: not chaotic there
    with np.errstate(invalid="ignore"):
        chaotic = slopes > CHAOS_SLOPE
    frac = np.where(judged, chaotic.mean(axis=0), np.nan)
    out["lyapunov_decade_slope"] = (("realization", "time"), slopes, {
        "units": "1", "long_name": "OLS slope of log10 Lambda against log10 t over the samples "
                                   "in [t/10, t], per realization (NaN where Lambda <= 0 in "
                                   "that decade: not chaotic)"})
    out["chaotic_fraction"] = (("time",), frac, {
        "units": "1", "long_name": f"fraction of realizations whose decade slope exceeds "
                                   f"{CHAOS_SLOPE:g} (chaotic at t)"})
    onset = chaos_onset(t, chaotic, judged)
    out["chaos_onset_time"] = (("realization",), onset, {
        "units": T, "long_name": "first time from which the realization is chaotic at every "
                                 "later sample, NaN if not chaotic at t_max" + IN_T})
    attrs.update(lyapunov_mean_from=float(t[k0]) if k0 < t.size else float("nan"))
    attrs.update(chaos_criterion=f"decade slope of log10 Lambda > {CHAOS_SLOPE:g}",
                 lyapunov_last=float(10 ** mean[-1]) if np.isfinite(mean[-1]) else float("nan"),
                 lyapunov_last_time=float(t[-1]),
                 chaotic_fraction_last=float(frac[-1]),
                 chaos_onset_median=float(np.nanmedian(onset)) if np.isfinite(onset).any()
                 else float("nan"))
    for name, long_name in (("dvd_m2", "<log10 m2 of the DVD> (m2 in sites^2)"),):
        out[f"log10_{name}_mean"] = (("time",), np.log10(ds[name].values).mean(axis=0),
                                     {"units": "1", "long_name": long_name})
    out["dvd_participation_mean"] = (("time",), ds["dvd_participation"].values.mean(axis=0),
                                     {"units": "1", "long_name": "<P> of the DVD, in sites"})
    dist = np.abs(ds["dvd_centroid"].values - ds["energy_centroid"].values)
    out["dvd_energy_distance_mean"] = (("time",), dist.mean(axis=0), {
        "units": "1", "long_name": "<|DVD centroid - energy centroid|> over realizations, in "
                                   "sites"})
    width = np.sqrt(ds["m2"].values)
    out["dvd_energy_distance_relative"] = (("time",), (dist / width).mean(axis=0), {
        "units": "1", "long_name": "<|DVD centroid - energy centroid| / sqrt(m2)>: the distance "
                                   "in units of the energy's width"})
    attrs.update(dvd_energy_distance_last=float(dist[:, -1].mean()),
                 dvd_energy_distance_relative_last=float((dist / width)[:, -1].mean()),
                 dvd_participation_last=float(ds["dvd_participation"].values[:, -1].mean()),
                 participation_last=float(ds["participation"].values[:, -1].mean()))
    return out, coords, attrs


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
                          {"units": T, "long_name": "time of the deviation vector distributions"
                                                    + IN_T})
    coords["offset"] = ("offset", offset, {"units": "1", "long_name": "n - n0"})
    out["dvd_mean"] = (("dvd_time", "offset"), mean_over_realizations(ds["dvd"]),
                       {"units": "1", "long_name": "<xi_n> over realizations"})
    front = ds["dvd_energy_front"].values[0]  # (dvd_time, side)
    reach = int(np.abs(front).max()) + DVD_MAP_MARGIN
    keep = np.abs(offset) <= reach
    coords["dvd_map_offset"] = ("dvd_map_offset", offset[keep],
                                {"units": "1", "long_name": "n - n0 of the DVD map"})
    xi = ds["dvd"].isel(realization=0).values[:, keep]
    with np.errstate(divide="ignore"):
        out["log10_dvd_map"] = (("dvd_time", "dvd_map_offset"), np.log10(xi), {
            "units": "1", "long_name": "log10 xi_n of realization "
                                       f"{int(ds['realization'].values[0])}",
            "realization": int(ds["realization"].values[0])})
    out["dvd_map_energy_front"] = (("dvd_time", "side"), front, {
        "units": "1", "long_name": "n - n0 of the energy's leading edges (left, right) in the "
                                   "DVD map's realization"})
    coords["side"] = ("side", np.array([-1, 1], np.int64), {"units": "1",
                                                            "long_name": "-1: left, 1: right"})
    return out, coords, {}


def summary_row(a: xr.Dataset) -> dict:
    """One row of the summary table of an analysis Dataset."""
    return {
        "run": a.attrs.get("source_run", "?"),
        "label": a.attrs.get("label", ""),
        "R": int(a.attrs.get("realizations_used", 0)),
        "t": a.attrs.get("beta_last_time", float("nan")),
        "beta": a.attrs.get("beta_last", float("nan")),
        "ci": (a.attrs.get("beta_last_ci_low", float("nan")),
               a.attrs.get("beta_last_ci_high", float("nan"))),
        "beta_c": a.attrs.get("beta_centered", float("nan")),
        "t_c": a.attrs.get("beta_centered_time", float("nan")),
        "P*": float(a["participation_star"]),
        "P*_se": float(a["participation_star"].attrs.get("standard_error", float("nan"))),
        "max_err": a.attrs.get("energy_error_max", float("nan")),
        "lyapunov": a.attrs.get("lyapunov_last", float("nan")),
        "lyapunov_slope": a.attrs.get("lyapunov_slope_centered", float("nan")),
        "chaotic": a.attrs.get("chaotic_fraction_last", float("nan")),
        "P_dvd": a.attrs.get("dvd_participation_last", float("nan")),
        "dvd_distance": a.attrs.get("dvd_energy_distance_relative_last", float("nan")),
    }


def format_summary(rows: Sequence[dict]) -> str:
    """The summary table: beta at t_max (``beta*``: one-sided, it trails a beta that still
    changes) with its band, and beta where the centred stencil last applies (``beta_c`` at
    ``t_c``)."""
    from pathlib import Path

    head = (f"{'run':28s} {'parameters':28s} {'R':>4s} {'t':>8s} {'beta*':>6s} "
            f"{'beta* band':>15s} {'t_c':>8s} {'beta_c':>6s} {'<P>*':>12s} "
            f"{'max energy err':>14s}")
    lines = [head, "-" * len(head)]
    for r in rows:
        band = f"[{r['ci'][0]:.2f}, {r['ci'][1]:.2f}]" if np.isfinite(r["ci"][0]) else "-"
        pst = f"{r['P*']:.1f}±{r['P*_se']:.1f}" if np.isfinite(r["P*_se"]) else f"{r['P*']:.1f}"
        lines.append(f"{Path(str(r['run'])).name[-28:]:28s} {r['label'][:28]:28s} {r['R']:4d} "
                     f"{r['t']:8.3g} {r['beta']:6.2f} {band:>15s} {r.get('t_c', np.nan):8.3g} "
                     f"{r.get('beta_c', np.nan):6.2f} {pst:>12s} {r['max_err']:14.2e}")
    # the runs with tangent dynamics (Lambda(t_max) is NaN where some realization still has
    # Lambda <= 0 at t_max; its chaotic fraction is still defined)
    chaos = [r for r in rows if np.isfinite(r.get("lyapunov", np.nan))
             or np.isfinite(r.get("chaotic", np.nan))]
    if chaos:  # the runs with tangent dynamics: Lambda(t_max), its slope and chaotic fraction
        lines.append("")
        h2 = (f"{'run':28s} {'parameters':28s} {'Lambda(t_max)':>13s} {'slope_c':>8s} "
              f"{'chaotic':>8s} {'P_dvd':>8s} {'dvd-E/sqrt(m2)':>14s}")
        lines += [h2, "-" * len(h2)]
        for r in chaos:
            lines.append(f"{Path(str(r['run'])).name[-28:]:28s} {r['label'][:28]:28s} "
                         f"{r['lyapunov']:13.3e} {r['lyapunov_slope']:8.2f} {r['chaotic']:8.2f} "
                         f"{r['P_dvd']:8.1f} {r['dvd_distance']:14.2f}")
    lines.append("beta* at t_max comes from one-sided LOWESS and stencils and trails a beta that "
                 "still changes; beta_c is beta where the centred ones last apply (t_c)")
    if chaos:
        lines.append(f"Lambda(t_max) = 10^<log10 Lambda>; slope_c: d<log10 Lambda>/d log10 t where "
                     f"centred (-1 regular, -> 0 chaotic); chaotic: fraction with a decade slope "
                     f"> {CHAOS_SLOPE:g} at t_max; P_dvd: <P> of the deviation vector "
                     f"distribution; dvd-E: <|its centroid - the energy's|> / sqrt(m2), at t_max")
    return "\n".join(lines)
